"""Search the learner's hyperparameters with Optuna, as rl-baselines3-zoo's ``--optimize`` does.

    python -m agents.train --algo ppo --optimize --n-trials 20 --timesteps 200000
                           [--storage URL] [--study-name NAME] [--sampler tpe] [--pruner median]

Each trial trains a model with hyperparameters sampled from the spaces below (on top of the
defaults and ``--hyperparams``), for ``--timesteps`` steps, evaluating it every ``--eval-freq``
steps on the validation people; the value is the last evaluation's mean return, and a trial whose
evaluations fall below the median of earlier trials at the same step is pruned. The held-out
people are never met here.

The study lives where ``tuning`` keeps its studies (``agents.optuna_backend``): a journal file in
``--out`` by default; any Optuna URL (PostgreSQL) to spread the search over several machines, each
running the same command with the same ``--storage`` and ``--study-name``. A worker killed
mid-trial leaves its trial to be failed and run again, by heartbeat (RDB) or by process id
(journal). ``--out`` gets ``trials/<number>/`` (each trial's run folder), ``trials.csv``,
``best_hyperparams.yml`` (a ``--hyperparams`` file for the best trial) and the run's
``command.txt``/``args.yml``/``run.yml``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import optuna
import yaml

from agents.optuna_backend import (
    StorageError,
    claim,
    describe,
    make_pruner,
    make_sampler,
    open_storage,
    point_drawn,
    recover_dead_trials,
)
from agents.training.build import build_envs, make_logger, record, resolve
from agents.training.callbacks import Validation
from agents.training.config import UsageError, algorithm_kwargs, algorithms, check_hyperparams
from agents.training.envs import VALIDATION_RESET_SEED
from drill_env.runinfo import write_run_info

NET_ARCHS = {"small": [64, 64], "medium": [256, 256]}


def sample_ppo(trial: optuna.Trial, n_envs: int, timesteps: int) -> dict:
    """PPO's space (after the zoo's ``sample_ppo_params``); a rollout is never longer than the
    trial, and a minibatch never larger than a rollout."""
    n_steps_choices = [n for n in (256, 512, 1024, 2048) if n * n_envs <= max(timesteps, 256 * n_envs)]
    n_steps = trial.suggest_categorical("n_steps", n_steps_choices)
    batch_size = trial.suggest_categorical("batch_size", [64, 128, 256])
    net_arch = trial.suggest_categorical("net_arch", list(NET_ARCHS))
    return {
        "n_steps": n_steps,
        "batch_size": min(batch_size, n_steps * n_envs),
        "learning_rate": trial.suggest_float("learning_rate", 1e-5, 1e-3, log=True),
        "gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "gae_lambda": trial.suggest_categorical("gae_lambda", [0.9, 0.95, 0.98]),
        "ent_coef": trial.suggest_float("ent_coef", 1e-8, 1e-2, log=True),
        "clip_range": trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3]),
        "n_epochs": trial.suggest_categorical("n_epochs", [5, 10, 20]),
        "max_grad_norm": trial.suggest_categorical("max_grad_norm", [0.5, 1.0, 2.0]),
        "policy_kwargs": {
            "net_arch": {"pi": NET_ARCHS[net_arch], "vf": NET_ARCHS[net_arch]},
            "activation_fn": "tanh",
            "log_std_init": trial.suggest_float("log_std_init", -2.0, 0.0),
        },
    }


def sample_sac(trial: optuna.Trial, n_envs: int, timesteps: int) -> dict:
    """SAC's space (after the zoo's ``sample_sac_params``); learning starts within the trial's
    first half, one gradient step per env step collected."""
    train_freq = trial.suggest_categorical("train_freq", [1, 4, 8, 16])
    learning_starts = trial.suggest_categorical("learning_starts", [0, 1000, 5000])
    net_arch = trial.suggest_categorical("net_arch", list(NET_ARCHS))
    return {
        "learning_rate": trial.suggest_float("learning_rate", 1e-5, 1e-3, log=True),
        "batch_size": trial.suggest_categorical("batch_size", [64, 128, 256, 512]),
        "buffer_size": trial.suggest_categorical("buffer_size", [100_000, 300_000, 1_000_000]),
        "learning_starts": min(learning_starts, timesteps // 2),
        "train_freq": train_freq,
        "gradient_steps": train_freq,
        "tau": trial.suggest_categorical("tau", [0.001, 0.005, 0.01, 0.02]),
        "gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "policy_kwargs": {"net_arch": NET_ARCHS[net_arch]},
    }


SAMPLERS = {"ppo": sample_ppo, "sac": sample_sac}


class TrialValidation(Validation):
    """Validation that reports each evaluation to the trial and stops a trial Optuna prunes."""

    def __init__(self, trial: optuna.Trial, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.trial = trial
        self.pruned = False

    def _on_step(self) -> bool:
        before = self.evaluations_done
        continue_training = super()._on_step()
        if self.evaluations_done > before:
            self.trial.report(self.last_mean_reward, self.evaluations_done)
            if self.trial.should_prune():
                self.pruned = True
                return False
        return continue_training


class Objective:
    """One trial: sample, train ``--timesteps`` steps in the trial's folder, score on validation."""

    def __init__(self, args: argparse.Namespace, run: dict) -> None:
        self.args = args
        self.run = run

    def __call__(self, trial: optuna.Trial) -> float:

        claim(trial)
        args, run = self.args, self.run
        sampled = SAMPLERS[args.algo](trial, run["n_envs"], run["timesteps"])
        hyperparams = {**run["hyperparams"], **sampled}
        check_hyperparams(args.algo, hyperparams, Path("the search space"))
        trial.set_user_attr("hyperparams", hyperparams)
        point_drawn(trial)
        folder = args.out / "trials" / f"{trial.number:04d}"
        folder.mkdir(parents=True, exist_ok=True)
        trial_run = {**run, "hyperparams": hyperparams}
        train_env, eval_env = build_envs(trial_run, folder, args.seed + trial.number, append_monitor=False)
        model = algorithms()[args.algo](
            hyperparams.get("policy", "MlpPolicy"),
            train_env,
            seed=args.seed + trial.number,
            device="cpu",
            verbose=0,
            **algorithm_kwargs(hyperparams),
        )
        model.drill_env_run = record(run["env_kwargs"], run["residual"])
        model.set_logger(make_logger(folder, 0, "progress.csv"))
        # At least one evaluation, at the trial's end if --eval-freq is longer than the trial.
        eval_freq = min(args.eval_freq, run["timesteps"]) if args.eval_freq > 0 else run["timesteps"]
        validation = TrialValidation(
            trial,
            eval_env,
            VALIDATION_RESET_SEED,
            folder / "best",
            folder,
            n_eval_episodes=args.eval_episodes,
            every=eval_freq,
            deterministic=True,
            verbose=0,
            warn=False,
        )
        try:
            model.learn(run["timesteps"], callback=validation, progress_bar=False)
        finally:
            train_env.close()
            eval_env.close()
        if validation.pruned:
            raise optuna.TrialPruned()
        metrics = validation.evaluations_metrics
        trial.set_user_attr("E_tot", float(sum(metrics["E_tot"][-1]) / len(metrics["E_tot"][-1])))
        trial.set_user_attr("safety_stops", float(sum(metrics["safety_stop"][-1])))
        return float(validation.last_mean_reward)


