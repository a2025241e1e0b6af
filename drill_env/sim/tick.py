"""One 1 kHz control tick of the cell, compiled: sensors -> admittance -> latency -> IK -> servo.

``DrillingCell.step`` calls, per tick: ``mj_step1`` (kinematics at the current state),
:func:`control_tick` (everything below, in one ``numba`` call), then ``mj_step2`` (actuation,
force sensors, integration); every operator period it first asks the operator (Python) for a hand
command, which the tick turns into the hand's wrench. Keeping the per-tick work inside one compiled
call, with arguments bound once, is what lets the loop run at a sizeable fraction of raw
``mj_step``: each call from Python into numpy or MuJoCo costs about a microsecond, whatever it
computes.

Order inside the tick, with the data it reads:

1. the tool's kinematics from MuJoCo's joint axes and anchors (the tip Jacobian, the tip and
   handle twists);
2. the sheet's force on the bit (contact, or drilling when the spindle runs; ``drill_env.sim.drilling``)
   and the hand's wrench from its command (``drill_env.sim.hand``), into ``xfrc_applied``;
3. the sensor readings of the previous step (bias, noise, quantisation, tare, payload
   compensation, moving average; ``drill_env.sim.sensors``) -> filtered interaction wrench at the tip
   and human wrench at the handle, world axes;
4. the admittance on the interaction wrench (``drill_env.sim.admittance``), gated, plus a commanded
   twist (for guidance that moves the robot itself);
5. the latency ring, then the resolved-rate IK with joint position and velocity limits and
   singularities as constraints (saturation in the null space, ``drill_env.sim.ik``) and the joint
   references ``ctrl`` of the position servos (``drill_env.sim.robot``);
6. the oscillation measure on the interaction force (``drill_env.sim.oscillation``), the metric
   sums and the interaction-force log (``drill_env.metrics``);
7. the safety limits (``drill_env.sim.safety``): the tick returns which one it passed, and the cell
   stops there.

All vectors are world axes; the admittance and the IK act at the drill tip.
"""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np

from drill_env import metrics as mx
from drill_env.sim import hand as hc
from drill_env.sim import safety as sf
from drill_env.sim.admittance import (
    AXIS_ROW,
    DAMPING_ROW,
    MASS_ROW,
    RATE_ROW,
    TARGET_ROW,
    VELOCITY_ROW,
    admittance_update,
    ramp_damping,
)
from drill_env.sim.drilling import drilling_force
from drill_env.sim.ik import resolved_rate_step
from drill_env.sim.oscillation import WINDOW_SUM, oscillation_tick


def _drop_stale_kernel_cache() -> None:
    """Numba's on-disk cache of a function is keyed on its own file only: a change in a compiled
    function (or a constant) it takes from another module would not be seen. Drop the cached
    kernels of this module, of ``contact`` (which reads ``workpiece``'s constants), of
    ``drilling`` (which calls ``contact``) and of ``ik`` (which calls ``jacobian``,
    ``joint_bounds`` and ``linalg``) when any module they take from is newer than them."""
    here = Path(__file__).parent
    sources = (
        "tick.py",
        "admittance.py",
        "contact.py",
        "drilling.py",
        "hand.py",
        "ik.py",
        "jacobian.py",
        "joint_bounds.py",
        "linalg.py",
        "../metrics.py",
        "workpiece.py",
        "oscillation.py",
        "safety.py",
    )
    try:
        newest = max((here / name).stat().st_mtime for name in sources)
        cache = here / "__pycache__"
        dependents = ("tick", "contact", "drilling", "ik")
        for cached in [path for name in dependents for path in cache.glob(f"{name}.*.nb[ic]")]:
            if cached.stat().st_mtime < newest:
                cached.unlink(missing_ok=True)
    except OSError:
        pass  # a read-only install: its files do not change under it


_drop_stale_kernel_cache()  # before any kernel of this module is first called (and loaded)

# Offsets in the ``state`` vector the tick writes (read back by DrillingCell's accessors).
TIP_POSITION = slice(0, 3)
TIP_TWIST = slice(3, 9)
HANDLE_POSITION = slice(9, 12)
HANDLE_TWIST = slice(12, 18)
INTERACTION_WRENCH = slice(18, 24)
HUMAN_WRENCH = slice(24, 30)
REFERENCE_TWIST = slice(30, 36)
CONTACT_FORCE = slice(36, 39)
PENETRATION = 39
MANIPULABILITY = 40
APPLIED_HAND_WRENCH = slice(41, 47)
TIP_AXIS = slice(47, 50)
STATE_SIZE = 50

