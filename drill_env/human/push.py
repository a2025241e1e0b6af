"""Pushing the drill: how hard the person leans on it, from bringing the bit onto the sheet to
feeling it break through.

A person cannot see the bit touch the sheet: they feel it. So they first push as hard as it takes
to move the bit on at a speed that slows as the gap closes (what they see on the display), and take
the bit's stopping under a push as contact. Then they build the feed-forward push to their
``drilling_push`` in ``push_ramp``, co-contract the arm, push harder when the bit hardly advances,
and stop on the sudden plunge of the breakthrough; they hold still a moment and lean in again if
the display does not say the hole is through. The hand holds the tool where pushing began and lets
it feed along the bit.

How the hand's intent follows the feed differs between the two people. The fixed-pace person's
intent leads the tool by the feed it has now times the reaction delay; through the arm's
stiffness that is a force in phase with the feed's speed, K_h times the delay (400 N s/m for a
2000 N/m co-contracted arm and 0.2 s): negative damping, undelayed, which no voluntary
correction can give. With it, the adaptive person ended unguided sessions on the oscillation
stop while the bit sat in the sheet (validation people 900 412 and 900 490 in Experiment I,
before it followed what it saw; both finish now). The adaptive person's intent follows the feed
as it was seen, a reaction delay ago (``Push.follows_seen``): the arm then lags the tool, which
damps it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from drill_env.human.arm import HandTarget
from drill_env.human.perception import Perceived
from drill_env.human.population import OperatorParameters
from drill_env.sim.operator_protocol import ToolState

APPROACH_SPEED = (0.004, 0.025)
"""Slowest and fastest speed at which a person brings the bit onto the sheet [m/s] ([U])."""
APPROACH_TIME = 0.6
"""The approach speed aims to close the remaining gap in about this time [s]."""
APPROACH_GAIN = 2000.0
"""How fast the push is adjusted to the approach speed wanted [N/s per m/s]."""
PLUNGE_PAUSE = 1.0
"""After feeling the bit give way, a person holds still this long before pushing on [s]."""
CONTACT_TIME = 0.3
"""The bit stopped under a push for this long is felt as on the sheet [s]."""
STUCK_TIME = 1.0
"""The bit hardly advancing for this long makes the person push harder [s]."""
PUSH_RISE = 10.0
"""How fast the person then raises the push [N/s], up to 90 % of what their arm can give."""
BREAKTHROUGH_SPEED = 0.01
"""A feed this fast after the push has built up is felt as the bit giving way [m/s]."""


class Push:
    """The push along the bit and the co-contraction that comes with it, for one person."""

    def __init__(self, params: OperatorParameters, follows_seen: bool = False) -> None:
        self.params = params
        self.follows_seen = follows_seen
        """The intent follows the feed as it was seen (the adaptive person), not a reaction
        delay ahead of the feed felt now (the fixed-pace person): the module doc."""
        self._seen: Perceived | None = None
        self.force = 0.0
        """The push along the bit [N]."""
        self.cocontraction = 0.0
        """Co-contraction built up by pushing, u_cc in [0, 1]."""
        self.felt_contact = False
        """The person has felt the bit on the sheet (and is drilling, no longer aiming)."""
        self._slow_since = np.inf
        self._contact_felt_at = np.inf
        self._plunge_felt_at: float | None = None
        self._anchor: tuple[np.ndarray, np.ndarray] | None = None

    def begin(self) -> None:
        """Start pushing anew: the bit is not yet felt on the sheet, the hand not yet anchored."""
        self._anchor = None
        self._seen = None
        self._plunge_felt_at = None
        self._slow_since = np.inf
        self.felt_contact = False

    def stop(self) -> None:
        """Stop pushing and relax the arm."""
        self.force = 0.0
        self.cocontraction = 0.0

    def update(self, seen: Perceived, target_point: np.ndarray, now: float, period: float) -> None:
        """Adjust the push to what the person sees and feels, ``period`` [s] after the last time."""
        self._seen = seen
        if self._plunge_felt_at is not None:
            if now - self._plunge_felt_at < PLUNGE_PAUSE:
                return  # it gave way: hold still and look
            # The display does not say the hole is through: lean in again.
            self._plunge_felt_at = None
            self._contact_felt_at = now
            self.force = 0.0
        feed = _dot(seen.tip_velocity.tolist(), _bit(seen.tip_rotation))
        if not self.felt_contact:
            self._bring_onto_sheet(seen, target_point, feed, now, period)
        else:
            self._drill(feed, now, period)

    def _bring_onto_sheet(
        self, seen: Perceived, target_point: np.ndarray, feed: float, now: float, period: float
    ) -> None:
        """Bring the bit onto the sheet: push as hard as it takes to move at a speed that slows
        as the gap to the target closes (seen on the display), then lean in."""
        bit = _bit(seen.tip_rotation)
        gap = max(_dot(_difference(target_point, seen.tip), bit), 0.0)
        wanted = _clip(gap / APPROACH_TIME, APPROACH_SPEED[0], APPROACH_SPEED[1])
        self.force = _clip(
            self.force + APPROACH_GAIN * (wanted - feed) * period, 0.0, self.params.drilling_push
        )
        if (abs(feed) < 0.002 and self.force > 3.0) or gap < 0.001:
            if not math.isfinite(self._slow_since):
                self._slow_since = now
            elif now - self._slow_since > CONTACT_TIME:
                # Pushing and the bit has stopped: it is on the sheet.
                self.felt_contact = True
                self._contact_felt_at = now
                self._slow_since = np.inf
        else:
            self._slow_since = np.inf

    def _drill(self, feed: float, now: float, period: float) -> None:
        p = self.params
        base = p.drilling_push * min(1.0, (now - self._contact_felt_at) / p.push_ramp)
        if feed < 0.0005:
            if not math.isfinite(self._slow_since):
                self._slow_since = now
            elif now - self._slow_since > STUCK_TIME:
                # The bit hardly advances: push harder, up to what the arm can give.
                cap = max(p.force_cap, p.drilling_push)
                self.force = min(self.force + PUSH_RISE * period, 0.9 * cap)
        else:
            self._slow_since = np.inf
        self.force = max(self.force, base)
        if feed > BREAKTHROUGH_SPEED and now - self._contact_felt_at > p.push_ramp:
            # A sudden plunge after the bit was held by the sheet: the breakthrough. Stop pushing.
            self.force = 0.0
            self._plunge_felt_at = now
            self.cocontraction = 0.0
            return
        self.cocontraction = p.cocontraction * min(1.0, (now - self._contact_felt_at) / p.cocontraction_rise)

    def hand_target(self, tool: ToolState, lateral: np.ndarray, guided: bool) -> HandTarget:
        """Hold the tool where pushing began, but let it feed along the bit: the intent follows
        the feed (a reaction delay ahead of what is felt) and keeps its place sideways. Push along
        the bit, a little sideways (along ``lateral``) if this person does."""
        p = self.params
        if self._anchor is None:
            self._anchor = (tool.handle_position.copy(), tool.handle_rotation.copy())
        anchor, anchor_rotation = self._anchor
        out = np.empty(12)
        seen = self._seen
        if self.follows_seen and seen is not None:
            followed, followed_velocity, lead = seen.handle, seen.tip_velocity, 0.0
        else:
            followed, followed_velocity, lead = tool.handle_position, tool.handle_twist, p.reaction_delay
        # Push through the bit: the wrist cancels the moment the side handle's offset gives the
        # push about the tip, as people learn to with a side-handle drill; not when the robot
        # holds the bit's orientation (with guidance), where that moment goes to the robot.
        _push_target(
            tool.tip_position,
            tool.tip_rotation,
            tool.handle_position,
            followed,
            followed_velocity,
            anchor,
            lateral,
            self.force,
            p.lateral_push_fraction,
            lead,
            out,
        )
        return HandTarget(
            out[0:3],
            anchor_rotation,
            velocity=out[3:6],
            push=out[6:9],
            push_torque=None if guided else out[9:12],
        )


@numba.njit(cache=True)
def _push_target(
    tip: np.ndarray,
    tip_rotation: np.ndarray,
    handle: np.ndarray,
    followed: np.ndarray,
    followed_velocity: np.ndarray,
    anchor: np.ndarray,
    lateral: np.ndarray,
    force: float,
    lateral_fraction: float,
    lead: float,
    out: np.ndarray,
) -> None:
    """:meth:`Push.hand_target`'s numbers, compiled (it runs every operator period while
    drilling), into ``out`` (12): the intent, its velocity, the push and the wrist's counter
    moment. The intent follows the handle position ``followed`` and its velocity
    ``followed_velocity`` (linear first), led by them times ``lead`` [s] (the module doc). Each
    operation numpy's in numpy's order (dot products summed from zero), to the bit."""
    along, feed_velocity = 0.0, 0.0
    for i in range(3):
        along += (followed[i] - anchor[i]) * tip_rotation[i, 2]
    for i in range(3):
        feed_velocity += followed_velocity[i] * tip_rotation[i, 2]
    reach = along + feed_velocity * lead
    lever = np.empty(3)
    for i in range(3):
        bit = tip_rotation[i, 2]
        out[i] = anchor[i] + reach * bit
        out[3 + i] = feed_velocity * bit
        out[6 + i] = force * (bit + lateral_fraction * lateral[i])
        lever[i] = handle[i] - tip[i]
    out[9] = -(lever[1] * out[8] - lever[2] * out[7])
    out[10] = -(lever[2] * out[6] - lever[0] * out[8])
    out[11] = -(lever[0] * out[7] - lever[1] * out[6])


# The push's arithmetic on plain floats: a handful of operations on 3-vectors every operator
# period, where each numpy call would cost more than the numbers it computes. Each is numpy's
# operation in numpy's order (a dot product sums from zero, as numpy's does), to the bit.


def _bit(rotation: np.ndarray) -> list[float]:
    """The z column of a rotation: the bit's direction."""
    return rotation[:, 2].tolist()


def _difference(a: np.ndarray | list[float], b: np.ndarray | list[float]) -> list[float]:
    """``a - b`` of 3-vectors."""
    a = a.tolist() if isinstance(a, np.ndarray) else a
    b = b.tolist() if isinstance(b, np.ndarray) else b
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _dot(a: list[float], b: list[float]) -> float:
    """``a @ b`` of 3-vectors, summed from zero as numpy sums it."""
    return ((0.0 + a[0] * b[0]) + a[1] * b[1]) + a[2] * b[2]


def _clip(value: float, low: float, high: float) -> float:
    """``np.clip`` of a float: NaN passes, a bound replaces only a value beyond it."""
    if value != value:
        return value
    value = value if value > low else low
    return value if value < high else high
