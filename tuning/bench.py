"""How many trials an hour a study runs: one or two worker processes, with and without the pruner.

    python -m tuning.bench [--trials 12] [--operators 8] [--out runs/tuning_bench]

Runs ``python -m tuning.study`` four times on fresh studies (``--n-jobs`` 1 and 2, ``--pruner``
none and median; random sampler, so that every configuration tries the same schedules, the paper's
first; no safety check after the trials, ``--safety-people 0``) and prints trials per hour,
timed from the first trial's start to the last one's end as the study records them (the paper's
reference episodes before the first trial are not counted). Figures of one run are comparable
with each other; across runs, machines are noisy.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import optuna
from optuna.trial import TrialState

from agents.optuna_backend import open_storage


def trials_per_hour(out: Path) -> tuple[float, int, int]:
    """Trials an hour, trials finished, trials pruned, from a study's journal."""
    study = optuna.load_study(study_name="bench", storage=open_storage(None, out))
    trials = [t for t in study.trials if t.state.is_finished() and t.datetime_start and t.datetime_complete]
    start = min(t.datetime_start for t in trials)
    end = max(t.datetime_complete for t in trials)
    hours = (end - start).total_seconds() / 3600.0
    return len(trials) / hours, len(trials), sum(t.state == TrialState.PRUNED for t in trials)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m tuning.bench", description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=12)
    parser.add_argument("--operators", type=int, default=8)
    parser.add_argument("--out", type=Path, default=Path("runs/tuning_bench"))
    args = parser.parse_args(argv)
    if args.trials < 2 or args.operators < 1:
        parser.error("--trials must be at least 2 and --operators at least 1")
    rows = []
    for jobs in (1, 2):
        for pruner in ("none", "median"):
            out = args.out / f"jobs{jobs}_{pruner}"
            if out.exists():
                import shutil

                shutil.rmtree(out)
            command = [
                sys.executable,
                "-m",
                "tuning.study",
                *("--n-trials", str(args.trials), "--n-jobs", str(jobs), "--pruner", pruner),
                *("--sampler", "random", "--operators", str(args.operators), "--held-out", "0"),
                # Trials are what is timed: the 300-person safety check after them is not a trial.
                *("--safety-people", "0"),
                *("--study-name", "bench", "--out", str(out)),
            ]
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            rate, finished, pruned = trials_per_hour(out)
            rows.append((jobs, pruner, rate, finished, pruned))
            print(
                f"n-jobs {jobs}, pruner {pruner:6s}: {rate:6.0f} trials/h "
                f"({finished} trials, {pruned} pruned)"
            )
    base = rows[0][2]
    print(
        "ratios to n-jobs 1 without pruner: "
        + ", ".join(f"{j}/{p} {r / base:.2f}x" for j, p, r, _, _ in rows)
    )


if __name__ == "__main__":
    main()