# Order of ``modes``.
ADMITTANCE_ON, PHASE, METRICS_ON = range(3)
# Order of ``counters``.
FILTER_SLOT, LATENCY_SLOT, TICK = range(3)

# Order of ``indices``.
TIP_SITE, HANDLE_SITE, INTERACTION_SITE, HUMAN_SITE, DRILL_BODY, HANDLE_BODY = range(6)
# Offsets of the sensors in ``sensordata`` (scene.py asserts them).
SENSOR_INTERACTION = 0
SENSOR_HUMAN = 6
SENSOR_INTERACTION_ACC = 12
SENSOR_HUMAN_ACC = 15
SENSOR_TOOL_ANGVEL = 18
SENSOR_TOOL_ANGACC = 21
SENSOR_CONTACTS = 24
"""Number of contacts of robot or tool with the environment (a ``contact`` sensor, position stage:
current at the tick, since the tick runs after ``mj_step1``)."""
N_JOINTS = 7

OK = 0
BAD_HUMAN_WRENCH = 1
BAD_STATE = 2
STOP_FORCE = 3
STOP_SPEED = 4
STOP_OSCILLATION = 5
STOP_COLLISION = 6
STOPS = dict(zip((STOP_FORCE, STOP_SPEED, STOP_OSCILLATION, STOP_COLLISION), sf.STOP_NAMES, strict=True))
"""Status codes of the safety stops, with the names ``termination`` reports (``drill_env.sim.safety``)."""


@numba.njit(cache=True)
def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@numba.njit(cache=True)
def _payload_wrench(
    reading: np.ndarray,
    rotation: np.ndarray,
    sensor_origin: np.ndarray,
    payload: np.ndarray,
    proper_acceleration: np.ndarray,
    angular_velocity: np.ndarray,
    angular_acceleration: np.ndarray,
    reference_point: np.ndarray,
    out: np.ndarray,
) -> None:
    """External wrench on a payload (world axes, about ``reference_point``) from the wrench its
    parent exerts on it (``reading``, sensor axes) and its motion.

    Newton-Euler for the payload: parent wrench + external wrench + weight = rate of momentum, so
    external = m (a_c - g) - F_parent and, about the sensor, I alpha + w x I w + (c - s) x m(a_c - g)
    - T_parent. ``proper_acceleration`` is a_c - g at the centre of mass, what an accelerometer
    there reads (MuJoCo's ``framelinacc`` includes gravity so). ``payload`` is mass, centre of mass
    and inertia (row-major, about the centre of mass), both in the sensor's frame.
    """
    mass = payload[0]
    force_parent = np.empty(3)
    torque_parent = np.empty(3)
    lever = np.empty(3)
    for i in range(3):
        force_parent[i] = (
            rotation[3 * i] * reading[0] + rotation[3 * i + 1] * reading[1] + rotation[3 * i + 2] * reading[2]
        )
        torque_parent[i] = (
            rotation[3 * i] * reading[3] + rotation[3 * i + 1] * reading[4] + rotation[3 * i + 2] * reading[5]
        )
        lever[i] = (
            rotation[3 * i] * payload[1] + rotation[3 * i + 1] * payload[2] + rotation[3 * i + 2] * payload[3]
        )
    inertial_force = np.empty(3)
    for i in range(3):
        inertial_force[i] = mass * proper_acceleration[i]
    # World inertia I_w = R I R^T applied to alpha and omega.
    body_alpha = np.empty(3)
    body_omega = np.empty(3)
    for i in range(3):
        body_alpha[i] = (
            rotation[i] * angular_acceleration[0]
            + rotation[3 + i] * angular_acceleration[1]
            + rotation[6 + i] * angular_acceleration[2]
        )
        body_omega[i] = (
            rotation[i] * angular_velocity[0]
            + rotation[3 + i] * angular_velocity[1]
            + rotation[6 + i] * angular_velocity[2]
        )
    body_moment = np.zeros(3)
    body_momentum = np.zeros(3)
    for i in range(3):
        for j in range(3):
            body_moment[i] += payload[4 + 3 * i + j] * body_alpha[j]
            body_momentum[i] += payload[4 + 3 * i + j] * body_omega[j]
    gyroscopic = np.empty(3)
    _cross(body_omega, body_momentum, gyroscopic)
    lever_moment = np.empty(3)
    _cross(lever, inertial_force, lever_moment)
    transport = np.empty(3)
    for i in range(3):
        out[i] = inertial_force[i] - force_parent[i]
        transport[i] = sensor_origin[i] - reference_point[i]
    moment_arm = np.empty(3)
    _cross(transport, out[:3], moment_arm)
    for i in range(3):
        body_term = (
            rotation[3 * i] * (body_moment[0] + gyroscopic[0])
            + rotation[3 * i + 1] * (body_moment[1] + gyroscopic[1])
            + rotation[3 * i + 2] * (body_moment[2] + gyroscopic[2])
        )
        out[3 + i] = body_term + lever_moment[i] - torque_parent[i] + moment_arm[i]


