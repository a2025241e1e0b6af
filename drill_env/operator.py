"""The simulated person at the handle (PARAMETERS.md section 3): intent, arm, delay, tremor.

A :class:`HumanOperator` decides a hand command every operator period from what it perceives,
late by its reaction delay: the tool's pose and motion and the guidance display. Its behaviour
follows the paper's protocol (III-C):

* reach: minimum-jerk sub-movements (Flash & Hogan 1985) of the handle toward the next target,
  with the drill roughly aligned (WH: within ``rough_alignment_error``), corrected by further
  sub-movements while the perceived error is large;
* WH: let go while the robot locks and aligns; grasp again when the display says "continue";
* WOH: fine alignment about the tip by sub-movements driven by the displayed angle errors, seen
  with ``perception_noise``, until both error bars look smaller than ``alignment_tolerance``
  (:func:`_bar_error`; the tolerance relaxes with time, ``PATIENCE``); then approach;
* drill: push along the bit with a feed-forward force ramped to ``drilling_push``, raised when the
  bit hardly advances, dropped on feeling the breakthrough; co-contract once pushing;
* retract along the axis, then the next target.

The arm is an impedance around the intent (``drill_env.sim.hand``): mass, anisotropic stiffness that
rises with force and co-contraction, damping at a fixed damping ratio, wrist stiffness, force and
torque caps, and band-limited tremor. :func:`sample_operator` draws a person from published
ranges (PARAMETERS.md 7.2); the same seed is the same person.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, fields
from enum import Enum, auto

import numpy as np
from scipy import signal

from drill_env.errors import BadValueError
from drill_env.rotations import align_rotation, cross, rotation_from_vector, rotation_vector
from drill_env.sim.hand import RELEASED, HandCommand
from drill_env.sim.operator_protocol import ToolState
from drill_env.task.guidance import Display, Phase, minimum_jerk

TREMOR_SECONDS = 60.0
"""Tremor is drawn for this long at reset and then repeats."""
APPROACH_SPEED = (0.004, 0.025)
"""Slowest and fastest speed at which a person brings the bit onto the sheet [m/s] ([U])."""
APPROACH_TIME = 0.6
"""The approach speed aims to close the remaining gap in about this time [s]."""
PATIENCE = 20.0
"""Aligning by hand, the tolerance a person accepts grows by its initial value every this many
seconds (twice it after 20 s, three times after 40 s) [s] ([U])."""
PLUNGE_PAUSE = 1.0
"""After feeling the bit give way, a person holds still this long before pushing on [s]."""
APPROACH_TOLERANCE = 0.005
"""Without guidance, the person starts drilling once the tip looks this close to the mark [m]."""
APPROACH_GAIN = 2000.0
"""How fast the push is adjusted to the approach speed wanted [N/s per m/s]."""


@dataclass(frozen=True)
class OperatorParameters:
    """One person. Defaults: PARAMETERS.md 7.2's; ranges in :data:`POPULATION`."""

    hand_mass: float = 1.5
    """Hand and arm mass felt at the handle, M_h [kg]."""
    stiffness: float = 500.0
    """Translational arm stiffness when guiding, K_h [N/m] (geometric mean of the ellipse)."""
    anisotropy: float = 2.0
    """Major/minor axis ratio of the stiffness ellipse in the horizontal plane."""
    anisotropy_angle: float = 0.0
    """Direction of the major axis from world x [rad]."""
    force_slope: float = 20.0
    """Stiffening with force, c_F [(N/m)/N]."""
    damping_ratio: float = 0.3
    """zeta_h: arm damping B_h = 2 zeta_h sqrt(K_h M_h), kept as K_h changes."""
    rotational_stiffness: float = 10.0
    """Wrist stiffness on the handle [N m/rad]."""
    rotational_damping: float = 0.2
    """Wrist damping [N m s/rad]."""
    cocontraction: float = 0.6
    """Co-contraction while pushing the drill, u_cc in [0, 1]."""
    cocontraction_stiffness: float = 1500.0
    """Stiffness added at full co-contraction, c_cc [N/m]; the wrist's scales by (1 + 2 u_cc)."""
    cocontraction_rise: float = 0.3
    """Time for the co-contraction to build once pushing [s]."""
    reaction_delay: float = 0.18
    """Voluntary reaction / visual feedback delay [s]."""
    movement_time: float = 1.5
    """Duration of a 0.2 m minimum-jerk sub-movement [s] (longer ones take longer, as sqrt)."""
    endpoint_noise: float = 0.005
    """Standard deviation of where a sub-movement ends [m]."""
    orientation_noise: float = np.deg2rad(2.0)
    """Standard deviation of the orientation a sub-movement ends at [rad]."""
    force_cap: float = 40.0
    """Largest force the hand applies [N] (raised to ``drilling_push`` if that is larger)."""
    torque_cap: float = 7.0
    """Largest wrist torque [N m] (extension-limited)."""
    drilling_push: float = 30.0
    """Feed-forward push when drilling [N]."""
    push_ramp: float = 0.5
    """Time to build the push [s]."""
    lateral_push_fraction: float = 0.0
    """Sideways force while drilling, as a fraction of the push (professionals ~0.13)."""
    tremor_frequency: float = 9.0
    """Centre of the physiological tremor band [Hz]."""
    tremor_amplitude: float = 0.2
    """RMS tremor force per axis [N]."""
    rough_alignment_error: float = np.deg2rad(5.0)
    """How far off the drilling axis a rough alignment ends, on average [rad] (WH)."""
    perception_noise: float = np.deg2rad(1.5)
    """Standard deviation of the angle errors as read from the display [rad] (WOH)."""
    alignment_tolerance: float = np.deg2rad(3.0)
    """The person stops correcting when the displayed errors look smaller than this [rad]."""
    correction_gain: float = 0.8
    """Fraction of a perceived error a corrective sub-movement removes."""
    precision_cocontraction: float = 0.3
    """Co-contraction while aligning and aiming by hand, u_cc in [0, 1]: people stiffen the arm
    for accuracy (Gribble et al. 2003, J Neurophysiol)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            low, high = PHYSICAL_RANGES[f.name]
            if not np.isfinite(value) or not low <= value <= high:
                raise BadValueError(
                    f"operator {f.name} = {value!r} is outside its physical range [{low}, {high}]"
                )

    def _principal(self) -> tuple[np.ndarray, np.ndarray]:
        """Principal stiffnesses and axes of the stiffness ellipse."""
        root = np.sqrt(self.anisotropy)
        c, s = np.cos(self.anisotropy_angle), np.sin(self.anisotropy_angle)
        rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return self.stiffness * np.array([root, 1.0 / root, 1.0]), rotation

    def stiffness_matrix(self, extra: float = 0.0) -> np.ndarray:
        """Anisotropic stiffness [N/m] plus an isotropic ``extra`` (co-contraction)."""
        principal, rotation = self._principal()
        return (rotation * (principal + extra)) @ rotation.T

    def damping_matrix(self, extra: float = 0.0) -> np.ndarray:
        """Damping at the damping ratio for the stiffness with ``extra``: 2 zeta sqrt(M K)."""
        principal, rotation = self._principal()
        damping = 2.0 * self.damping_ratio * np.sqrt(self.hand_mass * (principal + extra))
        return (rotation * damping) @ rotation.T


# What a person can physically be (wider than the population); outside: ValueError.
PHYSICAL_RANGES: dict[str, tuple[float, float]] = {
    "hand_mass": (0.1, 10.0),
    "stiffness": (10.0, 10_000.0),
    "anisotropy": (1.0, 10.0),
    "anisotropy_angle": (-np.pi, np.pi),
    "force_slope": (0.0, 100.0),
    "damping_ratio": (0.01, 2.0),
    "rotational_stiffness": (0.1, 100.0),
    "rotational_damping": (0.0, 5.0),
    "cocontraction": (0.0, 1.0),
    "cocontraction_stiffness": (0.0, 5000.0),
    "cocontraction_rise": (0.01, 2.0),
    "reaction_delay": (0.05, 0.5),
    "movement_time": (0.2, 5.0),
    "endpoint_noise": (0.0, 0.05),
    "orientation_noise": (0.0, np.deg2rad(20.0)),
    "force_cap": (5.0, 300.0),
    "torque_cap": (0.5, 30.0),
    "drilling_push": (0.0, 300.0),
    "push_ramp": (0.01, 5.0),
    "lateral_push_fraction": (0.0, 1.0),
    "tremor_frequency": (3.0, 15.0),
    "tremor_amplitude": (0.0, 2.0),
    "rough_alignment_error": (0.0, np.deg2rad(30.0)),
    "perception_noise": (0.0, np.deg2rad(10.0)),
    "alignment_tolerance": (np.deg2rad(0.2), np.deg2rad(20.0)),
    "correction_gain": (0.1, 1.5),
    "precision_cocontraction": (0.0, 1.0),
}

# The population a simulated operator is drawn from (PARAMETERS.md 7.2; [U] unless noted there):
# name -> (low, high, scale), scale "log" draws log-uniformly.
POPULATION: dict[str, tuple[float, float, str]] = {
    "hand_mass": (0.8, 3.0, "linear"),
    "stiffness": (150.0, 1500.0, "log"),
    "anisotropy": (1.5, 4.0, "linear"),
    "anisotropy_angle": (-np.deg2rad(30.0), np.deg2rad(30.0), "linear"),
    "force_slope": (5.0, 40.0, "linear"),
    "damping_ratio": (0.2, 0.5, "linear"),
    "rotational_stiffness": (2.0, 30.0, "log"),
    "rotational_damping": (0.05, 0.5, "log"),
    "cocontraction": (0.2, 1.0, "linear"),
    "cocontraction_stiffness": (1000.0, 2500.0, "linear"),
    "reaction_delay": (0.12, 0.25, "linear"),
    "movement_time": (0.8, 3.0, "linear"),
    "force_cap": (25.0, 60.0, "linear"),
    "torque_cap": (4.0, 12.0, "linear"),
    "drilling_push": (20.0, 60.0, "linear"),
    "lateral_push_fraction": (0.0, 0.15, "linear"),
    "tremor_frequency": (6.0, 12.0, "linear"),
    "tremor_amplitude": (0.05, 0.5, "log"),
    "rough_alignment_error": (np.deg2rad(3.0), np.deg2rad(10.0), "linear"),
    "perception_noise": (np.deg2rad(0.5), np.deg2rad(3.0), "linear"),
    "alignment_tolerance": (np.deg2rad(1.5), np.deg2rad(6.0), "linear"),
    "correction_gain": (0.6, 1.0, "linear"),
    "precision_cocontraction": (0.1, 0.5, "linear"),
}


HELD_OUT_SEED_START = 1_000_000
"""Population seeds from here on are kept for evaluation (Experiment I, comparisons of schedules);
tuning and learning draw operators below it, so that no schedule is scored on the people it was
fitted to."""


def sample_parameters(seed: int) -> OperatorParameters:
    """A person from the population; the same seed gives the same person."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x0DE7]))
    values = {}
    for name, (low, high, scale) in POPULATION.items():
        if scale == "log":
            values[name] = float(np.exp(rng.uniform(np.log(low), np.log(high))))
        else:
            values[name] = float(rng.uniform(low, high))
    return OperatorParameters(**values)


