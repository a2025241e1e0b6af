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
        applied = (10.0 ** batch[:, APPLIED_DAMPING]).tolist()
        # At rest: the ramp has ended at the applied damping.
        if state is None or np.shape(state) != (n, STATE_SIZE):
            rows = [_at_rest(row) for row in applied]
        else:
            rows = np.asarray(state, dtype=float).tolist()
            if episode_start is not None:
                restart = np.asarray(episode_start, dtype=bool).reshape(n).tolist()
                rows = [_at_rest(a) if r else row for row, a, r in zip(rows, applied, restart, strict=True)]
        # Plain floats row by row (numpy's per-call cost was most of a step's time here), with
        # numpy's own arithmetic and np.allclose's test, so that the values are the same.
        actions = []
        for k, row in enumerate(rows):
            wanted, ramp_time, context = self.target(batch[k])
            wanted = [float(w) for w in wanted]
            if not all(_close(w, previous) for w, previous in zip(wanted, row[2:4], strict=True)):
                row[:] = [*applied[k], *wanted, 0.0, float(ramp_time)]  # from where the damping is
            row[4] += self.dt
            ramp = row[5]
            fraction = 1.0 if ramp == 0.0 else min(row[4] / ramp, 1.0)
            value = np.array([row[0] + fraction * (row[2] - row[0]), row[1] + fraction * (row[3] - row[1])])
            actions.append(self.action(batch[k], value, context))
        state = np.array(rows, dtype=float)
        if observation.ndim > 1:
            return np.stack(actions), state
        return actions[0], state


def _at_rest(applied: list[float]) -> list[float]:
    """A ramp that has ended at the ``applied`` (translational, rotational) damping."""
    return [*applied, *applied, np.inf, 0.0]


def _close(value: float, reference: float) -> bool:
    """``np.allclose``'s test for one pair (rtol 1e-5, atol 1e-8, equal infinities close)."""
    if value == reference:
        return True
    return abs(value - reference) <= 1e-8 + 1e-5 * abs(reference)
