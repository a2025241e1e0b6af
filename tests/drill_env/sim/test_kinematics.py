"""The iiwa 7 R800 model against its published kinematics, inertias and limits."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from drill_env.sim import robot, tick
from drill_env.sim.posture import solve_posture
from drill_env.sim.scene import ASSETS
from drill_env.sim.state import STATE_SIZE

# KUKA "LBR iiwa technical data" (via RobotLocomotion/models iiwa_description/README.md).
DATASHEET_RANGE_DEG = [170, 120, 170, 120, 170, 120, 175]
DATASHEET_VELOCITY_DEG_S = [98, 98, 100, 130, 140, 180, 180]
DATASHEET_TORQUE_NM = [176, 176, 110, 110, 110, 40, 40]


@pytest.fixture(scope="module")
def robot_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSETS / "iiwa7.xml"))


def test_flange_is_1266_mm_above_the_base_on_its_axis_at_zero(robot_model: mujoco.MjModel) -> None:
    data = mujoco.MjData(robot_model)
    mujoco.mj_kinematics(robot_model, data)
    flange = data.site("flange").xpos - data.body("iiwa_link_0").xpos
    assert flange[2] == pytest.approx(1.266, abs=1e-3)
    assert np.hypot(flange[0], flange[1]) < 1e-6


def test_joint_axes_and_heights_match_published_kinematics(robot_model: mujoco.MjModel) -> None:
    data = mujoco.MjData(robot_model)
    mujoco.mj_kinematics(robot_model, data)
    axes = np.array([[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1]])
    np.testing.assert_allclose(data.xaxis[:7], axes, atol=1e-12)
    # d1 = 0.340, d3 = d5 = 0.400: A2 at 0.340 m, A4 at 0.740 m, A6 at 1.140 m.
    np.testing.assert_allclose(data.xanchor[[1, 3, 5], 2], [0.340, 0.740, 1.140], atol=1e-9)


def test_total_mass_is_the_catalogue_weight(robot_model: mujoco.MjModel) -> None:
    assert robot_model.body_mass.sum() == pytest.approx(23.9, abs=0.01)


def test_limits_equal_the_datasheet(robot_model: mujoco.MjModel) -> None:
    for j, name in enumerate(robot.JOINT_NAMES):
        joint = robot_model.joint(name)
        np.testing.assert_allclose(joint.range, np.deg2rad([-1, 1]) * DATASHEET_RANGE_DEG[j], atol=1e-5)
        actuator = robot_model.actuator(robot.ACTUATOR_NAMES[j])
        np.testing.assert_allclose(actuator.forcerange, [-DATASHEET_TORQUE_NM[j], DATASHEET_TORQUE_NM[j]])
    velocity = robot_model.numeric("iiwa_velocity_limit").data
    np.testing.assert_allclose(velocity, np.deg2rad(DATASHEET_VELOCITY_DEG_S), atol=1e-4)
    np.testing.assert_allclose(robot.VELOCITY_LIMITS, velocity, atol=1e-4)
    np.testing.assert_allclose(robot.POSITION_LIMITS, np.deg2rad(DATASHEET_RANGE_DEG))
    np.testing.assert_allclose(robot.TORQUE_LIMITS, DATASHEET_TORQUE_NM)


def test_cell_keeps_the_robot_names_and_limits(idle_cell) -> None:
    model = idle_cell.model
    for name in [f"iiwa_link_{i}" for i in range(8)]:
        assert model.body(name).id >= 0
    for name in ("flange", "drill_tip", "handle"):
        assert model.site(name).id >= 0
    for name in ("interaction_force", "interaction_torque", "human_force", "human_torque"):
        assert model.sensor(name).dim[0] == 3
    for j, name in enumerate(robot.ACTUATOR_NAMES):
        np.testing.assert_allclose(
            model.actuator(name).forcerange, [-DATASHEET_TORQUE_NM[j], DATASHEET_TORQUE_NM[j]]
        )
        assert model.jnt_actgravcomp[j]


def test_home_posture_points_the_drill_down_at_its_documented_place(idle_cell) -> None:
    idle_cell.reset()
    np.testing.assert_allclose(idle_cell.tip_position, [0.45, 0.0, 0.40], atol=1e-4)
    np.testing.assert_allclose(idle_cell.tip_axis, [0.0, 0.0, -1.0], atol=1e-4)


def test_servo_gains_give_the_configured_bandwidth(idle_cell) -> None:
    model = idle_cell.model
    omega = 2 * np.pi * idle_cell.inner_loop.servo_frequency
    for j, name in enumerate(robot.ACTUATOR_NAMES):
        kp = model.actuator(name).gainprm[0]
        kv = -model.actuator(name).biasprm[2]
        inertia = idle_cell.joint_inertia[j]
        assert np.sqrt(kp / inertia) == pytest.approx(omega, rel=1e-9)
        assert kv / (2 * np.sqrt(kp * inertia)) == pytest.approx(idle_cell.inner_loop.servo_damping_ratio)


def test_compiled_tip_jacobian_matches_mujoco(idle_cell) -> None:
    """The tick's Jacobian (from joint axes and anchors) against mj_jacSite at random postures."""
    model = idle_cell.model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    site = model.site("drill_tip").id
    for _ in range(10):
        data.qpos[:7] = rng.uniform(-1, 1, 7) * robot.POSITION_LIMITS * 0.9
        data.qvel[:7] = rng.normal(size=7)
        mujoco.mj_forward(model, data)
        jacobian = np.empty((6, 7))
        state = np.zeros(STATE_SIZE)
        robot.tool_kinematics(
            data.qvel, data.site_xpos, data.xanchor, data.xaxis, idle_cell._indices, jacobian, state
        )
        jac_position = np.zeros((3, model.nv))
        jac_rotation = np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jac_position, jac_rotation, site)
        np.testing.assert_allclose(jacobian, np.vstack([jac_position, jac_rotation])[:, :7], atol=1e-12)
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, site, velocity, 0)
        np.testing.assert_allclose(
            state[tick.TIP_TWIST], np.concatenate([velocity[3:], velocity[:3]]), atol=1e-10
        )


def test_posture_solver_reaches_tilted_poses(idle_cell) -> None:
    axis = np.array([np.sin(np.deg2rad(30)), 0.0, -np.cos(np.deg2rad(30))])
    q = solve_posture(idle_cell.model, [0.55, 0.05, 0.30], axis)
    data = mujoco.MjData(idle_cell.model)
    data.qpos[:7] = q
    mujoco.mj_kinematics(idle_cell.model, data)
    np.testing.assert_allclose(data.site("drill_tip").xpos, [0.55, 0.05, 0.30], atol=1e-5)
    np.testing.assert_allclose(data.site("drill_tip").xmat.reshape(3, 3)[:, 2], axis, atol=1e-5)
    with pytest.raises(ValueError, match="out of reach"):
        solve_posture(idle_cell.model, [2.0, 0.0, 0.3])
