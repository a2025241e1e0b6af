"""A policy that fails in one episode only, for the evaluation's crash-isolation test.

A policy never sees who the operator is, only observations; the episodes' first observations are
all the same (the arm at home, the sensors tared), but after one step each operator's hand shows.
So the policy is told the second observation of the episode it must fail in, and raises there;
everywhere else it is the paper's schedule. It lives in a module of its own (not in the test) so
that worker processes can unpickle it by name.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import drill_env
from agents.policies.paper import PaperSchedule


def second_observation(operator: int, seed: int, **env_kwargs) -> np.ndarray:
    """The observation after the paper's schedule's first step in that episode."""
    env = gym.make(drill_env.ENV_ID, operator=operator, **env_kwargs).unwrapped
    observation, _ = env.reset(seed=seed)
    action, _ = PaperSchedule().predict(observation, None, episode_start=np.ones((1,), dtype=bool))
    observation, *_ = env.step(action)
    env.close()
    return observation


class FailsInOneEpisode:
    """The paper's schedule, raising ``RuntimeError`` at the second step of the episode whose
    second observation is ``signature``."""

    def __init__(self, signature: np.ndarray) -> None:
        self.signature = np.asarray(signature, dtype=float)
        self.schedule = PaperSchedule()
        self.steps = 0

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        if episode_start is not None and np.any(episode_start):
            self.steps = 0
        self.steps += 1
        if self.steps == 2 and np.allclose(observation, self.signature, rtol=0.0, atol=1e-6):
            raise RuntimeError("this test policy fails in this episode on purpose")
        return self.schedule.predict(observation, state, episode_start, deterministic)
