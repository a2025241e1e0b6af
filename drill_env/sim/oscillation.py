"""The one measure of instability: oscillation power of the interaction force, every tick.

A limit cycle of the admittance loop shows as interaction force in 3-20 Hz, above a person's
voluntary band (< 2-3 Hz) and below the sensor's noise floor (PARAMETERS.md 5.3). Every tick, the
compiled kernel :func:`oscillation_tick` filters the filtered interaction force (world axes)
through two causal Butterworth band-passes, 3-20 Hz ("band") and 0.1-3 Hz ("slow"), squares and
sums them over the axes and averages each power exponentially over ``averaging_time``. The tick
*oscillates* when the band holds more than ``ratio`` of the two and more than ``rms``^2, and has
done so for the last ``sustain`` seconds; its **oscillation power** ``p`` is then the band power,
and 0 otherwise [N^2]. A push, a release or a breakthrough is a step, whose power lies mostly
below the band: the ratio test leaves it out once the slow band has caught up with it, within
about a tenth of a second (a 40 N step flags for 0.11 s), and ``sustain`` covers that tenth.
Tremor (<= ~0.5 N an axis) and sensor noise stay under the RMS floor.

Everything that speaks of stability uses this ``p`` and nothing else:

- the metric ``instability`` is the mean of ``p`` over the episode [N^2] (``drill_env.metrics``);
- the reward's instability part is the integral of ``p`` over the step [N^2 s] (``drill_env.env``);
- the oscillation safety stop fires when the mean of ``p`` over the last ``window`` seconds passes
  the limit (``drill_env.sim.safety``); ``peak_oscillation_power`` is the largest such mean.

Calibrated on the training population only (``python -m drill_env.oscillation_calibration``:
operators 0-7, with and without guidance, the paper's schedule at several drilling dampings):
the largest 1 s mean of a run that drills stably (1000 and 2000 N s/m) is 4.7 N^2, and under the
stability boundary (600 N s/m) every run reaches at least 237 N^2 (``results/oscillation_calibration/``).
The default limit, 100 N^2 (a round 10 N RMS held for a second), lies 20x above the one and 2.4x
below the other.

Because the episode mean of ``p`` cannot exceed the largest mean over a ``window`` (for episodes
longer than one window), a run that is not stopped scores at most the oscillation limit, and a run
stopped by any limit is charged at least that limit (``drill_env.task``): a safety stop always
scores less stable than a run that completes.

:func:`oscillation_power` runs the same kernel over a recorded force log, for analysis and tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from scipy import signal

from drill_env.checks import check_array, check_number, require
from drill_env.errors import BadValueError
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.layout import Layout

PARAMETERS = Layout("oscillation measure parameters", "alpha", "floor", "ratio", "sustain_ticks")
"""The packed parameters (the window's length is the ring's: ``window_ring.size``)."""
ALPHA = PARAMETERS.index("alpha")
FLOOR = PARAMETERS.index("floor")
RATIO = PARAMETERS.index("ratio")
SUSTAIN_TICKS = PARAMETERS.index("sustain_ticks")
# Rows of the packed second-order sections: the band-pass's two, then the slow band's two.
N_SECTIONS = 4
AVERAGES = Layout(
    "oscillation measure averages",
    "band_average",
    "slow_average",
    "window_sum",
    "window_slot",
    "run_ticks",
    "band_power",
)
"""The running averages and the window's running sum in ``averages``; ``BAND_POWER`` is this tick's
band power before averaging, which the stability guard reads (``drill_env.sim.guard``)."""
BAND_AVERAGE = AVERAGES.index("band_average")
SLOW_AVERAGE = AVERAGES.index("slow_average")
WINDOW_SUM = AVERAGES.index("window_sum")
WINDOW_SLOT = AVERAGES.index("window_slot")
RUN_TICKS = AVERAGES.index("run_ticks")
BAND_POWER = AVERAGES.index("band_power")
AVERAGES_SIZE = AVERAGES.size


@dataclass(frozen=True)
class OscillationMeasure:
    """Parameters of the oscillation measure (PARAMETERS.md 5.3 and 7.3)."""

    band: tuple[float, float] = (3.0, 20.0)
    """Band of a limit cycle [Hz]: above voluntary force, below the sensor's noise."""
    slow_band: tuple[float, float] = (0.1, 3.0)
    """Band of voluntary force [Hz], against which the band's share is judged."""
    ratio: float = 0.3
    """Least share of the band in band + slow power for a tick to oscillate (PARAMETERS.md 7.3)."""
    rms: float = 1.5
    """Least RMS of the band, over the three axes, for a tick to oscillate [N]: tremor (<= 0.5 N
    an axis, PARAMETERS.md 7.2) and sensor noise (0.1 N) stay below."""
    averaging_time: float = 0.25
    """Time constant of the running power averages [s] (about two periods at 8 Hz)."""
    sustain: float = 0.15
    """How long a tick must have oscillated in a row to count [s]: longer than the ~0.11 s a
    step's edge takes to leave the ratio test, shorter than a period of the slowest limit cycle
    worth catching (4 Hz: 0.25 s)."""
    window: float = 1.0
    """Length of the window whose mean power the oscillation stop and the peak measure [s]: long
    enough that the ringing after an impact or a breakthrough (a few tenths of a second) is
    averaged down, short enough to stop a limit cycle within about a second."""

    def __post_init__(self) -> None:
        require(self, ("ratio", "rms", "averaging_time", "window"), positive=True, what="oscillation")
        require(self, ("sustain",), what="oscillation")
        for name in ("band", "slow_band"):
            low, high = check_array(f"oscillation {name} [Hz]", getattr(self, name), (2,), positive=True)
            if not low < high:
                raise BadValueError(
                    f"oscillation {name} must be (low, high) with 0 < low < high, got {getattr(self, name)}"
                )
        check_number("oscillation ratio", self.ratio, above=0.0, below=1.0)

    def sections(self, dt: float) -> np.ndarray:
        """The two band-passes as second-order sections, band's first (4 x 6)."""
        rate = 1.0 / dt
        if self.band[1] >= rate / 2.0:
            raise BadValueError(
                f"oscillation band {self.band} must lie below the Nyquist frequency {rate / 2.0} Hz"
            )
        band = signal.butter(2, self.band, btype="bandpass", fs=rate, output="sos")
        slow = signal.butter(2, self.slow_band, btype="bandpass", fs=rate, output="sos")
        return np.ascontiguousarray(np.vstack([band, slow]))

    def packed(self, dt: float) -> np.ndarray:
        packed = np.empty(PARAMETERS.size)
        packed[ALPHA] = 1.0 - np.exp(-dt / self.averaging_time)
        packed[FLOOR] = self.rms**2
        packed[RATIO] = self.ratio
        packed[SUSTAIN_TICKS] = float(round(self.sustain / dt))
        return packed

    def window_ticks(self, dt: float) -> int:
        return max(round(self.window / dt), 1)


