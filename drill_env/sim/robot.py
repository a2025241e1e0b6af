"""The robot's inner motion loop, the paper's G(s): what turns a reference tool twist into torques.

A real iiwa under FRI receives a command every few milliseconds, late by a few milliseconds, and
tracks it with its own stiff joint controller. Modelled here, in this order:

1. command latency: the reference twist waits ``command_latency`` (a ring of ticks);
2. resolved-rate inverse kinematics at the drill tip (``drill_env.sim.ik``): damped least squares,
   with damping that rises as the manipulability falls (Nakamura & Hanafusa 1986), and a
   null-space task that pulls the arm toward its home posture (the iiwa is redundant by one);
3. joint position and velocity limits and singularities as constraints of that solve, not a clamp
   after it: Saturation in the Null Space (Flacco, De Luca & Khatib, ICRA 2012). A joint that would
   pass its bound this tick (its velocity limit, the distance to its stop, a braking bound before
   the stop) is driven at that bound, held at a stop, and the twist is re-solved with the others;
   near a singularity the manipulability may only approach a floor. When the twist cannot be
   delivered so, it is scaled down along its own direction: the tool slows or stops where the arm
   cannot follow, keeps its orientation, and never moves faster than the reference. The position
   limits are ``joint_limit_margin`` inside the datasheet stops, as lbr-stack's limits are; the
   braking constants are ``drill_env.sim.joint_bounds``' and the singularity ones ``drill_env.sim.ik``'s;
4. joint impedance: MuJoCo position actuators ``tau = kp (q_ref - q) - kv dq``, with gains set so
   that each joint, with its reflected rotor inertia, is a ``servo_frequency`` Hz,
   ``servo_damping_ratio`` second-order servo at the home posture; gravity compensation of arm
   and tool (MuJoCo ``gravcomp``) routed through the actuators, so that it counts against the
   datasheet torque limits (``forcerange``).

The bandwidth and the delay are there on purpose (PARAMETERS.md 1.3, 5.1): they are what makes low
admittance damping unstable in stiff contact. Latency 5 ms and damping ratio 0.9 are PARAMETERS.md
7.1's defaults. The servo frequency is not published (working assumption 10-20 Hz, range 8-25 Hz);
12 Hz is chosen so that the paper's drilling damping, 1000 N s/m, which the paper found stable, is
stable against the default sheet (k_e = 1e5 N/m) with a margin: with rigid joints the simulated
boundary is ~780 N s/m at 12 Hz, ~960 N s/m at 15 Hz and ~1170 N s/m at 20 Hz; v2's elastic
joints (``drill_env.sim.elasticity``) lower it to ~430 N s/m at 12 Hz (docs/stability.md).

The compiled parts the tick runs are here too: :func:`tool_kinematics`, the tip Jacobian from
MuJoCo's hinge axes and anchors (the tick needs it every millisecond, and ``mj_jacSite`` from
Python would cost more than the rest of the kinematics), and :func:`delay_twist`, the latency ring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_env.checks import require
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.linalg import N_JOINTS, cross
from drill_env.sim.scratch import empty_3, empty_6
from drill_env.sim.state import HANDLE_POSITION, HANDLE_SITE, HANDLE_TWIST, TIP_POSITION, TIP_SITE, TIP_TWIST

JOINT_NAMES = tuple(f"iiwa_joint_{i}" for i in range(1, 8))
ACTUATOR_NAMES = tuple(f"iiwa_actuator_{i}" for i in range(1, 8))

# Datasheet values (KUKA "LBR iiwa technical data", via RobotLocomotion/models iiwa_description);
# the MJCF carries the same numbers and a test checks that they agree.
POSITION_LIMITS = np.deg2rad([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0])
VELOCITY_LIMITS = np.deg2rad([98.0, 98.0, 100.0, 130.0, 140.0, 180.0, 180.0])
TORQUE_LIMITS = np.array([176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0])

# Home posture: elbow up, drill pointing straight down, tip at (0.45, 0, 0.40) m, 0.2 m above the
# cylinder's apex height. Found once by damped least squares from (0, 0.25, 0, -1.7, 0, 1.2, 0);
# a test checks the tip position and axis.
HOME_POSTURE = np.array([0.0, 0.1390, 0.0, -1.2672, 0.0, 1.7354, 0.0])


@dataclass(frozen=True)
class InnerLoopConfig:
    command_latency: float = 0.005
    """Lumped command-to-motion delay [s]."""
    servo_frequency: float = 12.0
    """Natural frequency of each joint servo at the home posture [Hz] (see the module docstring)."""
    servo_damping_ratio: float = 0.9
    """Damping ratio of each joint servo at the home posture."""
    ik_damping: float = 0.05
    """Largest damping of the least-squares inverse kinematics, reached at a singularity."""
    manipulability_threshold: float = 0.01
    """Manipulability sqrt(det(J J^T)) below which the inverse kinematics damping sets in."""
    nullspace_gain: float = 1.0
    """Rate of the pull toward the home posture in the null space [1/s]."""
    joint_limit_margin: float = np.deg2rad(1.0)
    """The reference keeps this far inside the datasheet position limits [rad]."""

    def __post_init__(self) -> None:
        require(
            self,
            (
                "command_latency",
                "ik_damping",
                "manipulability_threshold",
                "nullspace_gain",
                "joint_limit_margin",
            ),
        )
        require(self, ("servo_frequency", "servo_damping_ratio"), positive=True)

    def latency_ticks(self, dt: float) -> int:
        return round(self.command_latency / dt)

    def servo_gains(self, joint_inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Stiffness and damping of the joint servos for the given joint-space inertias."""
        omega = 2.0 * np.pi * self.servo_frequency
        stiffness = joint_inertia * omega**2
        damping = 2.0 * self.servo_damping_ratio * np.sqrt(stiffness * joint_inertia)
        return stiffness, damping


