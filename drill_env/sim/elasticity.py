"""The iiwa's elastic joints: a rotor behind each joint, coupled to its link through a spring.

The iiwa's joints are series elastic (harmonic drive and a joint torque sensor between motor and
link, PARAMETERS.md 1.4), and its position servo acts on the motor. That compliance is what puts a
floor under the virtual mass an admittance can render (Keemink et al. 2018, section 6.7: no passive
inertia below the mass beyond the compliance). Modelled after Spong's reduced elastic-joint model
(1987): each joint ``i`` gets a rotor, a hinge of its own carrying the reflected rotor inertia
``B_i`` (the rigid model's armature, moved there), and the link and its rotor are tied by a fixed
MuJoCo tendon of length ``q_i - theta_i`` with stiffness ``k_i`` and damping ``d_i``:

    B_i theta_i'' = tau_servo,i - k_i (theta_i - q_i) - d_i (theta_i' - q_i'),
    M(q) q'' + c + g = k (theta - q) + d (theta' - q') + J^T F_ext.

The servo (``drill_env.sim.robot``: ``kp (q_ref - theta) - kv theta'``) acts on the rotor, where
the real one acts; the inverse kinematics reads the link angles. Gravity is
compensated on the links (``gravcomp``), so the springs carry the dynamic load and the hand's, not
the arm's weight (a real controller compensates the static deflection too). The rotors' own
gyroscopic coupling with the links is neglected, as in Spong's model; the rotor bodies sit at the
world origin, have no geometry, and their centres of mass lie on their axes.

No per-joint stiffness of the iiwa 7 has been published that this project found (PARAMETERS.md
1.4 lists Chawda and Niemeyer's finding that the joints are elastic, without numbers). The
stiffness is therefore stated as an assumption with a range: each joint deflects
``deflection_at_torque_limit`` at its datasheet torque (harmonic drives and torque sensors are
sized with the joint's torque), 0.5 degrees by default (k = 2.0e4 N m/rad for A1-A2, 1.3e4 for
A3-A5, 4.6e3 for A6-A7), 0.25-2 degrees as the range of the sensitivity study
(``python -m drill_env.coupled_stability --deflection``). The damping of each spring is a fraction
``damping_ratio`` of critical for the link's own inertia about the joint at the home posture.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import mujoco
import numpy as np

from drill_env.checks import require
from drill_env.errors import BadValueError
from drill_env.sim.robot import ACTUATOR_NAMES, JOINT_NAMES, TORQUE_LIMITS

ROTOR_JOINT_NAMES = tuple(f"iiwa_rotor_{i}" for i in range(1, 8))
SPRING_NAMES = tuple(f"iiwa_elastic_{i}" for i in range(1, 8))


@dataclass(frozen=True)
class JointElasticity:
    """How compliant the joints are between motor and link ([U], see the module docstring)."""

    deflection_at_torque_limit: float = float(np.deg2rad(0.5))
    """Each joint's elastic deflection at its datasheet torque [rad]: k_i = tau_max,i / this."""
    damping_ratio: float = 0.1
    """Damping of each spring, as a fraction of critical for the link's inertia about the joint."""

    def __post_init__(self) -> None:
        require(self, ("deflection_at_torque_limit",), positive=True)
        require(self, ("damping_ratio",))

    def stiffnesses(self) -> np.ndarray:
        """Joint stiffness k_i [N m/rad], A1 to A7."""
        return TORQUE_LIMITS / self.deflection_at_torque_limit


def add_joint_arguments(parser: argparse.ArgumentParser) -> None:
    """The commands' ``--rigid`` and ``--deflection`` (the joints of the sensitivity study)."""
    parser.add_argument("--rigid", action="store_true", help="rigid joints (environments v0, v1)")
    parser.add_argument(
        "--deflection",
        type=float,
        default=float(np.degrees(JointElasticity.deflection_at_torque_limit)),
        help="each joint's elastic deflection at its datasheet torque [deg]",
    )


def joints_of(parser: argparse.ArgumentParser, args: argparse.Namespace) -> JointElasticity | bool:
    """The cell's ``joint_elasticity`` the command line asks for (``False``: rigid)."""
    if args.rigid:
        return False
    if not args.deflection > 0.0:
        parser.error(f"--deflection must be positive, got {args.deflection!r}")
    return JointElasticity(deflection_at_torque_limit=float(np.radians(args.deflection)))


