"""What the person means to do, step by step through the paper's protocol (III-C).

The intent changes only when the person decides, from what they perceived a reaction delay ago:

* reach: minimum-jerk sub-movements (Flash & Hogan 1985) of the handle toward the next target,
  with the drill roughly aligned (WH: within ``rough_alignment_error``), corrected by further
  sub-movements while the perceived error is large;
* WH: let go while the robot locks and aligns; grasp again when the display says "continue";
* WOH: fine alignment about the tip by sub-movements driven by the displayed angle errors, seen
  with ``perception_noise``, until both error bars look smaller than ``alignment_tolerance``
  (:func:`~drill_env.human.perception.bar_error`; the tolerance relaxes with time,
  :data:`PATIENCE`); then approach;
* drill: push along the bit with a feed-forward force ramped to ``drilling_push``, raised when the
  bit hardly advances, dropped on feeling the breakthrough; co-contract once pushing
  (``drill_env.human.push``);
* retract along the axis, then the next target.

Each target also fixes how this person's reach will be off (the rough alignment, a random tilt)
and which way they push sideways while drilling.

The two people of ``drill_env.human`` differ in their sub-movements. The fixed-pace person takes
``movement_time`` for one of 0.2 m, whatever the tool feels like, and corrects a tool that lags by
moving the intent on from where it already was (by the error left), so that the hand pulls harder.
The self-paced person (with a :class:`~drill_env.human.load.LoadBelief`) gives each sub-movement
the duration they choose for the load they expect (``drill_env.human.pace``), pushes with the
force it needs (``Movement.handle_target``), and starts a correction from where the tool is seen.
Aligning by eye, the fixed-pace person turns the bit by part of both errors the bars seem to show
until both look short enough; the self-paced person reads the bars first (``display_reading_time``)
and turns only by the errors of the bars that do not look short enough yet (:func:`leave_short_bars`).
"""

from __future__ import annotations

import math
from enum import Enum, auto

import numpy as np

from drill_env.errors import BadValueError
from drill_env.human.arm import HandTarget, holding_still
from drill_env.human.load import LoadBelief
from drill_env.human.movement import (
    AT_REST,
    ON_GOAL,
    Movement,
    aim_with_noise,
    movement_done,
    plan_correction,
    plan_movement,
    self_paced_duration,
    stalled,
    stalled_off_goal,
)
from drill_env.human.pace import Load
from drill_env.human.perception import DisplayReading, Perceived, bar_error, read_bars
from drill_env.human.population import OperatorParameters
from drill_env.human.push import Push
from drill_env.rotations import align_rotation, rotation_from_vector
from drill_env.sim.operator_protocol import ToolState
from drill_env.task.guidance import Display, Phase
from drill_env.task.pose_kernels import alignment_cosine, distance, norm
from drill_env.task.targets import Target, drilling_axis

PATIENCE = 20.0
"""Aligning by hand, the tolerance a person accepts grows by its initial value every this many
seconds (twice it after 20 s, three times after 40 s) [s] ([U])."""
APPROACH_TOLERANCE = 0.005
"""Without guidance, the person starts drilling once the tip looks this close to the mark [m]."""
REACH_STANDOFF = 0.03
"""A reach aims at the point this far out from the target on its axis, short of the sheet: without
guidance the bit is aligned there, in the air, before it is brought onto the mark [m]."""
ON_MARK_DEPTH = 0.002
"""Approaching the mark, the person aims the tip this far past it along the bit, so that the
movement ends on the sheet rather than short of it [m]."""
RETRACT_DISTANCE = 0.08
"""One pull back out along the bit [m]."""


class Intent(Enum):
    """What the person is doing with the drill, one protocol step at a time."""

    IDLE = auto()
    REACH = auto()
    FINE_ALIGN = auto()
    APPROACH = auto()
    HANDS_OFF = auto()
    PUSH = auto()
    RETRACT = auto()


