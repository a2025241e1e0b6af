"""The ramp state machine both damping schedules act through.

The paper changes the damping by linear ramps (1 s) from the value applied when the asked level
changed. A schedule policy sees only observations, so it carries each env's ramp in
stable-baselines3's recurrent ``state``: the ramp's start, its target, the time into it and its
length. A subclass says what level an observation asks for (:meth:`RampedSchedule.target`) and
how the ramped value becomes an action (:meth:`RampedSchedule.action`); the ramp is here, once.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from drill_env.rl.observation import OBSERVATION_NAMES

_INDEX = {name: i for i, name in enumerate(OBSERVATION_NAMES)}
APPLIED_DAMPING = [_INDEX["log_damping"], _INDEX["log_rotational_damping"]]
"""Where the observation holds the applied (translational, rotational) damping, as log10."""
STATE_SIZE = 6
"""A ramp's state per env: start (2), target (2), time into the ramp, the ramp's length."""


class RampedSchedule(ABC):
    """A schedule that ramps linearly to the level each observation asks for.

    ``dt`` is the time between two calls (the env's ``1 / policy_hz``).
    """

    dt: float

    @abstractmethod
    def target(self, observation: np.ndarray) -> tuple[np.ndarray, float, object]:
        """The (translational, rotational) damping asked for, the length of a ramp into it [s], and
        what :meth:`action` needs to know of the observation (e.g. the schedule's phase)."""

    @abstractmethod
    def action(self, observation: np.ndarray, damping: np.ndarray, context: object) -> np.ndarray:
        """The env's action for the ramped ``damping`` (a fresh array the method may change)."""

    def predict(
        self,
        observation: np.ndarray,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ):
        """stable-baselines3's interface: actions for one observation or a batch.

        ``state`` carries each env's ramp; pass back what the last call returned, as
        ``evaluate_policy`` does. Without it every call starts a ramp from the applied damping,
        which turns the linear ramps into exponential ones.
        """
        observation = np.asarray(observation, dtype=float)
        batch = observation.reshape(-1, observation.shape[-1])
        n = batch.shape[0]
        applied = 10.0 ** batch[:, APPLIED_DAMPING]
        # At rest: the ramp has ended at the applied damping.
        fresh = np.concatenate([applied, applied, np.full((n, 1), np.inf), np.zeros((n, 1))], axis=1)
        if state is None or np.shape(state) != (n, STATE_SIZE):
            state = fresh
        state = np.array(state, dtype=float)
        if episode_start is not None:
            restart = np.asarray(episode_start, dtype=bool).reshape(n)
            state[restart] = fresh[restart]
        actions = []
        for row in range(n):
            wanted, ramp_time, context = self.target(batch[row])
            if not np.allclose(wanted, state[row, 2:4]):
                state[row] = [*applied[row], *wanted, 0.0, ramp_time]  # from where the damping is
            state[row, 4] += self.dt
            ramp = state[row, 5]
            fraction = 1.0 if ramp == 0.0 else min(state[row, 4] / ramp, 1.0)
            value = state[row, 0:2] + fraction * (state[row, 2:4] - state[row, 0:2])
            actions.append(self.action(batch[row], value, context))
        actions = np.stack(actions)
        return (actions if observation.ndim > 1 else actions[0]), state
