"""The inner loop's resolved-rate inverse kinematics, under hard joint constraints (compiled).

Each tick, :func:`resolved_rate_step` turns the reference twist at the drill tip into joint
velocities, integrates them into the joint references of the position servos, and returns the
manipulability. Joint position and velocity limits and singularities are constraints of the solve,
not a clamp after it: Saturation in the Null Space (SNS; F. Flacco, A. De Luca and O. Khatib,
"Motion control of redundant robots under joint constraints: Saturation in the Null Space", ICRA
2012, Algorithm 1 with its task scaling; the prioritised version is their "Prioritized multi-task
motion control of redundant robots under hard joint constraints", IROS 2012). In order:

1. Bounds. Each joint's velocity this tick must lie in ``[lower, upper]``: its velocity limit, the
   distance to its stop in one tick, and a braking bound before the stop (``drill_env.sim.joint_bounds``).
2. Task. The minimum-norm joint velocity for the tip twist, damped least squares
   ``J^T (J J^T + lambda^2 I)^-1 x_dot``, ``lambda`` rising as the manipulability
   ``w = sqrt(det J J^T)`` falls below its threshold (Nakamura & Hanafusa 1986), as before; ``J`` is
   the Jacobian at the joint *references* (``drill_env.sim.jacobian``). If every bound holds,
   this is the answer.
3. Singularity. Near a singularity the arm's manipulability is a constraint like a joint bound:
   ``dw/dt >= -(w - w_floor) / MANIPULABILITY_TIME`` (and no further fall once at the floor,
   ``w_floor = MANIPULABILITY_FLOOR`` times the damping threshold), evaluated with the analytic
   gradient of ``w`` (``drill_env.sim.jacobian``). A twist that would take the arm into a
   singularity (stretched out, say) is scaled down along its own direction as it gets there, so
   the tool slows to a stop at the edge of the workspace instead of bending off the pushed
   direction as the damped solution would; motion that does not lower ``w`` is untouched. The
   damped least squares stays as the safety for postures already below the threshold.
4. Saturation. Otherwise SNS: the *most critical* joint (whose bound sets the smallest task
   scaling factor) is taken out of the solve and driven at the bound it would pass (held, at a
   position stop), and the twist is re-solved with the others, ``x_dot_N + (J W)^# (x_dot -
   J x_dot_N)``, ``W`` selecting the free joints and ``x_dot_N`` the saturated joints' rates. The
   iiwa has one degree of redundancy, so one joint can be saturated so; the free joints' own
   singularity is then constrained as the arm's is (item 3, with their manipulability). When a
   second joint would have to be saturated, or the free joints are rank-deficient for the task
   (their manipulability below the damping threshold: a damped solution would bend the twist), the
   twist cannot be delivered: it is scaled down along its own direction by the largest *task
   scaling factor* ``s`` in [0, 1] of the sets tried (the largest ``s`` for which ``s a + b`` keeps
   the free joints within their bounds and the manipulability constraints, ``a`` being the twist's
   part of the solution and ``b`` the saturated joints'). The tool slows, or stops, in the blocked
   direction, never outruns the reference, and keeps its orientation when the reference does.
5. Posture. The null-space pull toward the home posture, ``k (q_home - q)``, is a lower-priority
   task on the free joints only: projected into the null space of their Jacobian (so it moves
   neither the tip nor a saturated joint), then scaled by the largest factor in [0, 1] that keeps
   every bound and manipulability constraint (the SNS scaling of a lower-priority task, which
   saturates no joint of its own).

Then ``q_ref += q_dot dt``. Everything is small loops over the 6 x 7 Jacobian in one scratch
array, allocated once a tick. With no bound active a tick costs what the unconstrained solve did
(one 6 x 6 factorisation, two solves) plus the first-order Jacobian correction and, below
``MANIPULABILITY_GUARD``, the gradient's 7-column solve; a saturated joint adds a second
factorisation and two solves.
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.compiled import tick_kernel
from drill_env.sim.jacobian import jacobian_at_reference, manipulability_gradient
from drill_env.sim.joint_bounds import joint_rate_bounds
from drill_env.sim.linalg import (
    N_JOINTS,
    TASK_SIZE,
    cholesky,
    copy_square,
    jacobian_times,
    joint_dot,
    solve_factored,
    solve_factored_pair,
    transpose_times,
)
from drill_env.sim.scratch import empty_6, on_stack

MANIPULABILITY_FLOOR = 2.0
"""The twist may not take the manipulability below this many times the damping threshold (the
threshold itself, 0.01, is where the damped least squares starts to bend the twist; twice it
keeps the arm where the undamped solve is well conditioned)."""

MANIPULABILITY_TIME = 0.3
"""Time constant of the manipulability's approach to its floor [s]: the tool slows over a few
tenths of a second as the arm nears a singularity. Shorter stops are abrupt enough for the
servos' lag to throw the tool off the pushed direction near the stretched-out singularity."""

