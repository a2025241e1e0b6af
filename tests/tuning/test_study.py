"""The schedule family and the Optuna study: the paper's point, files, storages, workers, crashes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import optuna
import pytest
from optuna.trial import TrialState

from agents import load_policy
from agents.evaluation.episodes import Episode, run_episode, training_episodes
from agents.optuna_backend import POINT_DRAWN, claim, point_drawn, recover_dead_trials
from agents.policies.paper import PaperSchedule
from agents.policies.tuned import (
    PAPER_PARAMETERS,
    SCHEDULE_PHASES,
    ScheduleParameters,
    TunedSchedule,
    load_schedule,
    save_schedule,
)
from drill_env.errors import BadValueError
from tuning.objective import Objective, PaperReference
from tuning.space import paper_point
from tuning.study import main as study_main

ROOT = Path(__file__).resolve().parents[2]
FAST = ["--operators", "1", "--held-out", "0", "--pruner", "none", "--safety-people", "0"]


def _study(out: Path, name: str = "drill-schedule", storage: str | None = None) -> optuna.Study:
    from agents.optuna_backend import open_storage

    return optuna.load_study(study_name=name, storage=open_storage(storage, out))


@pytest.mark.slow
@pytest.mark.parametrize("guidance", [True, False])
def test_the_papers_point_of_the_family_is_the_papers_schedule(guidance: bool) -> None:
    episode = Episode(operator=7, seed=701)
    paper = run_episode(PaperSchedule(), episode, {"guidance": guidance})
    family = run_episode(TunedSchedule(PAPER_PARAMETERS), episode, {"guidance": guidance})
    assert paper["holes_drilled"] == 3
    assert family == paper  # every metric, exactly


def test_schedules_round_trip_through_json(tmp_path: Path) -> None:
    parameters = ScheduleParameters(
        free_damping=(55.0, 3.0),
        retract_damping=(140.0, 7.5),
        ramp_times={"free": 0.3, "near": 1.2, "align": 0.0, "drill": 2.0, "retract": 0.5},
        near_radius=0.14,
        virtual_mass={phase: (12.5, 2.0) for phase in SCHEDULE_PHASES},
        free_speed_gain=400.0,
        free_damping_floor=45.0,
    )
    path = save_schedule(tmp_path / "schedule.json", parameters, trial=3)
    assert load_schedule(path) == parameters
    policy = load_policy(f"tuned:{path}")
    assert isinstance(policy, TunedSchedule) and policy.parameters == parameters
    assert policy.env_kwargs == {"control_mass": True}


def test_loading_a_missing_or_malformed_schedule_names_the_file(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.json"
    with pytest.raises(BadValueError, match=r"nowhere\.json"):
        load_policy(f"tuned:{missing}")
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    with pytest.raises(BadValueError, match=r"broken\.json.*not valid JSON"):
        load_policy(f"tuned:{broken}")
    foreign = tmp_path / "foreign.json"
    foreign.write_text(json.dumps({"kind": "something else"}))
    with pytest.raises(BadValueError, match=r"foreign\.json"):
        load_policy(f"tuned:{foreign}")
    document = json.loads(save_schedule(tmp_path / "ok.json", PAPER_PARAMETERS).read_text())
    document["parameters"]["drill_dampning"] = [1.0, 2.0]
    bad = tmp_path / "typo.json"
    bad.write_text(json.dumps(document))
    with pytest.raises(BadValueError, match=r"typo\.json.*drill_dampning"):
        load_policy(f"tuned:{bad}")
    document["parameters"].pop("drill_dampning")
    document["parameters"]["virtual_mass"] = {phase: [500.0, 2.0] for phase in SCHEDULE_PHASES}
    bad.write_text(json.dumps(document))
    with pytest.raises(BadValueError, match=r"typo\.json.*virtual_mass.*bounds"):
        load_policy(f"tuned:{bad}")


def test_an_infeasible_crashing_schedule_never_becomes_the_best() -> None:
    """A drilling damping of 300 N s/m ends on the oscillation stop early, so its raw effort is
    lower than the paper's; the constraints make it infeasible and the paper stays the best."""
    episodes = training_episodes(1, seed=3)
    paper_records = [run_episode(PaperSchedule(), e, {"guidance": True}) for e in episodes]
    reference = PaperReference.from_records(paper_records)
    objective = Objective(episodes, reference, "paper", True, "effort", 0.05)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    crash = paper_point("paper", True) | {"drill_translational": 300.0}
    study.enqueue_trial(crash)
    study.enqueue_trial(paper_point("paper", True))
    study.optimize(objective, n_trials=2)
    crashing, paper = study.trials
    assert crashing.user_attrs["episodes"][0]["stopped"] == 1.0
    assert crashing.value < paper.value  # cheaper in raw effort ...
    assert crashing.constraints["safety_stops"] > 0 and crashing.constraints["unfinished_holes"] > 0
    assert study.best_trial.number == paper.number  # ... yet never the best


