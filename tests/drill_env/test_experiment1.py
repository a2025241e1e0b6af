"""The Experiment I command, on a tiny budget: it writes its results and resumes."""

from __future__ import annotations

import csv
import subprocess

import mujoco
import pytest
import yaml

from drill_env import experiment1


@pytest.mark.slow
def test_experiment_writes_results_and_resumes(tmp_path) -> None:
    args = ["--operators", "2", "--trials", "1", "--jobs", "1", "--out", str(tmp_path)]
    experiment1.main(args)
    for name in (
        "trials.csv",
        "summary.csv",
        "table.md",
        "metrics.png",
        "percent_difference.png",
        "command.txt",
        "args.yml",
        "run.yml",
    ):
        assert (tmp_path / name).stat().st_size > 0, name
    resolved = yaml.safe_load((tmp_path / "args.yml").read_text())
    assert resolved["operators"] == 2 and resolved["workpiece"] == "cylinder"  # defaults too
    run = yaml.safe_load((tmp_path / "run.yml").read_text())
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=False)
    if head.returncode == 0:  # inside the project's git checkout
        assert run["commit"] == head.stdout.strip()
    assert run["versions"]["mujoco"] == mujoco.__version__
    sessions = sorted((tmp_path / "trials").glob("*.json"))
    assert len(sessions) == 4
    rows = list(csv.DictReader(open(tmp_path / "summary.csv")))
    assert {row["metric"] for row in rows} >= {"t_tot", "E_tot", "muscle_activation_proxy"}
    # A rerun finds the sessions done and does not redo them.
    stamps = [p.stat().st_mtime_ns for p in sessions]
    experiment1.main(args)
    assert [p.stat().st_mtime_ns for p in sessions] == stamps
    # A corrupt session file is run again, the others are kept.
    sessions[0].write_text("{ not json")
    experiment1.main(args)
    assert [p.stat().st_mtime_ns for p in sessions][1:] == stamps[1:]
    assert "metrics" in sessions[0].read_text()