class Intentions:
    """The intent of one person through a session (see the module docstring); ``rng`` draws
    everything they decide at random."""

    def __init__(
        self, params: OperatorParameters, rng: np.random.Generator, belief: LoadBelief | None = None
    ) -> None:
        self.params = params
        self.belief = belief
        """The self-paced person's expected load; ``None``: the fixed-pace person (module doc)."""
        self.phase: Phase | None = None  # the step of the task shown at the last decision
        self.intent = Intent.IDLE
        self.movement: Movement | None = None
        self.push = Push(params, follows_seen=belief is not None)
        self.guided = True
        """The display says haptic guidance is on."""
        self._rng = rng
        self._target_index = -1
        self._rough_rotation = np.eye(3)
        self._lateral = np.zeros(3)
        self._aligning_since = np.inf
        self._approached = False
        self._reading = DisplayReading(params.display_reading_time)
        self._reach_goal: tuple[Target | None, np.ndarray, np.ndarray] = (None, np.zeros(3), np.zeros(3))
        """The target the reach's goal tip and pointing were worked out for, and those."""

    @property
    def aiming(self) -> bool:
        """Aligning or aiming the bit by hand, when people stiffen the arm for accuracy."""
        return self.intent in (Intent.FINE_ALIGN, Intent.APPROACH) or (
            self.intent == Intent.PUSH and not self.push.felt_contact and not self.guided
        )

    def decide(self, seen: Perceived, shown: Display, now: float, period: float) -> bool:
        """The intent from what was seen (a target shown), ``period`` [s] on; whether the hand holds."""
        if shown.target_index != self._target_index:
            self._new_target(shown)
        self.guided = shown.haptic_guidance
        phase = self.phase = shown.phase
        if phase == Phase.ALIGN:
            self.intent = Intent.HANDS_OFF
            self.push.force = 0.0
            return False
        if phase in (Phase.FREE, Phase.NEAR):
            self._reach(seen, shown, now, period)
        elif phase == Phase.DRILL:
            self._push_on(seen, shown, now, period)
        elif phase == Phase.RETRACT:
            self._retract(seen, now)
        return True

    def hand_target(self, tool: ToolState, now: float) -> HandTarget:
        """What the hand does for the current intent."""
        if self.intent == Intent.PUSH:
            return self.push.hand_target(tool, self._lateral, self.guided)
        if self.movement is None:
            return holding_still(tool)
        return self.movement.handle_target(tool, now, self.expected_load())

    def expected_load(self) -> Load | None:
        """The load the self-paced person expects now (``None``: the fixed-pace person)."""
        return (
            None
            if self.belief is None or self.phase is None
            else self.belief.expected(self.phase, self.guided)
        )

    def _new_target(self, shown: Display) -> None:
        """A new target: decide how this reach's rough alignment will be off."""
        self._target_index = shown.target_index
        self._aligning_since = np.inf
        self.intent = Intent.IDLE
        self.movement = None
        self.push.stop()
        axis = shown.target.axis
        direction = self._rng.normal(size=3)
        direction -= (direction @ axis) * axis
        direction /= np.linalg.norm(direction)
        error = self.params.rough_alignment_error
        angle = abs(self._rng.normal(error, 0.3 * error))
        self._rough_rotation = rotation_from_vector(angle * direction)
        lateral = self._rng.normal(size=3)
        lateral -= (lateral @ axis) * axis
        self._lateral = lateral / np.linalg.norm(lateral)

    # -- reaching, aligning, approaching --------------------------------------------------------

    def _reach(self, seen: Perceived, shown: Display, now: float, period: float) -> None:
        target = shown.target
        goal_tip, pointing = self._reach_goal_of(target)
        if alignment_cosine(seen.tip_rotation, pointing) < -1.0 + 1e-9:
            # What align_rotation refuses (the bit pointing straight out of the sheet), refused
            # every decision, whether or not a sub-movement is planned in it.
            raise BadValueError("cannot align a frame to the opposite of its axis by a smallest rotation")

        def rough_rotation() -> np.ndarray:
            # Worked out only for a sub-movement, the few decisions that plan one.
            return self._rough_rotation @ align_rotation(seen.tip_rotation, pointing)

        if shown.haptic_guidance:
            # The robot will align the drill: a rough reach will do.
            if self.intent != Intent.REACH:
                self.intent = Intent.REACH
                self._move(seen, goal_tip, rough_rotation(), now)
            elif stalled_off_goal(self.movement, seen.tip, seen.tip_velocity, goal_tip, now):
                self._move(seen, goal_tip, rough_rotation(), now, from_intent=True)
            return
        # Without guidance: reach, then align finely from the display, then approach the surface.
        if self.intent == Intent.PUSH and shown.phase == Phase.NEAR:
            if wandered(seen, shown, self._tolerance(seen.time)):
                # The bit skids or tilts away from the mark: stop, align again, aim again.
                self.intent = Intent.FINE_ALIGN
                self.push.force = 0.0
                self.movement = None
            else:
                self._push_on(seen, shown, now, period)
                return
        if self.intent in (Intent.IDLE, Intent.HANDS_OFF, Intent.RETRACT, Intent.PUSH):
            self.intent = Intent.REACH
            self._approached = False
            self._move(seen, goal_tip, rough_rotation(), now)
            return
        if not movement_done(self.movement, now):
            return
        if self.intent == Intent.REACH:
            if stalled_off_goal(self.movement, seen.tip, seen.tip_velocity, goal_tip, now):
                self._move(seen, goal_tip, rough_rotation(), now, from_intent=True)
                return
            if distance(seen.tip, goal_tip) > ON_GOAL:
                return  # still on its way
            self.intent = Intent.FINE_ALIGN
        if self.intent == Intent.FINE_ALIGN and shown.angle_errors is not None:
            self._align_by_eye(seen, shown, now)
        if self.intent == Intent.APPROACH:
            self._approach(seen, shown, now, period)

    def _reach_goal_of(self, target: Target) -> tuple[np.ndarray, np.ndarray]:
        """The reach's goal tip (:data:`REACH_STANDOFF` out on the axis) and pointing (into it)."""
        known, goal_tip, pointing = self._reach_goal
        if target is not known:
            goal_tip, pointing = target.point_on_axis(REACH_STANDOFF), -target.axis
            goal_tip.flags.writeable = pointing.flags.writeable = False  # kept: never changed
            self._reach_goal = (target, goal_tip, pointing)
        return goal_tip, pointing

    def _align_by_eye(self, seen: Perceived, shown: Display, now: float) -> None:
        """Turn the bit about its tip by part of the errors the bars seem to show (module doc)."""
        if self.belief is not None and not self._reading.done(now, norm(seen.tip_velocity) < AT_REST):
            return
        p = self.params
        target = shown.target
        eps_phi, eps_theta = read_bars(shown.angle_errors, p.perception_noise, self._rng)
        tolerance = self._tolerance(now)
        if bar_error((eps_phi, eps_theta)) < tolerance:
            self.intent = Intent.APPROACH
            self._approached = False
            return
        if self.belief is not None:
            eps_phi, eps_theta = leave_short_bars(eps_phi, eps_theta, tolerance)
        phi_now, theta_now = target.angles_of(-seen.tip_rotation[:, 2])
        goal_phi = phi_now - p.correction_gain * eps_phi
        goal_theta = theta_now - p.correction_gain * eps_theta
        goal_axis = drilling_axis(target.normal, target.tangent, max(goal_phi, 0.0), goal_theta)
        goal_rotation = align_rotation(seen.tip_rotation, -goal_axis)
        # Turn about the tip: the tip stays where it is seen.
        turn = self._move(seen, seen.tip.copy(), goal_rotation, now, noisy=False)
        turn.rotation_change += self._rng.normal(0.0, p.orientation_noise / 2, 3)

    def _approach(self, seen: Perceived, shown: Display, now: float, period: float) -> None:
        """Bring the tip onto the mark keeping the alignment, and push once it is on it."""
        p = self.params
        target = shown.target
        goal_tip = target.point + ON_MARK_DEPTH * seen.tip_rotation[:, 2]
        if not self._approached:
            # Bring the tip onto the target point (seen on the part), keeping the orientation.
            self._approached = True
            noisy_goal, held, duration = approach_plan(
                p, self._rng, goal_tip, seen.tip_rotation, self_paced=self.belief is not None
            )
            self._move(seen, noisy_goal, held, now, noisy=False, duration=duration)
        elif stalled(self.movement, seen.tip_velocity, now):
            if distance(seen.tip, target.point) < APPROACH_TOLERANCE:
                self._push_on(seen, shown, now, period)  # on the mark: push to drill
            else:
                self._move(seen, goal_tip, seen.tip_rotation.copy(), now, from_intent=True)

    def _tolerance(self, now: float) -> float:
        """The alignment error the person accepts now, growing with their patience (PATIENCE)."""
        if not math.isfinite(self._aligning_since):
            self._aligning_since = now
        return self.params.alignment_tolerance * (1.0 + (now - self._aligning_since) / PATIENCE)

    # -- drilling and retracting ----------------------------------------------------------------

    def _push_on(self, seen: Perceived, shown: Display, now: float, period: float) -> None:
        if self.intent != Intent.PUSH:
            self.intent = Intent.PUSH
            self.push.begin()
            self.movement = None
        self.push.update(seen, shown.target.point, now, period)

    def _retract(self, seen: Perceived, now: float) -> None:
        """Pull the drill back out along the bit; pull further while the display still says so."""
        if self.intent != Intent.RETRACT or stalled(self.movement, seen.tip_velocity, now):
            self.intent = Intent.RETRACT
            self.push.stop()
            goal_tip = seen.tip - RETRACT_DISTANCE * seen.tip_rotation[:, 2]
            self._move(seen, goal_tip, seen.tip_rotation.copy(), now, noisy=False)

    # -- sub-movements ---------------------------------------------------------------------------

    def _move(
        self,
        seen: Perceived,
        goal_tip: np.ndarray,
        goal_rotation: np.ndarray,
        now: float,
        noisy: bool = True,
        duration: float | None = None,
        from_intent: bool = False,
    ) -> Movement:
        """A minimum-jerk sub-movement of the intent toward a goal tip pose, from where the tool was
        seen; a fixed-pace person's correction (``from_intent``) starts where the intent already is
        (module doc)."""
        p = self.params
        if from_intent and self.movement is not None and self.belief is None:
            self.movement = plan_correction(
                self.movement, seen.tip, seen.tip_rotation, goal_tip, goal_rotation, now, p.movement_time
            )
            return self.movement
        if noisy:
            goal_tip, goal_rotation = aim_with_noise(
                goal_tip, goal_rotation, self._rng, p.endpoint_noise, p.orientation_noise
            )
        load = self.expected_load()
        if load is not None and duration is None:
            duration = self_paced_duration(
                p, load, seen.tip, seen.tip_rotation, seen.handle, goal_tip, goal_rotation
            )
        self.movement = plan_movement(
            seen.tip, seen.tip_rotation, goal_tip, goal_rotation, now, p.movement_time, duration
        )
        return self.movement