MANIPULABILITY_GUARD = 8.0
"""The manipulability constraint is evaluated below this many times the damping threshold (0.08,
just below home's 0.09: it costs a 7-column solve a tick). Above it the bound,
``-(w - w_floor) / MANIPULABILITY_TIME`` < -0.2 /s, is looser than the fall of the manipulability
that pushes of up to 30 N at 100 N s/m bring about there: a guard at 0.1 changes the worst
direction error of those pushes by less than 0.1 degree, while at 0.06 the constraint engages
abruptly and the error of a push toward the stretched-out arm grows from 2 to 7 degrees."""

VIOLATION_TOLERANCE = 1e-9
"""A joint rate beyond its bound by less than this [rad/s] counts as within it (rounding)."""

# Rows of the scratch array of resolved_rate_step, each N_JOINTS wide (a 6 x 6 matrix takes six
# rows and ignores the last column, a 6-vector the first six entries of a row). Set 0 is every
# joint; set 1 has one joint saturated (with one degree of redundancy there is no set 2).
_JACOBIAN = 0
_GRAM = 6
_FACTOR_0 = 12
_FACTOR_1 = 18
_GRADIENT_SOLVE = 24
_LOWER, _UPPER, _A_0, _A_1, _B_0, _B_1, _FREE_0, _FREE_1 = 30, 31, 32, 33, 34, 35, 36, 37
_SATURATED, _RATE, _PULL, _Y, _T, _ROW_ARM, _ROW_FREE = 38, 39, 40, 41, 42, 43, 44
_WORK_ROWS = 45
_empty_work = on_stack(_WORK_ROWS, N_JOINTS)


@tick_kernel(inline=True)
def _manipulability_bound(manipulability: float, threshold: float) -> float:
    """The lower bound on dw/dt of item 3: an exponential approach to the floor, then no fall."""
    return min(-(manipulability - MANIPULABILITY_FLOOR * threshold) / MANIPULABILITY_TIME, 0.0)


@tick_kernel(inline=True)
def _row_holds(row: np.ndarray, bound: float, rate: np.ndarray) -> bool:
    return bound == -np.inf or joint_dot(row, rate) >= bound - VIOLATION_TOLERANCE


@tick_kernel(inline=True)
def _row_fit(row: np.ndarray, bound: float, rate: np.ndarray, pull: np.ndarray, fit: float) -> float:
    """The largest factor up to ``fit`` keeping ``row . (rate + factor pull) >= bound``."""
    if bound == -np.inf:
        return fit
    row_rate = joint_dot(row, rate)
    row_pull = joint_dot(row, pull)
    if row_pull < 0.0 and row_rate + fit * row_pull < bound:
        return max(row_rate - bound, 0.0) / -row_pull
    return fit


