"""The damping-only space at the paper's mass, a schedule per condition, the file that joins two
studies, and the Pareto front of effort, instability and time."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import optuna
import pytest

from agents import load_policy
from agents.policies.tuned import (
    PAPER_PARAMETERS,
    SCHEDULE_PHASES,
    ScheduleParameters,
    TunedSchedule,
    load_schedule,
    load_schedules,
    save_schedule,
)
from drill_env.rl.actions import damping_from_action
from drill_env.rl.observation import OBSERVATION_NAMES
from tuning.combine import main as combine_main
from tuning.pareto import non_dominated
from tuning.space import holds_paper, paper_point, schedule_point, suggest

INDEX = {name: i for i, name in enumerate(OBSERVATION_NAMES)}


def test_a_point_is_on_the_front_when_nothing_is_as_good_everywhere_and_better_somewhere() -> None:
    points = np.array(
        [
            [30.0, 0.10, 50.0],  # 0: on the front
            [28.0, 0.20, 50.0],  # 1: cheaper, less quiet: on the front
            [31.0, 0.10, 50.0],  # 2: dominated by 0
            [30.0, 0.10, 50.0],  # 3: equal to 0: neither dominates the other
            [29.0, 0.15, 49.0],  # 4: on the front
            [40.0, 0.30, 60.0],  # 5: dominated by all of 0, 1, 4
        ]
    )
    assert non_dominated(points).tolist() == [True, True, False, True, True, False]


@pytest.mark.parametrize("guidance", [True, False])
def test_the_damping_space_leaves_the_papers_mass_and_holds_the_papers_schedule(guidance: bool) -> None:
    study = optuna.create_study()
    study.enqueue_trial(paper_point("damping", guidance))
    trial = study.ask()
    assert suggest(trial, "damping", guidance) == PAPER_PARAMETERS
    assert not any(name.startswith("mass_") for name in trial.params)
    drawn = suggest(study.ask(), "damping", guidance)
    assert drawn.virtual_mass is None and not drawn.control_mass


def test_the_steady_space_never_lowers_the_free_damping_as_the_person_speeds_up() -> None:
    """Every schedule it draws plays the same free-motion damping at rest and at 0.4 m/s (the
    ``damping`` space's law can take up to 400 N s/m off there), and a schedule with a law enqueued
    into it loses the law but keeps its levels."""
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3))
    at_rest, fast = _observation(True), _observation(True)
    fast[INDEX["tip_vx"]] = 0.4
    for _ in range(20):
        trial = study.ask()
        drawn = suggest(trial, "damping_steady", True)
        assert "free_speed_gain" not in trial.params and drawn.free_speed_gain == 0.0
        policy = TunedSchedule(drawn)
        levels = [damping_from_action(policy.predict(o, deterministic=True)[0]) for o in (at_rest, fast)]
        np.testing.assert_array_equal(levels[0], levels[1])
    with_law = ScheduleParameters(free_damping=(150.0, 12.0), free_speed_gain=425.0, free_damping_floor=48.0)
    point = schedule_point(with_law, "damping_steady", True)
    assert "free_speed_gain" not in point and point["free_translational"] == 150.0
    # The comparison above can fail: played by the same rule, the law's schedule slows with speed.
    law = [
        damping_from_action(TunedSchedule(with_law).predict(o, deterministic=True)[0])[0]
        for o in (at_rest, fast)
    ]
    assert law[0] > 100.0 and law[1] == pytest.approx(48.0, rel=1e-6)  # 425 x 0.4 m/s: down to its floor


def test_the_armed_steady_space_ramps_into_the_near_zone_within_0_3_s_and_does_not_hold_the_paper() -> None:
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=5))
    ramps = [suggest(study.ask(), "damping_steady_armed", True).ramp_times for _ in range(40)]
    assert max(r["near"] for r in ramps) <= 0.3 and max(r["free"] for r in ramps) > 0.3
    assert holds_paper("damping_steady") and holds_paper("damping") and holds_paper("approach_armed")
    assert not holds_paper("damping_steady_armed")  # the paper ramps for 1 s
    nearest = suggest(
        optuna.trial.FixedTrial(paper_point("damping_steady_armed", True)), "damping_steady_armed", True
    )
    assert nearest == replace(PAPER_PARAMETERS, ramp_times={**PAPER_PARAMETERS.ramp_times, "near": 0.3})


@pytest.mark.parametrize("guidance", [True, False])
def test_the_approach_space_moves_the_reach_and_the_near_zone_of_its_condition_only(guidance: bool) -> None:
    study = optuna.create_study()
    study.enqueue_trial(paper_point("approach", guidance))
    assert suggest(study.ask(), "approach", guidance) == PAPER_PARAMETERS
    drawn = suggest(study.ask(), "approach", guidance)
    for contact in ("align_damping", "drill_damping", "retract_damping"):
        assert getattr(drawn, contact) == getattr(PAPER_PARAMETERS, contact)
    for phase in ("align", "drill", "retract"):
        assert drawn.ramp_times[phase] == PAPER_PARAMETERS.ramp_times[phase]
    other = "near_damping" if not guidance else "near_damping_without_guidance"
    assert getattr(drawn, other) == getattr(PAPER_PARAMETERS, other)  # the other condition's stays
    moved = "near_damping" if guidance else "near_damping_without_guidance"
    assert getattr(drawn, moved) != getattr(PAPER_PARAMETERS, moved)
    assert drawn.virtual_mass is None and drawn.free_speed_gain == 0.0


@pytest.mark.parametrize("guidance", [True, False])
def test_the_approach_mass_space_adds_the_reach_and_near_masses_only(guidance: bool) -> None:
    """Its paper point is the paper's schedule at the paper's mass (50 kg, 10 kg m^2, Table I);
    a draw moves the free and near masses within the env's bounds, the contact phases' stay."""
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
    study.enqueue_trial(paper_point("approach_mass", guidance))
    first = suggest(study.ask(), "approach_mass", guidance)
    assert first.virtual_mass == dict.fromkeys(SCHEDULE_PHASES, (50.0, 10.0))
    assert replace(first, virtual_mass=None) == PAPER_PARAMETERS
    drawn = suggest(study.ask(), "approach_mass", guidance)
    for phase in ("align", "drill", "retract"):
        assert drawn.virtual_mass[phase] == (50.0, 10.0)
    for phase in ("free", "near"):
        translational, rotational = drawn.virtual_mass[phase]
        assert 10.0 <= translational <= 100.0 and 1.0 <= rotational <= 20.0
        assert drawn.virtual_mass[phase] != (50.0, 10.0)
    assert drawn.align_damping == PAPER_PARAMETERS.align_damping


@pytest.mark.parametrize("guidance", [True, False])
def test_a_schedule_with_masses_enqueued_in_the_approach_space_keeps_its_approach_at_the_papers_mass(
    guidance: bool,
) -> None:
    """What a damping-only study of the reach and the near zone makes of a schedule that also set
    the masses: its free and near damping, ramps and radius for the condition, everything else the
    paper's (Table I), no masses."""
    found = replace(
        PAPER_PARAMETERS,
        free_damping=(74.0, 3.3),
        near_damping=(250.0, 9.0),
        near_damping_without_guidance=(636.0, 33.0),
        ramp_times={**PAPER_PARAMETERS.ramp_times, "free": 0.43, "near": 1.15},
        near_radius=0.115,
        virtual_mass={**dict.fromkeys(SCHEDULE_PHASES, (50.0, 10.0)), "free": (71.0, 15.4)},
    )
    study = optuna.create_study()
    study.enqueue_trial(schedule_point(found, "approach", guidance))
    drawn = suggest(study.ask(), "approach", guidance)
    near_field = "near_damping" if guidance else "near_damping_without_guidance"
    other_field = "near_damping_without_guidance" if guidance else "near_damping"
    expected = replace(
        PAPER_PARAMETERS,
        free_damping=(74.0, 3.3),
        ramp_times={**PAPER_PARAMETERS.ramp_times, "free": 0.43, "near": 1.15},
        near_radius=0.115,
        **{near_field: getattr(found, near_field), other_field: getattr(PAPER_PARAMETERS, other_field)},
    )
    assert drawn == expected
    with_masses = optuna.create_study()
    with_masses.enqueue_trial(schedule_point(found, "approach_mass", guidance))
    assert suggest(with_masses.ask(), "approach_mass", guidance).virtual_mass["free"] == (71.0, 15.4)
    with pytest.raises(ValueError, match="not of 'paper'"):
        schedule_point(found, "paper", guidance)


def test_a_schedule_found_before_becomes_a_point_of_the_space_within_its_ranges() -> None:
    found = ScheduleParameters(
        free_damping=(97.7, 2.26),
        retract_damping=(10.0, 12.5),  # below the range's 30: clipped
        free_speed_gain=22.4,
        virtual_mass={phase: (12.0, 2.0) for phase in ("free", "near", "align", "drill", "retract")},
    )
    point = schedule_point(found, "damping", True)
    assert point["free_translational"] == 97.7 and point["retract_translational"] == 30.0
    assert point["free_speed_gain"] == 22.4 and "mass_free_translational" not in point
    assert schedule_point(found, "full", True)["mass_drill_translational"] == 12.0
    assert schedule_point(PAPER_PARAMETERS, "damping", False) == paper_point("damping", False)


def _observation(guided: bool) -> np.ndarray:
    observation = np.zeros(len(OBSERVATION_NAMES), dtype=np.float32)
    observation[INDEX["phase_free"]] = 1.0
    observation[INDEX["distance"]] = 0.5
    observation[INDEX["haptic_guidance"]] = float(guided)
    observation[INDEX["log_damping"]] = 2.0  # at the paper's free level already: no ramp
    observation[INDEX["log_rotational_damping"]] = np.log10(5.0)
    return observation


def test_a_schedule_per_condition_plays_the_point_of_the_observed_condition(tmp_path: Path) -> None:
    with_guidance = ScheduleParameters(free_damping=(100.0, 5.0))
    without = ScheduleParameters(
        free_damping=(60.0, 3.0), ramp_times=dict.fromkeys(PAPER_PARAMETERS.ramp_times, 0.0)
    )
    path = save_schedule(tmp_path / "both.json", with_guidance, without, study="test")
    assert load_schedules(path) == (with_guidance, without)
    assert load_schedule(path) == with_guidance
    policy = load_policy(f"tuned:{path}")
    for guided, expected in ((True, 100.0), (False, 60.0)):
        action, _ = policy.predict(_observation(guided), None)
        assert damping_from_action(action)[0] == pytest.approx(expected, rel=1e-5)


def test_a_version_1_file_still_reads_as_one_point_for_both(tmp_path: Path) -> None:
    path = tmp_path / "v1.json"
    document = {"kind": "drill_env damping schedule", "version": 1, "parameters": PAPER_PARAMETERS.to_dict()}
    path.write_text(json.dumps(document))
    assert load_schedules(path) == (PAPER_PARAMETERS, None)
    assert isinstance(load_policy(f"tuned:{path}"), TunedSchedule)


def test_combine_joins_two_studies_and_refuses_a_schedule_of_the_other_condition(tmp_path: Path) -> None:
    wh = save_schedule(tmp_path / "wh.json", ScheduleParameters(free_damping=(80.0, 4.0)), condition="WH")
    woh = save_schedule(tmp_path / "woh.json", ScheduleParameters(free_damping=(70.0, 4.0)), condition="WOH")
    out = tmp_path / "both.json"
    assert combine_main(["--with-guidance", str(wh), "--without-guidance", str(woh), "--out", str(out)]) == 0
    both = load_schedules(out)
    assert both[0].free_damping == (80.0, 4.0) and both[1].free_damping == (70.0, 4.0)
    with pytest.raises(SystemExit):
        combine_main(["--with-guidance", str(woh), "--without-guidance", str(wh), "--out", str(out)])
