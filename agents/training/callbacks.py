"""What runs beside the learner: validation with the best model kept, the training episodes'
metrics in the logs, and checkpoints a killed run resumes from.

:class:`Validation` is stable-baselines3's ``EvalCallback`` on the validation people, restarted at
the same reset seed before every evaluation (the same people every time), with the paper's metrics
(``E_tot``, holes, stops) logged and kept in ``evaluations.npz`` beside the returns, and the
``VecNormalize`` statistics saved with the best model (as rl-baselines3-zoo's
``SaveVecNormalizeCallback`` does). :class:`Checkpoints` saves the model, its normalisation and
(SAC) its replay buffer every ``every`` steps and on demand, named as SB3's ``CheckpointCallback``
names them.
"""

from __future__ import annotations

import re
from collections import deque
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

from agents.training.envs import EPISODE_METRICS, VALIDATION_RESET_SEED

VALIDATION_METRICS = ("E_tot", "t_tot", "instability", "holes_drilled", "safety_stop")
"""Per-episode metrics of every evaluation, kept in ``evaluations.npz`` (one array each)."""

CHECKPOINT_PREFIX = "rl_model"
_CHECKPOINT = re.compile(rf"^{CHECKPOINT_PREFIX}_(\d+)_steps\.zip$")


class SaveVecNormalize(BaseCallback):
    """Save the training env's ``VecNormalize`` statistics beside the new best model: the best
    model acts on observations normalised as they were when it was saved."""

    def __init__(self, folder: Path) -> None:
        super().__init__()
        self.folder = Path(folder)

    def _on_step(self) -> bool:
        normalizer = self.model.get_vec_normalize_env()
        if normalizer is not None:
            normalizer.save(str(self.folder / "vecnormalize.pkl"))
        return True