@tick_kernel
def _row_scaling(
    row: np.ndarray, bound: float, a: np.ndarray, b: np.ndarray, s_min: float, s_max: float
) -> tuple[float, float]:
    """[s_min, s_max] narrowed by ``row . (s a + b) >= bound`` (no constraint if bound = -inf)."""
    if bound == -np.inf:
        return s_min, s_max
    rate_a = joint_dot(row, a)
    rate_b = joint_dot(row, b)
    if abs(rate_a) > 1e-12:
        limit = (bound - rate_b) / rate_a
        if rate_a > 0.0:
            return max(s_min, limit), s_max
        return s_min, min(s_max, limit)
    if rate_b < bound - VIOLATION_TOLERANCE:
        return np.inf, s_max
    return s_min, s_max


@tick_kernel
def _task_scaling(
    work: np.ndarray, a: np.ndarray, b: np.ndarray, free: np.ndarray, arm_bound: float, free_bound: float
) -> tuple[float, int, float]:
    """SNS's task scaling factor for a set (its ``a``, ``b``, ``free``): the largest s in [0, 1]
    with ``s a + b`` within the free joints' bounds and the manipulability rows (0 if there is
    none); the most critical joint (whose bound gives the smallest upper limit on s; -1 if none
    does) and that joint's limit on s."""
    lower = work[_LOWER]
    upper = work[_UPPER]
    s_min = -np.inf
    s_max = np.inf
    critical = -1
    for j in range(N_JOINTS):
        if free[j] == 0.0:
            continue
        if abs(a[j]) > 1e-12:
            low = (lower[j] - b[j]) / a[j]
            high = (upper[j] - b[j]) / a[j]
            if a[j] < 0.0:
                low, high = high, low
            if high < s_max:
                s_max = high
                critical = j
            if low > s_min:
                s_min = low
        elif b[j] < lower[j] - VIOLATION_TOLERANCE or b[j] > upper[j] + VIOLATION_TOLERANCE:
            s_min = np.inf  # no scaling of the twist brings this joint within its bounds
    joint_limit = s_max
    s_min, s_max = _row_scaling(work[_ROW_ARM], arm_bound, a, b, s_min, s_max)
    s_min, s_max = _row_scaling(work[_ROW_FREE], free_bound, a, b, s_min, s_max)
    if s_min > s_max or s_max < 0.0 or s_min > 1.0:
        return 0.0, critical, joint_limit
    return min(s_max, 1.0), critical, joint_limit


@tick_kernel
def _most_violating(work: np.ndarray, a: np.ndarray, b: np.ndarray, free: np.ndarray) -> int:
    """The free joint whose rate ``a + b`` is furthest beyond its bounds; -1 if none is."""
    lower = work[_LOWER]
    upper = work[_UPPER]
    worst = -1
    worst_excess = VIOLATION_TOLERANCE
    for j in range(N_JOINTS):
        if free[j] != 0.0:
            v = a[j] + b[j]
            excess = max(lower[j] - v, v - upper[j])
            if excess > worst_excess:
                worst_excess = excess
                worst = j
    return worst


