"""The reward: the step's human effort, oscillation and time as costs, holes as gains, and at a
stop or a truncation the work left undone as a cost (the environment's docstring, "Rewards").

The effort and the oscillation are read from the cell's metric sums (``drill_env.metrics``), so
that the reward counts exactly what the paper's metrics and the oscillation stop count.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from drill_env import metrics
from drill_env.checks import check_instance, check_keys, require
from drill_env.session import DrillingTask

REWARD_PARTS = ("effort", "instability", "time", "holes", "safety")


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's parts (each part in ``info["reward_parts"]`` is already weighted)."""

    effort: float = 1.0
    """Per joule of human effort, E_tot, this step."""
    instability: float = 1.0
    """Per N^2 s of oscillation power p (``drill_env.sim.oscillation``) integrated over this step."""
    time: float = 0.1
    """Per second."""
    hole: float = 10.0
    """Per hole completed."""
    safety: float = 300.0
    """Once, when a safety limit stops the episode (on top of the unfinished work). More than the
    oscillation a finished run has been seen to cost: without guidance on v2 a validation person
    (1 000 003) at a constant 600 N s/m finished at 4.5 N^2 for 53 s, an instability cost of 240,
    and with the earlier 50 an early force stop (return -227) scored above that run (-250), so
    that an optimiser would rather be stopped than finish an oscillating session
    (``tests/drill_env/test_safety.py``). A stop is the event the user most needs to avoid: it
    must cost more than any session the person finished."""
    unfinished_hole_effort: float = 40.0
    """Effort charged per unfinished hole at a stop or truncation [J]: more than any hole took a
    simulated operator of the training population with the paper's schedule (WOH, the dearer
    condition, spends ~15 J a hole on average)."""
    unfinished_hole_time: float = 60.0
    """Time charged per unfinished hole at a stop or truncation [s] (WOH: ~23 s a hole on
    average, 40 s for the slowest)."""

    def __post_init__(self) -> None:
        require(self, tuple(f.name for f in fields(self)), what="reward weight")

    def unfinished_cost(self, holes_left: int) -> float:
        """What the unfinished holes cost at the end of an episode: each at its worth, the
        effort and the time it would have taken. Failing never pays: stopping or running out
        of time costs more than finishing the work would have."""
        per_hole = (
            self.hole + self.effort * self.unfinished_hole_effort + self.time * self.unfinished_hole_time
        )
        return holes_left * per_hole


REWARD_WEIGHT_NAMES = tuple(f.name for f in fields(RewardWeights))


def checked_reward_weights(weights: RewardWeights | dict | None) -> RewardWeights:
    """The ``reward_weights`` argument: weights, a dict of some of their names (the rest at their
    defaults), or ``None`` for the defaults."""
    kinds, what = (RewardWeights, dict), "a RewardWeights or a dict"
    check_instance("reward_weights", weights, kinds, optional=True, what=what)
    if isinstance(weights, dict):
        check_keys("reward_weights", weights, REWARD_WEIGHT_NAMES)
        weights = RewardWeights(**weights)
    return weights or RewardWeights()


def episode_end_cost(weights: RewardWeights, holes_left: int, stopped: bool, truncated: bool) -> float:
    """Paid once, when a safety limit stops the episode or time runs out: the unfinished holes,
    and for a stop the ``safety`` charge on top; nothing when the work is done."""
    cost = 0.0
    if stopped or truncated:
        cost = weights.unfinished_cost(holes_left)
        if stopped:
            cost += weights.safety
    return cost


def reward_parts(
    weights: RewardWeights,
    metric_change: np.ndarray,
    elapsed: float,
    holes_completed: int,
    end_cost: float,
) -> dict[str, float]:
    """The weighted parts of a step's reward, in :data:`REWARD_PARTS` order; they sum to the
    reward. ``metric_change`` is the cell's metric sums after the step minus before, ``elapsed``
    the step's simulated time [s]."""
    effort = float(metric_change[metrics.EFFORT_FORCE] + metric_change[metrics.EFFORT_TORQUE])
    return {
        "effort": -weights.effort * effort,
        "instability": -weights.instability * float(metric_change[metrics.OSCILLATION_ENERGY]),
        "time": -weights.time * elapsed,
        "holes": weights.hole * holes_completed,
        "safety": -end_cost,
    }


StepStart = tuple[np.ndarray, float, int]
"""What a step's reward is counted from: the task's metric sums, time [s] and holes drilled."""


def step_start(task: DrillingTask) -> StepStart:
    """The task as a step starts, for :func:`step_reward_parts` at its end."""
    return task.metric_sums, task.cell.time, task.holes_drilled


def step_reward_parts(
    weights: RewardWeights, task: DrillingTask, start: StepStart, truncated: bool
) -> dict[str, float]:
    """:func:`reward_parts` of the step from ``start`` to now, with the end cost when the step
    stopped the episode or ``truncated`` it."""
    sums_before, time_before, holes_before = start
    holes_left = len(task.holes) - task.holes_drilled
    return reward_parts(
        weights,
        metric_change=task.metric_sums - sums_before,
        elapsed=task.cell.time - time_before,
        holes_completed=task.holes_drilled - holes_before,
        end_cost=episode_end_cost(weights, holes_left, task.stopped, truncated),
    )
