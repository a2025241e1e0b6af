"""Physiological tremor: the small involuntary force a hand adds to whatever it does.

Its peak lies between 6 and 12 Hz, largely mechanical-resonant (Lakie et al. 2015), and at the
handle it amounts to some 0.1-0.5 N (PARAMETERS.md 3.3), so it is drawn as white noise through a
band-pass about 4 Hz wide around the person's tremor frequency, scaled to their RMS force. It is
drawn once per episode, at reset, before any other random draw of the person's, and then
repeats.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

TREMOR_SECONDS = 60.0
"""Tremor is drawn for this long at reset and then repeats."""
TREMOR_RATE = 1000.0
"""Tremor samples per second: one a tick of the cell [Hz]."""
FILTER_SETTLING = 1000
"""Samples drawn before the tremor starts, dropped so that the filter's start-up transient is not
part of it."""


def draw_tremor(
    rng: np.random.Generator, frequency: float, amplitude: float, rate: float = TREMOR_RATE
) -> np.ndarray:
    """Band-limited tremor force, ~4 Hz wide around the tremor frequency, scaled to its RMS."""
    band = [max(frequency - 2.0, 1.0), frequency + 2.0]
    sos = signal.butter(2, band, btype="bandpass", fs=rate, output="sos")
    white = rng.standard_normal((int(TREMOR_SECONDS * rate) + FILTER_SETTLING, 3))
    tremor = signal.sosfilt(sos, white, axis=0)[FILTER_SETTLING:]
    return tremor * (amplitude / tremor.std(axis=0))


class Tremor:
    """One person's tremor in an episode, handed out tick by tick, from the start again when it
    runs out (``samples``: ``(n, 3)`` force per tick [N, world axes])."""

    def __init__(self, samples: np.ndarray) -> None:
        self.samples = samples.view()
        self.samples.flags.writeable = False  # handed out as views, which must not change it
        self._next = 0

    @classmethod
    def draw(cls, rng: np.random.Generator, frequency: float, amplitude: float) -> Tremor:
        """A person's tremor for an episode; without tremor (``amplitude`` 0) no random draw."""
        if amplitude > 0.0:
            return cls(draw_tremor(rng, frequency, amplitude))
        return cls(np.zeros((1, 3)))

    def take(self, ticks: int) -> np.ndarray:
        """The tremor force for the next ``ticks`` ticks, ``(ticks, 3)`` (read-only: a view of
        the samples, unless it wraps round their end)."""
        start = self._next
        count = self.samples.shape[0]
        self._next = (start + ticks) % count
        if start + ticks <= count:
            return self.samples[start : start + ticks]
        return self.samples[(start + np.arange(ticks)) % count]
