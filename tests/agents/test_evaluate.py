"""``python -m agents.evaluate`` on a tiny budget: its files, its statistics, its failures, resuming."""

from __future__ import annotations

import csv
import functools
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents import evaluate
from agents.evaluation.episodes import EPISODE_METRICS, Episode, run_episode
from agents.evaluation.jobs import PolicySource
from agents.policies.paper import PaperSchedule
from agents.policies.tuned import ScheduleParameters, save_schedule
from agents.reporting.tables import summarize
from tests.failing_policy import FailsInOneEpisode, second_observation
from tests.shared import SharedResults

ROOT = Path(__file__).resolve().parents[2]
OPERATORS = ["--operators", "2", "--trials", "1"]


def _tuned(folder: Path) -> Path:
    """A schedule of the tuned family, a little softer than the paper's in free motion."""
    return save_schedule(
        folder / "tuned.json", ScheduleParameters(free_damping=(70.0, 4.0), near_damping=(500.0, 15.0))
    )


def _policies(folder: Path) -> list[str]:
    return ["baseline", f"tuned:{folder / 'tuned.json'}"]


def _evaluate(folder: Path) -> None:
    folder.mkdir()
    _tuned(folder)
    args = ["--policies", *_policies(folder), *OPERATORS, "--jobs", "2", "--video", "--video-seconds", "3"]
    assert evaluate.main([*args, "--out", str(folder / "out")]) == 0


@pytest.fixture(scope="session")
def evaluated(shared: SharedResults) -> tuple[Path, list[str]]:
    """Two policies on two held-out operators, in two worker processes, with short videos; run
    once for the run whatever the workers its tests land on (the tests only read it)."""
    folder = shared.folder_for("evaluation", _evaluate)
    return folder / "out", _policies(folder)


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.slow
def test_two_policies_on_two_operators_write_every_file(evaluated, capsys) -> None:
    out, _ = evaluated
    for name in (
        "episodes.csv",
        "summary.md",
        "summary.csv",
        "metrics.png",
        "percent_difference.png",
        "traces.png",
        "spectra.png",
        "effort_by_phase.png",
        "traces/baseline_WH.npz",
        "traces/tuned_WH.npz",
        "videos/baseline_WH.mp4",
        "videos/tuned_WH.mp4",
        "command.txt",
        "args.yml",
        "run.yml",
    ):
        assert (out / name).stat().st_size > 0, name
    rows = _rows(out / "episodes.csv")
    assert [(r["policy"], r["operator"], r["trial"]) for r in rows] == [
        ("baseline", "1000000", "0"),
        ("baseline", "1000001", "0"),
        ("tuned", "1000000", "0"),
        ("tuned", "1000001", "0"),
    ]
    assert all(r["termination"] == "done" and r["error"] == "" for r in rows)
    assert {"E_tot", "t_tot", "instability", "eps_phi_avg", "muscle_activation_proxy"} <= set(rows[0])
    summary = (out / "summary.md").read_text()
    assert "ratio of means" in summary and "Wilcoxon" in summary and "| E_tot [J] |" in summary
    assert yaml.safe_load((out / "args.yml").read_text())["operators"] == 2
    assert len(list((out / "episodes").rglob("*.json"))) == 4


def test_the_recorded_runner_scores_as_run_episode_does(evaluated) -> None:
    out, _ = evaluated
    row = _rows(out / "episodes.csv")[0]
    record = run_episode(PaperSchedule(), Episode(int(row["operator"]), int(row["seed"])), {"guidance": True})
    for name in ("E_tot", "t_tot", "peak_force", "instability", "return", "holes_drilled"):
        assert float(row[name]) == record[name], name
    assert row["termination"] == record["termination"]