def sample_operator(seed: int) -> HumanOperator:
    """A simulated operator drawn from the population (see :data:`POPULATION`); ``seed`` is a
    non-negative integer (seeds from :data:`HELD_OUT_SEED_START` on are the held-out people)."""
    from drill_env.checks import check_seed

    return HumanOperator(sample_parameters(check_seed("seed", seed, optional=False)))


def _bar_error(angle_errors: tuple[float, float]) -> float:
    """How far off the display looks [rad]: the longer of its two error bars.

    Without guidance the AR display shows the polar and the azimuth error as two horizontal bars,
    with an arrow each saying which way to turn, and the participants were asked to align "as
    accurately as they can" with them (paper III-C, Fig. 6b). A person reading two bars drives both
    toward zero and is satisfied when both look short: the azimuth bar is read as what it shows, an
    angle, not weighted by the sine of the polar angle (that takes the spherical geometry of the
    axis, and would accept azimuth errors up to tolerance / sin(phi), some 35-70 degrees at the
    paper's phi = 5 degrees, where the paper reports less). Near phi = 0 the azimuth bar is twitchy (a
    1 degree sideways tilt moves it some 11 degrees at phi = 5): aligning there takes more
    corrections, until patience (:data:`PATIENCE`) lets the person accept what they can reach; the
    paper notes that the alignment time without guidance varied considerably. The same tolerance
    for both bars (they show degrees alike) is an assumption [U]."""
    eps_phi, eps_theta = angle_errors
    return float(max(abs(eps_phi), abs(eps_theta)))


