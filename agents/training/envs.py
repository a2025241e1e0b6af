"""The environments a learner trains and validates on, as stable-baselines3 vector envs.

Every training env draws a new operator from the training population at each reset (the env's
``population="training"``, seeds below ``VALIDATION_SEED_START``); the validation env draws from
the validation population, starting every evaluation from the same reset seed, so that every
evaluation of a run meets the same people and the best model is chosen on like for like. The
held-out people are never met here.

Wrappers, inside out: :class:`EpisodeMetrics` (the paper's metrics flat in the last step's
``info``, and a diverged simulation ending the episode as a safety stop), the residual action
(``agents.policies.residual``) if asked for, and stable-baselines3's ``Monitor`` (episode returns, and the
metrics into ``monitor/*.monitor.csv``). ``VecNormalize`` goes around the vector env.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

import drill_env
from agents.policies.residual import ResidualAction, ResidualSpec
from drill_env.env import CurvedSurfaceDrillingEnv
from drill_env.errors import SimulationDivergedError
from drill_env.human import VALIDATION_SEED_START
from drill_env.rl.reward import episode_end_cost
from drill_env.rl.vec_env import OverlappedVecEnv

ENV_ID = f"drill_env:{drill_env.ENV_ID}"
"""The id with its module prefix, so that a worker process imports the package that registers it."""

ENV_KEYWORDS = tuple(name for name in inspect.signature(CurvedSurfaceDrillingEnv).parameters)
"""Every keyword the env takes (``--env-kwargs`` may set any of them)."""

EPISODE_METRICS = ("E_tot", "t_tot", "instability", "holes_drilled", "safety_stop", "operator_seed")
"""What :class:`EpisodeMetrics` puts in the last step's ``info`` (and ``Monitor`` logs)."""

VALIDATION_RESET_SEED = 0
"""The reset seed every evaluation starts from: the same validation people every time, whatever
the training seed, so that runs are compared on the same people too."""


class EpisodeMetrics(gym.Wrapper):
    """The episode's metrics flat in the last step's ``info`` (``EPISODE_METRICS``), for
    ``Monitor(info_keywords=...)`` and the callbacks.

    A simulation that diverges ends the episode as a safety stop, with the stop's cost (the env's
    ``safety`` charge and the unfinished holes): a damping that breaks the simulation is unsafe,
    never cheap, and one such episode must not end a run of hours.
    """

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        try:
            observation, reward, terminated, truncated, info = self.env.step(action)
        except SimulationDivergedError:
            return self._diverged()
        if terminated or truncated:
            metrics = info["metrics"]
            info.update(
                E_tot=float(metrics["E_tot"]),
                t_tot=float(metrics["t_tot"]),
                instability=float(metrics["instability"]),
                holes_drilled=float(metrics["holes_drilled"]),
                safety_stop=float(info["termination"] not in ("done", "time_limit")),
                operator_seed=info["operator_seed"],
            )
        return observation, reward, terminated, truncated, info

    def _diverged(self) -> tuple[np.ndarray, float, bool, bool, dict]:
        env = self.env.unwrapped
        task = env.task
        holes_left = len(task.holes) - task.holes_drilled
        cost = episode_end_cost(env.reward_weights, holes_left, stopped=True, truncated=False)
        metrics = task.metrics()
        info = {
            "termination": "diverged",
            "E_tot": float(metrics["E_tot"]),
            "t_tot": float(metrics["t_tot"]),
            "instability": float(metrics["instability"]),
            "holes_drilled": float(task.holes_drilled),
            "safety_stop": 1.0,
            "operator_seed": env.operator_seed,
        }
        observation = np.zeros(env.observation_space.shape, dtype=np.float32)
        return observation, -float(cost), True, False, info


