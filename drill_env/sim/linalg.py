"""Fixed-size linear algebra for the compiled tick: 3-vectors, the 6-D task, the 7 joints.

The tick works on a 6 x 7 Jacobian and a few 3-vectors. Written out as loops over known sizes,
these are a few dozen flops each; numpy's general routines (and ``np.cross``) would cost far more
in call overhead inside ``numba`` than they compute, every millisecond. For the same reason most
of them, and the IK's other small kernels (its bounds, its rows' tests, the Jacobian at the
references), are compiled into their callers (``inline``): as calls, with their array arguments,
they cost the IK about 5 % of the tick (measured on frozen states).
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.compiled import tick_kernel
from drill_env.sim.scratch import on_stack

N_JOINTS = 7
TASK_SIZE = 6
_empty_joints = on_stack(N_JOINTS)


@tick_kernel
def cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@tick_kernel(inline=True)
def cholesky(matrix: np.ndarray) -> float:
    """Factor the leading 6 x 6 block of ``matrix`` (SPD) in place (lower triangle: L with
    L L^T = matrix); return its determinant."""
    det = 1.0
    for j in range(TASK_SIZE):
        s = matrix[j, j]
        for k in range(j):
            s -= matrix[j, k] * matrix[j, k]
        if s <= 0.0:
            s = 1e-300
        d = np.sqrt(s)
        det *= s
        matrix[j, j] = d
        inverse = 1.0 / d
        for i in range(j + 1, TASK_SIZE):
            s = matrix[i, j]
            for k in range(j):
                s -= matrix[i, k] * matrix[j, k]
            matrix[i, j] = s * inverse
    return det


@tick_kernel
def solve_factored(factor: np.ndarray, rhs: np.ndarray, out: np.ndarray) -> None:
    """Solve L L^T x = rhs (6-vectors; ``out`` may be ``rhs``) with the factor of :func:`cholesky`."""
    for i in range(TASK_SIZE):
        s = rhs[i]
        for k in range(i):
            s -= factor[i, k] * out[k]
        out[i] = s / factor[i, i]
    for i in range(TASK_SIZE - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, TASK_SIZE):
            s -= factor[k, i] * out[k]
        out[i] = s / factor[i, i]


@tick_kernel(inline=True)
def solve_factored_pair(
    factor: np.ndarray, rhs: np.ndarray, out: np.ndarray, other_rhs: np.ndarray, other_out: np.ndarray
) -> None:
    """:func:`solve_factored` of two right-hand sides with one factor, side by side: each is
    solved by its own operations in their order (the same numbers as two calls), while the two
    chains of dependent divisions overlap. ``out`` may be ``rhs``, ``other_out`` ``other_rhs``."""
    for i in range(TASK_SIZE):
        s = rhs[i]
        u = other_rhs[i]
        for k in range(i):
            s -= factor[i, k] * out[k]
            u -= factor[i, k] * other_out[k]
        out[i] = s / factor[i, i]
        other_out[i] = u / factor[i, i]
    for i in range(TASK_SIZE - 1, -1, -1):
        s = out[i]
        u = other_out[i]
        for k in range(i + 1, TASK_SIZE):
            s -= factor[k, i] * out[k]
            u -= factor[k, i] * other_out[k]
        out[i] = s / factor[i, i]
        other_out[i] = u / factor[i, i]


@tick_kernel(inline=True)
def transpose_times(jacobian: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    """``out = J^T y`` (6 x 7 ``J``), each joint's sum in the order of the task's rows, as a loop
    over them per joint adds it; here a row of ``J`` at a time, the seven sums side by side in a
    stack array, which the compiler runs several at a time (the same numbers)."""
    sums = _empty_joints()
    for j in range(N_JOINTS):
        sums[j] = 0.0
    for i in range(TASK_SIZE):
        y_i = y[i]
        for j in range(N_JOINTS):
            sums[j] += jacobian[i, j] * y_i
    for j in range(N_JOINTS):
        out[j] = sums[j]


@tick_kernel(inline=True)
def jacobian_times(jacobian: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """``out = J v`` (6 x 7 ``J``, a joint-space ``v``), each row's sum over the joints in order."""
    for i in range(TASK_SIZE):
        s = 0.0
        for j in range(N_JOINTS):
            s += jacobian[i, j] * v[j]
        out[i] = s


@tick_kernel(inline=True)
def copy_square(source: np.ndarray, out: np.ndarray) -> None:
    """``out[:, :] = source`` element by element: numba's shape check of a slice assignment
    compiles its error message's string formatting, seconds of a fresh clone's first compile."""
    for r in range(source.shape[0]):
        for c in range(source.shape[1]):
            out[r, c] = source[r, c]


@tick_kernel(inline=True)
def joint_dot(u: np.ndarray, v: np.ndarray) -> float:
    """Dot product of two joint-space vectors (the first ``N_JOINTS`` entries)."""
    s = 0.0
    for j in range(N_JOINTS):
        s += u[j] * v[j]
    return s
