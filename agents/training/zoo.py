"""The project's parts as rl-baselines3-zoo takes them by name, so that the zoo's own command line
trains, searches and plays the residual damping policy:

    python -m rl_zoo3.train --algo ppo --env drill_env/CurvedSurfaceDrilling-v2 --gym-packages drill_env \\
        --conf-file agents/hyperparams/ppo_zoo.yml --eval-freq -1 --num-threads 1 \\
        --env-kwargs control_mass:True policy_hz:10 "reward_weights:{'time': 0.5}"

The hyperparameter file (``agents/hyperparams/ppo_zoo.yml``, keyed by env id) names them:

- ``env_wrapper``: :class:`ResidualAction` (the policy scales the paper's schedule) or, for a policy
  that sets the damping outright, :class:`EpisodeRecord`. Both put the paper's metrics flat in the
  last step's ``info``, end a diverged simulation as a safety stop, and write the training episodes
  with their metrics to ``monitor/train_<rank>.monitor.csv`` in the zoo's run folder, as
  ``python -m agents.train`` does: the zoo's own ``Monitor`` sits inside the wrapper and sees only
  the env's raw ``info``.
- ``callback``: :class:`RunRecord` (what ``agents.load_policy`` reads: ``drill_env_run`` on the
  model, ``vecnormalize.pkl`` beside the final zip; steps per second in ``timing.yml``),
  :class:`TrainingMetrics`, :class:`Checkpoints` (with their ``VecNormalize``, which the zoo's
  ``--save-freq`` leaves out) and :class:`Validation` (the same validation people at every
  evaluation, the best model with its statistics in ``best/``, the paper's schedule on those people
  as the line to beat). The zoo builds callbacks from keywords alone, so these find the run folder,
  the env keywords and the residual spec on the training env, where the wrapper recorded them.

The zoo's own evaluation (``--eval-freq``, on by default) draws new people at every evaluation and
writes ``evaluations.npz`` where :class:`Validation` does: run with ``--eval-freq -1``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from agents.policies.residual import ResidualAction as _ResidualAction
from agents.policies.residual import ResidualSpec
from agents.reporting.learning_curves import plot_learning_curve
from agents.training.build import record, validation_reference
from agents.training.callbacks import Checkpoints as _Checkpoints
from agents.training.callbacks import TrainingMetrics
from agents.training.callbacks import Validation as _Validation
from agents.training.envs import (
    EPISODE_METRICS,
    EpisodeMetrics,
    make_vec_env,
    validation_env_kwargs,
)

__all__ = ["Checkpoints", "EpisodeRecord", "ResidualAction", "RunRecord", "TrainingMetrics", "Validation"]

CONTROL_HZ = 1000.0
"""The admittance loop's rate: the env's ``policy_hz`` is this over its ticks per step."""


def _zoo_monitor(env: gym.Env) -> Monitor | None:
    """The zoo's ``Monitor`` under ``env`` (``make_vec_env`` puts it right under the wrapper)."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, Monitor):
            return env
        env = env.env
    return None


class EpisodeRecord(gym.Wrapper):
    """The env as ``python -m agents.train`` trains on it, for the zoo's ``env_wrapper``: the paper's
    metrics in the last ``info`` (``agents.training.envs.EpisodeMetrics``), the residual action if
    ``residual`` is given, and the episodes with their metrics in ``monitor/train_<rank>`` of the
    run folder when the zoo logs this env (its training envs, not its evaluation or test envs).

    Attributes the callbacks read through the vector env (plain values: they cross to
    ``SubprocVecEnv`` workers): ``env_kwargs`` (the keywords the env was made with),
    ``residual_spec`` (``None`` for the direct action) and ``run_folder`` (``None`` when unlogged).
    """

    def __init__(self, env: gym.Env, residual: ResidualSpec | None = None) -> None:
        zoo_monitor = _zoo_monitor(env)
        spec = env.unwrapped.spec
        self.env_kwargs: dict[str, Any] = dict(spec.kwargs) if spec is not None else {}
        self.residual_spec = residual
        self.run_folder: str | None = None
        inner: gym.Env = EpisodeMetrics(env)
        if residual is not None:
            inner = _ResidualAction(inner, residual)
        if zoo_monitor is not None and zoo_monitor.results_writer is not None:
            zoo_file = Path(zoo_monitor.results_writer.file_handler.name)
            rank = zoo_file.name.split(".")[0]
            self.run_folder = str(zoo_file.parent)
            inner = Monitor(
                inner,
                filename=str(zoo_file.parent / "monitor" / f"train_{rank}"),
                info_keywords=EPISODE_METRICS,
            )
        super().__init__(inner)


class ResidualAction(EpisodeRecord):
    """:class:`EpisodeRecord` with the residual action on the paper's schedule
    (``agents.policies.residual``). ``policy_hz`` and ``control_mass`` are read from the env itself, so that
    the schedule's ramps and the action's shape cannot disagree with it; the factors are the
    wrapper's keywords (``--residual-factor`` and ``--residual-mass-factor`` of ``agents.train``)."""

    def __init__(self, env: gym.Env, damping_factor: float = 2.0, mass_factor: float = 5.0) -> None:
        base = env.unwrapped
        spec = ResidualSpec(
            damping_factor=float(damping_factor),
            mass_factor=float(mass_factor),
            policy_hz=CONTROL_HZ / base.ticks_per_step,
            control_mass=bool(base.control_mass),
        )
        super().__init__(env, spec)