class Validation(EvalCallback):
    """``EvalCallback`` on the validation env, the same people at every evaluation (see the module
    docstring), every ``every`` training steps counted from the run's start (not from the
    callback's: a resumed run evaluates at the same steps as one that was never stopped)."""

    def __init__(
        self, eval_env, reset_seed: int, best_folder: Path, log_folder: Path, every: int, **kwargs
    ) -> None:
        super().__init__(
            eval_env,
            best_model_save_path=str(best_folder),
            log_path=str(log_folder),
            callback_on_new_best=SaveVecNormalize(best_folder),
            eval_freq=1,  # asked at every step; _on_step lets through the steps that are due
            **kwargs,
        )
        self.every = int(every)
        self._next = self.every
        self.evaluations_done = 0
        self.reset_seed = reset_seed
        self.evaluations_metrics: dict[str, list[list[float]]] = {name: [] for name in VALIDATION_METRICS}
        self._episode_metrics: dict[str, list[float]] = {name: [] for name in VALIDATION_METRICS}

    @classmethod
    def of_run(cls, eval_env, folder: Path, n_eval_episodes: int, every: int, verbose: int) -> Validation:
        """The run's validation: deterministic episodes on the validation people from
        ``VALIDATION_RESET_SEED``, the best model in ``folder/best``, the record in ``folder``."""
        return cls(
            eval_env,
            VALIDATION_RESET_SEED,
            folder / "best",
            folder,
            n_eval_episodes=n_eval_episodes,
            every=every,
            deterministic=True,
            verbose=verbose,
            warn=False,
        )

    def restore(self, path: Path, up_to_step: int) -> None:
        """Continue a killed run's record: its evaluations up to the checkpoint resumed from, and
        the best score of all it made (the best model on disk is the one that scored it)."""
        if not path.is_file():
            return
        record = np.load(path)
        keep = record["timesteps"] <= up_to_step
        self.evaluations_timesteps = [int(t) for t in record["timesteps"][keep]]
        self.evaluations_results = [list(r) for r in record["results"][keep]]
        self.evaluations_length = [list(n) for n in record["ep_lengths"][keep]]
        for name in VALIDATION_METRICS:
            if name in record:
                self.evaluations_metrics[name] = [list(v) for v in record[name][keep]]
        if len(record["results"]):
            self.best_mean_reward = float(np.max(np.mean(record["results"], axis=1)))

    def _log_success_callback(self, locals_: dict, globals_: dict) -> None:
        super()._log_success_callback(locals_, globals_)
        info = locals_["info"]
        if locals_["done"] and "episode" in info:
            for name in VALIDATION_METRICS:
                value = float(info[name])
                self._episode_metrics[name].append(value)
                self.logger.record_mean(f"eval/{name}", value)

    def _on_training_start(self) -> None:
        self._next = (self.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        if self.num_timesteps < self._next:
            return True
        self._next = (self.num_timesteps // self.every + 1) * self.every
        self.evaluations_done += 1
        self.eval_env.seed(self.reset_seed)
        self._episode_metrics = {name: [] for name in VALIDATION_METRICS}
        continue_training = super()._on_step()
        for name in VALIDATION_METRICS:
            self.evaluations_metrics[name].append(self._episode_metrics[name])
        if self.log_path is not None:
            np.savez(
                self.log_path,
                timesteps=self.evaluations_timesteps,
                results=self.evaluations_results,
                ep_lengths=self.evaluations_length,
                **self.evaluations_metrics,
            )
        return continue_training


class TrainingMetrics(BaseCallback):
    """The training episodes' ``E_tot``, holes, stops and time, averaged over the last 100, in
    the logs beside SB3's ``rollout/ep_rew_mean``."""

    def __init__(self, window: int = 100) -> None:
        super().__init__()
        self.recent = {name: deque(maxlen=window) for name in EPISODE_METRICS if name != "operator_seed"}

    def _on_step(self) -> bool:
        ended = False
        for info in self.locals.get("infos", ()):
            if "episode" in info:
                ended = True
                for name, values in self.recent.items():
                    values.append(float(info[name]))
        if ended:
            for name, values in self.recent.items():
                self.logger.record(f"rollout/{name}", float(np.mean(values)))
        return True


class Checkpoints(BaseCallback):
    """The model, its ``VecNormalize`` and (off-policy) its replay buffer every ``every`` steps and
    at :meth:`save`, in ``folder`` as ``rl_model_<steps>_steps.zip`` and its companions. The
    statistics and the buffer are written before the model, so that a checkpoint whose model file
    exists has them; only the newest replay buffer is kept (it is large)."""

    def __init__(self, folder: Path, every: int) -> None:
        super().__init__()
        self.folder = Path(folder)
        self.every = int(every)
        self._next = self.every

    def _on_training_start(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        self._next = (self.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self.save()
            self._next = (self.num_timesteps // self.every + 1) * self.every
        return True

    def save(self) -> Path:
        steps = self.model.num_timesteps
        normalizer = self.model.get_vec_normalize_env()
        if normalizer is not None:
            normalizer.save(str(checkpoint_companion(self.folder, "vecnormalize", steps)))
        if getattr(self.model, "replay_buffer", None) is not None:
            buffer = checkpoint_companion(self.folder, "replay_buffer", steps)
            self.model.save_replay_buffer(buffer)
            for old in self.folder.glob(f"{CHECKPOINT_PREFIX}_replay_buffer_*_steps.pkl"):
                if old != buffer:
                    old.unlink()
        path = self.folder / f"{CHECKPOINT_PREFIX}_{steps}_steps.zip"
        self.model.save(path)
        return path


def checkpoint_companion(folder: Path, kind: str, steps: int) -> Path:
    """Where a checkpoint's ``vecnormalize`` or ``replay_buffer`` file is (SB3's naming)."""
    return Path(folder) / f"{CHECKPOINT_PREFIX}_{kind}_{steps}_steps.pkl"


def checkpoints_newest_first(folder: Path) -> list[tuple[int, Path]]:
    """The checkpoints in ``folder`` as (steps, model file), the newest first."""
    found = []
    for path in Path(folder).glob(f"{CHECKPOINT_PREFIX}_*_steps.zip"):
        match = _CHECKPOINT.match(path.name)
        if match:
            found.append((int(match.group(1)), path))
    return sorted(found, reverse=True)
