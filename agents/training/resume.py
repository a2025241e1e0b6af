"""Resuming a killed training run: its newest complete checkpoint, with the step count, the
normalisation statistics and (off-policy) the replay buffer, under the run's recorded arguments.

rl-baselines3-zoo continues from a model (``--trained-agent``) as a new run; a resumed run here
goes on as the same run (``docs/learning.md`` says what differs, measured).
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

import drill_env
from agents.training.callbacks import checkpoint_companion, checkpoints_newest_first
from agents.training.config import UsageError, read_yaml_mapping

RESUMABLE_FLAGS = (
    "--resume",
    "--out",
    "--timesteps",
    "--progress-bar",
    "--no-progress-bar",
    "--verbose",
    "--torch-threads",
    "--held-out",
    "--compare",
)
"""What ``--resume`` may be given besides the run's recorded arguments."""


def newest_checkpoint(out: Path, args: argparse.Namespace, argv: list[str]) -> tuple[int, Path]:
    """The newest complete checkpoint of the run in ``out`` (a file cut short by a kill is
    skipped), after taking the run's recorded arguments into ``args`` (but those of
    ``RESUMABLE_FLAGS`` given now)."""

    recorded = out / "args.yml"
    if not recorded.is_file():
        raise UsageError(f"--resume: {out} holds no run (no args.yml)")
    check_same_environment(out)
    given = {token.split("=", 1)[0] for token in argv if token.startswith("--")}
    for name, value in read_yaml_mapping(recorded, "recorded arguments").items():
        flag = f"--{name.replace('_', '-')}"
        if flag in given or f"--no-{name.replace('_', '-')}" in given or name in ("out", "resume"):
            continue
        if hasattr(args, name):
            setattr(args, name, Path(value) if name == "hyperparams" and value is not None else value)
    normalized = (out / "vecnormalize.pkl").exists() or any(
        (out / "checkpoints").glob("*_vecnormalize_*.pkl")
    )
    for steps, path in checkpoints_newest_first(out / "checkpoints"):
        statistics = checkpoint_companion(out / "checkpoints", "vecnormalize", steps)
        if normalized and not statistics.is_file():
            continue
        try:
            with zipfile.ZipFile(path) as archive:
                if archive.testzip() is not None:
                    continue
        except (OSError, zipfile.BadZipFile):
            print(f"skipping the unreadable checkpoint {path}", file=sys.stderr)
            continue
        return steps, path
    raise UsageError(f"--resume: {out / 'checkpoints'} holds no complete checkpoint to resume from")


def load_checkpoint(
    algorithm: type[BaseAlgorithm], checkpoint: tuple[int, Path], train_env: VecEnv
) -> BaseAlgorithm:
    """The model of a checkpoint on ``train_env``, its normalisation statistics and (off-policy)
    replay buffer restored, so that learning goes on where it stopped."""
    steps, path = checkpoint
    folder = path.parent
    statistics = checkpoint_companion(folder, "vecnormalize", steps)
    if isinstance(train_env, VecNormalize) and statistics.is_file():
        train_env = VecNormalize.load(str(statistics), train_env.venv)
        train_env.training = True
    model = algorithm.load(path, env=train_env, device="cpu")
    buffer = checkpoint_companion(folder, "replay_buffer", steps)
    if hasattr(model, "load_replay_buffer") and buffer.is_file():
        model.load_replay_buffer(buffer)
    return model


def check_same_environment(out: Path) -> None:
    """A run goes on only in the environment it started in: v1's person is not v0's, and a model
    half trained on one and half on the other is neither's (a run.yml without ``env_id`` was
    written before v1, so by v0)."""
    info = out / "run.yml"
    if not info.is_file():
        return
    started_in = read_yaml_mapping(info, "run information").get("env_id", drill_env.ENV_ID_V0)
    if started_in != drill_env.ENV_ID:
        raise UsageError(
            f"--resume: the run in {out} was trained in {started_in}, this is {drill_env.ENV_ID}; "
            "start a new run (another --out)"
        )


def check_resume_flags(argv: list[str]) -> None:
    """``--resume`` takes the run's recorded arguments: other flags would silently differ."""
    given = {token.split("=", 1)[0] for token in argv if token.startswith("--")}
    extra = sorted(given.difference(RESUMABLE_FLAGS))
    if extra:
        raise UsageError(
            f"--resume continues a run with its recorded arguments (args.yml); {', '.join(extra)} cannot "
            f"change them (allowed: {', '.join(RESUMABLE_FLAGS)})"
        )
