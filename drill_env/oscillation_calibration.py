"""Calibrate the oscillation stop on the training population: how large the 1 s mean oscillation
power gets in runs that drill stably, and in runs under the stability boundary.

    python -m drill_env.oscillation_calibration [--operators 8] [--dampings 600 1000 2000] [--out DIR]

Each training operator (seeds 0..N-1, never the held-out population) drills the paper's three
holes with and without guidance, with the paper's schedule at each drilling damping, the
oscillation stop switched off (the other limits on), so that every run shows its largest
window mean. Prints the range per damping and writes ``runs.csv``, ``command.txt``,
``args.yml`` and ``run.yml``.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm

from drill_env.human import HELD_OUT_SEED_START, sample_operator
from drill_env.runinfo import write_run_info
from drill_env.session import DrillingTask
from drill_env.sim.oscillation import OscillationMeasure, oscillation_power
from drill_env.sim.safety import SafetyLimits
from drill_env.task.guidance import DampingSchedule, GuidanceConfig


def run(operator: int, guidance: bool, drill_damping: float, windows: tuple[float, ...]) -> dict:
    schedule = DampingSchedule(drill=(drill_damping, 20.0), near_without_guidance=(drill_damping, 20.0))
    task = DrillingTask(
        operator=sample_operator(operator),
        guidance=GuidanceConfig(haptic_guidance=guidance, schedule=schedule),
        seed=operator,
        safety=SafetyLimits(oscillation_power=np.inf),
    )
    metrics = task.run()["metrics"]
    force = task.cell.force_log()
    row = {
        "operator": operator,
        "guidance": guidance,
        "drill_damping": drill_damping,
        "termination": metrics["termination"],
        "holes_drilled": metrics["holes_drilled"],
    }
    for window in windows:
        _, window_mean = oscillation_power(force, task.cell.dt, OscillationMeasure(window=window))
        row[f"peak_{window:g}s"] = float(window_mean.max())
    return row


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--operators", type=int, default=8, help="training operators 0..N-1")
    parser.add_argument("--dampings", type=float, nargs="+", default=[600.0, 1000.0, 2000.0])
    parser.add_argument("--windows", type=float, nargs="+", default=[0.5, 1.0, 2.0])
    parser.add_argument("--out", type=Path, default=Path("results/oscillation_calibration"))
    args = parser.parse_args(argv)
    if not 1 <= args.operators <= HELD_OUT_SEED_START:
        parser.error(f"--operators must lie in [1, {HELD_OUT_SEED_START}] (training seeds only)")
    jobs = [(o, g, d) for o in range(args.operators) for g in (True, False) for d in args.dampings]
    rows = [run(o, g, d, tuple(args.windows)) for o, g, d in tqdm(jobs, desc="runs")]
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "runs.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    typed = sys.argv[1:] if argv is None else argv
    write_run_info(args.out, "drill_env.oscillation_calibration", args, typed)
    for damping in args.dampings:
        for window in args.windows:
            values = [row[f"peak_{window:g}s"] for row in rows if row["drill_damping"] == damping]
            print(
                f"drill damping {damping:6.0f} N s/m, {window:g} s window: "
                f"largest mean oscillation power {min(values):8.1f} .. {max(values):8.1f} N^2"
            )


if __name__ == "__main__":
    main()
