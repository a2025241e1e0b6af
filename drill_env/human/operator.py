"""The simulated person at the handle, put together: perception, intent, arm and tremor.

Every operator period the person records what they sense and acts on what they sensed a reaction
delay ago (``perception``); the display decides which step of the protocol they are in and what
they mean to do (``intents``, with ``movement`` and ``push``); the arm holds the handle as an
impedance around that intent, stiffened by co-contraction, with tremor on top (``arm``,
``tremor``). Who the person is, and the population they come from, is ``population``.
"""

from __future__ import annotations

import numpy as np

from drill_env.checks import check_choice, check_instance, check_seed
from drill_env.human.adaptation import ImpedanceAdaptation
from drill_env.human.arm import ArmImpedance, HandTarget, cocontraction_level, hand_command, holding_still
from drill_env.human.intents import Intent, Intentions, moving_freely
from drill_env.human.load import PAPER_PRACTICE, LoadBelief, Practice
from drill_env.human.pace import Load
from drill_env.human.perception import MOTION_WINDOW, DelayedPerception
from drill_env.human.population import DEFAULT_OPERATOR_MODEL, OperatorParameters, sample_parameters
from drill_env.human.tremor import Tremor
from drill_env.sim.hand import RELEASED, HandCommand
from drill_env.sim.operator_protocol import ToolState
from drill_env.task.guidance import Display, Phase

OPERATOR_MODELS = ("fixed", "adaptive")
"""The simulated people: the fixed-pace person and the adaptive one (:class:`HumanOperator`)."""


class HumanOperator:
    """A simulated person (see ``drill_env.human``). ``params`` fixes who it is."""

    def __init__(
        self,
        params: OperatorParameters | None = None,
        model: str = DEFAULT_OPERATOR_MODEL,
        practice: Practice = PAPER_PRACTICE,
    ) -> None:
        self.params = params or OperatorParameters()
        self.model = check_choice("operator model", model, OPERATOR_MODELS)
        """"fixed": sub-movements at the pace of ``movement_time`` whatever the robot feels like,
        an arm impedance that stiffens only while pushing (the person of environment v0);
        "adaptive": the self-paced person who learns the load they move
        (``drill_env.human.pace``, ``drill_env.human.load``), pushes with the force a movement
        needs, and stiffens along an instability felt (``drill_env.human.adaptation``)."""
        self.practice = check_instance("practice", practice, Practice)
        """What the adaptive person practised on, and so expects at the start of each session
        (``drill_env.human.load``); the fixed-pace person ignores it."""
        self._reset_due = True
        """Until the first reset: a person asked to act before any reset is first reset with
        ``default_rng(0)``, as if at construction. Deferred, not done here, because a cell resets
        its operator before it asks anything, and the tremor a reset draws is its dearest part (an
        environment meets a new person at every reset)."""

    def __repr__(self) -> str:
        return f"HumanOperator({self.params}, model={self.model!r})"

    @property
    def intent(self) -> Intent:
        """What the person means to do now (for tests and logs)."""
        if self._reset_due:
            self.reset(np.random.default_rng(0))
        return self._intentions.intent

    @property
    def push_force(self) -> float:
        """How hard the person means to push the drill along the bit now [N] (for tests and logs)."""
        return 0.0 if self._reset_due else self._intentions.push.force

    def reset(self, rng: np.random.Generator) -> None:
        """A new episode: nothing seen yet, no intent, and a fresh tremor drawn from ``rng`` first
        (the intent's random draws follow it, in the order the person decides)."""
        p = self.params
        self._reset_due = False
        self._impedance = ArmImpedance(p)
        adaptive = self.model == "adaptive"
        self._perception = DelayedPerception(p.reaction_delay, MOTION_WINDOW if adaptive else 0.0)
        self._tremor = Tremor.draw(rng, p.tremor_frequency, p.tremor_amplitude)
        self._belief = (
            LoadBelief(p.load_memory, max(p.force_cap, p.drilling_push), self.practice) if adaptive else None
        )
        self.adaptation = (
            ImpedanceAdaptation(p.adaptation_gain, p.adaptation_relaxation) if adaptive else None
        )
        """The adaptive person's co-contraction along a felt instability (``None``: fixed)."""
        self._intentions = Intentions(p, rng, self._belief)
        self._last_time = 0.0

    def act(self, tool: ToolState, display: object | None) -> HandCommand:
        """The hand's command for the next operator period (``drill_env.sim.operator_protocol``)."""
        if self._reset_due:
            self.reset(np.random.default_rng(0))
        display = display if isinstance(display, Display) else None
        seen = self._perception.sense(tool, display)
        now = tool.time
        if self._belief is not None and self.adaptation is not None:
            # What the hand feels now, undelayed: the load it moves and how the tool shakes.
            intentions = self._intentions
            self.adaptation.feel(now, tool.handle_twist)
            self._belief.feel(
                now,
                tool.tip_twist,
                wrench_about_tip(tool),
                intentions.phase,
                intentions.guided,
                moving_freely(intentions),
            )
        period, self._last_time = now - self._last_time, now  # time since the last decision
        shown = seen.display
        if shown is None or shown.target is None or shown.phase == Phase.DONE:
            if shown is not None and shown.phase == Phase.DONE:
                return RELEASED
            return self._command(tool, holding_still(tool), now)
        if not self._intentions.decide(seen, shown, now, period):
            return RELEASED  # the robot locks and aligns: hands off
        return self._command(tool, self._intentions.hand_target(tool, now), now)

    def _command(self, tool: ToolState, target: HandTarget, now: float) -> HandCommand:
        intentions = self._intentions
        cocontraction = cocontraction_level(self.params, intentions.push.cocontraction, intentions.aiming)
        tremor = self._tremor.take(tool.decision_ticks)
        stiffening = None if self.adaptation is None else self.adaptation.stiffening()
        return hand_command(self.params, target, cocontraction, now, tremor, self._impedance, stiffening)

    def expected_load(self) -> Load | None:
        """The load the adaptive person expects in the step of the task they are in (``None``:
        the fixed-pace person, or before any decision)."""
        return self._intentions.expected_load() if not self._reset_due else None


def sample_operator(seed: int, model: str = DEFAULT_OPERATOR_MODEL) -> HumanOperator:
    """A simulated operator drawn from the population (see
    :data:`~drill_env.human.population.POPULATIONS`); ``seed`` is a non-negative integer (seeds from
    :data:`~drill_env.human.population.HELD_OUT_SEED_START` on are the held-out people), ``model``
    one of :data:`OPERATOR_MODELS`."""
    model = check_choice("operator model", model, OPERATOR_MODELS)
    return HumanOperator(sample_parameters(check_seed("seed", seed, optional=False), model), model)


def wrench_about_tip(tool: ToolState) -> np.ndarray:
    """The hand's wrench (the human sensor's, about the handle) taken about the drill tip, where
    the admittance acts: the same force, and its moment about the tip added to the torque."""
    fx, fy, fz, tx, ty, tz = tool.human_wrench.tolist()
    hx, hy, hz = tool.handle_position.tolist()
    px, py, pz = tool.tip_position.tolist()
    rx, ry, rz = hx - px, hy - py, hz - pz
    return np.array([fx, fy, fz, tx + ry * fz - rz * fy, ty + rz * fx - rx * fz, tz + rx * fy - ry * fx])