def _recorded(callback: BaseCallback) -> tuple[Path | None, dict, ResidualSpec | None]:
    """The run folder, env keywords and residual spec :class:`EpisodeRecord` keeps on the training
    env; a training env without it is refused (the callbacks need all three)."""
    env = callback.training_env
    try:
        folder, kwargs, residual = (
            env.get_attr(name)[0] for name in ("run_folder", "env_kwargs", "residual_spec")
        )
    except AttributeError as error:
        raise ValueError(
            f"{type(callback).__name__} needs the env wrapped by agents.training.zoo.ResidualAction or "
            "EpisodeRecord (env_wrapper in the hyperparameter file)"
        ) from error
    return (None if folder is None else Path(folder)), kwargs, residual


class RunRecord(BaseCallback):
    """What ``agents.load_policy`` needs of a zoo run, and its speed: ``drill_env_run`` on the model
    (saved in every zip: the env keywords that change what an action means, the residual spec),
    ``vecnormalize.pkl`` beside the zoo's final zip (the zoo puts it one folder down, where
    ``load_policy`` does not look), and this run's steps per second in ``timing.yml``."""

    def __init__(self, verbose: int = 0) -> None:
        super().__init__(verbose)
        self._started: float | None = None
        self._start_steps = 0

    def _init_callback(self) -> None:
        self.folder, env_kwargs, residual = _recorded(self)
        self.model.drill_env_run = record(env_kwargs, residual)

    def _on_training_start(self) -> None:
        self._started = time.monotonic()
        self._start_steps = self.model.num_timesteps

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        if self._started is None or self.folder is None:  # the zoo calls its first callback's end twice
            return
        elapsed = time.monotonic() - self._started
        self._started = None
        normalizer = self.model.get_vec_normalize_env()
        if normalizer is not None:
            normalizer.save(str(self.folder / "vecnormalize.pkl"))
        steps = self.model.num_timesteps - self._start_steps
        timing = {"from_step": self._start_steps, "steps": steps, "seconds": round(elapsed, 1)}
        timing["steps_per_second"] = round(steps / elapsed, 1) if elapsed > 0 else None
        with open(self.folder / "timing.yml", "a") as handle:
            handle.write(yaml.safe_dump([timing], sort_keys=False))


class Checkpoints(_Checkpoints):
    """``agents.training.callbacks.Checkpoints`` in the zoo's run folder, every ``every`` training steps (all
    envs together): ``rl_model_<n>_steps.zip`` beside ``rl_model_vecnormalize_<n>_steps.pkl``, the
    names the zoo's ``enjoy --load-checkpoint`` and ``agents.load_policy`` read."""

    def __init__(self, every: int = 50_000) -> None:
        super().__init__(Path("."), every)
        self.active = False

    def _init_callback(self) -> None:
        folder, _, _ = _recorded(self)
        self.active = folder is not None  # not in the zoo's search trials: their envs are unlogged
        if folder is not None:
            self.folder = folder

    def _on_training_start(self) -> None:
        if self.active:
            super()._on_training_start()

    def _on_step(self) -> bool:
        return super()._on_step() if self.active else True


class Validation(BaseCallback):
    """``agents.training.callbacks.Validation`` for the zoo: every ``every`` training steps,
    ``n_eval_episodes`` episodes on the validation people, the same people each time (the env
    restarted at ``agents.training.envs.VALIDATION_RESET_SEED``), under the training env's keywords
    and residual action; the best model with the statistics it was saved with in ``best/``, every
    evaluation with the paper's metrics in ``evaluations.npz``, and (``reference``) the paper's
    schedule on the same people in ``validation_reference.yml``; at the end ``learning_curve.png``.

    The zoo builds a callback from its keywords only: the validation env is made here, at the start
    of training, from what the training env recorded. In the zoo's hyperparameter search (its
    trials' envs are unlogged) it stands aside: the zoo's trial evaluation prunes and scores."""

    def __init__(
        self, every: int = 50_000, n_eval_episodes: int = 10, reference: bool = True, verbose: int = 1
    ) -> None:
        super().__init__(verbose)
        self.every = int(every)
        self.n_eval_episodes = int(n_eval_episodes)
        self.reference = bool(reference)
        self.validation: _Validation | None = None
        self.folder: Path | None = None

    def _init_callback(self) -> None:
        folder, env_kwargs, residual = _recorded(self)
        if folder is None:
            return
        self.folder = folder
        eval_env: VecEnv = make_vec_env(
            validation_env_kwargs(env_kwargs), residual, 1, "DummyVecEnv", None, "validation"
        )
        normalizer = self.model.get_vec_normalize_env()
        if normalizer is not None:
            eval_env = VecNormalize(eval_env, training=False, norm_obs=normalizer.norm_obs, norm_reward=False)
        if self.reference:
            validation_reference({"env_kwargs": env_kwargs}, folder, self.n_eval_episodes)
        self.validation = _Validation.of_run(eval_env, folder, self.n_eval_episodes, self.every, self.verbose)
        self.validation.init_callback(self.model)

    def _on_training_start(self) -> None:
        if self.validation is None:
            return
        others = [
            callback
            for callback in getattr(self.locals.get("callback"), "callbacks", ())
            if isinstance(callback, EvalCallback)
        ]
        if others:
            raise ValueError(
                "the zoo's own evaluation is on (--eval-freq): it meets new people at every evaluation and "
                "writes evaluations.npz where Validation does; run with --eval-freq -1"
            )
        self.validation.on_training_start(self.locals, self.globals)

    def _on_step(self) -> bool:
        return True if self.validation is None else self.validation.on_step()

    def _on_training_end(self) -> None:
        if self.validation is None:
            return
        self.validation.eval_env.close()
        self.validation = None

        algorithm = type(self.model).__name__
        plot_learning_curve(self.folder, f"{algorithm} on drill_env, rl-baselines3-zoo ({self.folder.name})")
