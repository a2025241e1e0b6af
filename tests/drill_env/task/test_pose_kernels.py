"""The compiled pose kernels against the numpy expressions they replace (``drill_env.rotations``
and the guidance's, the person's and the observation's own), on random poses and the edge cases
of the rotations (no turn, a tiny one, a half turn, zero components).

Where numpy's BLAS sums 3 x 3 products as the kernels do (OpenBLAS on x86-64 with FMA) and its
``arctan2``, ``hypot`` and ``arccos`` are the C library's, which the kernels call (both checked on a
probe first), the kernels must give numpy's numbers to the bit, signed zeros included, as the
behaviour fingerprint needs; elsewhere they must agree to rounding. On a CPU with AVX-512 numpy
dispatches those three to SIMD loops of its own that differ from the C library's in the last bit
for some inputs (seen on an AMD EPYC with AVX-512); the kernels
are then held to rounding (and ``tests/test_fingerprint.py`` to its relative 1e-9: on that CPU
104 of its numbers differ in their last bits, docs/performance.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drill_env.rotations import cross, rotation_from_vector, rotation_vector, unit
from drill_env.task import pose_kernels as kernels

CASES = 400


def _blas_sums_as_the_kernels() -> bool:
    """Whether numpy's 3 x 3 products here are the kernels' chains of fused multiply-adds."""
    rng = np.random.default_rng(0)
    product = np.empty((3, 3))
    for _ in range(200):
        v, b = rng.normal(size=3), rng.normal(size=(3, 3))
        kernels.turned(v, 1.0, b, product)
        if not np.array_equal(product, rotation_from_vector(v) @ b):
            return False
    return True


def _numpy_math_is_the_c_librarys() -> bool:
    """Whether numpy's scalar ``arctan2``, ``hypot`` and ``arccos`` here are ``math``'s (the C
    library's, as the compiled kernels call it)."""
    rng = np.random.default_rng(0)
    for _ in range(500):
        y, x = rng.normal(size=2)
        cosine = math.tanh(y)
        if (
            np.arctan2(np.float64(y), np.float64(x)) != math.atan2(y, x)
            or np.hypot(np.float64(y), np.float64(x)) != math.hypot(y, x)
            or np.arccos(np.float64(cosine)) != math.acos(cosine)
        ):
            return False
    return True


EXACT = _blas_sums_as_the_kernels() and _numpy_math_is_the_c_librarys()


def same(got: object, want: object) -> None:
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    if EXACT:
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(want))
    else:
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(11)


def vector(rng: np.random.Generator) -> np.ndarray:
    """A rotation vector from none to a half turn, some components exactly (signed) zero."""
    scale = rng.choice([0.0, 1e-14, 1e-10, 1e-6, 0.1, 1.0, 3.0, np.pi - 1e-7, np.pi])
    v = rng.normal(size=3) * scale
    if rng.random() < 0.2:
        v[rng.integers(3)] = rng.choice([0.0, -0.0])
    return v


def rotation(rng: np.random.Generator) -> np.ndarray:
    return rotation_from_vector(vector(rng)) @ rotation_from_vector(rng.normal(size=3))


def test_the_rotation_functions_are_numpys(rng: np.random.Generator) -> None:
    matrix, turn = np.empty((3, 3)), np.empty(3)
    for _ in range(CASES):
        v, r, goal = vector(rng), rotation_from_vector(vector(rng)), rotation(rng)
        kernels.rotation_from_vector(v, matrix)
        same(matrix, rotation_from_vector(v))
        kernels.rotation_vector(r, turn)
        same(turn, rotation_vector(r))
        kernels.orientation_error(goal, r, turn)
        same(turn, rotation_vector(goal @ r.T))
        same(kernels.turn_angle(goal, r), np.linalg.norm(rotation_vector(goal @ r.T)))
        s = rng.random()
        kernels.turned(v, s, goal, matrix)
        same(matrix, rotation_from_vector(s * v) @ goal)
        axis = rng.normal(size=3)
        same(kernels.alignment_cosine(r, axis), r[:, 2] @ (axis / np.linalg.norm(axis)))


