"""What the tick records for the paper's metrics: running sums, and a log of the interaction force.

The metrics of III-D are integrals and extremes over an episode. Adding to them inside the
compiled tick costs a few flops a millisecond, where logging every tick for Python to reduce later
would cost a pass over some 10^5 rows a session; only the interaction force is logged, for the
stability analysis that needs its time course. The sums' layout is here, beside the kernel that
writes it; ``drill_env.metrics`` turns them into the episode's figures.

Every metered tick (metrics on, ``DrillingCell.set_metrics``) adds, with ``F_h`` the filtered
human-sensor wrench and ``v`` the handle's twist (world axes):

| offset | sum | unit |
|---|---|---|
| ``TICKS`` | metered ticks | - |
| ``LINEAR_PATH`` / ``ANGULAR_PATH`` | path of the drill tip, its angle | m, rad |
| ``EFFORT_FORCE`` / ``EFFORT_TORQUE`` | sum_i abs(F_h,i v_i) dt over forces / torques | J |
| ``PHASE_TICKS + phase`` / ``PHASE_EFFORT + phase`` | ticks and effort of each guidance phase | -, J |
| ``ACTIVATION`` / ``GRIP_TICKS`` | the activation proxy while gripping, and the ticks gripped | -, - |
| ``OSCILLATION_ENERGY`` | the oscillation power ``p``, times dt | N^2 s |
| ``OSCILLATION_TICKS`` | ticks with ``p`` > 0 | - |
| ``PEAK_WINDOW_POWER`` | largest mean of ``p`` over the measure's window | N^2 |
| ``PEAK_INTERACTION_FORCE`` / ``PEAK_HUMAN_FORCE`` | largest filtered force of each sensor | N |
| ``PEAK_TIP_SPEED`` | largest tip speed | m/s |
| ``GUARD_TICKS`` | ticks the stability guard added damping (``drill_env.sim.guard``) | - |
| ``GUARD_DAMPING`` / ``GUARD_DAMPING_PEAK`` | the guard's added damping summed, its largest | N s/m |
| ``GUARD_EFFORT`` | the effort (as ``EFFORT_*``) of the ticks the guard was active | J |
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.compiled import tick_kernel
from drill_env.sim.hand import COCONTRACTION, FORCE_CAP, GRASP, TORQUE_CAP
from drill_env.sim.layout import Layout

N_PHASES = 8
SUMS = Layout(
    "metric sums",
    "ticks",
    "linear_path",
    "angular_path",
    "effort_force",
    "effort_torque",
    "activation",
    "peak_interaction_force",
    "peak_human_force",
    ("phase_ticks", N_PHASES),
    ("phase_effort", N_PHASES),
    "grip_ticks",
    "oscillation_energy",
    "oscillation_ticks",
    "peak_window_power",
    "peak_tip_speed",
    "guard_ticks",
    "guard_damping",
    "guard_damping_peak",
    "guard_effort",
)
"""The sums the tick adds to (the table above)."""
TICKS = SUMS.index("ticks")
LINEAR_PATH = SUMS.index("linear_path")
ANGULAR_PATH = SUMS.index("angular_path")
EFFORT_FORCE = SUMS.index("effort_force")
EFFORT_TORQUE = SUMS.index("effort_torque")
ACTIVATION = SUMS.index("activation")
PEAK_INTERACTION_FORCE = SUMS.index("peak_interaction_force")
PEAK_HUMAN_FORCE = SUMS.index("peak_human_force")
PHASE_TICKS = SUMS.offset("phase_ticks")
PHASE_EFFORT = SUMS.offset("phase_effort")
GRIP_TICKS = SUMS.index("grip_ticks")
OSCILLATION_ENERGY = SUMS.index("oscillation_energy")
"""Integral of the oscillation power p over the metered ticks [N^2 s]."""
OSCILLATION_TICKS = SUMS.index("oscillation_ticks")
PEAK_WINDOW_POWER = SUMS.index("peak_window_power")
PEAK_TIP_SPEED = SUMS.index("peak_tip_speed")
"""How close the episode came to the speed limit: an optimiser's margin to it (``tuning``)."""
GUARD_TICKS = SUMS.index("guard_ticks")
GUARD_DAMPING = SUMS.index("guard_damping")
GUARD_DAMPING_PEAK = SUMS.index("guard_damping_peak")
GUARD_EFFORT = SUMS.index("guard_effort")
"""What the person's hand spent while the guard held the damping up: the cost of its help."""
SIZE = SUMS.size


