"""What an episode starts from: who holds the handle (the environment's ``operator`` argument, or
a person drawn from the population at each reset) and, for training, targets drawn around the
default ones. Draws use the environment's generator, so that a reset seed fixes them."""

from __future__ import annotations

import dataclasses
import numbers

import numpy as np

from drill_env.checks import check_seed, shown
from drill_env.errors import BadTypeError, BadValueError
from drill_env.human import (
    DEFAULT_OPERATOR_MODEL,
    HELD_OUT_SEED_START,
    VALIDATION_SEED_START,
    sample_operator,
)
from drill_env.sim.operator_protocol import Operator
from drill_env.sim.workpiece import Workpiece
from drill_env.task.targets import DEFAULT_LOCATIONS, Target, make_targets

POPULATION_SEEDS: dict[str, tuple[int, int]] = {
    "training": (0, VALIDATION_SEED_START),
    "validation": (VALIDATION_SEED_START, HELD_OUT_SEED_START),
    "held_out": (HELD_OUT_SEED_START, 2 * HELD_OUT_SEED_START),
}
"""Where ``operator=None`` draws its seeds, ``[low, high)``: tuning and learning train on
"training", a learner checks itself on "validation" while it trains (best model, pruning), and
"held_out" is the validation range that evaluations use (from 1 000 000; development has looked at
it). Disjoint, so that no person is both learnt from and judged on. The sealed test population
(``drill_env.human.TEST_SEED_START``) is no population of the env: only the final evaluation
command draws it, by seed."""
POPULATIONS = tuple(POPULATION_SEEDS)


GUIDANCE_BOTH = "both"
"""The env's ``guidance`` for a learner of both conditions: each reset draws one, even odds."""


def checked_guidance(guidance: object) -> bool | str:
    """The ``guidance`` argument: True (WH), False (WOH) or ``"both"`` (drawn at each reset)."""
    if isinstance(guidance, str) and guidance == GUIDANCE_BOTH:
        return GUIDANCE_BOTH
    if not isinstance(guidance, bool | np.bool_):
        raise BadTypeError(f"guidance must be True, False or {GUIDANCE_BOTH!r}, got {shown(guidance)}")
    return bool(guidance)


def draw_condition(rng: np.random.Generator, task, guidance: bool | str) -> None:
    """With ``guidance="both"``, give the session the condition drawn for this episode (the person
    sees it on the display, the agent in its observation); a fixed condition draws nothing, so that
    its episodes are what they were."""
    if guidance != GUIDANCE_BOTH:
        return
    config = dataclasses.replace(task.config, haptic_guidance=bool(rng.integers(0, 2)))
    task.config = task.guidance.config = config


def checked_operator(operator: object) -> int | Operator | None:
    """The ``operator`` argument: ``None`` (a person drawn at each reset), a population seed (that
    person every episode) or an :class:`~drill_env.sim.operator_protocol.Operator`."""
    if operator is not None and not isinstance(operator, Operator):
        if isinstance(operator, bool | np.bool_) or not isinstance(operator, numbers.Integral):
            raise BadValueError(
                f"operator must be None, a non-negative int seed or an Operator, got {shown(operator)}"
            )
        operator = check_seed("operator (a seed)", operator, optional=False)
    return operator


def first_operator(operator: int | Operator | None, model: str = DEFAULT_OPERATOR_MODEL) -> Operator:
    """Who holds the handle until the first reset: the operator given, or the person of the seed
    given, or seed 0's when each reset draws one."""
    if isinstance(operator, Operator):
        return operator
    return sample_operator(operator if isinstance(operator, int) else 0, model)


def draw_operator_seed(rng: np.random.Generator, population: str) -> int:
    """A population seed (``drill_env.human.sample_operator``) from ``population``."""
    low, high = POPULATION_SEEDS[population]
    return int(rng.integers(low, high))


def draw_targets(
    workpiece: Workpiece, angles: tuple[tuple[float, float], ...], rng: np.random.Generator
) -> list[Target]:
    """Targets for training: the given polar angles, azimuths within +-20 degrees, places
    jittered by up to 2 cm around the default ones."""
    angles = tuple((phi, theta + float(rng.uniform(-20.0, 20.0))) for phi, theta in angles)
    locations = tuple(
        (x + float(rng.uniform(-0.02, 0.02)), y + float(rng.uniform(-0.02, 0.02)))
        for x, y in DEFAULT_LOCATIONS[: len(angles)]
    )
    return make_targets(workpiece, angles, locations)
