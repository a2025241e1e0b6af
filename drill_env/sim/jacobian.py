"""The arm's Jacobian as the IK needs it: moved to the joint references, and its manipulability's
gradient (compiled).

Both are closed forms for a chain of hinges, whose Jacobian columns are ``[z_j x (tip - anchor_j);
z_j]``: the derivative of a column with respect to a joint is a cross product of columns, so the
first-order change of the Jacobian and the gradient of ``sqrt(det J J^T)`` cost a few loops over
the 6 x 7 matrix instead of finite differences of MuJoCo's kinematics (seven more ``mj_kinematics``
a tick).
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.compiled import tick_kernel
from drill_env.sim.linalg import N_JOINTS, TASK_SIZE
from drill_env.sim.scratch import empty_jacobian


@tick_kernel(inline=True)
def jacobian_at_reference(
    jacobian: np.ndarray, qpos: np.ndarray, joint_reference: np.ndarray, out: np.ndarray
) -> None:
    """The tip Jacobian at the joint references, to first order from the one at the measured
    joints: ``J(q_ref) = J(q) + sum_k dJ/dq_k (q_ref - q)_k``. For hinges (columns ``[Jv_j; z_j]``,
    ``Jv_j = z_j x (tip - anchor_j)``), ``dJ_j/dq_k = [z_k x Jv_j; z_k x z_j]`` for k < j and
    ``[z_j x Jv_k; 0]`` for k >= j, so column j gains ``[e_j x Jv_j + z_j x l_j; e_j x z_j]`` with
    ``e_j = sum_{k<j} z_k dq_k`` and ``l_j = sum_{k>=j} Jv_k dq_k``.

    The step integrates the references, so it must invert their Jacobian: with the measured one,
    the servos' lag and deflection under a push (``q_ref - q``, up to about 0.01 rad) let the
    references' tool pose drift off the reference twist (degrees of tool rotation over a long push
    with rotation locked)."""
    l0 = 0.0
    l1 = 0.0
    l2 = 0.0
    for j in range(N_JOINTS - 1, -1, -1):
        d = joint_reference[j] - qpos[j]
        l0 += jacobian[0, j] * d
        l1 += jacobian[1, j] * d
        l2 += jacobian[2, j] * d
        z0, z1, z2 = jacobian[3, j], jacobian[4, j], jacobian[5, j]
        out[0, j] = jacobian[0, j] + z1 * l2 - z2 * l1
        out[1, j] = jacobian[1, j] + z2 * l0 - z0 * l2
        out[2, j] = jacobian[2, j] + z0 * l1 - z1 * l0
    e0 = 0.0
    e1 = 0.0
    e2 = 0.0
    for j in range(N_JOINTS):
        v0, v1, v2 = jacobian[0, j], jacobian[1, j], jacobian[2, j]
        z0, z1, z2 = jacobian[3, j], jacobian[4, j], jacobian[5, j]
        out[0, j] += e1 * v2 - e2 * v1
        out[1, j] += e2 * v0 - e0 * v2
        out[2, j] += e0 * v1 - e1 * v0
        out[3, j] = z0 + e1 * z2 - e2 * z1
        out[4, j] = z1 + e2 * z0 - e0 * z2
        out[5, j] = z2 + e0 * z1 - e1 * z0
        d = joint_reference[j] - qpos[j]
        e0 += z0 * d
        e1 += z1 * d
        e2 += z2 * d


@tick_kernel
def manipulability_gradient(
    jacobian: np.ndarray,
    factor: np.ndarray,
    manipulability: float,
    free: np.ndarray,
    scratch: np.ndarray,
    out: np.ndarray,
) -> None:
    """``dw/dq`` of the manipulability ``w = sqrt(det J_W J_W^T)`` of the free joints' columns
    ``J_W`` of a hinge chain's Jacobian (``free`` all ones: the whole arm), into ``out``, from the
    Cholesky factor of ``J_W J_W^T``; differentiated with respect to every joint, free or not.

    ``dw/dq_k = w trace((J_W J_W^T)^-1 J_W^T dJ_W/dq_k)``. With ``Y = (J_W J_W^T)^-1 J_W`` (into
    the 6 x 7 ``scratch``) and the hinges' ``dJ_j/dq_k`` of
    :func:`jacobian_at_reference`, this is ``w (z_k . sum_{j>k} (Jv_j x Yv_j + z_j x Yw_j) +
    Jv_k . sum_{j<=k} Yv_j x z_j)``, sums over the free ``j``."""
    # Y, a column at a time in registers: L L^T y = J_j with the factor's entries held in locals.
    # Every column is solved, a saturated joint's too, into a stack array, and only then copied
    # out with zeros for the saturated joint's: a loop with no branch over columns that no store
    # of it can alias, which the compiler runs several columns at a time (each column's own
    # operations unchanged, so the numbers are too).
    l10, l20, l30, l40, l50 = factor[1, 0], factor[2, 0], factor[3, 0], factor[4, 0], factor[5, 0]
    l21, l31, l41, l51 = factor[2, 1], factor[3, 1], factor[4, 1], factor[5, 1]
    l32, l42, l52 = factor[3, 2], factor[4, 2], factor[5, 2]
    l43, l53 = factor[4, 3], factor[5, 3]
    l54 = factor[5, 4]
    d0, d1, d2 = 1.0 / factor[0, 0], 1.0 / factor[1, 1], 1.0 / factor[2, 2]
    d3, d4, d5 = 1.0 / factor[3, 3], 1.0 / factor[4, 4], 1.0 / factor[5, 5]
    solved = empty_jacobian()
    for c in range(N_JOINTS):
        x0 = jacobian[0, c] * d0
        x1 = (jacobian[1, c] - l10 * x0) * d1
        x2 = (jacobian[2, c] - l20 * x0 - l21 * x1) * d2
        x3 = (jacobian[3, c] - l30 * x0 - l31 * x1 - l32 * x2) * d3
        x4 = (jacobian[4, c] - l40 * x0 - l41 * x1 - l42 * x2 - l43 * x3) * d4
        x5 = (jacobian[5, c] - l50 * x0 - l51 * x1 - l52 * x2 - l53 * x3 - l54 * x4) * d5
        x5 *= d5
        x4 = (x4 - l54 * x5) * d4
        x3 = (x3 - l43 * x4 - l53 * x5) * d3
        x2 = (x2 - l32 * x3 - l42 * x4 - l52 * x5) * d2
        x1 = (x1 - l21 * x2 - l31 * x3 - l41 * x4 - l51 * x5) * d1
        x0 = (x0 - l10 * x1 - l20 * x2 - l30 * x3 - l40 * x4 - l50 * x5) * d0
        solved[0, c] = x0
        solved[1, c] = x1
        solved[2, c] = x2
        solved[3, c] = x3
        solved[4, c] = x4
        solved[5, c] = x5
    for i in range(TASK_SIZE):
        for c in range(N_JOINTS):
            scratch[i, c] = solved[i, c] if free[c] != 0.0 else 0.0
    s0 = 0.0  # sum over j > k of Jv_j x Yv_j + z_j x Yw_j
    s1 = 0.0
    s2 = 0.0
    for k in range(N_JOINTS - 1, -1, -1):
        v0, v1, v2 = jacobian[0, k], jacobian[1, k], jacobian[2, k]
        z0, z1, z2 = jacobian[3, k], jacobian[4, k], jacobian[5, k]
        out[k] = manipulability * (z0 * s0 + z1 * s1 + z2 * s2)
        a0, a1, a2 = scratch[0, k], scratch[1, k], scratch[2, k]
        b0, b1, b2 = scratch[3, k], scratch[4, k], scratch[5, k]
        s0 += v1 * a2 - v2 * a1 + z1 * b2 - z2 * b1
        s1 += v2 * a0 - v0 * a2 + z2 * b0 - z0 * b2
        s2 += v0 * a1 - v1 * a0 + z0 * b1 - z1 * b0
    s0 = 0.0  # sum over j <= k of Yv_j x z_j
    s1 = 0.0
    s2 = 0.0
    for k in range(N_JOINTS):
        z0, z1, z2 = jacobian[3, k], jacobian[4, k], jacobian[5, k]
        a0, a1, a2 = scratch[0, k], scratch[1, k], scratch[2, k]
        s0 += a1 * z2 - a2 * z1
        s1 += a2 * z0 - a0 * z2
        s2 += a0 * z1 - a1 * z0
        out[k] += manipulability * (jacobian[0, k] * s0 + jacobian[1, k] * s1 + jacobian[2, k] * s2)
