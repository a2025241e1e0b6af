"""Which model of a training run to use: the best on its validation people that also completes
without a stop for hundreds of validation people in each condition.

    python -m agents.select_model --run results/learned_both [--candidates 3] [--people 1000] [--jobs 2]

A run keeps the model that scored best on its validation people (``best/``), a dozen episodes
every few tens of thousands of steps: enough to rank models, too few to say that one is safe. So
the run's evaluations are ranked by their mean validation return (an evaluation with a stop is
skipped), the checkpoint of each of the best ``--candidates`` is played by the safety check's
people (``agents.evaluation.safety``: 1000 per condition, seeds from 1 100 000), best first, and the
first with no stop is copied to ``RUN/selected/`` (its model, its normalisation statistics and the
run's ``config.yml``, so that ``ppo:RUN/selected/model.zip`` loads as it trained). ``selection.md``
says what each candidate did. Exit code 0 when a model was selected, 1 when none passed.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np

from agents.evaluation.safety import SAFETY_PEOPLE, check_safety
from agents.evaluation.sources import resolve_policies
from agents.training.callbacks import CHECKPOINT_PREFIX, checkpoint_companion
from drill_env.errors import BadValueError
from drill_env.runinfo import write_run_info


def ranked_evaluations(run: Path) -> list[tuple[int, float]]:
    """(steps, mean validation return) of the run's evaluations without a stop, best first."""
    path = run / "evaluations.npz"
    if not path.is_file():
        raise BadValueError(f"{path} not found: --run must be a folder written by python -m agents.train")
    record = np.load(path)
    stops = record["safety_stop"] if "safety_stop" in record else np.zeros_like(record["results"])
    rows = [
        (int(steps), float(np.mean(returns)))
        for steps, returns, stopped in zip(record["timesteps"], record["results"], stops, strict=True)
        if not np.any(np.asarray(stopped) > 0)
    ]
    return sorted(rows, key=lambda row: -row[1])


def checkpoint_of(run: Path, steps: int) -> Path | None:
    model = run / "checkpoints" / f"{CHECKPOINT_PREFIX}_{steps}_steps.zip"
    statistics = checkpoint_companion(run / "checkpoints", "vecnormalize", steps)
    return model if model.is_file() and statistics.is_file() else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m agents.select_model", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--run", type=Path, required=True, help="a training run's folder")
    parser.add_argument("--candidates", type=int, default=3, help="best evaluations checked, best first")
    parser.add_argument("--people", type=int, default=SAFETY_PEOPLE, help="validation people per condition")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    for name in ("candidates", "people", "jobs"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be at least 1, got {getattr(args, name)}")
    try:
        ranked = ranked_evaluations(args.run)
    except BadValueError as error:
        parser.error(str(error))
    write_run_info(
        args.run / "selection", "agents.select_model", args, sys.argv[1:] if argv is None else argv
    )
    lines = [
        f"# Model selection of `{args.run}`",
        "",
        f"The run's evaluations without a stop, best mean validation return first; each checkpoint "
        f"played by {args.people} validation people per condition (seeds from 1 100 000).",
        "",
        "| steps | validation return | WH | WOH | verdict |",
        "|---|---|---|---|---|",
    ]
    chosen = None
    for steps, mean_return in ranked[: args.candidates]:
        model = checkpoint_of(args.run, steps)
        if model is None:
            lines.append(f"| {steps} | {mean_return:.1f} | - | - | no checkpoint kept at this step |")
            continue
        (source,) = resolve_policies([f"step{steps}=ppo:{model}"])
        results = check_safety(source, args.run / "selection" / "safety", people=args.people, jobs=args.jobs)
        for result in results.values():
            print(result.text())
        safe = len(results) == 2 and all(r.safe for r in results.values())
        cells = [
            f"{r.stops} stop{'' if r.stops == 1 else 's'} in {r.ran}, < {100 * r.bound:.1f} %"
            if r is not None
            else "not played"
            for r in (results.get("WH"), results.get("WOH"))
        ]
        verdict = "selected" if safe else "rejected"
        lines.append(f"| {steps} | {mean_return:.1f} | {cells[0]} | {cells[1]} | {verdict} |")
        (args.run / "selection" / f"step{steps}.json").write_text(
            json.dumps({c: r.to_dict() for c, r in results.items()}, indent=2) + "\n"
        )
        if safe:
            chosen = (steps, model)
            break
    if chosen is None:
        lines += ["", "No candidate completed the safety check: no model is selected."]
        (args.run / "selection.md").write_text("\n".join(lines) + "\n")
        print(f"no model selected ({args.run / 'selection.md'})")
        return 1
    steps, model = chosen
    selected = args.run / "selected"
    selected.mkdir(exist_ok=True)
    shutil.copyfile(model, selected / "model.zip")
    shutil.copyfile(
        checkpoint_companion(args.run / "checkpoints", "vecnormalize", steps), selected / "vecnormalize.pkl"
    )
    for name in ("config.yml", "args.yml"):
        if (args.run / name).is_file():
            shutil.copyfile(args.run / name, selected / name)
    lines += ["", f"Selected: the checkpoint at {steps} steps, in `{selected}/model.zip`."]
    (args.run / "selection.md").write_text("\n".join(lines) + "\n")
    print(f"selected the checkpoint at {steps} steps: ppo:{selected / 'model.zip'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