def wandered(seen: Perceived, shown: Display, tolerance: float) -> bool:
    """Without guidance, before the bit bites: has it skidded or tilted visibly off the mark (the
    person accepting ``tolerance`` [rad] now)?"""
    off_mark = distance(seen.tip, shown.target.point) > 2.0 * APPROACH_TOLERANCE
    tilted = shown.angle_errors is not None and bar_error(shown.angle_errors) > 2.0 * tolerance
    return off_mark or tilted


def moving_freely(intentions: Intentions) -> bool:
    """A sub-movement in the air is under way (not pushing, not touching the sheet): what the
    self-paced person learns the load from."""
    return intentions.movement is not None and intentions.intent in (
        Intent.REACH,
        Intent.FINE_ALIGN,
        Intent.RETRACT,
    )


def approach_plan(
    params: OperatorParameters,
    rng: np.random.Generator,
    goal_tip: np.ndarray,
    rotation: np.ndarray,
    self_paced: bool,
) -> tuple[np.ndarray, np.ndarray, float | None]:
    """Where the approach onto the mark really ends (tip, rotation) and how long it takes (``None``:
    the self-paced person chooses). The fixed-pace person keeps the bit's orientation exactly; for
    the self-paced person it is a sub-movement like any other: the hand's motor noise turns the bit
    as it moves it, and the person, watching the mark rather than the bars, aligns again only once
    the bars look clearly off (:func:`wandered`)."""
    if not self_paced:
        noisy_goal = goal_tip + rng.normal(0.0, params.endpoint_noise / 2.0, 3)
        return noisy_goal, rotation.copy(), max(0.6 * params.movement_time, 0.5)
    noisy_goal, held = aim_with_noise(
        goal_tip, rotation, rng, params.endpoint_noise / 2.0, params.orientation_noise
    )
    return noisy_goal, held, None


def leave_short_bars(eps_phi: float, eps_theta: float, tolerance: float) -> tuple[float, float]:
    """The errors a satisficing person corrects: a bar that already looks short enough is left as
    it is, and only the other is turned by."""
    return (eps_phi if abs(eps_phi) >= tolerance else 0.0, eps_theta if abs(eps_theta) >= tolerance else 0.0)
