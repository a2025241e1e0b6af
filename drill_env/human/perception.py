"""What the person sees: the tool and the guidance display, a reaction delay late.

Voluntary corrections act on what was seen some 120-250 ms ago (visual feedback is delayed by
about 200 ms, PARAMETERS.md 3.3), so the person decides from a record of the past, not from the
tool's state now; only the arm's impedance answers the present (``drill_env.human.arm``). The
display's two angle-error bars are read with noise and judged by the longer one.

The self-paced person sees the tool's speed as the eye does, by its displacement over a short
window (``MOTION_WINDOW``), not its instantaneous velocity: the vibration the tremor rings up in
the elastic joints' first modes (environment v2, 11 and 13 Hz at home) is too small to see, and the person
does not wait for it to stop before they read the display. The
fixed-pace person (v0) keeps the instantaneous velocity.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from drill_env.sim.operator_protocol import ToolState
from drill_env.task.guidance import Display


@dataclass(slots=True)
class Perceived:
    """The tool and the display as sensed at ``time`` (copies: the tool's state moves on)."""

    time: float
    tip: np.ndarray
    tip_rotation: np.ndarray
    tip_velocity: np.ndarray
    handle: np.ndarray
    handle_rotation: np.ndarray
    display: Display | None


MOTION_WINDOW = 0.1
"""The span over which the self-paced person judges the tool's motion [s] ([U]: of the order of
the eye's temporal integration of motion, 0.1-0.2 s)."""


class DelayedPerception:
    """The record of what was sensed, kept as long as the ``delay`` [s] and the ``motion_window``
    [s] need it (``motion_window`` 0: the instantaneous velocity)."""

    def __init__(self, delay: float, motion_window: float = 0.0) -> None:
        self.delay = delay
        self.motion_window = motion_window
        self._history: deque[Perceived] = deque()

    def sense(self, tool: ToolState, display: Display | None) -> Perceived:
        """Record what is sensed now; return what the person acts on: as it was a reaction delay
        ago (the oldest record if the episode is younger)."""
        now = Perceived(
            tool.time,
            tool.tip_position.copy(),
            tool.tip_rotation.copy(),
            tool.tip_twist[:3].copy(),
            tool.handle_position.copy(),
            tool.handle_rotation.copy(),
            display,
        )
        history = self._history
        history.append(now)
        seen_by = now.time - self.delay
        window = self.motion_window
        while len(history) > 1 and history[1].time <= seen_by - window:
            history.popleft()
        if window == 0.0:
            return history[0]
        seen = history[0]
        for record in history:
            if record.time > seen_by:
                break
            seen = record
        earliest = history[0]
        if seen.time - earliest.time < 0.5 * window:
            return seen  # the episode is younger than the window
        velocity = (seen.tip - earliest.tip) / (seen.time - earliest.time)
        return replace(seen, tip_velocity=velocity)


class DisplayReading:
    """Reading the display's two error bars takes the person time: with the tool at rest, they
    look, judge both bars and their arrows, and decide the next turn (the self-paced person's
    ``display_reading_time``). A tool that moves starts the reading again."""

    def __init__(self, duration: float) -> None:
        self.duration = duration
        self._since = math.inf

    def done(self, now: float, at_rest: bool) -> bool:
        """Whether the person has read the bars by ``now`` (then the next reading starts afresh)."""
        if not at_rest:
            self._since = math.inf
            return False
        if not math.isfinite(self._since):
            self._since = now
        if now - self._since < self.duration:
            return False
        self._since = math.inf
        return True


def read_bars(angle_errors: tuple[float, float], noise: float, rng: np.random.Generator) -> np.ndarray:
    """The displayed polar and azimuth errors as the person reads them off the bars: with reading
    noise of standard deviation ``noise`` [rad] each."""
    return np.array(angle_errors) + rng.normal(0.0, noise, 2)


def bar_error(angle_errors: tuple[float, float]) -> float:
    """How far off the display looks [rad]: the longer of its two error bars.

    Without guidance the AR display shows the polar and the azimuth error as two horizontal bars,
    with an arrow each saying which way to turn, and the participants were asked to align "as
    accurately as they can" with them (paper III-C, Fig. 6b). A person reading two bars drives both
    toward zero and is satisfied when both look short: the azimuth bar is read as what it shows, an
    angle, not weighted by the sine of the polar angle (that takes the spherical geometry of the
    axis, and would accept azimuth errors up to tolerance / sin(phi), some 35-70 degrees at the
    paper's phi = 5 degrees, where the paper reports less). Near phi = 0 the azimuth bar is twitchy (a
    1 degree sideways tilt moves it some 11 degrees at phi = 5): aligning there takes more
    corrections, until patience (:data:`drill_env.human.intents.PATIENCE`) lets the person accept
    what they can reach; the paper notes that the alignment time without guidance varied
    considerably. The same tolerance for both bars (they show degrees alike) is an assumption [U]."""
    eps_phi, eps_theta = angle_errors
    return float(max(abs(eps_phi), abs(eps_theta)))
