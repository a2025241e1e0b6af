"""The elastic joints against what is known without the simulation: the natural frequencies of
the links on their springs (a generalised eigenproblem of the stated stiffness and MuJoCo's
inertia), the static compliance of springs and servo in series, and the rigid arm as the limit."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from drill_env.errors import BadValueError
from drill_env.sim.cell import DrillingCell
from drill_env.sim.elasticity import JointElasticity, locked_rotor_frequencies, rotor_dofs, rotor_positions
from drill_env.sim.operator_protocol import ScriptedWrench


def _dominant_frequency(signal: np.ndarray, dt: float) -> float:
    """Frequency of the largest peak of ``signal``'s spectrum [Hz], refined by a parabola."""
    window = np.hanning(signal.size)
    spectrum = np.abs(np.fft.rfft((signal - signal.mean()) * window, n=8 * signal.size))
    k = int(np.argmax(spectrum[1:])) + 1
    a, b, c = np.log(spectrum[k - 1 : k + 2])
    offset = 0.5 * (a - c) / (a - 2 * b + c)
    return (k + offset) / (8 * signal.size * dt)


@pytest.mark.parametrize("mode", [0, 1])
def test_a_link_rings_on_its_spring_at_the_analytic_frequency(mode: int) -> None:
    """Rotors held (put back after every step), servo off, springs undamped: the links
    released along a mode shape ring at sqrt(eig(M_links^-1 K)), computed from MuJoCo's
    joint-space inertia and the stated stiffness, not from the simulated motion."""
    cell = DrillingCell(joint_elasticity=JointElasticity(damping_ratio=0.0))
    model = cell.model
    rotors, rotor_angle_at = rotor_dofs(model), rotor_positions(model)
    model.actuator_gainprm[:, 0] = 0.0
    model.actuator_biasprm[:, 1:3] = 0.0
    data = mujoco.MjData(model)  # no cell's context: the control callback leaves it alone
    data.qpos[:] = cell.data.qpos
    mujoco.mj_forward(model, data)
    inertia = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, inertia)
    stiffness = np.diag(model.tendon_stiffness)
    eigenvalues, shapes = np.linalg.eig(np.linalg.solve(inertia[:7, :7], stiffness))
    order = np.argsort(eigenvalues.real)
    expected = np.sqrt(eigenvalues.real[order[mode]]) / (2 * np.pi)
    shape = shapes[:, order[mode]].real
    assert locked_rotor_frequencies(model, data)[mode] / (2 * np.pi) == pytest.approx(expected, rel=1e-9)
    data.qpos[:7] += 1e-4 * shape / np.abs(shape).max()
    modal = np.empty(4000)
    rotor_angles = data.qpos[rotor_angle_at].copy()
    for i in range(modal.size):
        mujoco.mj_step(model, data)
        data.qpos[rotor_angle_at] = rotor_angles
        data.qvel[rotors] = 0.0
        modal[i] = shape @ (data.qpos[:7] - cell.data.qpos[:7])
    assert _dominant_frequency(modal, model.opt.timestep) == pytest.approx(expected, rel=0.01)


def test_a_force_at_the_handle_deflects_springs_and_servo_in_series() -> None:
    """Admittance off, the servo holding its reference: 20 N at the handle turns each joint by
    tau_j (1/k_j + 1/kp_j), tau = J^T F, and the handle moves by J of that (small deflections)."""
    force = np.array([0.0, 20.0, -20.0])
    moved = {}
    for elastic in (False, True):
        cell = DrillingCell(ScriptedWrench([*force, 0.0, 0.0, 0.0]), joint_elasticity=elastic)
        cell.set_admittance_enabled(False)
        model, data = cell.model, cell.data
        start = data.site_xpos[model.site("handle").id].copy()
        jacobian = np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacobian, None, model.site("handle").id)
        jacobian = jacobian[:, :7]
        compliance = 1.0 / model.actuator_gainprm[:7, 0]
        if elastic:
            compliance = compliance + 1.0 / model.tendon_stiffness
        expected = jacobian @ (compliance * (jacobian.T @ force))
        cell.step(3000)
        moved[elastic] = data.site_xpos[model.site("handle").id] - start
        np.testing.assert_allclose(moved[elastic], expected, rtol=0.03, atol=2e-5)
    # The springs add a compliance of the same order as the servo's (1 degree at 2x torque).
    assert np.linalg.norm(moved[True]) > 1.3 * np.linalg.norm(moved[False])


@pytest.mark.parametrize(
    "wrench", [[20.0, 0, 0, 0, 0, 0], [0, -20.0, 0, 0, 0, 0], [0, 0, 20.0, 0, 0, 0], [0, 0, 0, 2.0, 0, 0]]
)
def test_very_stiff_joints_reproduce_the_rigid_arms_step_response_within_a_percent(
    wrench: list[float],
) -> None:
    """The stiffest joints the 1 ms step integrates (0.15 degrees at the datasheet torque, the
    wrist's mode near 300 Hz): a push at the handle moves the tool as the rigid arm does."""
    paths = {}
    for elastic in (False, JointElasticity(deflection_at_torque_limit=np.deg2rad(0.15))):
        cell = DrillingCell(ScriptedWrench(wrench), joint_elasticity=elastic)
        tip = cell.model.site("drill_tip").id
        start = cell.data.site_xpos[tip].copy()
        path = np.empty((1500, 3))
        angle = np.empty(1500)
        axis0 = cell.tip_axis
        for i in range(path.shape[0]):
            cell.step()
            path[i] = cell.data.site_xpos[tip] - start
            angle[i] = np.arccos(np.clip(axis0 @ cell.tip_axis, -1.0, 1.0))
        paths[bool(elastic)] = (path, angle)
    rigid, stiff = paths[False], paths[True]
    signal = rigid[1] if wrench[3] else rigid[0]
    other = stiff[1] if wrench[3] else stiff[0]
    assert np.abs(other - signal).max() <= 0.01 * np.abs(signal).max()


def test_bad_elasticity_is_refused_by_name() -> None:
    with pytest.raises(BadValueError, match="deflection_at_torque_limit"):
        JointElasticity(deflection_at_torque_limit=-0.01)
    with pytest.raises(BadValueError, match="damping_ratio"):
        JointElasticity(damping_ratio=float("nan"))
    with pytest.raises(BadValueError, match="joint_elasticity"):
        DrillingCell(joint_elasticity="stiff")  # type: ignore[arg-type]
    with pytest.raises(BadValueError, match="too stiff for the 1 ms step"):
        DrillingCell(joint_elasticity=JointElasticity(deflection_at_torque_limit=np.deg2rad(0.05)))
