"""The full 1 kHz cell: guiding in free space, sensing, drift, seeds, and bad input."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from drill_env.sim import hand as hand_layout
from drill_env.sim.admittance import AdmittanceConfig
from drill_env.sim.cell import DrillingCell
from drill_env.sim.hand import HandCommand
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.posture import solve_posture


def test_push_reaches_the_admittance_speed_and_the_sensor_reads_the_push(pushed_cell: DrillingCell) -> None:
    """20 N along x at the handle, b = 100 N s/m, rotation held by a high rotational damping."""
    cell = pushed_cell
    cell.set_damping(100.0, 1e4)
    start_axis = cell.tip_axis
    # 2 s: past the 0.5 s rise (5 m/b), before joint 6 brakes for its stop at ~2.5 s.
    cell.step(2000)
    velocity = cell.tip_twist[:3]
    assert velocity[0] == pytest.approx(-20.0 / 100.0, rel=0.05)
    assert np.linalg.norm(velocity[1:]) < 0.01 * np.linalg.norm(velocity)
    assert cell.interaction_wrench[0] == pytest.approx(-20.0, abs=1.0)
    assert np.linalg.norm(cell.interaction_wrench[1:3]) < 1.0
    assert cell.human_wrench[0] == pytest.approx(-20.0, abs=1.0)
    assert np.degrees(np.arccos(np.clip(start_axis @ cell.tip_axis, -1, 1))) < 1.0


def test_untouched_tool_drifts_less_than_a_millimetre_in_ten_seconds(idle_cell: DrillingCell) -> None:
    idle_cell.reset(seed=4)
    start = idle_cell.tip_position
    idle_cell.step(10_000)
    assert np.linalg.norm(idle_cell.tip_position - start) < 1e-3


@pytest.mark.parametrize("tip", [[0.45, 0.0, 0.40], [0.5, 0.15, 0.35], [0.4, -0.2, 0.45]])
def test_resting_tool_reads_about_zero_in_any_pose(idle_cell: DrillingCell, tip: list[float]) -> None:
    """Gravity compensation of the payload below each sensor, with the tool tilted too."""
    axis = np.array([0.3, -0.2, -1.0])
    idle_cell.reset(seed=1, posture=solve_posture(idle_cell.model, tip, axis))
    true_reading = idle_cell.true_sensor_wrenches()
    assert np.linalg.norm(true_reading[:3]) > 15.0  # the sensor does carry the 2 kg payload
    idle_cell.step(300)
    assert np.linalg.norm(idle_cell.interaction_wrench[:3]) < 0.3
    assert np.linalg.norm(idle_cell.human_wrench[:3]) < 0.3
    assert np.linalg.norm(idle_cell.interaction_wrench[3:]) < 0.05


def test_inertia_compensation_holds_while_the_tool_accelerates() -> None:
    """Interaction sensor = applied wrench while the tool speeds up (payload inertia removed)."""
    push = np.array([0.0, 15.0, 0.0, 0.0, 0.0, 0.0])
    cell = DrillingCell(ScriptedWrench(push), seed=2)
    cell.set_damping(30.0, 1e4)
    errors, speeds = [], []
    for _ in range(600):
        cell.step()
        errors.append(np.linalg.norm(cell.human_wrench[:3] - push[:3]))
        speeds.append(cell.tip_twist[1])
    assert speeds[-1] > 0.1
    assert np.max(errors[50:]) < 0.6


def test_torque_at_the_handle_turns_the_tool_at_the_rotational_admittance_rate() -> None:
    torque = 2.0
    cell = DrillingCell(ScriptedWrench([0.0, 0.0, 0.0, 0.0, 0.0, torque]), seed=0)
    cell.set_damping(1e5, 5.0)
    cell.step(5000)
    assert cell.tip_twist[5] == pytest.approx(torque / 5.0 * (1 - np.exp(-5.0 * 5.0 / 10.0)), rel=0.05)


def test_same_seed_same_run_different_seed_different_noise() -> None:
    def run(seed: int) -> np.ndarray:
        cell = DrillingCell(ScriptedWrench([3.0, 1.0, 0.0, 0.0, 0.0, 0.1]), seed=seed)
        trace = []
        for _ in range(50):
            cell.step(10)
            trace.append(np.concatenate([cell.data.qpos[:7], cell.interaction_wrench]))
        return np.array(trace)

    first, again, other = run(11), run(11), run(12)
    np.testing.assert_array_equal(first, again)
    assert np.max(np.abs(first - other)) > 0.0


def test_reset_with_a_seed_reproduces_the_run(pushed_cell: DrillingCell) -> None:
    pushed_cell.reset(seed=5)
    pushed_cell.step(300)
    first = pushed_cell.data.qpos.copy()
    pushed_cell.reset(seed=5)
    pushed_cell.step(300)
    np.testing.assert_array_equal(pushed_cell.data.qpos, first)


def test_no_mujoco_warnings_under_varied_pushes() -> None:
    class Varied:
        def reset(self, rng: np.random.Generator) -> None:
            self.rng = rng

        def act(self, tool, display) -> HandCommand:
            return HandCommand(
                feedforward=np.concatenate([self.rng.normal(0, 15, 3), self.rng.normal(0, 1, 3)])
            )

    for workpiece in ("cylinder", "saddle"):
        cell = DrillingCell(Varied(), workpiece=workpiece, seed=0)
        cell.step(3000)
        assert all(w.number == 0 for w in cell.data.warning), workpiece
        assert np.all(np.isfinite(cell.data.qpos))
        assert np.all(np.abs(cell.data.actuator_force) <= cell.model.actuator_forcerange[:, 1] + 1e-9)


@pytest.mark.parametrize("push", [60.0, 300.0])
def test_joint_reference_never_outruns_the_velocity_limits(push: float) -> None:
    """The inner loop scales the joint rates down to the datasheet limits; under a push the
    servos can hold (60 N) the arm follows them; a 300 N shove overpowers the torque limits, as a
    person can backdrive a real arm, but the reference still keeps to its limits."""
    from drill_env.sim.robot import VELOCITY_LIMITS

    cell = DrillingCell(
        ScriptedWrench([0.0, push, 0.0, 0.0, 0.0, 0.0]),
        seed=0,
        admittance=AdmittanceConfig(mass=10.0, damping=10.0, rotational_damping=1e4),
    )
    reference_rate = np.zeros(7)
    actual_rate = np.zeros(7)
    previous = cell.joint_reference
    for _ in range(600):
        cell.step()
        reference_rate = np.maximum(reference_rate, np.abs(cell.joint_reference - previous) / cell.dt)
        actual_rate = np.maximum(actual_rate, np.abs(cell.data.qvel[:7]))
        previous = cell.joint_reference
    assert np.all(reference_rate <= VELOCITY_LIMITS * (1 + 1e-9))
    assert np.max(reference_rate / VELOCITY_LIMITS) == pytest.approx(1.0)
    if push <= 60.0:
        assert np.all(actual_rate <= VELOCITY_LIMITS * 1.15)


def test_bad_input_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="workpiece"):
        DrillingCell(workpiece="sphere")
    with pytest.raises(ValueError, match="wrench"):
        ScriptedWrench([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="wrench"):
        ScriptedWrench([1.0, 2.0])
    with pytest.raises(ValueError, match="operator"):
        DrillingCell(operator=object())
    with pytest.raises(ValueError, match="initial_posture"):
        DrillingCell(initial_posture=np.full(7, 3.0))

    class Broken:
        def reset(self, rng: np.random.Generator) -> None:
            pass

        def act(self, tool, display) -> HandCommand:
            return HandCommand(feedforward=np.array([0.0, np.inf, 0.0, 0.0, 0.0, 0.0]))

    cell = DrillingCell(Broken())
    with pytest.raises(ValueError, match="feedforward"):
        cell.step()
    with pytest.raises(ValueError, match="translational"):
        cell.set_damping(-1.0, 5.0)
    with pytest.raises(ValueError, match="rotational"):
        cell.set_damping(100.0, np.nan)
    with pytest.raises(ValueError, match="twist"):
        cell.set_commanded_twist(np.zeros(5))


def test_commanded_twist_moves_the_robot_with_the_admittance_off(idle_cell: DrillingCell) -> None:
    idle_cell.reset(seed=0)
    idle_cell.set_admittance_enabled(False)
    idle_cell.set_commanded_twist(np.array([0.0, 0.05, 0.0, 0.0, 0.0, 0.0]))
    start = idle_cell.tip_position
    idle_cell.step(1000)
    moved = idle_cell.tip_position - start
    idle_cell.set_commanded_twist(np.zeros(6))
    idle_cell.set_admittance_enabled(True)
    assert moved[1] == pytest.approx(0.05 * (1.0 - 0.005 - 0.02), abs=0.004)
    assert abs(moved[0]) < 1e-3 and abs(moved[2]) < 1e-3


def test_model_data_are_mujocos(idle_cell: DrillingCell) -> None:
    assert isinstance(idle_cell.model, mujoco.MjModel)
    assert isinstance(idle_cell.data, mujoco.MjData)
    assert idle_cell.model.opt.timestep == pytest.approx(0.001)


def test_hand_commands_are_checked_by_name() -> None:
    buffer = np.zeros(hand_layout.COMMAND_SIZE)
    with pytest.raises(ValueError, match="position"):
        HandCommand(position=np.array([1.0, 2.0])).pack(buffer)
    with pytest.raises(ValueError, match="position"):
        HandCommand(position=5.0).pack(buffer)
    with pytest.raises(ValueError, match="stiffness"):
        HandCommand(stiffness=np.ones(4)).pack(buffer)
    with pytest.raises(ValueError, match="mass"):
        HandCommand(mass=-1.0).pack(buffer)
    with pytest.raises(ValueError, match="velocity"):
        HandCommand(velocity=np.array([0.0, np.nan, 0.0])).pack(buffer)
    HandCommand(stiffness=300.0, damping=np.eye(3) * 20.0).pack(buffer)
    np.testing.assert_array_equal(buffer[hand_layout.STIFFNESS], (np.eye(3) * 300.0).ravel())


def test_command_latency_and_servo_lag_show_in_the_motion() -> None:
    """A step of commanded twist: nothing moves for the 5 ms latency; then the 12 Hz servo
    follows, reaching the commanded speed within a fraction of a second (rigid joints: elastic
    ones add their springs' lag, ``test_elasticity``)."""
    idle_cell = DrillingCell(None, seed=0, joint_elasticity=False)
    idle_cell.set_admittance_enabled(False)
    idle_cell.set_commanded_twist(np.array([0.0, 0.02, 0.0, 0.0, 0.0, 0.0]))
    speeds = []
    for _ in range(300):
        idle_cell.step()
        speeds.append(idle_cell.tip_twist[1])
    idle_cell.set_commanded_twist(np.zeros(6))
    idle_cell.set_admittance_enabled(True)
    speeds = np.array(speeds)
    latency = idle_cell.inner_loop.latency_ticks(idle_cell.dt)
    assert np.all(np.abs(speeds[:latency]) < 1e-6)
    assert speeds[latency + 10] > 1e-4
    assert speeds[-1] == pytest.approx(0.02, rel=0.05)
    # The servo's lag: the speed gets to 63 % in roughly its time constant, tens of milliseconds.
    rise = (np.argmax(speeds > 0.63 * 0.02) - latency) * idle_cell.dt
    assert 0.005 < rise < 0.08


def test_resting_sensor_noise_matches_its_model(idle_cell: DrillingCell) -> None:
    """At rest, the filtered force's spread is the raw noise (with quantisation) over sqrt(N)."""
    idle_cell.reset(seed=3)
    samples = []
    for _ in range(3000):
        idle_cell.step()
        samples.append(idle_cell.interaction_wrench[:3])
    config = idle_cell.sensor_config
    raw = np.sqrt(config.force_noise**2 + config.force_resolution**2 / 12.0)
    expected = raw / np.sqrt(config.filter_length)
    spread = np.array(samples)[500:].std(axis=0)
    np.testing.assert_allclose(spread, expected, rtol=0.15)