def new_accumulators() -> np.ndarray:
    return np.zeros(SIZE)


# Inlined where the tick calls it (``drill_env.sim.tick`` says why).
@tick_kernel(inline=True)
def record_tick(
    sums: np.ndarray,
    force_log: np.ndarray,
    phase: int,
    dt: float,
    tip_twist: np.ndarray,
    handle_twist: np.ndarray,
    interaction_force: np.ndarray,
    human_wrench: np.ndarray,
    applied: np.ndarray,
    hand_command: np.ndarray,
    oscillation: float,
    window_power: float,
    guard_added: float,
) -> None:
    """Add one metered tick to ``sums``, attributed to guidance ``phase``, and log the
    interaction force (a ring over ``force_log``'s rows, if it has any).

    ``applied`` is the hand's true wrench (not the sensor's) and ``hand_command`` its packed command
    (``drill_env.sim.hand``), whose grip, caps and co-contraction make the activation proxy;
    ``oscillation`` and ``window_power`` the tick's oscillation power and its window's mean
    (``drill_env.sim.oscillation``); ``guard_added`` the damping the stability guard adds this
    tick (0 without it)."""
    effort_force = 0.0
    effort_torque = 0.0
    for i in range(3):
        effort_force += abs(human_wrench[i] * handle_twist[i]) * dt
        effort_torque += abs(human_wrench[3 + i] * handle_twist[3 + i]) * dt
    sums[TICKS] += 1.0
    tip_speed = np.sqrt(tip_twist[0] ** 2 + tip_twist[1] ** 2 + tip_twist[2] ** 2)
    sums[LINEAR_PATH] += tip_speed * dt
    sums[PEAK_TIP_SPEED] = max(sums[PEAK_TIP_SPEED], tip_speed)
    sums[ANGULAR_PATH] += np.sqrt(tip_twist[3] ** 2 + tip_twist[4] ** 2 + tip_twist[5] ** 2) * dt
    sums[EFFORT_FORCE] += effort_force
    sums[EFFORT_TORQUE] += effort_torque
    sums[PHASE_TICKS + phase] += 1.0
    sums[PHASE_EFFORT + phase] += effort_force + effort_torque
    force_norm = np.sqrt(applied[0] ** 2 + applied[1] ** 2 + applied[2] ** 2)
    torque_norm = np.sqrt(applied[3] ** 2 + applied[4] ** 2 + applied[5] ** 2)
    if hand_command[GRASP] != 0.0:
        load = np.hypot(
            force_norm / max(hand_command[FORCE_CAP], 1e-9), torque_norm / max(hand_command[TORQUE_CAP], 1e-9)
        )
        cocontraction = hand_command[COCONTRACTION]
        sums[ACTIVATION] += cocontraction + (1.0 - cocontraction) * min(load, 1.0)
        sums[GRIP_TICKS] += 1.0
    sums[OSCILLATION_ENERGY] += oscillation * dt
    if oscillation > 0.0:
        sums[OSCILLATION_TICKS] += 1.0
    sums[PEAK_WINDOW_POWER] = max(sums[PEAK_WINDOW_POWER], window_power)
    if guard_added > 0.0:
        sums[GUARD_TICKS] += 1.0
        sums[GUARD_DAMPING] += guard_added
        sums[GUARD_DAMPING_PEAK] = max(sums[GUARD_DAMPING_PEAK], guard_added)
        sums[GUARD_EFFORT] += effort_force + effort_torque
    interaction = np.sqrt(interaction_force[0] ** 2 + interaction_force[1] ** 2 + interaction_force[2] ** 2)
    sums[PEAK_INTERACTION_FORCE] = max(sums[PEAK_INTERACTION_FORCE], interaction)
    sums[PEAK_HUMAN_FORCE] = max(
        sums[PEAK_HUMAN_FORCE], np.sqrt(human_wrench[0] ** 2 + human_wrench[1] ** 2 + human_wrench[2] ** 2)
    )
    if force_log.shape[0] > 0:
        row = int(sums[TICKS] - 1.0) % force_log.shape[0]
        for i in range(3):
            force_log[row, i] = interaction_force[i]
