"""Joint postures that put the drill tip at a place, pointing a way (inverse kinematics, offline).

Used to start the robot somewhere other than home (tests, scripted scenes, alignment targets);
the 1 kHz loop has its own resolved-rate IK (``drill_env.sim.ik``). The tool's roll about its axis
is the home posture's, turned by the smallest rotation that takes the home axis to the asked one,
so the handle stays on the operator's side.
"""

from __future__ import annotations

import mujoco
import numpy as np

from drill_env.errors import BadValueError
from drill_env.sim.elasticity import link_joint_inertia, rigid_joint_inertia
from drill_env.sim.robot import HOME_POSTURE, POSITION_LIMITS


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    v = np.cross(a, b)
    c = float(a @ b)
    if c < -1.0 + 1e-12:
        raise BadValueError("the asked axis is opposite the home axis; no unique smallest rotation")
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def solve_posture(
    model: mujoco.MjModel,
    tip_position: np.ndarray,
    tip_axis: np.ndarray = (0.0, 0.0, -1.0),
    *,
    site: str = "drill_tip",
    initial: np.ndarray = HOME_POSTURE,
    iterations: int = 300,
    tolerance: float = 1e-7,
) -> np.ndarray:
    """Joint angles putting ``site`` at ``tip_position`` with its z axis along ``tip_axis``.

    Damped least squares on the 6-D pose error with a null-space pull toward ``initial``; raises
    ``ValueError`` when the pose is out of reach or would need a joint beyond its limits.
    """
    target = np.asarray(tip_position, dtype=float)
    axis = np.asarray(tip_axis, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise BadValueError(f"tip_position must be a finite 3-vector, got {tip_position!r}")
    if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-9:
        raise BadValueError(f"tip_axis must be a finite non-zero 3-vector, got {tip_axis!r}")
    axis = axis / np.linalg.norm(axis)
    data = mujoco.MjData(model)
    site_id = model.site(site).id
    q = np.asarray(initial, dtype=float).copy()
    data.qpos[:7] = q
    mujoco.mj_kinematics(model, data)
    home_rotation = data.site_xmat[site_id].reshape(3, 3).copy()
    target_rotation = _rotation_between(home_rotation[:, 2], axis) @ home_rotation
    jac_position = np.zeros((3, model.nv))
    jac_rotation = np.zeros((3, model.nv))
    error = np.full(6, np.inf)
    for _ in range(iterations):
        data.qpos[:7] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        rotation = data.site_xmat[site_id].reshape(3, 3)
        rotation_error = 0.5 * sum(np.cross(rotation[:, i], target_rotation[:, i]) for i in range(3))
        error = np.concatenate([target - data.site_xpos[site_id], rotation_error])
        if error @ error < tolerance**2:
            break
        mujoco.mj_jacSite(model, data, jac_position, jac_rotation, site_id)
        jacobian = np.vstack([jac_position, jac_rotation])[:, :7]
        gram = jacobian @ jacobian.T + 1e-6 * np.eye(6)
        step = jacobian.T @ np.linalg.solve(gram, error)
        pseudo_inverse = jacobian.T @ np.linalg.inv(gram)
        null = (np.eye(7) - pseudo_inverse @ jacobian) @ (np.asarray(initial) - q)
        q = q + step + 0.1 * null
    if error @ error > 1e-8:
        raise BadValueError(
            f"tip pose {target.tolist()} along {axis.tolist()} is out of reach "
            f"(residual {np.linalg.norm(error):.2e})"
        )
    if np.any(np.abs(q) > POSITION_LIMITS):
        raise BadValueError(f"tip pose {target.tolist()} needs joints beyond their limits: {q.round(3)}")
    return q


def tip_apparent_masses(model: mujoco.MjModel, data: mujoco.MjData, rotors: bool = True) -> np.ndarray:
    """The arm's apparent mass at the drill tip along world x, y and z in the posture ``data``
    holds [kg]: the diagonal of the operational-space inertia (J M^-1 J^T)^-1 of the tip's full
    twist, the mass felt along that axis with the other five held still (link inertias and the
    drill, and with ``rotors`` each joint's reflected rotor inertia: the rigid arm's mass; without,
    the mass beyond the joints' compliance, Keemink et al.'s m_r gamma)."""
    inertia = rigid_joint_inertia(model, data) if rotors else link_joint_inertia(model, data)
    position = np.zeros((3, model.nv))
    rotation = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, position, rotation, model.site("drill_tip").id)
    jacobian = np.vstack([position, rotation])[:, :7]
    return np.diag(np.linalg.inv(jacobian @ np.linalg.solve(inertia, jacobian.T)))[:3].copy()
