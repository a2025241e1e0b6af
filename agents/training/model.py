"""A training run's model, new or from its checkpoint, on its envs, and the callbacks beside it.

What ``agents.train`` builds between reading its arguments and calling ``learn``: the
algorithm with the run's hyperparameters and record (or the checkpoint with its statistics), its
logger, and the checkpoints, training metrics and validation (with the paper's schedule on the
same validation people, and a resumed run's record so far).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import VecEnv

from agents.training.build import build_envs, make_logger, record, validation_reference
from agents.training.callbacks import Checkpoints, TrainingMetrics, Validation
from agents.training.config import algorithm_kwargs, algorithms
from agents.training.resume import load_checkpoint


def make_model(
    args: argparse.Namespace, run: dict, resume_from: tuple[int, Path] | None
) -> tuple[BaseAlgorithm, VecEnv, VecEnv]:
    """The model on its training env, new or from the checkpoint, its logger set; and the
    validation env. A resumed run's envs and sampling are seeded with ``seed + steps``: it meets
    new people, reproducibly."""
    start_steps = resume_from[0] if resume_from is not None else 0
    seed = args.seed + start_steps
    train_env, eval_env = build_envs(run, args.out, seed, append_monitor=resume_from is not None)
    algorithm = algorithms()[args.algo]
    if resume_from is None:
        model = algorithm(
            run["hyperparams"].get("policy", "MlpPolicy"),
            train_env,
            seed=args.seed,
            device="cpu",
            verbose=args.verbose,
            **algorithm_kwargs(run["hyperparams"]),
        )
        model.drill_env_run = record(run["env_kwargs"], run["residual"])
        csv_name = "progress.csv"
    else:
        model = load_checkpoint(algorithm, resume_from, train_env)
        model.set_random_seed(seed)
        csv_name = f"progress_resumed_{start_steps}.csv"
        print(f"resuming {args.out} from its checkpoint at {start_steps} steps, to {run['timesteps']}")
    model.set_logger(make_logger(args.out, args.verbose, csv_name))
    return model, train_env, eval_env


def make_callbacks(
    args: argparse.Namespace, run: dict, eval_env: VecEnv, start_steps: int, extra: tuple[BaseCallback, ...]
) -> tuple[Checkpoints, CallbackList]:
    """The checkpoints (also returned alone: an interrupt saves one), the training metrics, the
    validation with its reference and, resumed, its record so far."""
    out: Path = args.out
    checkpoints = Checkpoints(out / "checkpoints", args.checkpoint_freq)
    callbacks = [TrainingMetrics(), checkpoints, *extra]
    if args.eval_freq > 0:
        validation_reference(run, out, args.eval_episodes)
        validation = Validation.of_run(eval_env, out, args.eval_episodes, args.eval_freq, args.verbose)
        if start_steps > 0:
            validation.restore(out / "evaluations.npz", start_steps)
        callbacks.append(validation)
    return checkpoints, CallbackList(callbacks)