def add_rotors(spec: mujoco.MjSpec, elasticity: JointElasticity) -> None:
    """Give each joint a rotor carrying its armature, move its servo onto the rotor, and tie the
    two with a spring (the springs' damping is set by :func:`set_spring_damping` after compiling,
    once the link inertias are known). The rotors come after every other joint, so the link
    angles keep their places (``qpos[:7]``)."""
    for joint_name, rotor_name, spring_name, actuator_name, stiffness in zip(
        JOINT_NAMES, ROTOR_JOINT_NAMES, SPRING_NAMES, ACTUATOR_NAMES, elasticity.stiffnesses(), strict=True
    ):
        link_joint = spec.joint(joint_name)
        body = spec.worldbody.add_body(name=f"{rotor_name}_body")
        body.explicitinertial = True
        body.mass = 1e-3
        body.inertia = [1e-6, 1e-6, 1e-6]
        body.add_joint(
            name=rotor_name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 0.0, 1.0],
            armature=link_joint.armature,
        )
        link_joint.armature = 0.0
        spec.actuator(actuator_name).target = rotor_name
        spring = spec.add_tendon(
            name=spring_name, stiffness=[float(stiffness), 0.0, 0.0], springlength=[0.0, 0.0]
        )
        spring.wrap_joint(joint_name, 1.0)
        spring.wrap_joint(rotor_name, -1.0)


def set_spring_damping(model: mujoco.MjModel, link_inertia: np.ndarray, elasticity: JointElasticity) -> None:
    """Each spring's damping, ``damping_ratio`` of critical for ``link_inertia`` about its joint."""
    critical = 2.0 * np.sqrt(elasticity.stiffnesses() * link_inertia)
    for name, damping in zip(SPRING_NAMES, elasticity.damping_ratio * critical, strict=True):
        model.tendon_damping[model.tendon(name).id] = damping


STABLE_STEP = 2.0
"""The largest omega dt of an undamped spring that semi-implicit Euler integrates stably."""


def locked_rotor_frequencies(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The links' natural frequencies on their springs with the rotors held still [rad/s],
    lowest first: the generalised eigenvalues of the joint stiffness K and the links' own inertia
    M(q) in ``data``'s posture."""
    stiffness = np.array([model.tendon_stiffness[model.tendon(name).id] for name in SPRING_NAMES])
    links = link_joint_inertia(model, data)
    eigenvalues = np.linalg.eigvals(np.linalg.solve(links, np.diag(stiffness))).real
    return np.sqrt(np.sort(eigenvalues))


def check_integrable(model: mujoco.MjModel, data: mujoco.MjData, elasticity: JointElasticity) -> None:
    """Refuse joints too stiff for the physics step: their fastest mode would diverge."""
    fastest = locked_rotor_frequencies(model, data)[-1]
    if fastest * model.opt.timestep > STABLE_STEP:
        raise BadValueError(
            f"joint_elasticity: deflection_at_torque_limit {elasticity.deflection_at_torque_limit:.3g} rad "
            f"makes the joints too stiff for the {model.opt.timestep * 1e3:g} ms step (fastest mode "
            f"{fastest / (2 * np.pi):.0f} Hz, omega dt {fastest * model.opt.timestep:.2f} > {STABLE_STEP}); "
            "use a larger deflection, or rigid joints (joint_elasticity=False)"
        )


def rotor_dofs(model: mujoco.MjModel) -> np.ndarray:
    """The rotors' velocity addresses, A1 to A7 (empty for a rigid model)."""
    if model.njnt <= 7 or mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, ROTOR_JOINT_NAMES[0]) < 0:
        return np.zeros(0, dtype=int)
    return np.array([model.joint(name).dofadr[0] for name in ROTOR_JOINT_NAMES])


def rotor_positions(model: mujoco.MjModel) -> np.ndarray:
    """The rotors' position addresses, A1 to A7 (empty for a rigid model)."""
    if rotor_dofs(model).size == 0:
        return np.zeros(0, dtype=int)
    return np.array([model.joint(name).qposadr[0] for name in ROTOR_JOINT_NAMES])


def link_joint_inertia(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The 7x7 joint-space inertia of the links and the tool alone in ``data``'s posture, without
    any rotor inertia (the rigid model's armature, the elastic model's rotors): the mass beyond
    the joints' compliance."""
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return full[:7, :7] - np.diag(model.dof_armature[:7])


def rigid_joint_inertia(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The 7x7 joint-space inertia the rigid arm would have in ``data``'s posture: the links'
    plus each rotor's reflected inertia on its joint's diagonal (the elastic model's rotors
    are dofs of their own)."""
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    inertia = full[:7, :7].copy()
    rotors = rotor_dofs(model)
    if rotors.size:
        inertia[np.arange(7), np.arange(7)] += full[rotors, rotors]
    return inertia
