"""One 1 kHz control tick of the cell, compiled: the cell's kernels composed in one call.

The tick runs inside ``mj_step``, as MuJoCo's control callback (``drill_env.sim.control_callback``):
MuJoCo calls it after the position and velocity stages (kinematics at the current state, the
sensors of the previous step already in ``sensordata``) and before the actuation, so that what it
writes into ``ctrl`` and ``xfrc_applied`` acts in the same step, exactly as the loop of
``mj_step1``, :func:`control_tick` and ``mj_step2`` it replaced. ``DrillingCell.step`` runs
``mj_step(model, data, nstep=k)`` for the ticks between the operator's decisions (Python), which
the tick turns into the hand's wrench; no Python runs per tick. Keeping the per-tick work inside
compiled code is what lets the loop run near raw ``mj_step``: each call from Python into numpy or
MuJoCo costs about a microsecond, whatever it computes, while a compiled kernel calls another
without returning to Python, and the kernels' temporaries live on the stack
(``drill_env.sim.scratch``), not the heap.

Each step is a kernel beside the model it computes; in order, with the data it reads:

1. kinematics: the tip Jacobian from MuJoCo's joint axes and anchors, the tip and handle twists
   (``drill_env.sim.robot``);
2. contact and drilling: the sheet's force on the bit (``drill_env.sim.drilling``, which is the
   contact of ``drill_env.sim.contact`` until a hole starts);
3. hand: the operator's wrench at the handle from its command (``drill_env.sim.hand``); it and the
   sheet's force go into ``xfrc_applied``;
4. sensors: the readings of the previous step (bias, noise, quantisation, tare, payload
   compensation, moving average; ``drill_env.sim.sensors``) -> filtered interaction wrench at the
   tip and human wrench at the handle, world axes;
5. admittance on the interaction wrench, gated, its damping raised by what the guard added at
   step 7 of the tick before (0 without the guard), plus a commanded twist (for guidance that
   moves the robot itself; ``drill_env.sim.admittance``);
6. latency and IK: the latency ring (``drill_env.sim.robot``), then the resolved-rate IK with joint
   position and velocity limits and singularities as constraints (saturation in the null space,
   ``drill_env.sim.ik``), which writes the joint references ``ctrl`` of the position servos;
7. oscillation: the instability measure on the interaction force (``drill_env.sim.oscillation``),
   then, if it is on, the stability guard on the measure's band power (``drill_env.sim.guard``),
   whose added damping the admittance of step 5 runs with from the next tick on (a millisecond
   later: the measure needs this tick's force, which the admittance uses first);
8. sums: the paper's metric sums and the interaction-force log (``drill_env.sim.recording``);
9. safety: the limits (``drill_env.sim.safety``); the tick returns which one it passed, and the
   cell stops there.

All vectors are world axes; the admittance and the IK act at the drill tip; the tool state the
tick leaves is laid out in ``drill_env.sim.state``.

Speed decided two things here. The arguments are flat, grouped by subsystem in the order of the
steps (the signature's comments; ``drill_env.sim.tick_arrays`` binds them, and the callback's
context holds their addresses in that order): a tuple per subsystem would read better, but made
the tick 1-2.5 us slower when it was called from Python. And the kernels that exist only to give a
step of the tick a name (the sensors' reading, the admittance's packed tick, the latency ring, the
sums, the safety check, :func:`_apply_wrench`) are compiled inline into it (``inline="always"``):
as calls, with their dozen array arguments, they cost the tick 0.5 us. The tick itself is compiled
into the callback's one-argument ``_run_tick`` the same way (its 42 arrays as call arguments cost
about 100 ns a tick); called from Python, it compiles on its own. The kernels are compiled without
numba's reference counting (``drill_env.sim.compiled``).
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.admittance import VELOCITY_ROW, admittance_tick
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.drilling import drilling_force
from drill_env.sim.guard.kernel import guard_cell_tick
from drill_env.sim.guard.packed import ADDED as GUARD_ADDED
from drill_env.sim.guard.packed import ENABLED as GUARD_ENABLED
from drill_env.sim.guard.packed import ROTATIONAL_SHARE
from drill_env.sim.hand import hand_wrench
from drill_env.sim.ik import resolved_rate_step
from drill_env.sim.kernel_cache import drop_stale_kernel_cache
from drill_env.sim.layout import Layout
from drill_env.sim.linalg import cross
from drill_env.sim.oscillation import WINDOW_SUM, oscillation_tick
from drill_env.sim.recording import record_tick
from drill_env.sim.robot import delay_twist, tool_kinematics
from drill_env.sim.safety import NO_STOP, STOP_NAMES, first_limit_passed
from drill_env.sim.scratch import empty_3, empty_6, empty_12, empty_jacobian
from drill_env.sim.sensors import SENSOR_CONTACTS, SENSOR_HUMAN_ACC, filtered_wrenches
from drill_env.sim.state import (
    APPLIED_HAND_WRENCH,
    CONTACT_FORCE,
    DRILL_BODY,
    HANDLE_BODY,
    HANDLE_SITE,
    HANDLE_TWIST,
    HUMAN_SITE,
    HUMAN_WRENCH,
    INTERACTION_SITE,
    INTERACTION_WRENCH,
    MANIPULABILITY,
    PENETRATION,
    REFERENCE_TWIST,
    TIP_AXIS,
    TIP_SITE,
    TIP_TWIST,
)

drop_stale_kernel_cache()

MODES = Layout("tick modes", "admittance_on", "phase", "metrics_on")
"""Order of ``modes``: the admittance on, the guidance phase, the metrics on."""
ADMITTANCE_ON = MODES.index("admittance_on")
PHASE = MODES.index("phase")
METRICS_ON = MODES.index("metrics_on")
COUNTERS = Layout("tick counters", "filter_slot", "latency_slot", "tick")
"""Order of ``counters``: the sensor filter's and the latency ring's write slots, the tick."""
FILTER_SLOT = COUNTERS.index("filter_slot")
LATENCY_SLOT = COUNTERS.index("latency_slot")
TICK = COUNTERS.index("tick")

# What the tick returns.
OK = 0
BAD_HUMAN_WRENCH = 1
BAD_STATE = 2
SAFETY_STOP = 3
"""``SAFETY_STOP + i``: the tick passed the limit ``STOP_NAMES[i]`` (the tick is complete: apply
it, then stop)."""
STOPS = {SAFETY_STOP + i: name for i, name in enumerate(STOP_NAMES)}
"""Status codes of the safety stops, with the names ``termination`` reports (``drill_env.sim.safety``)."""


@tick_kernel(inline=True)
def _apply_wrench(
    xfrc_applied: np.ndarray,
    xipos: np.ndarray,
    body: int,
    point: np.ndarray,
    force: np.ndarray,
    torque: np.ndarray,
) -> None:
    """A wrench acting at ``point`` (world), as MuJoCo takes it: about the body's centre of mass."""
    arm = empty_3()
    moment = empty_3()
    for i in range(3):
        arm[i] = point[i] - xipos[body, i]
    cross(arm, force, moment)
    for i in range(3):
        xfrc_applied[body, i] = force[i]
        xfrc_applied[body, 3 + i] = torque[i] + moment[i]


