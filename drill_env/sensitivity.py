"""How the simulated person answers the controller: effort and time under changed admittances.

    python -m drill_env.sensitivity [--operators 20] [--first-seed 900300] [--jobs 2]
                                    [--out results/sensitivity]

Guided sessions (three holes, the paper's Table II) of validation people under the paper's
schedule and under one change at a time: free and near damping halved and doubled, virtual mass
25 and 100 kg (the paper's 50), retraction damping 100 against the paper's 1000 N s/m; each
person twice, as the fixed-pace person and as the adaptive one (``drill_env.human``). The
adaptive person practised on the paper's schedule and meets the change as a person would, with
the old expectation, and adapts over the session. An optimiser can lower effort only through what
the person answers: if effort falls with a lighter robot because the person never slows down for
a heavier one, the saving is the model's, not the schedule's. This table shows which.

Written to ``--out``: ``sessions/*.json`` (one per session as it finishes; a rerun resumes),
``sessions.csv``, ``table.md`` (per condition and person: E_tot, t_tot and their change against
the paper's schedule over the sessions done in both, and stops) and the run's ``command.txt``,
``args.yml``, ``run.yml``.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from drill_env.checks import check_choice
from drill_env.human import OPERATOR_MODELS, VALIDATION_SEED_START, sample_operator
from drill_env.runinfo import write_run_info
from drill_env.session import DrillingTask
from drill_env.sim.admittance import AdmittanceConfig
from drill_env.task.guidance import DampingSchedule, GuidanceConfig

PAPER = DampingSchedule()
CONDITIONS: dict[str, tuple[DampingSchedule, float]] = {
    "paper": (PAPER, 50.0),
    "free and near damping x0.5": (
        replace(PAPER, free=(50.0, 2.5), near=(300.0, 10.0)),
        50.0,
    ),
    "free and near damping x2": (replace(PAPER, free=(200.0, 10.0), near=(1200.0, 40.0)), 50.0),
    "virtual mass 25 kg": (PAPER, 25.0),
    "virtual mass 100 kg": (PAPER, 100.0),
    "retraction damping 100 N s/m": (replace(PAPER, retract=(100.0, 20.0)), 50.0),
}
"""Each condition's schedule and translational virtual mass [kg] (10 kg m^2 throughout)."""


def run_session(seed: int, condition: str, model: str) -> dict:
    """One guided session of the person of ``seed`` (``model``) under ``condition``."""
    check_choice("condition", condition, tuple(CONDITIONS))
    schedule, mass = CONDITIONS[condition]
    task = DrillingTask(
        operator=sample_operator(seed, model),
        guidance=GuidanceConfig(schedule=schedule),
        seed=None,
        admittance=AdmittanceConfig(mass=mass),
    )
    task.reset(seed=seed * 100)
    metrics = task.run()["metrics"]
    return {
        "operator": seed,
        "condition": condition,
        "operator_model": model,
        **{key: metrics[key] for key in ("E_tot", "t_tot", "holes_drilled", "termination", "peak_force")},
    }


def _path(folder: Path, seed: int, condition: str, model: str) -> Path:
    return folder / f"{model}_{seed}_{condition.replace(' ', '_').replace('/', '-')}.json"


def run_all(seeds: list[int], folder: Path, jobs: int) -> list[dict]:
    """Every session, resuming from the files already in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    plan = [
        (seed, condition, model) for model in OPERATOR_MODELS for seed in seeds for condition in CONDITIONS
    ]
    todo = [p for p in plan if not _path(folder, *p).exists()]
    failures = []
    with (
        tqdm(total=len(plan), initial=len(plan) - len(todo), desc="sessions", unit="session") as bar,
        ProcessPoolExecutor(max_workers=jobs) as pool,
    ):
        futures = {pool.submit(run_session, *p): p for p in todo}
        for future in as_completed(futures):
            try:
                record = future.result()
            except Exception as error:  # one session's crash loses nothing already computed
                failures.append((futures[future], repr(error)))
            else:
                path = _path(folder, *futures[future])
                path.with_suffix(".tmp").write_text(json.dumps(record, indent=1))
                path.with_suffix(".tmp").replace(path)
            bar.update()
    if failures:
        raise RuntimeError(f"{len(failures)} sessions failed (the others are saved): {failures[:3]}")
    return [json.loads(_path(folder, *p).read_text()) for p in plan]


def table(records: list[dict]) -> str:
    """Per person model and condition: mean E_tot and t_tot, and their mean change against the
    same people under the paper's schedule, over the sessions done in both (a session cut short by
    a stop spends less and would look like a saving); and how many sessions stopped."""
    lines = [
        "| person | condition | E_tot [J] | vs paper | t_tot [s] | vs paper | not done |",
        "|---|---|---|---|---|---|---|",
    ]
    for model in OPERATOR_MODELS:
        mine = [r for r in records if r["operator_model"] == model]
        paper = {r["operator"]: r for r in mine if r["condition"] == "paper"}
        for condition in CONDITIONS:
            rows = [r for r in mine if r["condition"] == condition]
            done = [
                r
                for r in rows
                if r["termination"] == "done" and paper[r["operator"]]["termination"] == "done"
            ]
            effort = np.array([r["E_tot"] for r in done])
            time = np.array([r["t_tot"] for r in done])
            effort_change = np.mean([r["E_tot"] / paper[r["operator"]]["E_tot"] - 1.0 for r in done])
            time_change = np.mean([r["t_tot"] / paper[r["operator"]]["t_tot"] - 1.0 for r in done])
            endings = [r["termination"] for r in rows if r["termination"] != "done"]
            lines.append(
                f"| {model} | {condition} | {effort.mean():.2f} | {100 * effort_change:+.1f} % | "
                f"{time.mean():.1f} | {100 * time_change:+.1f} % | {len(endings)} of {len(rows)}"
                f"{' (' + ', '.join(sorted(set(endings))) + ')' if endings else ''} |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--operators", type=int, default=20, help="validation people")
    parser.add_argument(
        "--first-seed",
        type=int,
        default=VALIDATION_SEED_START + 300,
        help="population seed of the first person",
    )
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--out", type=Path, default=Path("results/sensitivity"))
    args = parser.parse_args(argv)
    if args.operators < 1 or args.jobs < 1:
        parser.error("need --operators >= 1 and --jobs >= 1")
    seeds = list(range(args.first_seed, args.first_seed + args.operators))
    records = run_all(seeds, args.out / "sessions", args.jobs)
    with open(args.out / "sessions.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(records[0]))
        writer.writeheader()
        writer.writerows(records)
    text = table(records)
    (args.out / "table.md").write_text(text)
    write_run_info(args.out, "drill_env.sensitivity", args, sys.argv[1:] if argv is None else argv)
    print(text)


if __name__ == "__main__":
    main()
