"""The sensors' payload compensation, alone, against Newton's law summed over point masses.

``payload_wrench`` uses the rigid-body (Newton-Euler) form: the payload's mass, centre of mass and
inertia, and the tool's measured acceleration and rotation. The reference here never forms an
inertia tensor's dynamics: the payload is a handful of point masses moving with the rigid motion,
each obeying ``m a = f``, and the wrench the parent must exert follows from summing them. The
kernel must recover, from that reading, the external wrench that was applied.
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.sim.scene import Payload
from drill_env.sim.sensors import payload_wrench

GRAVITY = np.array([0.0, 0.0, -9.81])


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _rigid_acceleration(
    at_sensor: np.ndarray,
    rotation: np.ndarray,
    origin_acceleration: np.ndarray,
    omega: np.ndarray,
    alpha: np.ndarray,
) -> np.ndarray:
    """Acceleration of a point fixed in the sensor frame (world axes), from the frame's motion."""
    lever = rotation @ at_sensor
    return origin_acceleration + np.cross(alpha, lever) + np.cross(omega, np.cross(omega, lever))


@pytest.mark.parametrize("seed", range(20))
def test_payload_compensation_recovers_the_external_wrench_on_moving_point_masses(seed: int) -> None:
    rng = np.random.default_rng(seed)
    # The payload: point masses at fixed places in the sensor frame, below it.
    masses = rng.uniform(0.05, 0.8, 5)
    points = rng.normal(scale=0.08, size=(5, 3))
    points[:, 2] += 0.1
    total = masses.sum()
    centre = masses @ points / total
    offsets = points - centre
    inertia = sum(m * (r @ r * np.eye(3) - np.outer(r, r)) for m, r in zip(masses, offsets, strict=True))
    payload = Payload(total, centre, inertia)

    # A rigid motion: the sensor frame's pose, its origin's acceleration, the spin.
    rotation = _random_rotation(rng)
    origin = rng.normal(scale=0.5, size=3)
    origin_acceleration = rng.normal(scale=2.0, size=3)
    omega = rng.normal(scale=3.0, size=3)
    alpha = rng.normal(scale=20.0, size=3)
    motion = (rotation, origin_acceleration, omega, alpha)

    # An external force at a point of the payload, and a pure torque.
    external_force = rng.normal(scale=20.0, size=3)
    external_torque = rng.normal(scale=2.0, size=3)
    applied_at = origin + rotation @ points[2]
    # Each mass: m_k a_k = f_k + m_k g. Summed: the parent's wrench (about the sensor origin)
    # plus the external wrench equals the rate of momentum less gravity.
    force_parent = -external_force
    torque_parent = -external_torque - np.cross(applied_at - origin, external_force)
    for m, point in zip(masses, points, strict=True):
        inertial = m * (_rigid_acceleration(point, *motion) - GRAVITY)
        force_parent = force_parent + inertial
        torque_parent = torque_parent + np.cross(rotation @ point, inertial)
    reading = np.concatenate([rotation.T @ force_parent, rotation.T @ torque_parent])

    reference_point = rng.normal(scale=0.5, size=3)
    out = np.empty(6)
    payload_wrench(
        reading,
        rotation.ravel(),
        origin,
        payload.packed(),
        _rigid_acceleration(centre, *motion) - GRAVITY,
        omega,
        alpha,
        reference_point,
        out,
    )
    np.testing.assert_allclose(out[:3], external_force, atol=1e-9)
    expected_torque = external_torque + np.cross(applied_at - reference_point, external_force)
    np.testing.assert_allclose(out[3:], expected_torque, atol=1e-9)


def test_payload_compensation_reads_zero_for_a_payload_at_rest() -> None:
    """At rest the parent carries the weight alone: nothing external is left."""
    payload = Payload(1.7, np.array([0.01, -0.02, 0.09]), np.diag([0.004, 0.005, 0.002]))
    rotation = _random_rotation(np.random.default_rng(2))
    origin = np.array([0.5, 0.1, 0.6])
    centre = origin + rotation @ payload.center_of_mass
    weight = payload.mass * GRAVITY
    # The parent holds the weight up: -m g, and its moment about the sensor origin.
    force_parent = -weight
    torque_parent = np.cross(centre - origin, -weight)
    reading = np.concatenate([rotation.T @ force_parent, rotation.T @ torque_parent])
    out = np.empty(6)
    zero = np.zeros(3)
    payload_wrench(reading, rotation.ravel(), origin, payload.packed(), -GRAVITY, zero, zero, centre, out)
    np.testing.assert_allclose(out, 0.0, atol=1e-12)
