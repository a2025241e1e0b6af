"""The simulated person at the handle, put together: perception, intent, arm and tremor.

Every operator period the person records what they sense and acts on what they sensed a reaction
delay ago (``perception``); the display decides which step of the protocol they are in and what
they mean to do (``intents``, with ``movement`` and ``push``); the arm holds the handle as an
impedance around that intent, stiffened by co-contraction, with tremor on top (``arm``,
``tremor``). Who the person is, and the population they come from, is ``population``.
"""

from __future__ import annotations

import numpy as np

from drill_env.checks import check_seed
from drill_env.human.arm import ArmImpedance, HandTarget, cocontraction_level, hand_command, holding_still
from drill_env.human.intents import Intent, Intentions
from drill_env.human.perception import DelayedPerception
from drill_env.human.population import OperatorParameters, sample_parameters
from drill_env.human.tremor import Tremor
from drill_env.sim.hand import RELEASED, HandCommand
from drill_env.sim.operator_protocol import ToolState
from drill_env.task.guidance import Display, Phase


class HumanOperator:
    """A simulated person (see ``drill_env.human``). ``params`` fixes who it is."""

    def __init__(self, params: OperatorParameters | None = None) -> None:
        self.params = params or OperatorParameters()
        self._reset_due = True
        """Until the first reset: a person asked to act before any reset is first reset with
        ``default_rng(0)``, as if at construction. Deferred, not done here, because a cell resets
        its operator before it asks anything, and the tremor a reset draws is its dearest part (an
        environment meets a new person at every reset)."""

    def __repr__(self) -> str:
        return f"HumanOperator({self.params})"

    @property
    def intent(self) -> Intent:
        """What the person means to do now (for tests and logs)."""
        if self._reset_due:
            self.reset(np.random.default_rng(0))
        return self._intentions.intent

    def reset(self, rng: np.random.Generator) -> None:
        """A new episode: nothing seen yet, no intent, and a fresh tremor drawn from ``rng`` first
        (the intent's random draws follow it, in the order the person decides)."""
        p = self.params
        self._reset_due = False
        self._impedance = ArmImpedance(p)
        self._perception = DelayedPerception(p.reaction_delay)
        self._intentions = Intentions(p, rng)
        self._last_time = 0.0
        self._tremor = Tremor.draw(rng, p.tremor_frequency, p.tremor_amplitude)

    def act(self, tool: ToolState, display: object | None) -> HandCommand:
        """The hand's command for the next operator period (``drill_env.sim.operator_protocol``)."""
        if self._reset_due:
            self.reset(np.random.default_rng(0))
        display = display if isinstance(display, Display) else None
        seen = self._perception.sense(tool, display)
        now = tool.time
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
        return hand_command(self.params, target, cocontraction, now, tremor, self._impedance)


def sample_operator(seed: int) -> HumanOperator:
    """A simulated operator drawn from the population (see
    :data:`~drill_env.human.population.POPULATION`); ``seed`` is a non-negative integer (seeds from
    :data:`~drill_env.human.population.HELD_OUT_SEED_START` on are the held-out people)."""
    return HumanOperator(sample_parameters(check_seed("seed", seed, optional=False)))
