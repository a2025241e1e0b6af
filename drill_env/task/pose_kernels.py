"""The pose arithmetic of the guidance and the person, compiled: numpy's numbers, to the bit.

Every operator period (50 Hz) the guidance turns the tool along its alignment or holds it on the
drilling axis, and the person works out where the handle goes on a sub-movement. In numpy each
3-vector or 3 x 3 step of it costs a microsecond or more of call overhead for a few flops, and
these computations take some twenty steps each; a kernel here does one in a single call.

They give what the numpy expressions of ``drill_env.rotations`` and of their callers give, to
the last bit (the behaviour fingerprint checks it, ``tests/fingerprint.py``): each operation is
numpy's, in numpy's order. numpy hands 3 x 3 products to OpenBLAS, whose kernels on x86-64 with
FMA sum each entry as a chain of fused multiply-adds from a zero accumulator (``_matmul``), a
matrix times a vector in the order of ``_matvec``, a transposed matrix times a vector and a dot
product in plain order from zero (``_matvec_t``, ``_dot``); the rest is elementwise or libm's
(``sin``, ``cos``, ``acos``, ``atan2``, ``hypot`` as numpy calls them). Where a BLAS forms its
sums otherwise, the kernels and numpy agree to rounding (within the fingerprint's 1e-9), and
``tests/drill_env/task/test_pose_kernels.py`` says which holds on the machine it runs on.

Every kernel is in this one file, so that numba's cache, keyed on the file, is fresh whenever
any of them changes. Outputs are written into arrays the caller gives.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic

_kernel = numba.njit(cache=True, error_model="numpy")
"""Compiled and cached; a division by zero gives inf or NaN, as in numpy, rather than raising."""
_inline_kernel = numba.njit(cache=True, error_model="numpy", inline="always")


@intrinsic
def _fma(typingctx, a, b, c):  # type: ignore[no-untyped-def]
    """``a * b + c`` rounded once, as the FMA instruction of OpenBLAS's kernels computes it."""
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.fma(*args)

    return signature, codegen


@_inline_kernel
def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """``a @ b`` of 3-vectors."""
    return ((0.0 + a[0] * b[0]) + a[1] * b[1]) + a[2] * b[2]