@pytest.mark.slow
def test_a_study_runs_and_the_same_command_adds_trials(tmp_path: Path) -> None:
    out = tmp_path / "run"
    argv = ["--n-trials", "3", "--out", str(out), "--space", "paper", *FAST[:-2], "--safety-people", "1"]
    assert study_main(argv) == 0
    study = _study(out)
    assert [t.state for t in study.trials] == [TrialState.COMPLETE] * 3
    first = study.trials[0]
    assert first.user_attrs.get("paper") is True
    assert first.params == paper_point("paper", True)
    for name in ("best_schedule.json", "trials.csv", "summary.md", "history.png", "pareto.png", "args.yml"):
        assert (out / name).is_file(), name
    rows = (out / "trials.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("number,state,paper,E_tot,unfinished_holes")
    assert study_main(argv) == 0
    study = _study(out)
    assert len(study.trials) == 6 and all(t.state == TrialState.COMPLETE for t in study.trials)
    assert sum(bool(t.user_attrs.get("paper")) for t in study.trials) == 1  # enqueued once
    # The named schedule's file plays what its trial scored, and that trial passed the safety
    # check: its one validation person (seed 1 100 000) finished without a stop.
    named = json.loads((out / "best_schedule.json").read_text())["source"]["trial"]
    best = load_policy(f"tuned:{out / 'best_schedule.json'}")
    assert best.parameters == ScheduleParameters.from_dict(study.trials[named].user_attrs["schedule"])
    (checked,) = (out / "safety" / "episodes" / f"trial{named}" / "WH").glob("*.json")
    assert checked.name == "operator1100000_trial0.json"
    assert json.loads(checked.read_text())["record"]["stopped"] == 0
    summary = (out / "summary.md").read_text()
    assert "## Safety across the population" in summary and "| safe |" in summary
    assert "## The front of effort, instability and time" in summary and (out / "pareto_front.csv").is_file()


@pytest.mark.slow
def test_two_worker_processes_share_one_storage(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert study_main(["--n-trials", "5", "--n-jobs", "2", "--out", str(out), "--space", "paper", *FAST]) == 0
    trials = _study(out).trials
    assert sorted(t.number for t in trials) == list(range(5))
    assert all(t.state == TrialState.COMPLETE for t in trials)
    workers = {t.user_attrs["worker"]["pid"] for t in trials}
    assert len(workers) == 2  # both processes ran trials
    assert len({json.dumps(t.params, sort_keys=True) for t in trials}) == 5  # none run twice


def _command(out: Path, n_trials: int) -> list[str]:
    return [
        sys.executable,
        "-m",
        "tuning.study",
        "--n-trials",
        str(n_trials),
        "--out",
        str(out),
        "--space",
        "paper",
        "--operators",
        "1",
        "--held-out",
        "0",
        "--pruner",
        "none",
        "--safety-people",
        "0",
    ]


@pytest.mark.parametrize("drawn", [True, False], ids=["whole point", "part of a point"])
def test_a_dead_workers_trial_is_retried_only_with_its_whole_point(tmp_path: Path, drawn: bool) -> None:
    study = optuna.create_study(
        storage=optuna.storages.JournalStorage(
            optuna.storages.journal.JournalFileBackend(str(tmp_path / "study.journal"))
        )
    )
    trial = study.ask()
    claim(trial)
    trial.suggest_float("free_translational", 30.0, 300.0)
    if drawn:
        trial.suggest_float("near_radius", 0.05, 0.2)
        point_drawn(trial)
    gone = subprocess.Popen(["true"])
    gone.wait()  # a process that has ended: the trial's worker, killed
    worker = {**trial.user_attrs["worker"], "pid": gone.pid, "start": None}
    study._storage.set_trial_user_attr(trial._trial_id, "worker", worker)
    assert recover_dead_trials(study) == [trial.number]
    trials = study.get_trials()
    assert trials[0].state == TrialState.FAIL
    waiting = [t for t in trials if t.state == TrialState.WAITING]
    if drawn:
        assert len(waiting) == 1 and waiting[0].system_attrs["fixed_params"] == trials[0].params
        assert waiting[0].user_attrs["retry_of"] == trial.number
    else:
        assert waiting == []  # half a point is not repeated as if it were the trial


@pytest.mark.slow
def test_a_worker_killed_mid_trial_leaves_a_usable_study(tmp_path: Path) -> None:
    out = tmp_path / "run"
    process = subprocess.Popen(
        _command(out, 2),
        cwd=ROOT,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 180.0
    running = None
    try:
        while time.monotonic() < deadline and running is None:
            time.sleep(0.5)
            if (out / "study.journal").exists():
                try:
                    trials = _study(out).trials
                except KeyError:
                    continue
                running = next(
                    (t for t in trials if t.state == TrialState.RUNNING and POINT_DRAWN in t.user_attrs), None
                )
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    assert running is not None, "no trial started within 3 minutes"
    assert _study(out).trials[running.number].state == TrialState.RUNNING  # left behind by the kill
    subprocess.run(_command(out, 2), cwd=ROOT, check=True, capture_output=True, timeout=600)
    trials = _study(out).trials
    killed = trials[running.number]
    assert killed.state == TrialState.FAIL
    retries = [t for t in trials if t.user_attrs.get("retry_of") == running.number]
    assert len(retries) == 1 and retries[0].state == TrialState.COMPLETE
    assert retries[0].params == killed.params
    assert sum(t.state == TrialState.COMPLETE for t in trials) == 2 + running.number


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--sampler", "bayes"], "--sampler must be one of tpe, cmaes, nsgaii, random"),
        (["--n-trials", "0"], "--n-trials must be at least 1"),
        (["--pruner", "median", "--objectives", "pareto"], "cannot be pruned"),
        (["--storage", "postgresql+psycopg://nobody@127.0.0.1:9/none"], "cannot open the storage"),
        (["--storage", "study.db"], "neither an Optuna database URL"),
        (["--space", "paper", "--enqueue", "results/tuned/best_schedule.json"], "--enqueue needs"),
        (["--enqueue", "no/such/schedule.json"], "does not exist"),
    ],
)
def test_bad_flags_exit_with_code_2_and_say_why(
    tmp_path: Path, capsys, flags: list[str], message: str
) -> None:
    """In this process, as the command runs ``main`` (the test below runs the command itself)."""
    try:
        code = study_main(["--out", str(tmp_path / "run"), *flags])
    except SystemExit as exited:  # argparse's refusals
        code = exited.code
    assert code == 2
    assert message in capsys.readouterr().err


def test_a_folder_holding_another_study_is_refused(tmp_path: Path) -> None:
    """The command line itself: its exit code and message."""
    out = tmp_path / "run"
    out.mkdir()
    (out / "study.yml").write_text("study_name: other\nstorage: elsewhere\n")
    result = subprocess.run(
        [sys.executable, "-m", "tuning.study", "--out", str(out), "--n-trials", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "holds another study" in result.stderr and "study_name: 'other' there" in result.stderr


@pytest.mark.slow
def test_a_study_on_a_postgresql_server_with_two_workers(tmp_path: Path, postgres_url: str) -> None:
    """As a user with several machines runs it: each machine the same command and storage URL
    (here two commands at once, each with its own worker), one study between them."""
    name = f"pg-{os.getpid()}-{int(time.time())}"
    commands = [
        [
            *_command(tmp_path / f"machine{i}", 2),
            "--storage",
            postgres_url,
            "--study-name",
            name,
            "--seed",
            str(i),
        ]
        for i in range(2)
    ]
    processes = [
        subprocess.Popen(c, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for c in commands
    ]
    for process in processes:
        _, error = process.communicate(timeout=600)
        assert process.returncode == 0, error.decode()[-2000:]
    study = optuna.load_study(study_name=name, storage=postgres_url)
    complete = [t for t in study.trials if t.state == TrialState.COMPLETE]
    assert len(complete) == 4 and len(study.trials) == 4
    assert sum(bool(t.user_attrs.get("paper")) for t in study.trials) == 1
    assert len({t.user_attrs["worker"]["pid"] for t in complete}) == 2
    assert np.isfinite(study.best_value)
    optuna.delete_study(study_name=name, storage=postgres_url)


@pytest.mark.slow
def test_the_unconstrained_studys_best_is_now_infeasible_by_its_speed_margin() -> None:
    """The first reference study's best schedule passed its training operators and then stopped 7
    of 40 held-out episodes on the speed limit (``results/tuned_without_margins/NOTE.md``). On the
    training operator where it came past 90 % of the limit it must now be infeasible, though it
    stops nowhere, while the paper's schedule on the same operator is feasible. With the person it
    was found with, v0's fixed-pace one: v1's adaptive person, who chooses the pace for the load,
    does not speed up under it (0.20 m/s at most on this operator, when v1 came)."""
    # v0's person on v0's robot
    person = {"operator_model": "fixed", "joint_elasticity": False, "physical_hand_mass": False}
    episode = training_episodes(8, seed=0)[3]
    parameters = load_schedule(ROOT / "results/tuned_without_margins/best_schedule.json")
    paper_record = run_episode(PaperSchedule(), episode, {"guidance": True, **person})
    reference = PaperReference.from_records([paper_record])
    study = optuna.create_study()
    objective = Objective([episode], reference, "full", True, "effort", 0.05, env_options=person)
    study.enqueue_trial(_full_space_point(parameters))
    study.enqueue_trial(paper_point("full", True))
    study.optimize(objective, n_trials=2)
    light, paper = study.trials
    record = light.user_attrs["episodes"][0]
    assert record["stopped"] == 0.0 and record["holes_drilled"] == 3.0
    assert record["peak_tip_speed"] > 0.9 * 0.5 > 0.4 > paper.user_attrs["episodes"][0]["peak_tip_speed"]
    assert light.constraints["speed_margin"] > 0.0 and light.value < paper.value
    assert all(value <= 0.0 for value in paper.constraints.values())
    assert study.best_trial.number == paper.number


def _full_space_point(parameters: ScheduleParameters) -> dict[str, float]:
    """The ``full`` space's trial parameters of a schedule (the inverse of ``tuning.space.suggest``)."""
    point: dict[str, float] = {}
    for phase in SCHEDULE_PHASES:
        point[f"{phase}_translational"], point[f"{phase}_rotational"] = parameters.damping(phase, True)
        point[f"ramp_{phase}"] = parameters.ramp_times[phase]
        mass = parameters.virtual_mass[phase]
        point[f"mass_{phase}_translational"], point[f"mass_{phase}_rotational"] = mass
    point["near_radius"] = parameters.near_radius
    point["free_speed_gain"] = parameters.free_speed_gain
    point["free_damping_floor"] = parameters.free_damping_floor
    return point