@numba.njit(cache=True)
def tool_kinematics(
    qvel: np.ndarray,
    site_xpos: np.ndarray,
    xanchor: np.ndarray,
    xaxis: np.ndarray,
    indices: np.ndarray,
    jacobian: np.ndarray,
    state: np.ndarray,
) -> None:
    """The tip Jacobian (world axes, into ``jacobian``) from the hinge axes and anchors, and the
    tip and handle positions and twists (into ``state``)."""
    tip = site_xpos[indices[TIP_SITE]]
    handle = site_xpos[indices[HANDLE_SITE]]
    offset = np.empty(3)
    column = np.empty(3)
    for j in range(N_JOINTS):
        for i in range(3):
            offset[i] = tip[i] - xanchor[j, i]
        _cross(xaxis[j], offset, column)
        for i in range(3):
            jacobian[i, j] = column[i]
            jacobian[3 + i, j] = xaxis[j, i]
    tip_twist = np.zeros(6)
    for i in range(6):
        for j in range(N_JOINTS):
            tip_twist[i] += jacobian[i, j] * qvel[j]
    lever = np.empty(3)
    for i in range(3):
        lever[i] = handle[i] - tip[i]
    spin = np.empty(3)
    _cross(tip_twist[3:], lever, spin)
    for i in range(3):
        state[TIP_POSITION.start + i] = tip[i]
        state[HANDLE_POSITION.start + i] = handle[i]
        state[HANDLE_TWIST.start + i] = tip_twist[i] + spin[i]
        state[HANDLE_TWIST.start + 3 + i] = tip_twist[3 + i]
    for i in range(6):
        state[TIP_TWIST.start + i] = tip_twist[i]


@numba.njit(cache=True)
def hand_wrench(
    command: np.ndarray,
    tremor: np.ndarray,
    time: float,
    handle: np.ndarray,
    handle_rotation: np.ndarray,
    handle_twist: np.ndarray,
    handle_proper_acceleration: np.ndarray,
    previous_force: float,
    out: np.ndarray,
) -> None:
    """The operator's wrench at the handle this tick (``drill_env.sim.hand``)."""
    if command[hc.GRASP] == 0.0:
        out[:] = 0.0
        return
    elapsed = time - command[hc.START_TIME]
    stiffness = command[hc.STIFFNESS]
    base = (stiffness[0] + stiffness[4] + stiffness[8]) / 3.0
    scale = 1.0
    if base > 0.0:
        scale = 1.0 + command[hc.FORCE_SLOPE] * previous_force / base
    damping_scale = np.sqrt(scale)
    error = np.empty(3)
    rate_error = np.empty(3)
    for i in range(3):
        error[i] = command[hc.POSITION.start + i] + command[hc.VELOCITY.start + i] * elapsed - handle[i]
        rate_error[i] = command[hc.VELOCITY.start + i] - handle_twist[i]
    mass = command[hc.MASS]
    force = np.empty(3)
    for i in range(3):
        f = command[hc.FEEDFORWARD.start + i] + tremor[i]
        for j in range(3):
            f += scale * stiffness[3 * i + j] * error[j]
            f += damping_scale * command[hc.DAMPING.start + 3 * i + j] * rate_error[j]
        acceleration = handle_proper_acceleration[i] + (-9.81 if i == 2 else 0.0)
        force[i] = f - mass * acceleration
    cap = command[hc.FORCE_CAP]
    norm = np.sqrt(force[0] ** 2 + force[1] ** 2 + force[2] ** 2)
    if norm > cap:
        for i in range(3):
            force[i] *= cap / norm
    # Wrist: rotation vector from the handle's frame to the intended one (small-angle form).
    intended = command[hc.ORIENTATION]
    rotation_error = np.zeros(3)
    for c in range(3):
        a0, a1, a2 = handle_rotation[c], handle_rotation[3 + c], handle_rotation[6 + c]
        b0, b1, b2 = intended[c], intended[3 + c], intended[6 + c]
        rotation_error[0] += 0.5 * (a1 * b2 - a2 * b1)
        rotation_error[1] += 0.5 * (a2 * b0 - a0 * b2)
        rotation_error[2] += 0.5 * (a0 * b1 - a1 * b0)
    torque = np.empty(3)
    for i in range(3):
        torque[i] = (
            command[hc.FEEDFORWARD.start + 3 + i]
            + command[hc.ROTATIONAL_STIFFNESS] * rotation_error[i]
            + command[hc.ROTATIONAL_DAMPING] * (command[hc.ANGULAR_VELOCITY.start + i] - handle_twist[3 + i])
        )
    cap = command[hc.TORQUE_CAP]
    norm = np.sqrt(torque[0] ** 2 + torque[1] ** 2 + torque[2] ** 2)
    if norm > cap:
        for i in range(3):
            torque[i] *= cap / norm
    for i in range(3):
        out[i] = force[i]
        out[3 + i] = torque[i]