def test_an_episode_of_another_environment_version_is_run_again(evaluated, tmp_path) -> None:
    """A folder of v0 episodes (the earlier person) resumed under v1 must not mix them in: the
    episode whose file names another environment runs again and is stored with this one's id."""
    import json

    import drill_env

    reference, _ = evaluated
    out = tmp_path / "out"
    shutil.copytree(reference / "episodes", out / "episodes")
    files = sorted(out.rglob("episodes/baseline/*/*.json"))
    stale, kept = files[0], files[1:]
    document = json.loads(stale.read_text())
    assert document["env_id"] == drill_env.ENV_ID
    document["env_id"] = drill_env.ENV_ID_V0
    stale.write_text(json.dumps(document))
    stamps = {path: path.stat().st_mtime_ns for path in kept}
    args = ["--policies", "baseline", *OPERATORS, "--jobs", "1", "--no-video", "--out", str(out)]
    assert evaluate.main(args) == 0
    assert json.loads(stale.read_text())["env_id"] == drill_env.ENV_ID
    assert {path: path.stat().st_mtime_ns for path in kept} == stamps  # the others not run again


@pytest.mark.slow
def test_an_interrupted_run_resumed_gives_the_same_csv(evaluated, tmp_path) -> None:
    """Killed after its first episode, the same command finishes the rest and writes the CSV of
    the uninterrupted run (which ran with two workers and videos: the CSV is the seeds', not the
    schedule's)."""
    reference, policies = evaluated
    out = tmp_path / "out"
    command = [sys.executable, "-m", "agents.evaluate", "--policies", *policies, *OPERATORS, "--jobs", "1"]
    command += ["--no-video", "--out", str(out)]
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    process = subprocess.Popen(
        command, cwd=ROOT, env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.monotonic() + 300
    try:
        while not list(out.rglob("episodes/*/*/*.json")) and time.monotonic() < deadline:
            assert process.poll() is None, "the run ended before it could be interrupted"
            time.sleep(0.05)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    finished = list(out.rglob("episodes/*/*/*.json"))
    assert 1 <= len(finished) < 4
    stamps = {path: path.stat().st_mtime_ns for path in finished}
    assert evaluate.main([*command[3:]]) == 0
    assert {path: path.stat().st_mtime_ns for path in finished} == stamps  # not run again
    assert (out / "episodes.csv").read_text() == (reference / "episodes.csv").read_text()


def test_a_policy_that_raises_in_one_episode_is_reported_for_it(evaluated, tmp_path) -> None:
    """The failing policy's other episode and the baseline's finish; the failure is a row of the
    CSV with its message, the summary lists it, and the exit code says so."""
    reference, _ = evaluated
    out = tmp_path / "out"
    shutil.copytree(reference / "episodes" / "baseline", out / "episodes" / "baseline")
    shutil.copytree(reference / "traces", out / "traces")
    failing_operator = 1000001
    signature = second_observation(failing_operator, failing_operator * 100, guidance=True)
    flaky = PolicySource(
        "flaky", "test:fails-in-one-episode", functools.partial(FailsInOneEpisode, signature), {}, "flaky-1"
    )
    baseline = evaluate.resolve_policies(["baseline"])[0]
    result = evaluate.run_evaluation([baseline, flaky], out, operators=2, trials=1, jobs=2, video=False)
    rows = {(r["policy"], r["operator"]): r for r in _rows(out / "episodes.csv")}
    failed = rows[("flaky", str(failing_operator))]
    assert failed["termination"] == "error"
    assert "RuntimeError: this test policy fails in this episode on purpose" in failed["error"]
    assert failed["E_tot"] == ""
    assert rows[("flaky", "1000000")]["termination"] == "done"
    assert all(rows[("baseline", op)]["termination"] == "done" for op in ("1000000", "1000001"))
    assert [r["operator"] for r in result["failed"]] == [failing_operator]
    assert "Failed episodes (1)" in (out / "summary.md").read_text()


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("nonsense", "unknown policy spec 'nonsense'"),
        ("tuned:{missing}/schedule.json", "schedule.json does not exist"),
        ("ppo:{missing}/model.zip", "model.zip"),
    ],
)
def test_an_unknown_spec_or_a_missing_file_exits_with_code_2(spec, message, tmp_path, capsys) -> None:
    spec = spec.format(missing=tmp_path / "missing")
    with pytest.raises(SystemExit) as raised:
        evaluate.main(["--policies", "baseline", spec, "--out", str(tmp_path / "out")])
    assert raised.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()  # refused before anything is written


