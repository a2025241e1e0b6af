"""The bench's split of an env step: its arithmetic against numbers worked by hand, and the
timing leaving the env's behaviour and methods as they were."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from drill_env import ENV_ID
from drill_env.human import HumanOperator
from drill_env.rl.actions import action_from_damping
from drill_env.sim.control_callback import TickContext
from drill_env.step_split import StepSplit, describe, split_env_step
from drill_env.task.guidance import Guidance


def test_ceilings_are_the_ticks_over_the_time_left() -> None:
    # 10 steps of 100 ticks in 1 s, of which physics 0.5 s, person 0.2 s, guidance 0.1 s.
    split = StepSplit(10, 100, 1.0, {"physics": 0.5, "person": 0.2, "guidance": 0.1})
    assert split.env_python == pytest.approx(0.2)
    assert split.per_step_us(split.total) == pytest.approx(1e5)
    # 1000 ticks/s against a raw 2000 steps/s; 1000 ticks in 0.7 s; 1000 ticks in 0.5 s.
    assert split.ratio_to_raw(2000.0) == pytest.approx(0.5)
    assert split.ratio_to_raw(2000.0, ("person", "guidance")) == pytest.approx(1000 / 0.7 / 2000)
    assert split.ratio_to_raw(2000.0, ("person", "guidance", "env_python")) == pytest.approx(1.0)
    lines = describe(split, 2000.0)
    assert any("person" in line and "20.0%" in line for line in lines)


def test_timing_changes_neither_the_episode_nor_the_methods() -> None:
    originals = (TickContext.run, HumanOperator.act, Guidance.update)
    action = action_from_damping(100.0, 5.0)
    observations = []  # the observation after 13 steps, timed and not
    for timed in (False, True):
        env = gym.make(ENV_ID)
        env.reset(seed=3)
        if timed:
            split = split_env_step(env, action, 12)
            assert 0.0 < split.parts["physics"] < split.total
            assert split.parts["person"] > 0.0 and split.parts["guidance"] > 0.0
            assert split.env_python > 0.0
        else:
            for _ in range(12):
                env.step(action)
        observations.append(env.step(action)[0])
        env.close()
    np.testing.assert_array_equal(observations[0], observations[1])
    assert (TickContext.run, HumanOperator.act, Guidance.update) == originals