@tick_kernel(inline=True)
def control_tick(
    # MuJoCo's arrays at the callback (after the velocity stage); the tick writes ctrl and xfrc_applied.
    qpos: np.ndarray,
    qvel: np.ndarray,
    ctrl: np.ndarray,
    xfrc_applied: np.ndarray,
    site_xpos: np.ndarray,
    site_xmat: np.ndarray,
    xanchor: np.ndarray,
    xaxis: np.ndarray,
    xipos: np.ndarray,
    sensordata: np.ndarray,
    # The tick's own: model ids (``drill_env.sim.state``), counters, modes, the state it leaves.
    indices: np.ndarray,
    counters: np.ndarray,
    modes: np.ndarray,
    state: np.ndarray,
    # 2. The sheet: Workpiece, ContactConfig and DrillConfig kernel parameters, the hole's state.
    surface: np.ndarray,
    contact: np.ndarray,
    drill: np.ndarray,
    hole: np.ndarray,
    # 3. The hand: its packed command, the tremor of each tick of the command.
    hand: np.ndarray,
    tremor_block: np.ndarray,
    # 4. Sensors: payloads, noise (a row a tick, cycled), bias and tare, resolution, filter ring.
    payloads: np.ndarray,
    noise: np.ndarray,
    sensor_offset: np.ndarray,
    sensor_resolution: np.ndarray,
    filter_ring: np.ndarray,
    # 5. Admittance: AdmittanceController.packed, the commanded twist.
    admittance: np.ndarray,
    commanded_twist: np.ndarray,
    # 6. Inner loop: latency ring, joint references, null-space posture, limits, IK parameters.
    latency_ring: np.ndarray,
    joint_reference: np.ndarray,
    joint_home: np.ndarray,
    joint_limits: np.ndarray,
    ik_parameters: np.ndarray,
    # 7. Oscillation: the measure's sections, state and parameters.
    oscillation_sections: np.ndarray,
    oscillation_filter: np.ndarray,
    oscillation_averages: np.ndarray,
    oscillation_window: np.ndarray,
    oscillation_parameters: np.ndarray,
    # 7. The stability guard: its packed StabilityGuard (zeros: off) and state.
    guard_parameters: np.ndarray,
    guard_state: np.ndarray,
    # 8. Recording: the metric sums, the interaction-force log.
    sums: np.ndarray,
    force_log: np.ndarray,
    # 9. Safety: the packed SafetyLimits.
    safety_limits: np.ndarray,
) -> int:
    """Run one control tick (see the module docstring); return OK, a safety stop's code (the
    tick is complete: apply it, then stop) or an error code.

    ``counters`` = [filter write index, latency write index, tick]; ``modes`` = [admittance on,
    guidance phase, metrics on]; ``sensor_offset`` = per-episode bias then tare (2 x 12);
    ``joint_limits`` rows = lower, upper position limit, velocity limit; ``ik_parameters`` = dt,
    largest damping, manipulability threshold, null-space gain.
    """
    dt = ik_parameters[0]
    tick = counters[TICK]
    time = tick * dt
    counters[TICK] = tick + 1
    tip = site_xpos[indices[TIP_SITE]]
    handle = site_xpos[indices[HANDLE_SITE]]

    # 1. Kinematics: the tip Jacobian (world axes) and the tool's twists.
    jacobian = empty_jacobian()
    tool_kinematics(qvel, site_xpos, xanchor, xaxis, indices, jacobian, state)
    tip_twist = state[TIP_TWIST]
    tip_rotation = site_xmat[indices[TIP_SITE]]
    bit_axis = empty_3()
    for i in range(3):
        bit_axis[i] = tip_rotation[3 * i + 2]
        state[TIP_AXIS.start + i] = bit_axis[i]

    # 2. Contact and drilling: the sheet on the bit.
    contact_force = empty_3()
    contact_torque = empty_3()
    depth = drilling_force(
        surface, contact, drill, hole, tip, tip_twist[:3], bit_axis, time, dt, contact_force, contact_torque
    )

    # 3. The hand on the handle; then both forces applied for this step.
    applied = empty_6()
    previous_force = np.sqrt(
        state[APPLIED_HAND_WRENCH.start] ** 2
        + state[APPLIED_HAND_WRENCH.start + 1] ** 2
        + state[APPLIED_HAND_WRENCH.start + 2] ** 2
    )
    hand_wrench(
        hand,
        tremor_block[tick % tremor_block.shape[0]],
        time,
        handle,
        site_xmat[indices[HANDLE_SITE]],
        state[HANDLE_TWIST],
        sensordata[SENSOR_HUMAN_ACC : SENSOR_HUMAN_ACC + 3],
        previous_force,
        applied,
    )
    for i in range(6):
        if not np.isfinite(applied[i]):
            return BAD_HUMAN_WRENCH
        state[APPLIED_HAND_WRENCH.start + i] = applied[i]
    _apply_wrench(xfrc_applied, xipos, indices[DRILL_BODY], tip, contact_force, contact_torque)
    _apply_wrench(xfrc_applied, xipos, indices[HANDLE_BODY], handle, applied[:3], applied[3:])
    for i in range(3):
        state[CONTACT_FORCE.start + i] = contact_force[i]
    state[PENETRATION] = depth

    # 4. Sensors: the readings of the previous step, as the controller gets them.
    filtered = empty_12()
    interaction_site = indices[INTERACTION_SITE]
    human_site = indices[HUMAN_SITE]
    counters[FILTER_SLOT] = filtered_wrenches(
        sensordata,
        noise[tick % noise.shape[0]],
        sensor_offset,
        sensor_resolution,
        payloads,
        site_xmat[interaction_site],
        site_xpos[interaction_site],
        site_xmat[human_site],
        site_xpos[human_site],
        tip,
        handle,
        filter_ring,
        counters[FILTER_SLOT],
        filtered,
    )
    for i in range(6):
        state[INTERACTION_WRENCH.start + i] = filtered[i]
        state[HUMAN_WRENCH.start + i] = filtered[6 + i]

    # 5. Admittance on the interaction wrench (damping ramps toward its target), plus any
    #    commanded twist.
    #    The guard's damping, decided last tick, goes on top (none without the guard).
    guarded = guard_parameters[GUARD_ENABLED] != 0.0
    added = guard_state[GUARD_ADDED] if guarded else 0.0
    rotational_added = added * guard_parameters[ROTATIONAL_SHARE]
    admittance_tick(admittance, filtered[0:6], modes[ADMITTANCE_ON] != 0, dt, added, rotational_added)
    reference = empty_6()
    for i in range(6):
        reference[i] = admittance[VELOCITY_ROW, i] + commanded_twist[i]
        if not np.isfinite(reference[i]):
            return BAD_STATE

    # 6. Latency, then resolved-rate IK at the tip with a null-space posture task.
    delayed = empty_6()
    counters[LATENCY_SLOT] = delay_twist(latency_ring, counters[LATENCY_SLOT], reference, delayed)
    for i in range(6):
        state[REFERENCE_TWIST.start + i] = delayed[i]
    state[MANIPULABILITY] = resolved_rate_step(
        jacobian, delayed, qpos, joint_home, joint_limits, ik_parameters, joint_reference, ctrl
    )

    # 7. The oscillation measure, every tick.
    oscillation = oscillation_tick(
        oscillation_sections,
        oscillation_filter,
        oscillation_averages,
        oscillation_window,
        filtered[0:3],
        oscillation_parameters,
    )
    window_power = oscillation_averages[WINDOW_SUM] / oscillation_window.size
    guard_added = 0.0
    if guarded:
        # What the admittance ran with this tick is what is recorded; the guard then decides
        # the next tick's.
        guard_added = added if modes[ADMITTANCE_ON] != 0 else 0.0
        guard_cell_tick(
            guard_parameters,
            guard_state,
            oscillation_averages,
            surface,
            hole,
            admittance,
            tip,
            tip_twist,
            filtered[0:3],
        )

    # 8. The paper's sums and the interaction-force log, while metered.
    if modes[METRICS_ON] != 0:
        record_tick(
            sums,
            force_log,
            modes[PHASE],
            dt,
            tip_twist,
            state[HANDLE_TWIST],
            filtered[0:3],
            filtered[6:12],
            applied,
            hand,
            oscillation,
            window_power,
            guard_added,
        )

    # 9. Safety: the first limit this tick passes stops the cell.
    passed = first_limit_passed(
        safety_limits, filtered[0:3], tip_twist[:3], window_power, sensordata[SENSOR_CONTACTS]
    )
    if passed != NO_STOP:
        return SAFETY_STOP + passed
    return OK
