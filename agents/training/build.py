"""A training run's parts, made from its arguments: the resolved configuration (hyperparameters,
steps, envs, env keywords, residual spec) checked before anything heavy is built, the vector envs,
the logger, the record a saved model carries, and the paper's schedule on the validation people.
Shared by ``agents.train`` and ``agents.training.search``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

import drill_env
from agents.policies.paper import PaperSchedule
from agents.policies.residual import ResidualSpec, residual_base
from agents.training.config import UsageError, load_hyperparams, normalize_kwargs, parse_env_kwargs
from agents.training.envs import (
    VALIDATION_RESET_SEED,
    EnvFactory,
    check_training_operator,
    make_vec_env,
    training_env_kwargs,
    validation_env_kwargs,
    vec_env_kind,
)
from drill_env.errors import BadValueError

if TYPE_CHECKING:
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import VecEnv

RECORD_KEYWORDS = ("policy_hz", "control_mass")
"""Env keywords a saved model records for ``load_policy``: what they change is what its actions
mean (the action's shape, the step a ramp is counted in)."""


def resolve(args: argparse.Namespace) -> dict:
    """Everything a run is built from, checked: hyperparameters, steps, envs, env keywords,
    residual spec. Bad input raises :class:`UsageError` before anything heavy is made."""

    hyperparams = load_hyperparams(args.algo, args.hyperparams)
    env_kwargs = parse_env_kwargs(args.env_kwargs)
    try:
        check_training_operator(env_kwargs)
    except ValueError as error:
        raise UsageError(str(error)) from error
    timesteps = args.timesteps or int(hyperparams.get("n_timesteps", 1_000_000))
    n_envs = args.n_envs or int(hyperparams.get("n_envs", 1))
    try:
        vec_env = vec_env_kind(args.vec_env, n_envs)
    except ValueError as error:
        raise UsageError(str(error)) from error
    residual = None
    if args.residual:
        try:
            residual = ResidualSpec(
                damping_factor=args.residual_factor,
                mass_factor=args.residual_mass_factor,
                policy_hz=float(env_kwargs.get("policy_hz", 10.0)),
                control_mass=bool(env_kwargs.get("control_mass", False)),
                base=None if args.residual_base is None else _residual_base(args.residual_base),
                floor_phases=tuple(args.residual_floor_phases),
                speed_shield=args.residual_speed_shield,
                hold_phases=tuple(args.residual_hold_phases),
            )
        except BadValueError as error:
            raise UsageError(f"the residual action: {error}") from error
    elif args.residual_base is not None:
        raise UsageError("--residual-base needs --residual")
    elif args.residual_floor_phases:
        raise UsageError("--residual-floor-phases needs --residual")
    elif args.residual_speed_shield:
        raise UsageError("--residual-speed-shield needs --residual")
    elif args.residual_hold_phases:
        raise UsageError("--residual-hold-phases needs --residual")
    check_env_kwargs(env_kwargs, residual)
    return {
        "hyperparams": hyperparams,
        "env_kwargs": env_kwargs,
        "timesteps": timesteps,
        "n_envs": n_envs,
        "vec_env": vec_env,
        "residual": residual,
    }


def _residual_base(path: Path) -> dict:
    try:
        return residual_base(path)
    except ValueError as error:
        raise UsageError(f"--residual-base: {error}") from error


def check_env_kwargs(env_kwargs: dict, residual: ResidualSpec | None) -> None:
    """Make one env (and its residual wrapper) here, so that a bad value is one line, not a
    worker process's traceback; it also compiles the simulation's kernels once for the workers."""

    try:
        env = EnvFactory(training_env_kwargs(env_kwargs), residual)()
    except (TypeError, ValueError) as error:
        raise UsageError(f"--env-kwargs: {error}") from error
    env.close()


def record(env_kwargs: dict, residual: ResidualSpec | None) -> dict:
    """What a saved model carries for ``load_policy`` (see ``agents/__init__.py``)."""
    kept = {key: env_kwargs[key] for key in RECORD_KEYWORDS if key in env_kwargs}
    return {"env_kwargs": kept, "residual": None if residual is None else residual.to_dict()}


def write_config(out: Path, args: argparse.Namespace, run: dict) -> None:
    """``config.yml``: what the run was built from, resolved (the zoo's file of the same name)."""

    config = {
        "algo": args.algo,
        "env_id": drill_env.ENV_ID,
        "timesteps": run["timesteps"],
        "n_envs": run["n_envs"],
        "vec_env": run["vec_env"],
        # n_timesteps and n_envs are only defaults of the flags: what was used is above.
        "hyperparams": {k: v for k, v in run["hyperparams"].items() if k not in ("n_timesteps", "n_envs")},
        "env_kwargs": run["env_kwargs"],
        "residual": None if run["residual"] is None else run["residual"].to_dict(),
    }
    (out / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))