@tick_kernel
def _filtered(sections: np.ndarray, filter_state: np.ndarray, first: int, x: float, axis: int) -> float:
    """``x`` through the two sections from ``first`` on (direct form II transposed)."""
    for k in range(first, first + 2):
        y = sections[k, 0] * x + filter_state[k, 0, axis]
        filter_state[k, 0, axis] = sections[k, 1] * x - sections[k, 4] * y + filter_state[k, 1, axis]
        filter_state[k, 1, axis] = sections[k, 2] * x - sections[k, 5] * y
        x = y
    return x


@tick_kernel
def oscillation_tick(
    sections: np.ndarray,
    filter_state: np.ndarray,
    averages: np.ndarray,
    window_ring: np.ndarray,
    force: np.ndarray,
    parameters: np.ndarray,
) -> float:
    """One tick of the measure on ``force`` (3 axes); returns the oscillation power ``p`` [N^2].

    ``filter_state`` (4 sections x 2 x 3 axes) holds the direct-form-II-transposed states; the
    window's mean of ``p`` is ``averages[WINDOW_SUM] / window_ring.size`` afterwards.
    """
    band_power = 0.0
    slow_power = 0.0
    for axis in range(3):
        band_power += _filtered(sections, filter_state, 0, force[axis], axis) ** 2
        slow_power += _filtered(sections, filter_state, 2, force[axis], axis) ** 2
    averages[BAND_POWER] = band_power
    alpha = parameters[ALPHA]
    averages[BAND_AVERAGE] += alpha * (band_power - averages[BAND_AVERAGE])
    averages[SLOW_AVERAGE] += alpha * (slow_power - averages[SLOW_AVERAGE])
    band = averages[BAND_AVERAGE]
    power = 0.0
    if band > parameters[FLOOR] and band > parameters[RATIO] * (band + averages[SLOW_AVERAGE]):
        averages[RUN_TICKS] += 1.0
        if averages[RUN_TICKS] > parameters[SUSTAIN_TICKS]:
            power = band
    else:
        averages[RUN_TICKS] = 0.0
    slot = int(averages[WINDOW_SLOT])
    total = averages[WINDOW_SUM] + power - window_ring[slot]
    averages[WINDOW_SUM] = total if total > 0.0 else 0.0
    window_ring[slot] = power
    averages[WINDOW_SLOT] = (slot + 1) % window_ring.size
    return power