@dataclass(frozen=True)
class EnvFactory:
    """Makes one wrapped env (picklable, for ``SubprocVecEnv``'s worker processes)."""

    env_kwargs: dict = field(default_factory=dict)
    residual: ResidualSpec | None = None
    monitor_file: str | None = None
    monitor_append: bool = False
    """Append to the monitor file (a resumed run) rather than start it anew with its header."""

    def __call__(self) -> gym.Env:
        from stable_baselines3.common.monitor import Monitor

        env = EpisodeMetrics(gym.make(ENV_ID, **self.env_kwargs))
        if self.residual is not None:
            env = ResidualAction(env, self.residual)
        return Monitor(
            env,
            filename=self.monitor_file,
            info_keywords=EPISODE_METRICS,
            override_existing=not self.monitor_append,
        )


def training_env_kwargs(env_kwargs: dict) -> dict:
    """The training envs' keywords: the user's, with operators from the training population."""
    return {**env_kwargs, "population": "training"}


def validation_env_kwargs(env_kwargs: dict) -> dict:
    """The validation env's keywords: the user's, with operators drawn from the validation range
    (a fixed ``operator`` for training does not carry over: validation is on other people)."""
    return {**env_kwargs, "operator": None, "population": "validation"}


def check_training_operator(env_kwargs: dict) -> None:
    """Training never meets validation or held-out people: refuse keywords that would."""
    population = env_kwargs.get("population", "training")
    if population != "training":
        raise ValueError(
            f"env keyword population={population!r}: a learner trains on the training population only "
            "(validation and held-out people are for judging it)"
        )
    operator = env_kwargs.get("operator")
    if isinstance(operator, int) and not isinstance(operator, bool) and operator >= VALIDATION_SEED_START:
        raise ValueError(
            f"env keyword operator={operator}: seeds from {VALIDATION_SEED_START} on are validation and "
            "held-out people, never trained on"
        )


VEC_ENVS = ("DummyVecEnv", "SubprocVecEnv", "OverlappedVecEnv")
"""The vector envs a run may step its envs in: all in this process, all in workers, or the first
here and the rest in workers (``drill_env.rl.vec_env``); the same envs and seed give the same
episodes in each (SubprocVecEnv's rewards are float64, the others' float32)."""


def vec_env_kind(choice: str, n_envs: int) -> str:
    """The vector env of ``--vec-env`` (auto: overlapped for two envs or more, in-process for one)."""
    kinds = {"dummy": "DummyVecEnv", "subproc": "SubprocVecEnv", "overlapped": "OverlappedVecEnv"}
    if choice == "auto":
        return "OverlappedVecEnv" if n_envs > 1 else "DummyVecEnv"
    if choice not in kinds:
        raise ValueError(f"unknown vector env {choice!r}; one of auto, {', '.join(kinds)}")
    if choice == "overlapped" and n_envs < 2:
        raise ValueError(f"--vec-env overlapped needs 2 envs or more, got --n-envs {n_envs}")
    return kinds[choice]


def make_vec_env(
    factory_kwargs: dict,
    residual: ResidualSpec | None,
    n_envs: int,
    vec_env: str,
    monitor_dir: Path | None,
    prefix: str,
    monitor_append: bool = False,
) -> VecEnv:
    """``n_envs`` wrapped envs in the vector env named ``vec_env`` (one of :data:`VEC_ENVS`)."""
    if vec_env not in VEC_ENVS:
        raise ValueError(f"unknown vector env {vec_env!r}; one of {', '.join(VEC_ENVS)}")
    factories = [
        EnvFactory(
            env_kwargs=factory_kwargs,
            residual=residual,
            monitor_file=None if monitor_dir is None else str(monitor_dir / f"{prefix}_{rank}"),
            monitor_append=monitor_append,
        )
        for rank in range(n_envs)
    ]
    if vec_env == "SubprocVecEnv":
        return SubprocVecEnv(factories)
    if vec_env == "OverlappedVecEnv":
        return OverlappedVecEnv(factories)
    return DummyVecEnv(factories)