class _Intent(Enum):
    IDLE = auto()
    REACH = auto()
    FINE_ALIGN = auto()
    APPROACH = auto()
    HANDS_OFF = auto()
    PUSH = auto()
    RETRACT = auto()


@dataclass
class _Perceived:
    time: float
    tip: np.ndarray
    tip_rotation: np.ndarray
    tip_velocity: np.ndarray
    handle: np.ndarray
    handle_rotation: np.ndarray
    display: Display | None


@dataclass
class _Movement:
    start_time: float
    duration: float
    start_tip: np.ndarray
    goal_tip: np.ndarray
    start_rotation: np.ndarray
    rotation_change: np.ndarray


class HumanOperator:
    """A simulated person (see the module docstring). ``params`` fixes who it is."""

    def __init__(self, params: OperatorParameters | None = None) -> None:
        self.params = params or OperatorParameters()
        self._rng = np.random.default_rng(0)
        self._tremor = np.zeros((1, 3))
        self.reset(np.random.default_rng(0))

    def __repr__(self) -> str:
        return f"HumanOperator({self.params})"

    # -- episode ---------------------------------------------------------------------------------

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        p = self.params
        self._history: deque[_Perceived] = deque()
        self._intent = _Intent.IDLE
        self._movement: _Movement | None = None
        self._target_index = -1
        self._rough_rotation = np.eye(3)
        self._push = 0.0
        self._cocontraction = 0.0
        self._slow_since = np.inf
        self._lateral = np.zeros(3)
        self._felt_contact = False
        self._aligning_since = np.inf
        self._plunge_felt_at: float | None = None
        self._guided = True
        self._anchor: tuple[np.ndarray, np.ndarray] | None = None
        self._contact_felt_at = np.inf
        self._approached = False
        self._last_time = 0.0
        self._period = 0.0
        self._tremor = self._draw_tremor(rng) if p.tremor_amplitude > 0.0 else np.zeros((1, 3))
        self._tremor_index = 0

    def _draw_tremor(self, rng: np.random.Generator, rate: float = 1000.0) -> np.ndarray:
        """Band-limited tremor force, ~4 Hz wide around the tremor frequency, scaled to its RMS."""
        p = self.params
        band = [max(p.tremor_frequency - 2.0, 1.0), p.tremor_frequency + 2.0]
        sos = signal.butter(2, band, btype="bandpass", fs=rate, output="sos")
        white = rng.standard_normal((int(TREMOR_SECONDS * rate) + 1000, 3))
        tremor = signal.sosfilt(sos, white, axis=0)[1000:]
        return tremor * (p.tremor_amplitude / tremor.std(axis=0))

    # -- perception --------------------------------------------------------------------------------

    def _perceive(self, tool: ToolState, display: Display | None) -> _Perceived:
        """Record what is sensed now; return what the person acts on: as it was a reaction delay
        ago (the oldest record if the episode is younger)."""
        now = _Perceived(
            tool.time,
            tool.tip_position.copy(),
            tool.tip_rotation.copy(),
            tool.tip_twist[:3].copy(),
            tool.handle_position.copy(),
            tool.handle_rotation.copy(),
            display,
        )
        self._history.append(now)
        while len(self._history) > 1 and self._history[1].time <= now.time - self.params.reaction_delay:
            self._history.popleft()
        return self._history[0]

    # -- deciding ----------------------------------------------------------------------------------

    def act(self, tool: ToolState, display: object | None) -> HandCommand:
        display = display if isinstance(display, Display) else None
        seen = self._perceive(tool, display)
        now = tool.time
        self._period, self._last_time = now - self._last_time, now  # time since the last decision
        shown = seen.display
        if shown is None or shown.target is None or shown.phase == Phase.DONE:
            if shown is not None and shown.phase == Phase.DONE:
                return RELEASED
            return self._command(tool, tool.handle_position.copy(), tool.handle_rotation.copy(), now)
        if shown.target_index != self._target_index:
            self._new_target(shown)
        self._guided = shown.haptic_guidance
        phase = shown.phase
        if phase == Phase.ALIGN:
            self._intent = _Intent.HANDS_OFF
            self._push = 0.0
            return RELEASED
        if phase in (Phase.FREE, Phase.NEAR):
            self._plan_reach(seen, shown, now)
        elif phase == Phase.DRILL:
            self._plan_push(seen, shown, now)
        elif phase == Phase.RETRACT:
            self._plan_retract(seen, shown, now)
        return self._follow(tool, now)

    def _new_target(self, shown: Display) -> None:
        """A new target: decide how this reach's rough alignment will be off."""
        self._target_index = shown.target_index
        self._aligning_since = np.inf
        self._intent = _Intent.IDLE
        self._movement = None
        self._push = 0.0
        self._cocontraction = 0.0
        direction = self._rng.normal(size=3)
        direction -= (direction @ shown.target.axis) * shown.target.axis
        direction /= np.linalg.norm(direction)
        angle = abs(
            self._rng.normal(self.params.rough_alignment_error, 0.3 * self.params.rough_alignment_error)
        )
        self._rough_rotation = rotation_from_vector(angle * direction)
        lateral = self._rng.normal(size=3)
        lateral -= (lateral @ shown.target.axis) * shown.target.axis
        self._lateral = lateral / np.linalg.norm(lateral)

    def _movement_done(self, now: float) -> bool:
        return self._movement is None or now >= self._movement.start_time + self._movement.duration

    def _stalled(self, seen: _Perceived, now: float) -> bool:
        """The sub-movement is over and the tool has come to rest."""
        return self._movement_done(now) and float(np.linalg.norm(seen.tip_velocity)) < 0.005

    def _stalled_off_goal(self, seen: _Perceived, goal_tip: np.ndarray, now: float) -> bool:
        """The sub-movement is over, the tool has come to rest, and not where it should be."""
        return self._stalled(seen, now) and float(np.linalg.norm(seen.tip - goal_tip)) > 0.015

    def _start_movement(
        self,
        seen: _Perceived,
        goal_tip: np.ndarray,
        goal_rotation: np.ndarray,
        now: float,
        noisy: bool = True,
        duration: float | None = None,
        from_intent: bool = False,
    ) -> None:
        """A minimum-jerk sub-movement of the intent toward a goal tip pose. It starts where the
        tool was seen, or, for a correction (``from_intent``), where the intent already is, moved
        on by the error that is left, so that the hand pulls harder on a tool that lags."""
        p = self.params
        if from_intent and self._movement is not None:
            previous = self._movement
            intent_tip = previous.goal_tip
            intent_rotation = rotation_from_vector(previous.rotation_change) @ previous.start_rotation
            goal_tip = intent_tip + (goal_tip - seen.tip)
            self._movement = _Movement(
                now,
                max(0.5 * p.movement_time, 0.4),
                intent_tip,
                goal_tip,
                intent_rotation,
                rotation_vector(goal_rotation @ seen.tip_rotation.T),
            )
            return
        if noisy:
            goal_tip = goal_tip + self._rng.normal(0.0, p.endpoint_noise, 3)
            goal_rotation = (
                rotation_from_vector(self._rng.normal(0.0, p.orientation_noise, 3)) @ goal_rotation
            )
        distance = float(np.linalg.norm(goal_tip - seen.tip))
        turn = rotation_vector(goal_rotation @ seen.tip_rotation.T)
        if duration is None:
            size = max(distance / 0.2, np.linalg.norm(turn) / np.deg2rad(30.0))
            duration = p.movement_time * float(np.clip(np.sqrt(size), 0.4, 1.6))
        # The movement starts from where the person last saw the tool, which it has moved on from.
        self._movement = _Movement(now, duration, seen.tip.copy(), goal_tip, seen.tip_rotation.copy(), turn)

    def _plan_reach(self, seen: _Perceived, shown: Display, now: float) -> None:
        p = self.params
        target = shown.target
        approach = 0.03
        goal_tip = target.point_on_axis(approach)
        axis_rotation = align_rotation(seen.tip_rotation, -target.axis)
        if shown.haptic_guidance:
            if self._intent != _Intent.REACH:
                self._intent = _Intent.REACH
                self._start_movement(seen, goal_tip, self._rough_rotation @ axis_rotation, now)
            elif self._stalled_off_goal(seen, goal_tip, now):
                self._start_movement(
                    seen, goal_tip, self._rough_rotation @ axis_rotation, now, from_intent=True
                )
            return
        # Without guidance: reach, then align finely from the display, then approach the surface.
        if self._intent == _Intent.PUSH and shown.phase == Phase.NEAR:
            if self._wandered(seen, shown):
                # The bit skids or tilts away from the mark: stop, align again, aim again.
                self._intent = _Intent.FINE_ALIGN
                self._push = 0.0
                self._movement = None
            else:
                self._plan_push(seen, shown, now)
                return
        if self._intent in (_Intent.IDLE, _Intent.HANDS_OFF, _Intent.RETRACT, _Intent.PUSH):
            self._intent = _Intent.REACH
            self._approached = False
            self._start_movement(seen, goal_tip, self._rough_rotation @ axis_rotation, now)
            return
        if not self._movement_done(now):
            return
        if self._intent == _Intent.REACH:
            if self._stalled_off_goal(seen, goal_tip, now):
                self._start_movement(
                    seen, goal_tip, self._rough_rotation @ axis_rotation, now, from_intent=True
                )
                return
            if np.linalg.norm(seen.tip - goal_tip) > 0.015:
                return  # still on its way
            self._intent = _Intent.FINE_ALIGN
        if self._intent == _Intent.FINE_ALIGN and shown.angle_errors is not None:
            eps_phi, eps_theta = np.array(shown.angle_errors) + self._rng.normal(0.0, p.perception_noise, 2)
            if _bar_error((eps_phi, eps_theta)) < self._tolerance(now):
                self._intent = _Intent.APPROACH
                self._approached = False
            else:
                phi_now, theta_now = target.angles_of(-seen.tip_rotation[:, 2])
                goal_phi = phi_now - p.correction_gain * eps_phi
                goal_theta = theta_now - p.correction_gain * eps_theta
                from drill_env.task.targets import drilling_axis

                goal_axis = drilling_axis(target.normal, target.tangent, max(goal_phi, 0.0), goal_theta)
                goal_rotation = align_rotation(seen.tip_rotation, -goal_axis)
                # Turn about the tip: the tip stays where it is seen.
                self._start_movement(seen, seen.tip.copy(), goal_rotation, now, noisy=False)
                self._movement.rotation_change += self._rng.normal(0.0, p.orientation_noise / 2, 3)
                return
        if self._intent == _Intent.APPROACH:
            goal_tip = target.point + 0.002 * seen.tip_rotation[:, 2]
            if not self._approached:
                # Bring the tip onto the target point (seen on the part), keeping the orientation.
                self._approached = True
                noisy_goal = goal_tip + self._rng.normal(0.0, p.endpoint_noise / 2.0, 3)
                self._start_movement(
                    seen,
                    noisy_goal,
                    seen.tip_rotation.copy(),
                    now,
                    noisy=False,
                    duration=max(0.6 * p.movement_time, 0.5),
                )
            elif self._stalled(seen, now):
                if float(np.linalg.norm(seen.tip - target.point)) < APPROACH_TOLERANCE:
                    self._plan_push(seen, shown, now)  # on the mark: push to drill
                else:
                    self._start_movement(seen, goal_tip, seen.tip_rotation.copy(), now, from_intent=True)

    def _tolerance(self, now: float) -> float:
        """The alignment error the person accepts now. Patience: the longer aligning this target
        takes, the less exact they insist on being (the tolerance grows linearly, by its initial
        value every PATIENCE s)."""
        if not np.isfinite(self._aligning_since):
            self._aligning_since = now
        return self.params.alignment_tolerance * (1.0 + (now - self._aligning_since) / PATIENCE)

    def _wandered(self, seen: _Perceived, shown: Display) -> bool:
        """Without guidance, before the bit bites: has it skidded or tilted visibly off the mark?"""
        off_mark = float(np.linalg.norm(seen.tip - shown.target.point)) > 2.0 * APPROACH_TOLERANCE
        tilted = shown.angle_errors is not None and _bar_error(shown.angle_errors) > 2.0 * self._tolerance(
            seen.time
        )
        return off_mark or tilted

    def _plan_push(self, seen: _Perceived, shown: Display, now: float) -> None:
        p = self.params
        if self._intent != _Intent.PUSH:
            self._intent = _Intent.PUSH
            self._anchor = None
            self._plunge_felt_at = None
            self._slow_since = np.inf
            self._felt_contact = False
            self._movement = None
        if self._plunge_felt_at is not None:
            if now - self._plunge_felt_at < PLUNGE_PAUSE:
                return  # it gave way: hold still and look
            # The display does not say the hole is through: lean in again.
            self._plunge_felt_at = None
            self._contact_felt_at = now
            self._push = 0.0
        feed = float(seen.tip_velocity @ seen.tip_rotation[:, 2])
        if not self._felt_contact:
            # Bring the bit onto the sheet: push as hard as it takes to move at a speed that slows
            # as the gap to the target closes (seen on the display), then lean in.
            bit = seen.tip_rotation[:, 2]
            gap = max(float((shown.target.point - seen.tip) @ bit), 0.0)
            wanted = float(np.clip(gap / APPROACH_TIME, APPROACH_SPEED[0], APPROACH_SPEED[1]))
            step = self._period
            self._push = float(
                np.clip(self._push + APPROACH_GAIN * (wanted - feed) * step, 0.0, p.drilling_push)
            )
            if (abs(feed) < 0.002 and self._push > 3.0) or gap < 0.001:
                if not np.isfinite(self._slow_since):
                    self._slow_since = now
                elif now - self._slow_since > 0.3:
                    # Pushing and the bit has stopped: it is on the sheet.
                    self._felt_contact = True
                    self._contact_felt_at = now
                    self._slow_since = np.inf
            else:
                self._slow_since = np.inf
            return
        base = p.drilling_push * min(1.0, (now - self._contact_felt_at) / p.push_ramp)
        if feed < 0.0005:
            if not np.isfinite(self._slow_since):
                self._slow_since = now
            elif now - self._slow_since > 1.0:
                # The bit hardly advances: push harder, up to what the arm can give.
                cap = max(p.force_cap, p.drilling_push)
                self._push = min(self._push + 10.0 * self._period, 0.9 * cap)
        else:
            self._slow_since = np.inf
        self._push = max(self._push, base)
        if feed > 0.01 and now - self._contact_felt_at > p.push_ramp:
            # A sudden plunge after the bit was held by the sheet: the breakthrough. Stop pushing.
            self._push = 0.0
            self._plunge_felt_at = now
            self._cocontraction = 0.0
            return
        self._cocontraction = p.cocontraction * min(1.0, (now - self._contact_felt_at) / p.cocontraction_rise)

    def _plan_retract(self, seen: _Perceived, shown: Display, now: float) -> None:
        """Pull the drill back out along the bit; pull further while the display still says so."""
        if self._intent != _Intent.RETRACT or self._stalled(seen, now):
            self._intent = _Intent.RETRACT
            self._push = 0.0
            self._cocontraction = 0.0
            goal_tip = seen.tip - 0.08 * seen.tip_rotation[:, 2]
            self._start_movement(seen, goal_tip, seen.tip_rotation.copy(), now, noisy=False)

    # -- the hand command ----------------------------------------------------------------------

    def _follow(self, tool: ToolState, now: float) -> HandCommand:
        """The hand command for the current intent."""
        tip_to_handle = tool.tip_rotation.T @ (tool.handle_position - tool.tip_position)
        tip_to_handle_rotation = tool.tip_rotation.T @ tool.handle_rotation
        if self._intent == _Intent.PUSH:
            # Hold the tool where pushing began, but let it feed along the bit: the intent follows
            # the feed (a reaction delay ahead of what is felt) and keeps its place sideways.
            # Push along the bit, a little sideways if this person does.
            p = self.params
            bit = tool.tip_rotation[:, 2]
            if self._anchor is None:
                self._anchor = (tool.handle_position.copy(), tool.handle_rotation.copy())
            anchor, anchor_rotation = self._anchor
            along = float((tool.handle_position - anchor) @ bit)
            feed_velocity = float(tool.handle_twist[:3] @ bit)
            intent = anchor + (along + feed_velocity * p.reaction_delay) * bit
            push = self._push * (bit + p.lateral_push_fraction * self._lateral)
            # Push through the bit: the wrist cancels the moment the side handle's offset gives the
            # push about the tip, as people learn to with a side-handle drill; not when the robot
            # holds the bit's orientation (with guidance), where that moment goes to the robot.
            counter_moment = None if self._guided else -cross(tool.handle_position - tool.tip_position, push)
            return self._command(
                tool,
                intent,
                anchor_rotation,
                now,
                velocity=feed_velocity * bit,
                push=push,
                push_torque=counter_moment,
            )
        movement = self._movement
        if movement is None:
            return self._command(tool, tool.handle_position.copy(), tool.handle_rotation.copy(), now)
        tau = (now - movement.start_time) / movement.duration
        s, rate = minimum_jerk(tau)
        rate /= movement.duration
        tip = movement.start_tip + s * (movement.goal_tip - movement.start_tip)
        rotation = rotation_from_vector(s * movement.rotation_change) @ movement.start_rotation
        tip_velocity = rate * (movement.goal_tip - movement.start_tip)
        angular_velocity = rate * movement.rotation_change
        handle = tip + rotation @ tip_to_handle
        handle_velocity = tip_velocity + cross(angular_velocity, rotation @ tip_to_handle)
        return self._command(
            tool,
            handle,
            rotation @ tip_to_handle_rotation,
            now,
            velocity=handle_velocity,
            angular_velocity=angular_velocity,
        )

    def _command(
        self,
        tool: ToolState,
        position: np.ndarray,
        rotation: np.ndarray,
        now: float,
        velocity: np.ndarray | None = None,
        angular_velocity: np.ndarray | None = None,
        push: np.ndarray | None = None,
        push_torque: np.ndarray | None = None,
    ) -> HandCommand:
        p = self.params
        u = self._cocontraction
        aiming = self._intent in (_Intent.FINE_ALIGN, _Intent.APPROACH) or (
            self._intent == _Intent.PUSH and not self._felt_contact and not self._guided
        )
        if aiming:
            u = max(u, p.precision_cocontraction)
        extra = p.cocontraction_stiffness * u
        feedforward = np.zeros(6)
        if push is not None:
            feedforward[:3] = push
        if push_torque is not None:
            feedforward[3:] = push_torque
        period = tool.decision_ticks
        start = self._tremor_index
        indices = (start + np.arange(period)) % self._tremor.shape[0]
        self._tremor_index = (start + period) % self._tremor.shape[0]
        return HandCommand(
            grasp=True,
            position=position,
            velocity=np.zeros(3) if velocity is None else velocity,
            orientation=rotation,
            angular_velocity=np.zeros(3) if angular_velocity is None else angular_velocity,
            stiffness=p.stiffness_matrix(extra),
            damping=p.damping_matrix(extra),
            rotational_stiffness=p.rotational_stiffness * (1.0 + 2.0 * u),
            rotational_damping=p.rotational_damping * (1.0 + 2.0 * u),
            mass=p.hand_mass,
            force_slope=p.force_slope,
            force_cap=max(p.force_cap, p.drilling_push),
            torque_cap=p.torque_cap,
            feedforward=feedforward,
            start_time=now,
            tremor=self._tremor[indices],
            cocontraction=u,
        )
