"""The paper's metrics (III-D) and the stability measures, accumulated every tick.

The tick adds to a small array of sums and writes the interaction force into a log (their layout
and the kernel that writes them: ``drill_env.sim.recording``); :func:`summarize` turns them into
the per-episode figures:

| key | meaning | unit |
|---|---|---|
| ``t_tot`` | time with metrics on | s |
| ``s_lin_avg`` / ``s_ang_avg`` | mean speed / angular speed of the drill bit | m/s, rad/s |
| ``E_F`` / ``E_tau`` / ``E_tot`` | integral of sum_i abs(F_h,i v_i) over forces / torques / both | J |
| ``muscle_activation_proxy`` | mean while gripping of u_cc + (1 - u_cc) min(1, hypot(F/F_c, T/T_c)) (*) | - |
| ``muscle_activation_integral`` | the proxy summed over the grip time (activation x seconds) | s |
| ``grip_time`` | time the hand grips the handle | s |
| ``instability`` | mean oscillation power ``p``; after a safety stop at least its limit (**) | N^2 |
| ``peak_oscillation_power`` | largest mean of ``p`` over the measure's window (1 s) | N^2 |
| ``oscillation_time`` | time with ``p`` > 0 | s |
| ``peak_force`` | largest interaction force | N |
| ``peak_tip_speed`` | largest tip speed | m/s |
| ``guard_time`` | time the stability guard added damping (``drill_env.sim.guard``; 0 without it) | s |
| ``guard_damping_mean`` / ``guard_damping_peak`` | added damping: mean over ``guard_time``, largest | N s/m |
| ``guard_effort`` | ``E_tot`` accumulated while the guard was active: what its help cost the hand | J |
| ``unsafe_events`` | runs of interaction force above ``force_limit`` | count |
| ``effort_by_phase`` | ``E_tot`` split by guidance phase | J |
| ``termination`` | how the episode ended: "done", a safety limit's name, "time_limit" (or "running") | - |

(*) a *proxy* for the paper's sEMG of the flexor carpi: co-contraction and load relative to the
person's force and torque caps, not a muscle model. It is averaged over the time the hand works:
with guidance the hand lets go while the robot aligns, and those ticks are no rest of the muscle
to average in.

(**) ``drill_env.sim.oscillation``: the interaction force's 3-20 Hz power, counted where the band
holds > 30 % of the power and > 1.5 N RMS. Steps (a push, a breakthrough) and tremor do not count.
The same ``p`` makes the reward's instability part and the oscillation stop; the charge of a stop
(:func:`instability`) makes every stopped run score less stable than any run that completes.

``F_h`` is the filtered, compensated human-sensor wrench about the handle and ``v`` the handle's
twist, both in world axes: the power at the person's hand, as the paper's two-sensor setup
measures it.
"""

from __future__ import annotations

import numpy as np

# The sums' layout, re-exported: the task and the environment read the sums by these names.
from drill_env.sim.recording import (
    ACTIVATION,
    ANGULAR_PATH,
    EFFORT_FORCE,
    EFFORT_TORQUE,
    GRIP_TICKS,
    GUARD_DAMPING,
    GUARD_DAMPING_PEAK,
    GUARD_EFFORT,
    GUARD_TICKS,
    LINEAR_PATH,
    N_PHASES,
    OSCILLATION_ENERGY,
    OSCILLATION_TICKS,
    PEAK_HUMAN_FORCE,
    PEAK_INTERACTION_FORCE,
    PEAK_TIP_SPEED,
    PEAK_WINDOW_POWER,
    PHASE_EFFORT,
    PHASE_TICKS,
    SIZE,
    TICKS,
    new_accumulators,
)