def test_distances_and_angles_are_numpys(rng: np.random.Generator) -> None:
    for _ in range(CASES):
        a, b, axis = vector(rng), rng.normal(size=3), unit(rng.normal(size=3))
        same(kernels.distance(a, b), np.linalg.norm(a - b))
        same(kernels.norm(a), np.linalg.norm(a))
        outward = -b
        same(
            kernels.bit_axis_error(b, axis), np.arctan2(np.linalg.norm(cross(outward, axis)), outward @ axis)
        )
        frame = np.stack([axis, unit(cross(axis, a + 1.0)), unit(rng.normal(size=3))], axis=1)
        local = frame.T @ unit(outward)
        phi, theta = np.arctan2(np.hypot(local[0], local[1]), local[2]), np.arctan2(local[1], local[0])
        same(kernels.axis_angles(frame, outward), (phi, theta))
        target_phi, target_theta = rng.uniform(0.0, 1.5), rng.uniform(-4.0, 4.0)
        wrapped = np.angle(np.exp(1j * (theta - target_theta)))
        same(kernels.bit_angle_errors(frame, b, target_phi, target_theta), (phi - target_phi, wrapped))


def test_the_guidance_twists_are_numpys(rng: np.random.Generator) -> None:
    twist = np.empty(6)
    for _ in range(CASES):
        tip, point, axis = rng.normal(size=3), rng.normal(size=3), unit(rng.normal(size=3))
        goal, now = rotation(rng), rotation(rng)
        kernels.axis_hold_twist(tip, point, axis, goal, now, 10.0, 7.0, twist)
        offset = tip - point
        lateral = offset - (offset @ axis) * axis
        same(twist, np.concatenate([-10.0 * lateral, 7.0 * rotation_vector(goal @ now.T)]))
        start, end, change = rng.normal(size=3), rng.normal(size=3), vector(rng)
        s, rate = rng.random(), rng.normal()
        kernels.path_tracking_twist(start, end, goal, change, s, rate, tip, now, 10.0, 7.0, twist)
        reference = start + s * (end - start)
        turned = rotation_from_vector(s * change) @ goal
        same(
            twist,
            np.concatenate(
                [
                    rate * (end - start) + 10.0 * (reference - tip),
                    rate * change + 7.0 * rotation_vector(turned @ now.T),
                ]
            ),
        )


def test_the_handle_on_a_sub_movement_is_numpys(rng: np.random.Generator) -> None:
    out = np.empty(18)
    for _ in range(CASES):
        # The tool's rotations as the cell holds them: views into MuJoCo's site matrices.
        site_xmat = np.stack([rotation(rng).reshape(9), rotation(rng).reshape(9)])
        tip_rotation, handle_rotation = site_xmat[0].reshape(3, 3), site_xmat[1].reshape(3, 3)
        tip, handle = rng.normal(size=3), rng.normal(size=3)
        start, goal, start_rotation, change = (
            rng.normal(size=3),
            rng.normal(size=3),
            rotation(rng),
            vector(rng),
        )
        s, rate = rng.random(), rng.normal()
        kernels.handle_on_path(
            tip, tip_rotation, handle, handle_rotation, start, goal, start_rotation, change, s, rate, out
        )
        tip_to_handle = tip_rotation.T @ (handle - tip)
        turned = rotation_from_vector(s * change) @ start_rotation
        angular = rate * change
        want = np.concatenate(
            [
                start + s * (goal - start) + turned @ tip_to_handle,
                (turned @ (tip_rotation.T @ handle_rotation)).reshape(9),
                rate * (goal - start) + cross(angular, turned @ tip_to_handle),
                angular,
            ]
        )
        same(out, want)


def test_the_tip_seen_from_a_target_is_numpys(rng: np.random.Generator) -> None:
    out = np.empty(8)
    for _ in range(CASES):
        frame, point, axis = rotation(rng), rng.normal(size=3), unit(rng.normal(size=3))
        tip, bit = rng.normal(size=3), unit(rng.normal(size=3))
        kernels.tip_in_frame(frame, point, axis, tip, bit, out)
        outward = -bit
        error = np.arctan2(np.linalg.norm(cross(outward, axis)), outward @ axis)
        same(out, [*(frame.T @ (tip - point)), *(frame.T @ bit), np.linalg.norm(tip - point), error])