@dataclass
class OscillationState:
    """The measure's running state (filters, averages, window), reset in place."""

    filter_state: np.ndarray
    averages: np.ndarray
    window_ring: np.ndarray

    @classmethod
    def new(cls, window_ticks: int) -> OscillationState:
        return cls(np.zeros((N_SECTIONS, 2, 3)), np.zeros(AVERAGES_SIZE), np.zeros(window_ticks))

    def reset(self) -> None:
        self.filter_state[:] = 0.0
        self.averages[:] = 0.0
        self.window_ring[:] = 0.0


@numba.njit(cache=True)
def _run_log(
    sections: np.ndarray,
    state: np.ndarray,
    averages: np.ndarray,
    ring: np.ndarray,
    force: np.ndarray,
    parameters: np.ndarray,
    power: np.ndarray,
    window_mean: np.ndarray,
) -> None:
    for t in range(force.shape[0]):
        power[t] = oscillation_tick(sections, state, averages, ring, force[t], parameters)
        window_mean[t] = averages[WINDOW_SUM] / ring.size


def oscillation_power(
    force: np.ndarray, dt: float, measure: OscillationMeasure | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The oscillation power ``p`` of each tick of a force log (ticks x 3, or ticks for one
    axis) and its mean over the last window, as the cell computes them while it runs [N^2]."""
    force = np.asarray(force, dtype=float)
    if force.ndim == 1:
        force = np.stack([force, np.zeros_like(force), np.zeros_like(force)], axis=1)
    if force.ndim != 2 or force.shape[1] != 3:
        raise BadValueError(f"force must be a (ticks, 3) or (ticks,) array, got shape {force.shape}")
    if not np.all(np.isfinite(force)):
        raise BadValueError("force must be finite")
    if not np.isfinite(dt) or dt <= 0.0:
        raise BadValueError(f"dt must be a positive number of seconds, got {dt!r}")
    measure = measure or OscillationMeasure()
    state = OscillationState.new(measure.window_ticks(dt))
    power = np.zeros(force.shape[0])
    window_mean = np.zeros(force.shape[0])
    _run_log(
        measure.sections(dt),
        state.filter_state,
        state.averages,
        state.window_ring,
        np.ascontiguousarray(force),
        measure.packed(dt),
        power,
        window_mean,
    )
    return power, window_mean