@_inline_kernel
def _matmul(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``a @ b`` of 3 x 3 matrices (``out`` apart from both)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = _fma(a[i, 2], b[2, j], _fma(a[i, 1], b[1, j], _fma(a[i, 0], b[0, j], 0.0)))


@_inline_kernel
def _matmul_bt(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``a @ b.T`` of 3 x 3 matrices."""
    for i in range(3):
        for j in range(3):
            out[i, j] = _fma(a[i, 2], b[j, 2], _fma(a[i, 1], b[j, 1], _fma(a[i, 0], b[j, 0], 0.0)))


@_inline_kernel
def _matmul_at(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``a.T @ b`` of 3 x 3 matrices."""
    for i in range(3):
        for j in range(3):
            out[i, j] = _fma(a[2, i], b[2, j], _fma(a[1, i], b[1, j], _fma(a[0, i], b[0, j], 0.0)))


@_inline_kernel
def _matvec(m: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """``m @ v``, a 3 x 3 matrix times a 3-vector."""
    for i in range(3):
        out[i] = _fma(m[i, 2], v[2], _fma(m[i, 0], v[0], _fma(m[i, 1], v[1], 0.0)))


@_inline_kernel
def _matvec_t(m: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """``m.T @ v``."""
    for i in range(3):
        out[i] = ((0.0 + m[0, i] * v[0]) + m[1, i] * v[1]) + m[2, i] * v[2]


@_kernel
def rotation_from_vector(vector: np.ndarray, out: np.ndarray) -> None:
    """``drill_env.rotations.rotation_from_vector(vector)`` into ``out``."""
    angle = math.sqrt(_dot(vector, vector))
    if angle < 1e-12:
        for i in range(3):
            for j in range(3):
                out[i, j] = 1.0 if i == j else 0.0
        return
    u0, u1, u2 = vector[0] / angle, vector[1] / angle, vector[2] / angle
    k = np.empty((3, 3))
    k[0, 0], k[0, 1], k[0, 2] = 0.0, -u2, u1
    k[1, 0], k[1, 1], k[1, 2] = u2, 0.0, -u0
    k[2, 0], k[2, 1], k[2, 2] = -u1, u0, 0.0
    sine, versine = math.sin(angle), 1.0 - math.cos(angle)
    scaled = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            scaled[i, j] = versine * k[i, j]
    square = np.empty((3, 3))
    _matmul(scaled, k, square)  # (1 - cos) * k @ k reads ((1 - cos) * k) @ k
    for i in range(3):
        for j in range(3):
            out[i, j] = ((1.0 if i == j else 0.0) + sine * k[i, j]) + square[i, j]


@_inline_kernel
def _maximum(a: float, b: float) -> float:
    """``np.maximum`` of two floats (NaN first, and ``a`` on a tie, as numpy)."""
    return a if (a >= b or a != a) else b


@_kernel
def rotation_vector(rotation: np.ndarray, out: np.ndarray) -> None:
    """``drill_env.rotations.rotation_vector(rotation)`` into ``out``."""
    trace = ((0.0 + rotation[0, 0]) + rotation[1, 1]) + rotation[2, 2]
    cosine = (trace - 1.0) / 2.0
    if cosine == cosine:  # np.clip passes NaN through
        cosine = min(max(cosine, -1.0), 1.0)
    angle = math.acos(cosine)
    skew0 = rotation[2, 1] - rotation[1, 2]
    skew1 = rotation[0, 2] - rotation[2, 0]
    skew2 = rotation[1, 0] - rotation[0, 1]
    if angle < 1e-9:
        out[0], out[1], out[2] = 0.5 * skew0, 0.5 * skew1, 0.5 * skew2
        return
    if math.pi - angle < 1e-6:
        axis = np.empty(3)
        skew = (skew0, skew1, skew2)
        for i in range(3):
            root = math.sqrt(_maximum((rotation[i, i] + 1.0) / 2.0, 0.0))
            part = 1.0 if skew[i] == 0.0 else skew[i]
            sign = 1.0 if part > 0.0 else (-1.0 if part < 0.0 else part)
            axis[i] = root * sign
        norm = math.sqrt(_dot(axis, axis))
        for i in range(3):
            out[i] = angle * axis[i] / norm
        return
    scale = angle / (2.0 * math.sin(angle))
    out[0], out[1], out[2] = scale * skew0, scale * skew1, scale * skew2


@_kernel
def orientation_error(goal: np.ndarray, rotation: np.ndarray, out: np.ndarray) -> None:
    """``rotation_vector(goal @ rotation.T)``: the turn from ``rotation`` to ``goal``."""
    relative = np.empty((3, 3))
    _matmul_bt(goal, rotation, relative)
    rotation_vector(relative, out)


@_kernel
def turned(vector: np.ndarray, scale: float, rotation: np.ndarray, out: np.ndarray) -> None:
    """``rotation_from_vector(scale * vector) @ rotation``: ``rotation`` turned by part of a turn."""
    part = np.empty(3)
    for i in range(3):
        part[i] = scale * vector[i]
    turn = np.empty((3, 3))
    rotation_from_vector(part, turn)
    _matmul(turn, rotation, out)


@_kernel
def axis_hold_twist(
    tip: np.ndarray,
    point: np.ndarray,
    axis: np.ndarray,
    goal_rotation: np.ndarray,
    rotation: np.ndarray,
    position_gain: float,
    orientation_gain: float,
    out: np.ndarray,
) -> None:
    """The guidance's virtual fixture (``Guidance._hold_on_axis``): the twist that pulls the tip
    at ``tip`` back onto the axis line through ``point`` and turns ``rotation`` to
    ``goal_rotation``, ``[-k_p lateral offset, k_r orientation error]``."""
    offset = np.empty(3)
    for i in range(3):
        offset[i] = tip[i] - point[i]
    along = _dot(offset, axis)
    error = np.empty(3)
    orientation_error(goal_rotation, rotation, error)
    for i in range(3):
        out[i] = -position_gain * (offset[i] - along * axis[i])
        out[3 + i] = orientation_gain * error[i]


@_kernel
def path_tracking_twist(
    start_position: np.ndarray,
    goal_position: np.ndarray,
    start_rotation: np.ndarray,
    rotation_change: np.ndarray,
    s: float,
    rate: float,
    tip: np.ndarray,
    rotation: np.ndarray,
    position_gain: float,
    orientation_gain: float,
    out: np.ndarray,
) -> None:
    """The alignment's twist (``Guidance._align``): the reference pose a fraction ``s`` along the
    path from the start to the goal, moving at ``rate`` (per unit path), with feedback of the
    tool's error from it (tip at ``tip``, orientation ``rotation``)."""
    reference = np.empty((3, 3))
    turned(rotation_change, s, start_rotation, reference)
    error = np.empty(3)
    orientation_error(reference, rotation, error)
    for i in range(3):
        change = goal_position[i] - start_position[i]
        position_error = (start_position[i] + s * change) - tip[i]
        out[i] = rate * change + position_gain * position_error
        out[3 + i] = rate * rotation_change[i] + orientation_gain * error[i]


@_kernel
def handle_on_path(
    tip: np.ndarray,
    tip_rotation: np.ndarray,
    handle: np.ndarray,
    handle_rotation: np.ndarray,
    start_tip: np.ndarray,
    goal_tip: np.ndarray,
    start_rotation: np.ndarray,
    rotation_change: np.ndarray,
    s: float,
    rate: float,
    out: np.ndarray,
) -> None:
    """Where the handle goes when the tip is a fraction ``s`` along a sub-movement, moving at
    ``rate`` (per unit path): the tool's tip-to-handle offset now (``tip``, ``handle`` and their
    rotations) carried along the tip's pose (``Movement.handle_target``). ``out`` (18): the
    handle's position, orientation (row by row), velocity and angular velocity."""
    offset = np.empty(3)
    for i in range(3):
        offset[i] = handle[i] - tip[i]
    tip_to_handle = np.empty(3)
    _matvec_t(tip_rotation, offset, tip_to_handle)
    tip_to_handle_rotation = np.empty((3, 3))
    _matmul_at(tip_rotation, handle_rotation, tip_to_handle_rotation)
    rotation = np.empty((3, 3))
    turned(rotation_change, s, start_rotation, rotation)
    lever = np.empty(3)
    _matvec(rotation, tip_to_handle, lever)
    orientation = np.empty((3, 3))
    _matmul(rotation, tip_to_handle_rotation, orientation)
    angular = np.empty(3)
    for i in range(3):
        change = goal_tip[i] - start_tip[i]
        out[i] = (start_tip[i] + s * change) + lever[i]
        out[12 + i] = rate * change
        angular[i] = rate * rotation_change[i]
        out[15 + i] = angular[i]
    out[12] += angular[1] * lever[2] - angular[2] * lever[1]
    out[13] += angular[2] * lever[0] - angular[0] * lever[2]
    out[14] += angular[0] * lever[1] - angular[1] * lever[0]
    for i in range(3):
        for j in range(3):
            out[3 + 3 * i + j] = orientation[i, j]


@_kernel
def axis_angles(frame: np.ndarray, outward: np.ndarray) -> tuple[float, float]:
    """(phi, theta) [rad] of the axis ``outward`` in the frame whose columns are ``frame``
    (``Target.angles_of``)."""
    norm = math.sqrt(_dot(outward, outward))
    unit = np.empty(3)
    for i in range(3):
        unit[i] = outward[i] / norm
    local = np.empty(3)
    _matvec_t(frame, unit, local)
    return math.atan2(math.hypot(local[0], local[1]), local[2]), math.atan2(local[1], local[0])


@_kernel
def bit_angle_errors(frame: np.ndarray, bit: np.ndarray, phi: float, theta: float) -> tuple[float, float]:
    """(eps_phi, eps_theta) [rad] of the bit against the axis at (``phi``, ``theta``) in the frame
    whose columns are ``frame``, eps_theta wrapped to (-pi, pi] as the angle of
    exp(i (theta_bit - theta)) (``Target.angle_errors``)."""
    outward = np.empty(3)
    for i in range(3):
        outward[i] = -bit[i]
    bit_phi, bit_theta = axis_angles(frame, outward)
    wrapped = bit_theta - theta
    return bit_phi - phi, math.atan2(math.sin(wrapped), math.cos(wrapped))


@_kernel
def norm(vector: np.ndarray) -> float:
    """``np.linalg.norm(vector)`` of a 3-vector."""
    return math.sqrt(_dot(vector, vector))


@_kernel
def alignment_cosine(rotation: np.ndarray, axis: np.ndarray) -> float:
    """The cosine between the z column of ``rotation`` and ``axis``, as
    ``drill_env.rotations.align_rotation`` checks it before aligning the one to the other."""
    size = math.sqrt(_dot(axis, axis))
    cosine = 0.0
    for i in range(3):
        cosine += rotation[i, 2] * (axis[i] / size)
    return cosine


@_kernel
def distance(a: np.ndarray, b: np.ndarray) -> float:
    """``np.linalg.norm(a - b)`` of 3-vectors."""
    d0, d1, d2 = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return math.sqrt(((0.0 + d0 * d0) + d1 * d1) + d2 * d2)


@_kernel
def turn_angle(goal: np.ndarray, rotation: np.ndarray) -> float:
    """``np.linalg.norm(rotation_vector(goal @ rotation.T))``: how far ``rotation`` is turned from
    ``goal`` [rad]."""
    error = np.empty(3)
    orientation_error(goal, rotation, error)
    return math.sqrt(_dot(error, error))


@_kernel
def bit_axis_error(bit: np.ndarray, axis: np.ndarray) -> float:
    """The angle between ``-bit`` and ``axis`` [rad] (``Target.axis_error``)."""
    o0, o1, o2 = -bit[0], -bit[1], -bit[2]
    c0 = o1 * axis[2] - o2 * axis[1]
    c1 = o2 * axis[0] - o0 * axis[2]
    c2 = o0 * axis[1] - o1 * axis[0]
    size = math.sqrt(((0.0 + c0 * c0) + c1 * c1) + c2 * c2)
    return math.atan2(size, ((0.0 + o0 * axis[0]) + o1 * axis[1]) + o2 * axis[2])


@_kernel
def tip_in_frame(
    frame: np.ndarray, point: np.ndarray, axis: np.ndarray, tip: np.ndarray, bit: np.ndarray, out: np.ndarray
) -> None:
    """The tip and the bit seen from a target (``frame``'s columns at ``point``, drilling
    ``axis``), into ``out`` (8): the tip's coordinates, the bit's, the tip's distance from the
    point and the bit's angle from the axis (the environment's observation reads them)."""
    offset = np.empty(3)
    for i in range(3):
        offset[i] = tip[i] - point[i]
    position = np.empty(3)
    _matvec_t(frame, offset, position)
    direction = np.empty(3)
    _matvec_t(frame, bit, direction)
    for i in range(3):
        out[i] = position[i]
        out[3 + i] = direction[i]
    out[6] = math.sqrt(_dot(offset, offset))
    out[7] = bit_axis_error(bit, axis)
