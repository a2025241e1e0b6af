"""What a training run leaves in its folder besides the logs: its record (command, arguments,
configuration), the final model with its normalisation, the timing of each segment, and the
best model on held-out people beside the paper's schedule."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import yaml
from stable_baselines3.common.base_class import BaseAlgorithm

from agents.training.build import write_config
from agents.training.comparison import compare_on_held_out
from agents.training.config import read_yaml_mapping
from drill_env.runinfo import write_run_info


def record_run(
    out: Path, command: str, args: argparse.Namespace, argv: list[str], run: dict, resumed: bool
) -> None:
    """The run's record: ``command.txt``, ``args.yml``, ``run.yml`` and ``config.yml`` for a new
    run; for a resumed one ``config.yml`` and ``args.yml``'s steps again (``--timesteps`` may
    extend the run)."""

    if resumed:
        recorded = read_yaml_mapping(out / "args.yml", "recorded arguments")
        (out / "args.yml").write_text(
            yaml.safe_dump({**recorded, "timesteps": args.timesteps}, sort_keys=True)
        )
    else:
        out.mkdir(parents=True, exist_ok=True)
        write_run_info(out, command, args, argv)
    write_config(out, args, run)


def save_final(model: BaseAlgorithm, out: Path) -> None:
    """``model.zip`` and ``vecnormalize.pkl`` beside it (what ``load_policy`` reads)."""
    model.save(out / "model.zip")
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        normalizer.save(str(out / "vecnormalize.pkl"))


def report_timing(out: Path, steps: int, start_steps: int, elapsed: float) -> None:
    """Print and append to ``timing.yml`` this segment's steps per second (one entry per resume)."""
    timing = {"from_step": start_steps, "steps": steps, "seconds": round(elapsed, 1)}
    timing["steps_per_second"] = round(steps / elapsed, 1)
    with open(out / "timing.yml", "a") as handle:
        handle.write(yaml.safe_dump([timing], sort_keys=False))
    print(f"trained {steps} steps in {elapsed:.0f} s ({timing['steps_per_second']} steps/s); model in {out}")


TRAINING_ONLY_ENV_KWARGS = ("operator", "population", "safety_limits")
"""Env keywords of a run that its held-out comparison leaves out: who the learner meets, and the
stricter limits it may train under (``safety_limits``, a margin below the real ones); held out,
every policy is judged under the same, real limits."""


def final_comparison(args: argparse.Namespace, run: dict, out: Path) -> None:
    """The best model (or the final one without evaluations) on held-out people, beside the
    paper's schedule and ``--compare``'s policies: ``held_out.md``."""

    best = out / "best" / "best_model.zip"
    model_file = best if best.is_file() else out / "model.zip"
    specs = {"learned": f"{args.algo}:{model_file}"}
    for spec in args.compare:
        specs[spec.split(":", 1)[0]] = spec
    common = {key: value for key, value in run["env_kwargs"].items() if key not in TRAINING_ONLY_ENV_KWARGS}
    table = compare_on_held_out(specs, common, args.held_out, out, jobs=min(2, os.cpu_count() or 1))
    print(table)