def search(args: argparse.Namespace, argv: list[str]) -> int:
    """Add ``--n-trials`` trials to the study; write the study's tables into ``--out``."""

    run = resolve(args)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    write_run_info(out, "agents.train", args, argv)
    try:
        storage = open_storage(args.storage, out)
    except StorageError as error:
        raise UsageError(str(error)) from error
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    evaluations = max(run["timesteps"] // args.eval_freq, 1) if args.eval_freq > 0 else 1
    study = optuna.create_study(
        storage=storage,
        study_name=args.study_name,
        direction="maximize",
        sampler=make_sampler(args.sampler, args.seed, startup_trials=5),
        pruner=make_pruner(args.pruner, warmup_steps=max(evaluations // 3, 1)),
        load_if_exists=True,
    )
    recover_dead_trials(study)
    # A trial that diverges numerically (NaN losses) is failed and the search goes on, as in the zoo.
    study.optimize(Objective(args, run), n_trials=args.n_trials, catch=(ValueError, FloatingPointError))
    write_study_tables(study, out)
    print(
        f"study {args.study_name!r} in {describe(args.storage, out)}: {len(study.trials)} trials; "
        f"tables in {out}"
    )
    return 0


def write_study_tables(study: optuna.Study, out: Path) -> None:
    """``trials.csv`` and, once a trial completed, ``best_hyperparams.yml``."""
    frame = study.trials_dataframe(attrs=("number", "state", "value", "params", "user_attrs", "duration"))
    if "user_attrs_hyperparams" in frame:
        frame = frame.drop(columns="user_attrs_hyperparams")
    frame.to_csv(out / "trials.csv", index=False)
    try:
        best = study.best_trial
    except ValueError:
        return
    header = (
        f"# Best trial {best.number} of study {study.study_name!r}: mean validation return "
        f"{best.value:.3f}. Use with --hyperparams.\n"
    )
    (out / "best_hyperparams.yml").write_text(
        header + yaml.safe_dump(best.user_attrs["hyperparams"], sort_keys=False)
    )