@tick_kernel
def _saturate(
    work: np.ndarray, twist: np.ndarray, threshold: float, arm_bound: float
) -> tuple[int, float, float]:
    """SNS (item 4 of the module docstring), from set 0's solution in ``work``, which violates a
    bound. Returns the set to use (0 or 1), its task scaling factor and the bound of set 1's
    free-joints row."""
    jacobian = work[_JACOBIAN:_GRAM]
    gram = work[_GRAM:_FACTOR_0]
    factor = work[_FACTOR_1:_GRADIENT_SOLVE]
    a_0, a_1, b_0, b_1 = work[_A_0], work[_A_1], work[_B_0], work[_B_1]
    free_0, free = work[_FREE_0], work[_FREE_1]
    saturated = work[_SATURATED]
    free_bound = -np.inf
    scale_0, critical, joint_limit = _task_scaling(work, a_0, b_0, free_0, arm_bound, free_bound)
    worst = _most_violating(work, a_0, b_0, free_0)
    if worst < 0:
        return 0, scale_0, free_bound  # only the arm's manipulability binds: no joint to saturate
    if critical < 0 or joint_limit >= 1.0:
        critical = worst
    # Set 1: the critical joint driven at the bound it would pass, the twist re-solved without it.
    for j in range(N_JOINTS):
        free[j] = 1.0
        saturated[j] = 0.0
    v = a_0[critical]
    saturated[critical] = work[_UPPER, critical] if v > work[_UPPER, critical] else work[_LOWER, critical]
    free[critical] = 0.0
    for p in range(TASK_SIZE):
        for r in range(p, TASK_SIZE):
            factor[p, r] = gram[p, r] - jacobian[p, critical] * jacobian[r, critical]
            factor[r, p] = factor[p, r]
    reduced = np.sqrt(max(cholesky(factor), 0.0))
    if reduced < threshold:
        return 0, scale_0, free_bound  # set 1 is rank-deficient (or nearly) for the task
    # The free joints' own singularity is a constraint too, approached as the arm's is.
    manipulability_gradient(jacobian, factor, reduced, free, work[_GRADIENT_SOLVE:_LOWER], work[_ROW_FREE])
    free_bound = _manipulability_bound(reduced, threshold)
    # a = (J W)^# x_dot, b = x_dot_N - (J W)^# J x_dot_N.
    y = work[_Y]
    t = work[_T]
    solve_factored(factor, twist, y)
    for i in range(TASK_SIZE):
        t[i] = jacobian[i, critical] * saturated[critical]
    solve_factored(factor, t, t)
    for j in range(N_JOINTS):
        if free[j] == 0.0:
            a_1[j] = 0.0
            b_1[j] = saturated[j]
        else:
            sa = 0.0
            sb = 0.0
            for i in range(TASK_SIZE):
                sa += jacobian[i, j] * y[i]
                sb += jacobian[i, j] * t[i]
            a_1[j] = sa
            b_1[j] = -sb
    rate = work[_RATE]
    for j in range(N_JOINTS):
        rate[j] = a_1[j] + b_1[j]
    if (
        _most_violating(work, a_1, b_1, free) < 0
        and _row_holds(work[_ROW_ARM], arm_bound, rate)
        and _row_holds(work[_ROW_FREE], free_bound, rate)
    ):
        return 1, 1.0, free_bound  # set 1 delivers the whole twist
    # A second joint would have to be saturated: scale the twist, with the set that lets it most.
    scale_1 = _task_scaling(work, a_1, b_1, free, arm_bound, free_bound)[0]
    if scale_1 > scale_0:
        return 1, scale_1, free_bound
    return 0, scale_0, free_bound


