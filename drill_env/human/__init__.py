"""The simulated person at the handle (PARAMETERS.md section 3): intent, arm, delay, tremor.

A :class:`HumanOperator` decides a hand command every operator period from what it perceives,
late by its reaction delay: the tool's pose and motion and the guidance display. Its behaviour
follows the paper's protocol (III-C): reach, align (by hand without guidance, by the robot with),
push to drill, retract, the next target (``intents``).

The arm is an impedance around the intent (``drill_env.sim.hand``): mass, anisotropic stiffness that
rises with force and co-contraction, damping at a fixed damping ratio, wrist stiffness, force and
torque caps, and band-limited tremor. :func:`sample_operator` draws a person from published
ranges (PARAMETERS.md 7.2); the same seed is the same person.

Two models of the person (:data:`OPERATOR_MODELS`; "adaptive" unless asked otherwise, environment
v1; "fixed" is environment v0's): "fixed" moves at the pace of its
``movement_time`` whatever the robot feels like and pulls harder on a tool that lags; "adaptive"
answers the controller: it chooses each sub-movement's duration trading effort against time for
the load it expects (``pace``), learns that load from what it felt (``load``), pushes with the
force a movement needs, and stiffens its arm along an instability it felt (``adaptation``).
See docs/human.md.

Its parts, each usable alone, from the bottom up: ``population`` (who a person is), ``arm`` (the
impedance and the hand command), ``perception`` (what is seen, a reaction delay late), ``movement``
(minimum-jerk sub-movements), ``pace``, ``load``, ``adaptation``, ``tremor``, ``push`` (leaning on
the drill), ``intents`` (the protocol as a state machine) and ``operator`` (:class:`HumanOperator`,
putting them together).
"""

from drill_env.human.operator import OPERATOR_MODELS, HumanOperator, sample_operator
from drill_env.human.population import (
    DEFAULT_OPERATOR_MODEL,
    HELD_OUT_SEED_START,
    TEST_BLOCK_SIZE,
    TEST_SEED_START,
    VALIDATION_SEED_START,
    OperatorParameters,
    open_test_block,
    sample_parameters,
    sealed_block_seeds,
)

__all__ = [
    "DEFAULT_OPERATOR_MODEL",
    "HELD_OUT_SEED_START",
    "OPERATOR_MODELS",
    "TEST_BLOCK_SIZE",
    "TEST_SEED_START",
    "VALIDATION_SEED_START",
    "HumanOperator",
    "OperatorParameters",
    "open_test_block",
    "sample_operator",
    "sample_parameters",
    "sealed_block_seeds",
]
