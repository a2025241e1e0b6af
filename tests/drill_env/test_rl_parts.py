"""The agent's parts of the environment without Gymnasium's env: actions, observation, reward, draws.

Each is held to a fact stated independently of its code: the action bounds of the environment's
docstring and their log scale, the observation of a task put in a known pose, the effort metric's
definition (``drill_env.metrics``) and the end cost the docstring's "Rewards" section describes.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drill_env import metrics
from drill_env.human import HELD_OUT_SEED_START, VALIDATION_SEED_START
from drill_env.rl.actions import (
    action_from_damping,
    action_from_mass,
    apply_action,
    checked_action,
    damping_from_action,
    mass_from_action,
    passive_mass,
)
from drill_env.rl.episode_start import draw_operator_seed, draw_targets
from drill_env.rl.observation import OBSERVATION_NAMES, observe
from drill_env.rl.reward import (
    REWARD_PARTS,
    RewardWeights,
    checked_reward_weights,
    episode_end_cost,
    reward_parts,
)
from drill_env.session import DrillingTask
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.posture import solve_posture
from drill_env.task.targets import DEFAULT_LOCATIONS, PAPER_ANGLES, make_target, make_targets

INDEX = {name: i for i, name in enumerate(OBSERVATION_NAMES)}
PHASES = ("phase_free", "phase_near", "phase_align", "phase_drill", "phase_retract", "phase_done")


@pytest.fixture(scope="module")
def task() -> DrillingTask:
    """A task nobody pushes (reset and give it targets before use)."""
    return DrillingTask(operator=ScriptedWrench(np.zeros(6)), seed=0)


# -- actions ----------------------------------------------------------------------------------------


def test_damping_action_spans_the_documented_bounds_on_a_log_scale() -> None:
    assert damping_from_action(np.array([-1.0, -1.0])) == pytest.approx((30.0, 1.0))
    assert damping_from_action(np.array([1.0, 1.0])) == pytest.approx((3000.0, 100.0))
    # The middle is the geometric mean, and equal steps of the action are equal ratios.
    assert damping_from_action(np.zeros(2)) == pytest.approx((np.sqrt(30.0 * 3000.0), 10.0))
    steps = [damping_from_action(np.array([a, a])) for a in (-1.0, -0.5, 0.0, 0.5, 1.0)]
    ratios = [after[0] / before[0] for before, after in itertools.pairwise(steps)]
    assert ratios == pytest.approx([100.0**0.25] * 4)
    # Beyond the bounds, asked and applied are the bounds.
    assert damping_from_action(np.array([7.0, -3.0])) == pytest.approx((3000.0, 1.0))
    np.testing.assert_allclose(action_from_damping(1e5, 0.01), [1.0, -1.0])


def test_damping_and_action_round_trip() -> None:
    rng = np.random.default_rng(0)
    for translational, rotational in zip(
        np.exp(rng.uniform(np.log(30.0), np.log(3000.0), 20)),
        np.exp(rng.uniform(np.log(1.0), np.log(100.0), 20)),
        strict=True,
    ):
        action = action_from_damping(translational, rotational)
        assert action.dtype == np.float32 and np.all(np.abs(action) <= 1.0)
        assert damping_from_action(action) == pytest.approx((translational, rotational), rel=1e-5)
    for action in rng.uniform(-1.0, 1.0, (20, 2)):
        np.testing.assert_allclose(action_from_damping(*damping_from_action(action)), action, atol=1e-6)
    # The paper's values (Table I) lie inside the action's range.
    for value in (action_from_damping(100.0, 5.0), action_from_damping(1000.0, 20.0)):
        assert np.all(np.abs(value) < 1.0)


def test_mass_action_is_linear_within_the_documented_bounds() -> None:
    np.testing.assert_allclose(mass_from_action(np.array([-1.0, -1.0])), [10.0] * 3 + [1.0] * 3)
    np.testing.assert_allclose(mass_from_action(np.array([1.0, 1.0])), [100.0] * 3 + [20.0] * 3)
    np.testing.assert_allclose(mass_from_action(np.zeros(2)), [55.0] * 3 + [10.5] * 3)
    np.testing.assert_allclose(mass_from_action(action_from_mass(50.0, 10.0)), [50.0] * 3 + [10.0] * 3)
    np.testing.assert_allclose(action_from_mass(500.0, 0.0), [1.0, -1.0])


def test_virtual_mass_rises_at_most_two_b_dt_and_falls_at_once() -> None:
    current = np.array([50.0] * 3 + [10.0] * 3)
    wanted = np.array([100.0] * 3 + [20.0] * 3)
    damping_now = np.array([100.0] * 3 + [5.0] * 3)
    ramping_to = np.array([30.0] * 3 + [20.0] * 3)
    # The lowest damping over the step's ramp bounds the rise: 30 N s/m and 5 N m s/rad.
    risen = passive_mass(wanted, current, damping_now, ramping_to, dt=0.1)
    np.testing.assert_allclose(risen, [50.0 + 2.0 * 30.0 * 0.1] * 3 + [10.0 + 2.0 * 5.0 * 0.1] * 3)
    small_step = passive_mass(np.array([50.5] * 6), current, damping_now, ramping_to, dt=0.1)
    np.testing.assert_allclose(small_step[:3], 50.5)
    lowered = passive_mass(np.full(6, 1.0), current, damping_now, ramping_to, dt=0.1)
    np.testing.assert_allclose(lowered, 1.0)


def test_bad_actions_are_refused_and_others_clipped() -> None:
    with pytest.raises(ValueError, match="finite"):
        checked_action(np.array([np.nan, 0.0]), (2,))
    with pytest.raises(ValueError, match="finite"):
        checked_action(np.array([0.0, -np.inf]), (2,))
    with pytest.raises(ValueError, match="shape"):
        checked_action(np.zeros(4), (2,))
    np.testing.assert_array_equal(checked_action([5.0, -0.5, -7.0, 1.0], (4,)), [1.0, -0.5, -1.0, 1.0])


def test_an_action_sets_the_tasks_damping_ramp_and_a_passive_mass(task: DrillingTask) -> None:
    task.set_targets(make_targets(task.cell.workpiece))
    task.reset(seed=0)
    mass_before = task.virtual_mass
    np.testing.assert_allclose(task.damping, [100.0] * 3 + [5.0] * 3)  # Table I's free motion
    apply_action(task, checked_action([-1.0, -1.0, 1.0, 1.0], (4,)), 0.1)
    np.testing.assert_allclose(task.damping_target, [30.0] * 3 + [1.0] * 3)
    np.testing.assert_allclose(task.damping, [100.0] * 3 + [5.0] * 3)  # ramped over the step, not set
    expected = mass_before + 2.0 * np.array([30.0] * 3 + [1.0] * 3) * 0.1
    np.testing.assert_allclose(task.virtual_mass, expected)
    apply_action(task, checked_action([0.0, 0.0], (2,)), 0.1)  # no mass part: the mass stays
    np.testing.assert_allclose(task.virtual_mass, expected)


# -- observation ------------------------------------------------------------------------------------


def test_observation_of_a_known_pose_reads_the_target_frame_and_phase(task: DrillingTask) -> None:
    phi, theta = np.deg2rad(30.0), np.deg2rad(10.0)
    task.set_targets(make_targets(task.cell.workpiece, ((30.0, 10.0),), ((0.0, 0.0),)))
    task.reset(seed=0)
    target = task.targets[0]
    # 8 cm out on the drilling axis, the bit along it into the sheet: inside the near radius
    # (10 cm), outside the lock radius (5 cm).
    task.cell.reset(posture=solve_posture(task.cell.model, target.point + 0.08 * target.axis, -target.axis))
    observation = observe(task)
    assert observation.dtype == np.float32 and observation.shape == (len(OBSERVATION_NAMES),)
    # The axis at polar phi and azimuth theta in (u_d, v_d, n_d), paper Fig. 4.
    axis_in_frame = np.array([np.sin(phi) * np.cos(theta), np.sin(phi) * np.sin(theta), np.cos(phi)])
    tip = observation[[INDEX["tip_x"], INDEX["tip_y"], INDEX["tip_z"]]]
    bit = observation[[INDEX["bit_x"], INDEX["bit_y"], INDEX["bit_z"]]]
    np.testing.assert_allclose(tip, 0.08 * axis_in_frame, atol=1e-5)
    np.testing.assert_allclose(bit, -axis_in_frame, atol=1e-5)
    assert observation[INDEX["distance"]] == pytest.approx(0.08, abs=1e-5)
    assert observation[INDEX["axis_error"]] == pytest.approx(0.0, abs=1e-4)
    assert [observation[INDEX[name]] for name in PHASES] == [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert observation[INDEX["log_damping"]] == pytest.approx(2.0)  # 100 N s/m
    assert observation[INDEX["log_rotational_damping"]] == pytest.approx(np.log10(5.0))
    assert observation[INDEX["haptic_guidance"]] == 1.0
    assert observation[INDEX["hole_progress"]] == 0.0 and observation[INDEX["holes_done"]] == 0.0
    # The guidance's next update sees the tip within the near radius.
    task.advance(1)
    assert [observe(task)[INDEX[name]] for name in PHASES] == [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]


def test_observation_is_clipped_at_the_documented_bounds(task: DrillingTask) -> None:
    # A target 10 m away along world x, its u_d along world y: the tip is ~9.4 m off along v_d
    # (= n_d x u_d = -x), beyond the 3 m bound of positions, and its distance beyond 3 sqrt(3) m.
    far = make_target(np.array([10.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), 0.0, 0.0)
    task.set_targets([far])
    task.reset(seed=0)
    tip = task.cell.tip_position
    assert 10.0 - tip[0] > 3.0 * np.sqrt(3.0)
    observation = observe(task)
    assert observation[INDEX["tip_x"]] == pytest.approx(tip[1], abs=1e-6)
    assert observation[INDEX["tip_y"]] == np.float32(3.0)
    assert observation[INDEX["tip_z"]] == pytest.approx(tip[2], abs=1e-6)
    assert observation[INDEX["distance"]] == np.float32(3.0 * np.sqrt(3.0))


# -- reward -----------------------------------------------------------------------------------------


def test_reward_parts_are_minus_the_weighted_increments_of_the_published_sums() -> None:
    change = np.zeros(metrics.SIZE)
    change[metrics.EFFORT_FORCE], change[metrics.EFFORT_TORQUE] = 2.0, 0.5
    change[metrics.OSCILLATION_ENERGY] = 3.0
    change[metrics.TICKS] = 100.0
    weights = RewardWeights(effort=2.0, instability=0.5, time=0.1, hole=10.0)
    parts = reward_parts(weights, change, elapsed=0.1, holes_completed=1, end_cost=0.0)
    assert tuple(parts) == REWARD_PARTS
    assert parts == pytest.approx(
        {"effort": -5.0, "instability": -1.5, "time": -0.01, "holes": 10.0, "safety": 0.0}
    )


def test_reward_of_a_task_step_is_its_effort_by_definition_and_its_time() -> None:
    """E = integral of sum_i |F_h,i v_i| dt, human-sensor wrench about the handle times the
    handle's twist (``drill_env.metrics``), summed here tick by tick from the cell's readings."""
    task = DrillingTask(operator=ScriptedWrench(np.array([-20.0, 5.0, 0.0, 0.0, 0.0, 0.5])), seed=0)
    task.advance(300)  # past the start's transient
    sums_before, time_before = task.metric_sums, task.cell.time
    effort = 0.0
    for _ in range(100):  # one step at 10 Hz
        task.advance(1)
        effort += float(np.sum(np.abs(task.cell.human_wrench * task.cell.handle_twist))) * task.cell.dt
    assert effort > 0.1
    weights = RewardWeights()
    parts = reward_parts(
        weights, task.metric_sums - sums_before, task.cell.time - time_before, 0, end_cost=0.0
    )
    assert parts["effort"] == pytest.approx(-weights.effort * effort, rel=1e-9)
    assert parts["time"] == pytest.approx(-weights.time * 0.1)


def test_unfinished_work_costs_each_hole_its_worth_effort_and_time_plus_the_stop() -> None:
    # Defaults, per the docstring: a hole is worth 10, and would have cost 40 J and 60 s at 0.1/s;
    # a safety stop costs 300 on top.
    defaults = RewardWeights()
    for holes_left in range(4):
        per_hole = 10.0 + 1.0 * 40.0 + 0.1 * 60.0
        assert episode_end_cost(defaults, holes_left, stopped=True, truncated=False) == pytest.approx(
            holes_left * per_hole + 300.0
        )
        assert episode_end_cost(defaults, holes_left, stopped=False, truncated=True) == pytest.approx(
            holes_left * per_hole
        )
        assert episode_end_cost(defaults, holes_left, stopped=False, truncated=False) == 0.0
    assert episode_end_cost(defaults, 3, stopped=True, truncated=False) == pytest.approx(468.0)
    weights = RewardWeights(
        effort=0.5, time=2.0, hole=3.0, safety=7.0, unfinished_hole_effort=10.0, unfinished_hole_time=4.0
    )
    assert episode_end_cost(weights, 2, stopped=True, truncated=False) == pytest.approx(
        2 * (3.0 + 0.5 * 10.0 + 2.0 * 4.0) + 7.0
    )


def test_reward_weights_argument_takes_weights_a_dict_or_none() -> None:
    assert checked_reward_weights(None) == RewardWeights()
    assert checked_reward_weights({"time": 0.5}) == RewardWeights(time=0.5)
    weights = RewardWeights(hole=1.0)
    assert checked_reward_weights(weights) is weights
    with pytest.raises(ValueError, match="speed"):
        checked_reward_weights({"speed": 1.0})
    with pytest.raises(TypeError, match="reward_weights"):
        checked_reward_weights([1.0])


# -- episode start ----------------------------------------------------------------------------------


def test_operator_seeds_come_from_the_asked_population() -> None:
    rng = np.random.default_rng(0)
    training = [draw_operator_seed(rng, "training") for _ in range(200)]
    validation = [draw_operator_seed(rng, "validation") for _ in range(200)]
    held_out = [draw_operator_seed(rng, "held_out") for _ in range(200)]
    assert all(0 <= seed < VALIDATION_SEED_START for seed in training)
    assert all(VALIDATION_SEED_START <= seed < HELD_OUT_SEED_START for seed in validation)
    assert all(HELD_OUT_SEED_START <= seed < 2 * HELD_OUT_SEED_START for seed in held_out)
    # Over the whole range, not only its start: the draws spread across each part.
    assert max(training) > VALIDATION_SEED_START // 2 and min(validation) < VALIDATION_SEED_START + 50_000


def test_drawn_targets_keep_the_polar_angles_and_stay_near_the_defaults(task: DrillingTask) -> None:
    workpiece = task.cell.workpiece
    rng = np.random.default_rng(0)
    for _ in range(5):
        targets = draw_targets(workpiece, PAPER_ANGLES, rng)
        for target, (phi, theta), (x, y) in zip(targets, PAPER_ANGLES, DEFAULT_LOCATIONS, strict=True):
            assert np.rad2deg(target.phi) == pytest.approx(phi)
            assert abs(np.rad2deg(target.theta) - theta) <= 20.0
            local = workpiece.to_local(target.point)
            assert abs(local[0] - x) <= 0.02 + 1e-4 and abs(local[1] - y) <= 0.02 + 1e-4