@tick_kernel
def resolved_rate_step(
    measured_jacobian: np.ndarray,
    twist: np.ndarray,
    qpos: np.ndarray,
    joint_home: np.ndarray,
    joint_limits: np.ndarray,
    ik_parameters: np.ndarray,
    joint_reference: np.ndarray,
    ctrl: np.ndarray,
) -> float:
    """One tick of the constrained resolved-rate IK (the module docstring): the joint rates for
    the tip ``twist`` (world axes) under the joint bounds and the manipulability constraints,
    integrated into ``joint_reference`` and written to ``ctrl``; returns the manipulability
    ``sqrt(det J J^T)`` at the references.

    ``measured_jacobian`` is the tip Jacobian (world axes) at the measured joints ``qpos``;
    ``joint_home`` is the posture the null-space task pulls ``qpos`` toward; ``joint_limits`` rows
    = lower, upper position limit (margin-shrunk), velocity limit; ``ik_parameters`` = dt, largest
    damping, manipulability threshold, null-space gain.
    """
    dt = ik_parameters[0]
    threshold = ik_parameters[2]
    work = _empty_work()
    jacobian = work[_JACOBIAN:_GRAM]
    gram = work[_GRAM:_FACTOR_0]
    factor = work[_FACTOR_0:_FACTOR_1]
    lower = work[_LOWER]
    upper = work[_UPPER]
    a = work[_A_0]
    b = work[_B_0]
    free = work[_FREE_0]
    rate = work[_RATE]
    pull = work[_PULL]
    y = work[_Y]
    t = work[_T]
    arm_row = work[_ROW_ARM]

    jacobian_at_reference(measured_jacobian, qpos, joint_reference, jacobian)
    joint_rate_bounds(joint_reference, joint_limits, dt, lower, upper)
    for j in range(N_JOINTS):
        b[j] = 0.0
        free[j] = 1.0

    # 2. The twist with every joint (set 0), damped near singularities.
    for p in range(TASK_SIZE):
        for r in range(p, TASK_SIZE):
            s = 0.0
            for j in range(N_JOINTS):
                s += jacobian[p, j] * jacobian[r, j]
            gram[p, r] = s
            gram[r, p] = s
    copy_square(gram, factor)
    manipulability = np.sqrt(max(cholesky(factor), 0.0))
    # 3. The arm's singularity as a constraint, near one.
    arm_bound = -np.inf
    if 1e-3 * threshold < manipulability < MANIPULABILITY_GUARD * threshold:
        manipulability_gradient(jacobian, factor, manipulability, free, work[_GRADIENT_SOLVE:_LOWER], arm_row)
        arm_bound = _manipulability_bound(manipulability, threshold)
    if manipulability < threshold:
        damping_sq = (ik_parameters[1] * (1.0 - manipulability / threshold)) ** 2
        copy_square(gram, factor)
        for p in range(TASK_SIZE):
            factor[p, p] += damping_sq
        cholesky(factor)
    # The posture's pull on every joint (set 0, item 5) is solved beside the twist; set 1, if
    # chosen, solves its own below.
    gain = ik_parameters[3]
    for j in range(N_JOINTS):
        pull[j] = gain * (joint_home[j] - qpos[j]) * free[j]
    jacobian_times(jacobian, pull, t)
    posture = empty_6()
    solve_factored_pair(factor, twist, y, t, posture)
    transpose_times(jacobian, y, a)
    violated = False
    for j in range(N_JOINTS):
        if a[j] < lower[j] - VIOLATION_TOLERANCE or a[j] > upper[j] + VIOLATION_TOLERANCE:
            violated = True
    if not violated and not _row_holds(arm_row, arm_bound, a):
        violated = True

    # 4. Saturation in the null space, and task scaling if the free joints cannot deliver it.
    scale = 1.0
    free_bound = -np.inf
    chosen = 0
    if violated:
        chosen, scale, free_bound = _saturate(work, twist, threshold, arm_bound)
        if chosen == 1:
            factor = work[_FACTOR_1:_GRADIENT_SOLVE]
            a = work[_A_1]
            b = work[_B_1]
            free = work[_FREE_1]
        else:
            free_bound = -np.inf
    for j in range(N_JOINTS):
        rate[j] = scale * a[j] + b[j]

    # 5. The posture pull on the free joints, in the null space of their Jacobian, scaled to fit.
    if chosen == 1:
        for j in range(N_JOINTS):
            pull[j] = gain * (joint_home[j] - qpos[j]) * free[j]
        jacobian_times(jacobian, pull, t)
        solve_factored(factor, t, posture)
    transpose_times(jacobian, posture, t)  # the pull's part that moves the tip, in joint space
    fit = 1.0
    for j in range(N_JOINTS):
        if free[j] == 0.0:
            pull[j] = 0.0
            continue
        p = pull[j] - t[j]
        pull[j] = p
        if p > 0.0 and rate[j] + fit * p > upper[j]:
            fit = max(upper[j] - rate[j], 0.0) / p
        elif p < 0.0 and rate[j] + fit * p < lower[j]:
            fit = max(rate[j] - lower[j], 0.0) / -p
    fit = _row_fit(arm_row, arm_bound, rate, pull, fit)
    fit = _row_fit(work[_ROW_FREE], free_bound, rate, pull, fit)
    for j in range(N_JOINTS):
        q_dot = rate[j] + fit * pull[j]
        if not np.isfinite(q_dot):
            q_dot = 0.0  # a degenerate Jacobian (a posture exactly at a singularity): hold
        q_dot = min(max(q_dot, lower[j]), upper[j])
        q = joint_reference[j] + q_dot * dt
        joint_reference[j] = q
        ctrl[j] = q
    return manipulability
