"""The drilling task: guidance phases, alignment, the axis constraint, whole trials, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.human import (
    HELD_OUT_SEED_START,
    HumanOperator,
    OperatorParameters,
    sample_operator,
    sample_parameters,
)
from drill_env.session import DrillingTask
from drill_env.task.guidance import DampingSchedule, GuidanceConfig, Phase


@pytest.fixture(scope="module")
def guided_trial() -> DrillingTask:
    # The fixed-pace person: long enough in each phase for the ramps to reach Table I's values.
    task = DrillingTask(
        operator=HumanOperator(OperatorParameters(lateral_push_fraction=0.3), "fixed"),
        seed=0,
        joint_elasticity=False,  # the axis constraint, not the arm's compliance under the push
    )
    task.alignment_checks = []
    task.lateral_offsets = {0: [], 1: [], 2: []}
    task.damping_trace = []
    previous = task.phase
    while not task.done and not task.timed_out:
        task.step()
        cell, index = task.cell, task.guidance.target_index
        task.damping_trace.append((cell.time, cell.admittance.damping[0]))
        if previous == Phase.ALIGN and task.phase == Phase.DRILL:
            target = task.targets[index]
            task.alignment_checks.append(
                (target.axis_error(cell.tip_axis), cell.tip_position - target.point_on_axis(0.05))
            )
        if index < 3 and cell.hole_started and not cell.hole_complete:
            target = task.targets[index]
            offset = cell.tip_position - target.point
            task.lateral_offsets[index].append(np.linalg.norm(offset - (offset @ target.axis) * target.axis))
        previous = task.phase
    return task


def test_guided_trial_drills_all_three_holes(guided_trial: DrillingTask) -> None:
    metrics = guided_trial.metrics()
    assert guided_trial.done and metrics["holes_drilled"] == 3
    assert metrics["axis_error_avg"] < 0.5
    assert [p.name for _, _, p in guided_trial.guidance.events[:6]] == [
        "FREE",
        "NEAR",
        "ALIGN",
        "DRILL",
        "RETRACT",
        "FREE",
    ]


def test_alignment_ends_on_the_axis_five_centimetres_out(guided_trial: DrillingTask) -> None:
    assert len(guided_trial.alignment_checks) == 3
    for axis_error, position_error in guided_trial.alignment_checks:
        assert np.degrees(axis_error) < 0.5
        assert np.linalg.norm(position_error) < 1e-3


def test_tip_stays_on_the_axis_while_pushed_sideways(guided_trial: DrillingTask) -> None:
    """The operator pushes sideways with 30 % of the feed force (~9-15 N) the whole time."""
    for offsets in guided_trial.lateral_offsets.values():
        assert len(offsets) > 100
        assert max(offsets) < 0.5e-3


def test_damping_follows_the_papers_schedule_with_one_second_ramps(guided_trial: DrillingTask) -> None:
    trace = np.array(guided_trial.damping_trace)
    values = set(np.round(trace[:, 1]).astype(int))
    assert {100, 600, 1000} <= values
    moved = np.diff(trace[:, 0]) > 0
    rates = np.abs(np.diff(trace[:, 1]))[moved] / np.diff(trace[:, 0])[moved]
    # A ramp from 100 to 600 over 1 s moves at 500 N s/m per second, never faster than the
    # largest step of the table (900 per second).
    assert rates.max() <= 900.0 * 1.01
    assert np.isclose(rates, 500.0, rtol=0.02).any()


def test_unguided_trial_drills_with_several_degrees_of_error() -> None:
    task = DrillingTask(operator=sample_operator(HELD_OUT_SEED_START + 3), guidance=False, seed=5)
    metrics = task.run()["metrics"]
    assert metrics["holes_drilled"] == 3
    assert 1.0 < metrics["axis_error_avg"] < 20.0
    assert all(p.name != "ALIGN" for _, _, p in task.guidance.events)


def test_same_operator_seed_same_episode_to_the_last_digit() -> None:
    def run(operator_seed: int, episode_seed: int) -> tuple[dict, np.ndarray]:
        task = DrillingTask(operator=sample_operator(operator_seed), guidance=False, seed=episode_seed)
        for _ in range(300):
            task.step()
        return task.metrics(), task.cell.data.qpos.copy()

    first, again, other = run(7, 1), run(7, 1), run(8, 1)
    np.testing.assert_array_equal(first[1], again[1])
    assert first[0]["E_tot"] == again[0]["E_tot"]
    assert not np.array_equal(first[1], other[1])
    assert sample_parameters(7) == sample_parameters(7) != sample_parameters(8)


def test_bad_task_input_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="reaction_delay"):
        OperatorParameters(reaction_delay=-0.1)
    with pytest.raises(ValueError, match="stiffness"):
        OperatorParameters(stiffness=1e6)
    with pytest.raises(ValueError, match="alignment_time"):
        GuidanceConfig(alignment_time=-4.0)
    with pytest.raises(ValueError, match="near_radius"):
        GuidanceConfig(near_radius=-0.1)
    with pytest.raises(ValueError, match="lock_radius"):
        GuidanceConfig(lock_radius=0.2)
    with pytest.raises(ValueError, match="ramp_time"):
        DampingSchedule(ramp_time=-1.0)
    with pytest.raises(ValueError, match="time_limit"):
        DrillingTask(time_limit=-5.0)
    with pytest.raises(ValueError, match="phi"):
        DrillingTask(angles=((95.0, 0.0), (30.0, 10.0), (45.0, 10.0)))


def test_guided_trial_on_the_saddle() -> None:
    task = DrillingTask(operator=sample_operator(HELD_OUT_SEED_START + 3), workpiece="saddle", seed=0)
    metrics = task.run()["metrics"]
    assert metrics["holes_drilled"] == 3 and metrics["axis_error_avg"] < 0.5


def test_drill_env_never_imports_agents_or_tuning() -> None:
    """The layout of the design: the simulation knows nothing of who tunes or learns on it."""
    import ast
    from pathlib import Path

    import drill_env

    for path in Path(drill_env.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                assert name.split(".")[0] not in ("agents", "tuning"), f"{path.name} imports {name}"
