"""The paper's metrics (III-D) and the stability measures, accumulated every tick.

The tick adds to a small array of sums (:data:`SIZE` numbers, offsets below) and writes the
interaction force into a log; :func:`summarize` turns them into the per-episode figures:

| key | meaning | unit |
|---|---|---|
| ``t_tot`` | time with metrics on | s |
| ``s_lin_avg`` / ``s_ang_avg`` | mean speed / angular speed of the drill bit | m/s, rad/s |
| ``E_F`` / ``E_tau`` / ``E_tot`` | integral of sum_i abs(F_h,i v_i) over forces / torques / both | J |
| ``muscle_activation_proxy`` | mean of u_cc + (1 - u_cc) min(1, hypot(F/F_cap, T/T_cap)) (*) | - |
| ``instability`` | 3-20 Hz interaction-force power while the detector flags, episode mean (**) | N^2 |
| ``oscillation_time`` | time the detector flags | s |
| ``peak_force`` | largest interaction force | N |
| ``unsafe_events`` | runs of interaction force above ``force_limit`` | count |
| ``effort_by_phase`` | ``E_tot`` split by guidance phase | J |

(*) a *proxy* for the paper's sEMG of the flexor carpi: co-contraction and load relative to the
person's force and torque caps, not a muscle model.

(**) ``drill_env.stability.oscillation_detector``, PARAMETERS.md 5.3: the band holds > 30 % of
the power and > 1 N RMS for >= 0.2 s. Steps (a push, a breakthrough) and tremor do not count.

``F_h`` is the filtered, compensated human-sensor wrench about the handle and ``v`` the handle's
twist, both in world axes: the power at the person's hand, as the paper's two-sensor setup
measures it.
"""

from __future__ import annotations

import numpy as np

from drill_env.stability import oscillation_detector

N_PHASES = 8
TICKS = 0
LINEAR_PATH = 1
ANGULAR_PATH = 2
EFFORT_FORCE = 3
EFFORT_TORQUE = 4
ACTIVATION = 5
PEAK_INTERACTION_FORCE = 6
PEAK_HUMAN_FORCE = 7
PHASE_TICKS = 8
PHASE_EFFORT = PHASE_TICKS + N_PHASES
SIZE = PHASE_EFFORT + N_PHASES


def new_accumulators() -> np.ndarray:
    return np.zeros(SIZE)


def unsafe_events(force_norm: np.ndarray, limit: float) -> int:
    """Number of separate runs of ``force_norm`` above ``limit``."""
    above = force_norm > limit
    return int(np.count_nonzero(above[1:] & ~above[:-1]) + (1 if above.size and above[0] else 0))


def summarize(
    sums: np.ndarray, force_log: np.ndarray, dt: float, phase_names: list[str], force_limit: float = 150.0
) -> dict[str, float | dict[str, float]]:
    """Episode metrics from the tick's sums and the interaction-force log (ticks x 3)."""
    ticks = sums[TICKS]
    duration = ticks * dt
    inverse = 1.0 / duration if duration > 0.0 else 0.0
    norm = np.linalg.norm(force_log, axis=1) if force_log.size else np.zeros(0)
    oscillation = oscillation_detector(force_log, dt)
    return {
        "t_tot": duration,
        "s_lin_avg": sums[LINEAR_PATH] * inverse,
        "s_ang_avg": sums[ANGULAR_PATH] * inverse,
        "E_F": sums[EFFORT_FORCE],
        "E_tau": sums[EFFORT_TORQUE],
        "E_tot": sums[EFFORT_FORCE] + sums[EFFORT_TORQUE],
        "muscle_activation_proxy": sums[ACTIVATION] / ticks if ticks else 0.0,
        "instability": oscillation["instability"],
        "oscillation_time": oscillation["oscillation_time"],
        "peak_force": sums[PEAK_INTERACTION_FORCE],
        "peak_human_force": sums[PEAK_HUMAN_FORCE],
        "unsafe_events": unsafe_events(norm, force_limit),
        "effort_by_phase": {name: float(sums[PHASE_EFFORT + i]) for i, name in enumerate(phase_names)},
        "time_by_phase": {name: float(sums[PHASE_TICKS + i] * dt) for i, name in enumerate(phase_names)},
    }
