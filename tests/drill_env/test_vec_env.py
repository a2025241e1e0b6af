"""The overlapped vector env gives DummyVecEnv's numbers: the same envs and seeds, step by step,
through auto-resets, whether it spins or blocks while it waits for its workers."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from drill_env import ENV_ID
from drill_env.rl.vec_env import OverlappedVecEnv


def _cartpole() -> gym.Env:
    return gym.make("CartPole-v1")


def _monitored_cartpole() -> gym.Env:
    return Monitor(gym.make("CartPole-v1"))


def _drilling() -> gym.Env:
    return gym.make(ENV_ID)


def _run(venv, steps: int, seed: int) -> list:
    """Every step's numbers, the actions drawn from the action space seeded alike in both."""
    venv.seed(seed)
    venv.action_space.seed(seed)
    record = [venv.reset().copy()]
    for _ in range(steps):
        action = np.stack([venv.action_space.sample() for _ in range(venv.num_envs)])
        obs, rewards, dones, infos = venv.step(action)
        terminal = [info.get("terminal_observation") for info in infos]
        record.append((obs.copy(), rewards.copy(), dones.copy(), terminal))
    venv.close()
    return record


def _assert_same(left: list, right: list) -> None:
    np.testing.assert_array_equal(left[0], right[0])
    for step, (a, b) in enumerate(zip(left[1:], right[1:], strict=True)):
        for part in range(3):
            np.testing.assert_array_equal(a[part], b[part], err_msg=f"step {step}, part {part}")
        for t_a, t_b in zip(a[3], b[3], strict=True):
            assert (t_a is None) == (t_b is None), f"step {step}: a reset in one only"
            if t_a is not None:
                np.testing.assert_array_equal(t_a, t_b)


@pytest.mark.parametrize("spin_seconds", [None, 0.0])
def test_matches_dummy_vec_env_through_resets(spin_seconds: float | None) -> None:
    dummy = _run(DummyVecEnv([_cartpole] * 3), steps=120, seed=7)
    overlapped = _run(OverlappedVecEnv([_cartpole] * 3, spin_seconds=spin_seconds), steps=120, seed=7)
    resets = sum(int(np.sum(step[2])) for step in dummy[1:])
    assert resets >= 6, "the comparison should cross several auto-resets"
    _assert_same(dummy, overlapped)


def test_drilling_env_gives_the_same_steps_and_normalisation() -> None:
    """The drilling env under VecNormalize, as the learners run it: the same observations and
    rewards to the bit, and the same running statistics."""
    dummy = VecNormalize(DummyVecEnv([_drilling] * 2))
    overlapped = VecNormalize(OverlappedVecEnv([_drilling] * 2))
    runs = []
    for venv in (dummy, overlapped):
        venv.seed(3)
        obs = [venv.reset()]
        action = np.zeros((2, *venv.action_space.shape), dtype=np.float32)
        for _ in range(15):
            obs.append(venv.step(action)[0])
        runs.append((np.array(obs), venv.obs_rms.mean.copy(), venv.ret_rms.var))
        venv.close()
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    assert runs[0][2] == runs[1][2]


def test_attributes_and_methods_by_index() -> None:
    venv = OverlappedVecEnv([_monitored_cartpole, _cartpole, _monitored_cartpole])
    try:
        venv.set_attr("probe", 5, indices=[0, 2])
        venv.set_attr("probe", 9, indices=1)
        assert venv.get_attr("probe") == [5, 9, 5]
        assert venv.get_attr("probe", indices=[2, 0]) == [5, 5]
        spaces = venv.env_method("get_wrapper_attr", "observation_space", indices=[1, 2])
        assert all(space == venv.observation_space for space in spaces)
        assert venv.has_attr("probe") and not venv.has_attr("no_such_attribute")
        assert venv.env_is_wrapped(Monitor) == [True, False, True]
        assert venv.env_is_wrapped(Monitor, indices=[2, 1]) == [True, False]
    finally:
        venv.close()


def test_bad_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="at least 2 envs"):
        OverlappedVecEnv([_cartpole])
    with pytest.raises(ValueError, match="spin_seconds"):
        OverlappedVecEnv([_cartpole] * 2, spin_seconds=float("nan"))