@tick_kernel
def tool_kinematics(
    qvel: np.ndarray,
    site_xpos: np.ndarray,
    xanchor: np.ndarray,
    xaxis: np.ndarray,
    indices: np.ndarray,
    jacobian: np.ndarray,
    state: np.ndarray,
) -> None:
    """The tip Jacobian (world axes, into ``jacobian``) from the hinge axes and anchors, and the
    tip and handle positions and twists (into ``state``)."""
    tip = site_xpos[indices[TIP_SITE]]
    handle = site_xpos[indices[HANDLE_SITE]]
    offset = empty_3()
    column = empty_3()
    for j in range(N_JOINTS):
        for i in range(3):
            offset[i] = tip[i] - xanchor[j, i]
        cross(xaxis[j], offset, column)
        for i in range(3):
            jacobian[i, j] = column[i]
            jacobian[3 + i, j] = xaxis[j, i]
    tip_twist = empty_6()
    for i in range(6):
        tip_twist[i] = 0.0
        for j in range(N_JOINTS):
            tip_twist[i] += jacobian[i, j] * qvel[j]
    lever = empty_3()
    for i in range(3):
        lever[i] = handle[i] - tip[i]
    spin = empty_3()
    cross(tip_twist[3:], lever, spin)
    for i in range(3):
        state[TIP_POSITION.start + i] = tip[i]
        state[HANDLE_POSITION.start + i] = handle[i]
        state[HANDLE_TWIST.start + i] = tip_twist[i] + spin[i]
        state[HANDLE_TWIST.start + 3 + i] = tip_twist[3 + i]
    for i in range(6):
        state[TIP_TWIST.start + i] = tip_twist[i]


# Inlined where the tick calls it (``drill_env.sim.tick`` says why).
@tick_kernel(inline=True)
def delay_twist(latency_ring: np.ndarray, slot: int, reference: np.ndarray, out: np.ndarray) -> int:
    """The reference twist of ``latency_ring.shape[0]`` ticks ago into ``out``, this tick's into
    the ring at ``slot``; returns the next slot. An empty ring is no latency."""
    n_latency = latency_ring.shape[0]
    # Element loops, not slice assignments: numba's shape check of an array assignment compiles
    # its error message's string formatting, seconds of a fresh clone's first compile.
    if n_latency == 0:
        for i in range(out.shape[0]):
            out[i] = reference[i]
        return slot
    for i in range(out.shape[0]):
        out[i] = latency_ring[slot, i]
        latency_ring[slot, i] = reference[i]
    return (slot + 1) % n_latency