@numba.njit(cache=True)
def control_tick(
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
    indices: np.ndarray,
    payloads: np.ndarray,
    noise: np.ndarray,
    sensor_offset: np.ndarray,
    sensor_resolution: np.ndarray,
    filter_ring: np.ndarray,
    counters: np.ndarray,
    admittance: np.ndarray,
    modes: np.ndarray,
    commanded_twist: np.ndarray,
    latency_ring: np.ndarray,
    joint_reference: np.ndarray,
    joint_home: np.ndarray,
    joint_limits: np.ndarray,
    ik_parameters: np.ndarray,
    hand: np.ndarray,
    tremor_block: np.ndarray,
    surface: np.ndarray,
    contact: np.ndarray,
    drill: np.ndarray,
    hole: np.ndarray,
    sums: np.ndarray,
    force_log: np.ndarray,
    oscillation_sections: np.ndarray,
    oscillation_filter: np.ndarray,
    oscillation_averages: np.ndarray,
    oscillation_window: np.ndarray,
    oscillation_parameters: np.ndarray,
    safety_limits: np.ndarray,
    state: np.ndarray,
) -> int:
    """Run one control tick (see the module docstring); return OK, a safety stop's code (the
    tick is complete: apply it, then stop) or an error code.

    ``counters`` = [filter write index, latency write index, tick]; ``noise`` and
    ``tremor_block`` hold one row per tick, cycled; ``modes`` = [admittance on, guidance phase,
    metrics on]; ``admittance`` is AdmittanceController.packed
    (mass, damping, damping target, damping rate, reference twist, axis); ``sensor_offset`` = per-episode bias
    then tare (2 x 12); ``joint_limits`` rows = lower, upper position limit, velocity limit;
    ``ik_parameters`` = dt, largest damping, manipulability threshold, null-space gain;
    ``oscillation_*`` the measure's sections, state and parameters (``drill_env.sim.oscillation``);
    ``safety_limits`` the packed ``drill_env.sim.safety.SafetyLimits``.
    """
    dt = ik_parameters[0]
    tick = counters[TICK]
    time = tick * dt
    counters[TICK] = tick + 1
    sensor_noise = noise[tick % noise.shape[0]]
    tremor = tremor_block[tick % tremor_block.shape[0]]
    tip = site_xpos[indices[TIP_SITE]]
    handle = site_xpos[indices[HANDLE_SITE]]
    tip_rotation = site_xmat[indices[TIP_SITE]]

    # 1. Tip Jacobian (world axes) and the tool's twists.
    jacobian = np.empty((6, N_JOINTS))
    tool_kinematics(qvel, site_xpos, xanchor, xaxis, indices, jacobian, state)
    tip_twist = state[TIP_TWIST]
    bit_axis = np.empty(3)
    for i in range(3):
        bit_axis[i] = tip_rotation[3 * i + 2]
        state[TIP_AXIS.start + i] = bit_axis[i]

    # 2. Applied forces of this step: the sheet on the bit, the hand on the handle.
    contact_force = np.empty(3)
    contact_torque = np.empty(3)
    depth = drilling_force(
        surface, contact, drill, hole, tip, tip_twist[:3], bit_axis, time, dt, contact_force, contact_torque
    )
    applied = np.empty(6)
    previous_force = np.sqrt(
        state[APPLIED_HAND_WRENCH.start] ** 2
        + state[APPLIED_HAND_WRENCH.start + 1] ** 2
        + state[APPLIED_HAND_WRENCH.start + 2] ** 2
    )
    hand_wrench(
        hand,
        tremor,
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
    drill_body = indices[DRILL_BODY]
    handle_body = indices[HANDLE_BODY]
    arm = np.empty(3)
    moment = np.empty(3)
    for i in range(3):
        arm[i] = tip[i] - xipos[drill_body, i]
    _cross(arm, contact_force, moment)
    for i in range(3):
        xfrc_applied[drill_body, i] = contact_force[i]
        xfrc_applied[drill_body, 3 + i] = moment[i] + contact_torque[i]
        arm[i] = handle[i] - xipos[handle_body, i]
        state[CONTACT_FORCE.start + i] = contact_force[i]
    _cross(arm, applied[:3], moment)
    for i in range(3):
        xfrc_applied[handle_body, i] = applied[i]
        xfrc_applied[handle_body, 3 + i] = applied[3 + i] + moment[i]
    state[PENETRATION] = depth

    # 3. Sensors: the readings of the previous step, as the controller gets them.
    reading = np.empty(12)
    for i in range(12):
        raw = sensordata[i] + sensor_offset[0, i] + sensor_noise[i]
        if sensor_resolution[i] > 0.0:
            raw = np.round(raw / sensor_resolution[i]) * sensor_resolution[i]
        reading[i] = raw - sensor_offset[1, i]
    compensated = np.empty(12)
    interaction_site = indices[INTERACTION_SITE]
    human_site = indices[HUMAN_SITE]
    angular_velocity = sensordata[SENSOR_TOOL_ANGVEL : SENSOR_TOOL_ANGVEL + 3]
    angular_acceleration = sensordata[SENSOR_TOOL_ANGACC : SENSOR_TOOL_ANGACC + 3]
    _payload_wrench(
        reading[0:6],
        site_xmat[interaction_site],
        site_xpos[interaction_site],
        payloads[0],
        sensordata[SENSOR_INTERACTION_ACC : SENSOR_INTERACTION_ACC + 3],
        angular_velocity,
        angular_acceleration,
        tip,
        compensated[0:6],
    )
    _payload_wrench(
        reading[6:12],
        site_xmat[human_site],
        site_xpos[human_site],
        payloads[1],
        sensordata[SENSOR_HUMAN_ACC : SENSOR_HUMAN_ACC + 3],
        angular_velocity,
        angular_acceleration,
        handle,
        compensated[6:12],
    )
    n_filter = filter_ring.shape[0]
    slot = counters[FILTER_SLOT]
    for i in range(12):
        filter_ring[slot, i] = compensated[i]
    counters[FILTER_SLOT] = (slot + 1) % n_filter
    filtered = np.zeros(12)
    for k in range(n_filter):
        for i in range(12):
            filtered[i] += filter_ring[k, i]
    for i in range(12):
        filtered[i] /= n_filter
    for i in range(6):
        state[INTERACTION_WRENCH.start + i] = filtered[i]
        state[HUMAN_WRENCH.start + i] = filtered[6 + i]

    # 4. Admittance on the interaction wrench (damping ramps toward its target), plus any
    #    commanded twist.
    damping = admittance[DAMPING_ROW]
    ramp_damping(damping, admittance[TARGET_ROW], admittance[RATE_ROW], dt)
    velocity = admittance[VELOCITY_ROW]
    if modes[ADMITTANCE_ON] != 0:
        admittance_update(
            admittance[MASS_ROW],
            damping,
            velocity,
            admittance[AXIS_ROW, :3],
            admittance[AXIS_ROW, 3] != 0.0,
            filtered[0:6],
            dt,
        )
    else:
        velocity[:] = 0.0
    reference = np.empty(6)
    for i in range(6):
        reference[i] = velocity[i] + commanded_twist[i]
        if not np.isfinite(reference[i]):
            return BAD_STATE

    # 5. Latency, then resolved-rate IK at the tip with a null-space posture task.
    n_latency = latency_ring.shape[0]
    if n_latency > 0:
        slot = counters[LATENCY_SLOT]
        delayed = latency_ring[slot].copy()
        latency_ring[slot] = reference
        counters[LATENCY_SLOT] = (slot + 1) % n_latency
    else:
        delayed = reference
    for i in range(6):
        state[REFERENCE_TWIST.start + i] = delayed[i]

    state[MANIPULABILITY] = resolved_rate_step(
        jacobian, delayed, qpos, joint_home, joint_limits, ik_parameters, joint_reference, ctrl
    )

    # 6. The oscillation measure (every tick), then the paper's sums and the interaction-force log.
    oscillation = oscillation_tick(
        oscillation_sections,
        oscillation_filter,
        oscillation_averages,
        oscillation_window,
        filtered[0:3],
        oscillation_parameters,
    )
    window_power = oscillation_averages[WINDOW_SUM] / oscillation_window.size
    if modes[METRICS_ON] != 0:
        handle_twist = state[HANDLE_TWIST]
        human = filtered[6:12]
        effort_force = 0.0
        effort_torque = 0.0
        for i in range(3):
            effort_force += abs(human[i] * handle_twist[i]) * dt
            effort_torque += abs(human[3 + i] * handle_twist[3 + i]) * dt
        phase = modes[PHASE]
        sums[mx.TICKS] += 1.0
        sums[mx.LINEAR_PATH] += np.sqrt(tip_twist[0] ** 2 + tip_twist[1] ** 2 + tip_twist[2] ** 2) * dt
        sums[mx.ANGULAR_PATH] += np.sqrt(tip_twist[3] ** 2 + tip_twist[4] ** 2 + tip_twist[5] ** 2) * dt
        sums[mx.EFFORT_FORCE] += effort_force
        sums[mx.EFFORT_TORQUE] += effort_torque
        sums[mx.PHASE_TICKS + phase] += 1.0
        sums[mx.PHASE_EFFORT + phase] += effort_force + effort_torque
        force_norm = np.sqrt(applied[0] ** 2 + applied[1] ** 2 + applied[2] ** 2)
        torque_norm = np.sqrt(applied[3] ** 2 + applied[4] ** 2 + applied[5] ** 2)
        if hand[hc.GRASP] != 0.0:
            load = np.hypot(
                force_norm / max(hand[hc.FORCE_CAP], 1e-9), torque_norm / max(hand[hc.TORQUE_CAP], 1e-9)
            )
            cocontraction = hand[hc.COCONTRACTION]
            sums[mx.ACTIVATION] += cocontraction + (1.0 - cocontraction) * min(load, 1.0)
            sums[mx.GRIP_TICKS] += 1.0
        sums[mx.OSCILLATION_ENERGY] += oscillation * dt
        if oscillation > 0.0:
            sums[mx.OSCILLATION_TICKS] += 1.0
        sums[mx.PEAK_WINDOW_POWER] = max(sums[mx.PEAK_WINDOW_POWER], window_power)
        interaction = np.sqrt(filtered[0] ** 2 + filtered[1] ** 2 + filtered[2] ** 2)
        sums[mx.PEAK_INTERACTION_FORCE] = max(sums[mx.PEAK_INTERACTION_FORCE], interaction)
        sums[mx.PEAK_HUMAN_FORCE] = max(
            sums[mx.PEAK_HUMAN_FORCE], np.sqrt(human[0] ** 2 + human[1] ** 2 + human[2] ** 2)
        )
        if force_log.shape[0] > 0:
            row = int(sums[mx.TICKS] - 1.0) % force_log.shape[0]
            for i in range(3):
                force_log[row, i] = filtered[i]

    # 7. Safety: the first limit this tick passes stops the cell.
    if safety_limits[sf.ENABLED] != 0.0:
        if np.sqrt(filtered[0] ** 2 + filtered[1] ** 2 + filtered[2] ** 2) > safety_limits[sf.MAX_FORCE]:
            return STOP_FORCE
        speed = np.sqrt(tip_twist[0] ** 2 + tip_twist[1] ** 2 + tip_twist[2] ** 2)
        if speed > safety_limits[sf.MAX_SPEED]:
            return STOP_SPEED
        if window_power > safety_limits[sf.OSCILLATION_POWER]:
            return STOP_OSCILLATION
        if safety_limits[sf.COLLISIONS] != 0.0 and sensordata[SENSOR_CONTACTS] > 0.0:
            return STOP_COLLISION
    return OK
