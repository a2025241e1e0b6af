"""The exception family: one base error, argument errors that stay ValueError / TypeError."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import drill_env
from agents import load_policy
from agents.policies.paper import PaperSchedule
from drill_env.human import sample_operator
from drill_env.sim.safety import SafetyLimits


@pytest.mark.parametrize(
    ("make", "builtin", "family"),
    [
        (lambda: gym.make(drill_env.ENV_ID, guidance="maybe"), TypeError, drill_env.BadTypeError),
        (lambda: PaperSchedule(drill_damping=-1.0), ValueError, drill_env.BadValueError),
        (lambda: sample_operator("x"), TypeError, drill_env.BadTypeError),
        (lambda: SafetyLimits(max_force=np.nan), ValueError, drill_env.BadValueError),
        (lambda: load_policy("dqn:model.zip"), ValueError, drill_env.BadValueError),
    ],
)
def test_bad_arguments_raise_the_projects_errors_and_the_builtins(make, builtin, family) -> None:
    with pytest.raises(family) as caught:
        make()
    assert isinstance(caught.value, builtin) and isinstance(caught.value, drill_env.DrillEnvError)


def test_every_error_class_derives_from_the_base() -> None:
    for error in (drill_env.BadValueError, drill_env.BadTypeError, drill_env.SimulationDivergedError):
        assert issubclass(error, drill_env.DrillEnvError)