__all__ = [
    "ACTIVATION",
    "ANGULAR_PATH",
    "EFFORT_FORCE",
    "EFFORT_TORQUE",
    "GRIP_TICKS",
    "GUARD_DAMPING",
    "GUARD_DAMPING_PEAK",
    "GUARD_EFFORT",
    "GUARD_TICKS",
    "LINEAR_PATH",
    "N_PHASES",
    "OSCILLATION_ENERGY",
    "OSCILLATION_TICKS",
    "PEAK_HUMAN_FORCE",
    "PEAK_INTERACTION_FORCE",
    "PEAK_TIP_SPEED",
    "PEAK_WINDOW_POWER",
    "PHASE_EFFORT",
    "PHASE_TICKS",
    "SIZE",
    "TICKS",
    "instability",
    "new_accumulators",
    "summarize",
    "unsafe_events",
]


def unsafe_events(force_norm: np.ndarray, limit: float) -> int:
    """Number of separate runs of ``force_norm`` above ``limit``."""
    above = force_norm > limit
    return int(np.count_nonzero(above[1:] & ~above[:-1]) + (1 if above.size and above[0] else 0))


def instability(sums: np.ndarray, dt: float, stopped: bool, oscillation_limit: float) -> float:
    """The episode's instability [N^2]: the mean oscillation power, and for a run that a safety
    limit stopped at least ``oscillation_limit``.

    A run that is not stopped never had a window's mean power above the limit, so its mean stays
    at or below it (``drill_env.sim.oscillation``); a stop is the cell leaving its safe envelope and
    scores at least the limit, however short the episode and whichever limit stopped it. Without
    the charge a crash would score as stable as its few seconds before it.
    """
    duration = sums[TICKS] * dt
    mean = sums[OSCILLATION_ENERGY] / duration if duration > 0.0 else 0.0
    if stopped and np.isfinite(oscillation_limit):
        return max(mean, oscillation_limit)
    return mean


def summarize(
    sums: np.ndarray,
    force_log: np.ndarray,
    dt: float,
    phase_names: list[str],
    force_limit: float = 150.0,
    termination: str = "running",
    oscillation_limit: float = 100.0,
) -> dict[str, float | str | dict[str, float]]:
    """Episode metrics from the tick's sums and the interaction-force log (ticks x 3);
    ``termination`` as the task reports it (a safety limit's name for a stop)."""
    ticks = sums[TICKS]
    duration = ticks * dt
    inverse = 1.0 / duration if duration > 0.0 else 0.0
    norm = np.linalg.norm(force_log, axis=1) if force_log.size else np.zeros(0)
    stopped = termination not in ("running", "done", "time_limit")
    return {
        "t_tot": duration,
        "s_lin_avg": sums[LINEAR_PATH] * inverse,
        "s_ang_avg": sums[ANGULAR_PATH] * inverse,
        "E_F": sums[EFFORT_FORCE],
        "E_tau": sums[EFFORT_TORQUE],
        "E_tot": sums[EFFORT_FORCE] + sums[EFFORT_TORQUE],
        "muscle_activation_proxy": sums[ACTIVATION] / sums[GRIP_TICKS] if sums[GRIP_TICKS] else 0.0,
        "muscle_activation_integral": sums[ACTIVATION] * dt,
        "grip_time": sums[GRIP_TICKS] * dt,
        "instability": instability(sums, dt, stopped, oscillation_limit),
        "peak_oscillation_power": sums[PEAK_WINDOW_POWER],
        "oscillation_time": sums[OSCILLATION_TICKS] * dt,
        "peak_force": sums[PEAK_INTERACTION_FORCE],
        "peak_human_force": sums[PEAK_HUMAN_FORCE],
        "peak_tip_speed": sums[PEAK_TIP_SPEED],
        "guard_time": sums[GUARD_TICKS] * dt,
        "guard_damping_mean": sums[GUARD_DAMPING] / sums[GUARD_TICKS] if sums[GUARD_TICKS] else 0.0,
        "guard_damping_peak": sums[GUARD_DAMPING_PEAK],
        "guard_effort": sums[GUARD_EFFORT],
        "unsafe_events": unsafe_events(norm, force_limit),
        "effort_by_phase": {name: float(sums[PHASE_EFFORT + i]) for i, name in enumerate(phase_names)},
        "time_by_phase": {name: float(sums[PHASE_TICKS + i] * dt) for i, name in enumerate(phase_names)},
        "termination": termination,
    }