def test_the_command_line_exits_with_code_2_for_a_bad_spec(tmp_path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "agents.evaluate", "--policies", "dqn:model.zip", "--out", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "unknown policy spec 'dqn:model.zip'" in result.stderr


def test_the_paired_comparison_says_which_percent_is_which() -> None:
    """Made-up episodes: the ratio of means, its percent, and the CI of the paired difference."""
    rows = []
    for operator, (control, treatment) in enumerate([(10.0, 8.0), (20.0, 17.0), (30.0, 24.0)]):
        for policy, value in (("baseline", control), ("tuned", treatment)):
            row = {"policy": policy, "guidance": "WH", "operator": operator, "trial": 0, "error": ""}
            row.update(dict.fromkeys(EPISODE_METRICS, value))
            rows.append(row)
    entry = next(
        e
        for e in summarize(rows, ["baseline", "tuned"], "baseline")
        if e["policy"] == "tuned" and e["metric"] == "E_tot"
    )
    assert entry["ratio_of_means"] == pytest.approx(49.0 / 60.0)
    assert entry["change_percent"] == pytest.approx(100.0 * (49.0 / 60.0 - 1.0))
    differences = np.array([-2.0, -3.0, -6.0])
    half = 4.302652729911275 * differences.std(ddof=1) / math.sqrt(3)  # t(0.975, 2)
    assert entry["difference_ci_low"] == pytest.approx(differences.mean() - half)
    assert entry["change_percent_ci_high"] == pytest.approx(100.0 * (differences.mean() + half) / 20.0)
    assert entry["n_pairs"] == 3


def test_a_session_cut_short_is_not_compared_as_a_saving() -> None:
    """A policy that stops one operator's session early spends less there; its effort and time are
    compared over the pairs both finished (two of three here, by hand: 8 + 17 against 10 + 20), while
    its stops and holes are compared over all three."""
    rows = []
    episodes = [((10.0, 3.0, 0.0), (8.0, 3.0, 0.0)), ((20.0, 3.0, 0.0), (17.0, 3.0, 0.0))]
    episodes.append(((30.0, 3.0, 0.0), (5.0, 1.0, 1.0)))  # stopped after one hole
    for operator, pair in enumerate(episodes):
        for policy, (effort, holes, stopped) in zip(("baseline", "tuned"), pair, strict=True):
            row = {"policy": policy, "guidance": "WOH", "operator": operator, "trial": 0, "error": ""}
            row.update(dict.fromkeys(EPISODE_METRICS, effort))
            row.update(holes_drilled=holes, holes_total=3.0, stopped=stopped)
            rows.append(row)
    entries = {
        e["metric"]: e for e in summarize(rows, ["baseline", "tuned"], "baseline") if e["policy"] == "tuned"
    }
    assert entries["E_tot"]["n_pairs"] == entries["t_tot"]["n_pairs"] == 2
    assert entries["E_tot"]["ratio_of_means"] == pytest.approx(25.0 / 30.0)
    assert entries["stopped"]["n_pairs"] == entries["holes_drilled"]["n_pairs"] == 3
    assert entries["stopped"]["difference"] == pytest.approx(1.0 / 3.0)


def test_a_negative_mean_return_is_compared_by_its_difference_only() -> None:
    """A return of -2 against the paper's -10 is better by 8; a percent of the negative mean
    would read -80 %, a loss: the summary gives the difference and no percent."""
    rows = []
    for operator in range(3):
        for policy, value in (("baseline", -10.0 - operator), ("tuned", -2.0 - operator)):
            row = {"policy": policy, "guidance": "WH", "operator": operator, "trial": 0, "error": ""}
            row.update(dict.fromkeys(EPISODE_METRICS, 1.0), **{"return": value})
            rows.append(row)
    entry = next(
        e
        for e in summarize(rows, ["baseline", "tuned"], "baseline")
        if e["policy"] == "tuned" and e["metric"] == "return"
    )
    assert entry["difference"] == pytest.approx(8.0)
    assert math.isnan(entry["change_percent"]) and math.isnan(entry["ratio_of_means"])