def build_envs(run: dict, out: Path, seed: int, append_monitor: bool) -> tuple[VecEnv, VecEnv]:
    """The training vector env (with ``VecNormalize`` unless off) and the validation one."""
    from stable_baselines3.common.vec_env import VecNormalize

    monitor = out / "monitor"
    monitor.mkdir(parents=True, exist_ok=True)
    train_env = make_vec_env(
        training_env_kwargs(run["env_kwargs"]),
        run["residual"],
        run["n_envs"],
        run["vec_env"],
        monitor,
        "train",
        monitor_append=append_monitor,
    )
    train_env.seed(seed)
    eval_env = make_vec_env(
        validation_env_kwargs(run["env_kwargs"]), run["residual"], 1, "DummyVecEnv", None, "validation"
    )
    normalize = normalize_kwargs(run["hyperparams"])
    if normalize is not None:
        train_env = VecNormalize(train_env, **normalize)
        eval_env = VecNormalize(
            eval_env, training=False, norm_obs=normalize.get("norm_obs", True), norm_reward=False
        )
    return train_env, eval_env


def validation_reference(run: dict, out: Path, n_episodes: int) -> dict:
    """The paper's schedule on the validation people every evaluation meets (the same reset seed,
    the same env): the line a learning curve has to cross. A residual on a tuned schedule
    (``--residual-base``) also has that schedule's figures under ``base``: what the learner starts
    from, the line its own saving is measured from. Kept in ``validation_reference.yml``."""
    path = out / "validation_reference.yml"
    reference = yaml.safe_load(path.read_text()) if path.is_file() else None
    residual = run.get("residual")  # the zoo's run has none: its wrapper is the zoo's own
    wants_base = residual is not None and residual.base is not None
    if reference is not None and (not wants_base or "base" in reference):
        return reference
    control_mass = bool(run["env_kwargs"].get("control_mass", False))
    policy_hz = float(run["env_kwargs"].get("policy_hz", 10.0))
    if reference is None:
        reference = _reference_figures(
            run, n_episodes, lambda: PaperSchedule(policy_hz=policy_hz, control_mass=control_mass)
        )
    if wants_base:
        base = _reference_figures(run, n_episodes, residual.base_schedule)
        reference["base"] = {**base, "source": residual.base["source"]}
    path.write_text(yaml.safe_dump(reference, sort_keys=False))
    return reference


def _reference_figures(run: dict, n_episodes: int, make_policy) -> dict:
    """A schedule's mean figures on the evaluations' validation episodes (a fresh policy each)."""
    import numpy as np

    env = EnvFactory(validation_env_kwargs(run["env_kwargs"]))()
    rows = []
    for episode in range(n_episodes):
        observation, _ = env.reset(seed=VALIDATION_RESET_SEED if episode == 0 else None)
        policy, state, total = make_policy(), None, 0.0
        while True:
            action, state = policy.predict(observation, state)
            observation, reward, terminated, truncated, info = env.step(action)
            total += reward
            if terminated or truncated:
                break
        rows.append(
            {
                "return": total,
                "E_tot": info["E_tot"],
                "safety_stop": info["safety_stop"],
                "holes_drilled": info["holes_drilled"],
                "operator_seed": info["operator_seed"],
            }
        )
    env.close()
    reference = {
        key: float(np.mean([row[key] for row in rows]))
        for key in ("return", "E_tot", "safety_stop", "holes_drilled")
    }
    reference["operators"] = [int(row["operator_seed"]) for row in rows]
    return reference


def make_logger(out: Path, verbose: int, csv_name: str) -> Logger:
    """SB3's logger: stdout (verbose), ``progress*.csv`` and TensorBoard in ``tensorboard/``."""
    from stable_baselines3.common.logger import (
        CSVOutputFormat,
        HumanOutputFormat,
        Logger,
        TensorBoardOutputFormat,
    )

    formats = [CSVOutputFormat(str(out / csv_name)), TensorBoardOutputFormat(str(out / "tensorboard"))]
    if verbose >= 1:
        formats.insert(0, HumanOutputFormat(sys.stdout))
    return Logger(folder=str(out), output_formats=formats)
