"""One episode scored as ``agents.evaluation.episodes.run_episode`` scores it, plus what the
figures need.

The evaluation's plots need more from an episode than its metrics: the effort of each guidance
phase, the spectrum of the interaction force (is the coupled system ringing?), and, for one episode
per policy, the damping and the forces over time. ``run_episode`` returns the metrics only, so this
runner repeats its loop (same env, same seed, same scoring of a diverged simulation as a stop) and
keeps the rest; ``tests/agents/test_evaluate.py`` checks that both give the same metrics.

The spectrum is Welch's (``scipy.signal.welch``) of the 1 kHz interaction-force log, summed over
the three axes and kept up to ``SPECTRUM_MAX_HZ``: the admittance loop's limit cycles lie at
3-20 Hz (``drill_env.sim.oscillation``), a person's voluntary motion below 3 Hz.
"""

from __future__ import annotations

import numpy as np

from agents.evaluation.episodes import Episode, make_env, play_episode

CONTROL_RATE = 1000.0
"""The cell's tick rate, the rate of its interaction-force log [Hz]."""
SPECTRUM_SEGMENT = 1024
"""Welch's segment (and FFT) length in ticks: 1.02 s, a frequency step of 0.98 Hz."""
SPECTRUM_MAX_HZ = 50.0
SPECTRUM_FREQUENCIES = np.fft.rfftfreq(SPECTRUM_SEGMENT, 1.0 / CONTROL_RATE)
SPECTRUM_FREQUENCIES = SPECTRUM_FREQUENCIES[SPECTRUM_FREQUENCIES <= SPECTRUM_MAX_HZ]
"""The frequencies [Hz] of every stored spectrum (the same grid for every episode, so that
spectra average)."""
TRACE_DECIMATION = 5
"""The interaction force of a traced episode is kept at 1 kHz / 5 = 200 Hz: above the 3-20 Hz
oscillation band with room, a fifth of the size."""


def force_spectrum(force_log: np.ndarray) -> np.ndarray:
    """Power spectral density of the interaction force (ticks x 3) summed over the axes, on
    ``SPECTRUM_FREQUENCIES`` [N^2/Hz]; zeros for a log too short for a spectrum."""
    from scipy import signal

    if force_log.shape[0] < 16:
        return np.zeros(SPECTRUM_FREQUENCIES.size)
    segment = min(SPECTRUM_SEGMENT, force_log.shape[0])
    _, density = signal.welch(
        force_log, fs=CONTROL_RATE, nperseg=segment, nfft=SPECTRUM_SEGMENT, detrend="constant", axis=0
    )
    return density.sum(axis=1)[: SPECTRUM_FREQUENCIES.size]


def run_recorded_episode(
    policy, episode: Episode, env_kwargs: dict | None = None, keep_trace: bool = False
) -> dict:
    """Run ``episode`` with ``policy``; its metrics (the keys of ``run_episode``'s record), the
    effort and time of each phase, the force spectrum, and with ``keep_trace`` its time courses.

    The trace (numpy arrays, under ``"trace"``): at each policy step ``time`` [s], ``damping``
    (translational, rotational), ``phase`` (``drill_env.task.guidance.Phase``), ``human_force`` (norm,
    N), ``oscillation_power`` (the oscillation stop's measure, its window's mean, N^2),
    ``contact_force`` (the sheet's force on the bit, norm, N: what a force stop before the lock
    comes from); and the interaction force ``force`` (x, y, z, N) at ``force_time``, 200 Hz.
    """
    env = make_env({**(env_kwargs or {}), "operator": episode.operator})
    steps: list[tuple[float, float, float, int, float, float, float]] = []

    def keep(info: dict) -> None:
        steps.append(
            (
                info["time"],
                *info["damping"],
                int(env.task.phase),
                float(np.linalg.norm(info["human_wrench"][:3])),
                env.cell.oscillation_window_power,
                float(np.linalg.norm(env.cell.contact_force)),
            )
        )

    record, metrics = play_episode(env, policy, episode, on_step=keep if keep_trace else None)
    force_log = env.cell.force_log()
    extra = {
        "effort_by_phase": {k: float(v) for k, v in metrics["effort_by_phase"].items()},
        "time_by_phase": {k: float(v) for k, v in metrics["time_by_phase"].items()},
        "spectrum": force_spectrum(force_log).tolist(),
    }
    result = {"record": record, **extra}
    if keep_trace:
        table = np.array(steps, dtype=float).reshape(-1, 7)
        kept = force_log[::TRACE_DECIMATION] if force_log.size else np.zeros((0, 3))
        if force_log.shape[0] >= 64:
            from scipy import signal

            kept = signal.decimate(force_log, TRACE_DECIMATION, axis=0, zero_phase=True)
        result["trace"] = {
            "time": table[:, 0],
            "damping": table[:, 1:3],
            "phase": table[:, 3].astype(np.int8),
            "human_force": table[:, 4],
            "oscillation_power": table[:, 5],
            "contact_force": table[:, 6],
            "force_time": np.arange(kept.shape[0]) * TRACE_DECIMATION / CONTROL_RATE,
            "force": kept.astype(np.float32),
        }
    return result
