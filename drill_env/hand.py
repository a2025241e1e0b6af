"""What an operator's hand does to the handle, as the 1 kHz tick evaluates it.

A person's arm is a mechanical impedance around a moving intent: the intent (where the hand means
to be) changes at the speed of voluntary control, tenths of a second late; the impedance acts at
once. So an operator decides a :class:`HandCommand` every few milliseconds (``operator_period``
of the cell) and the compiled tick turns it into a wrench every tick (PARAMETERS.md 3.1):

    F = K (x_d + v_d (t - t_0) - x) + B (v_d - v) - M_h a + F_ff + F_tremor,
    K, B scaled by (1 + c_F |F| / k_0) as the arm stiffens with force (damping by the square root,
    keeping the damping ratio), the force capped at ``force_cap``,
    T = K_r rotvec(R_d R^T) + B_r (w_d - w) + T_ff, capped at ``torque_cap``,

at the handle site, world axes. ``grasp = False`` is a hand off the handle: no wrench.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Layout of the packed command the tick reads.
GRASP = 0
POSITION = slice(1, 4)
VELOCITY = slice(4, 7)
ORIENTATION = slice(7, 16)
ANGULAR_VELOCITY = slice(16, 19)
STIFFNESS = slice(19, 28)
DAMPING = slice(28, 37)
ROTATIONAL_STIFFNESS = 37
ROTATIONAL_DAMPING = 38
MASS = 39
FORCE_SLOPE = 40
FORCE_CAP = 41
TORQUE_CAP = 42
FEEDFORWARD = slice(43, 49)
START_TIME = 49
COCONTRACTION = 50
COMMAND_SIZE = 51


def _matrix(name: str, value: float | np.ndarray) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.eye(3) * float(array)
    if array.shape != (3, 3) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be a finite scalar or 3x3 matrix, got {value!r}")
    return array


@dataclass
class HandCommand:
    """One decision of the operator's hand, held until the next one."""

    grasp: bool = True
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """Intended handle position at ``start_time`` [m, world]."""
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """Intended handle velocity [m/s]; the intent moves on at it until the next command."""
    orientation: np.ndarray = field(default_factory=lambda: np.eye(3))
    """Intended handle orientation (rotation matrix, world)."""
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    stiffness: np.ndarray | float = 0.0
    """Translational arm stiffness at zero force [N/m], scalar or 3x3 (anisotropic)."""
    damping: np.ndarray | float = 0.0
    """Translational arm damping [N s/m], scalar or 3x3."""
    rotational_stiffness: float = 0.0
    """Wrist stiffness [N m/rad]."""
    rotational_damping: float = 0.0
    """Wrist damping [N m s/rad]."""
    mass: float = 0.0
    """Hand/arm mass felt at the handle [kg]."""
    force_slope: float = 0.0
    """Stiffening with force, c_F [(N/m)/N]."""
    force_cap: float = np.inf
    torque_cap: float = np.inf
    feedforward: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """Wrench the person means to apply regardless of motion [N, N m], e.g. the drilling push."""
    start_time: float = 0.0
    """Time the intent ``position`` refers to [s]."""
    tremor: np.ndarray | None = None
    """Tremor force for each tick this command is held, ``(operator_period, 3)`` [N]; ``None``
    for none."""
    cocontraction: float = 0.0
    """Co-contraction level u_cc in [0, 1]; enters the muscle-activation proxy only (the
    stiffening it causes is already in ``stiffness``)."""

    def pack(self, out: np.ndarray) -> None:
        """Write the command in the tick's layout, checking it on the way."""
        stiffness = _matrix("stiffness", self.stiffness)
        damping = _matrix("damping", self.damping)
        orientation = np.asarray(self.orientation, dtype=float)
        for name, value, shape in (
            ("position", self.position, (3,)),
            ("velocity", self.velocity, (3,)),
            ("orientation", orientation, (3, 3)),
            ("angular_velocity", self.angular_velocity, (3,)),
            ("feedforward", self.feedforward, (6,)),
        ):
            value = np.asarray(value, dtype=float)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise ValueError(f"hand command {name} must be finite with shape {shape}, got {value!r}")
        scalars = {
            "rotational_stiffness": self.rotational_stiffness,
            "rotational_damping": self.rotational_damping,
            "mass": self.mass,
            "force_slope": self.force_slope,
        }
        for name, value in scalars.items():
            if not np.isfinite(value) or value < 0.0:
                raise ValueError(f"hand command {name} must be non-negative and finite, got {value!r}")
        for name, value in (("force_cap", self.force_cap), ("torque_cap", self.torque_cap)):
            if np.isnan(value) or value < 0.0:
                raise ValueError(f"hand command {name} must be non-negative, got {value!r}")
        out[GRASP] = 1.0 if self.grasp else 0.0
        out[POSITION] = self.position
        out[VELOCITY] = self.velocity
        out[ORIENTATION] = orientation.ravel()
        out[ANGULAR_VELOCITY] = self.angular_velocity
        out[STIFFNESS] = stiffness.ravel()
        out[DAMPING] = damping.ravel()
        out[ROTATIONAL_STIFFNESS] = self.rotational_stiffness
        out[ROTATIONAL_DAMPING] = self.rotational_damping
        out[MASS] = self.mass
        out[FORCE_SLOPE] = self.force_slope
        out[FORCE_CAP] = self.force_cap
        out[TORQUE_CAP] = self.torque_cap
        out[FEEDFORWARD] = self.feedforward
        out[START_TIME] = self.start_time
        out[COCONTRACTION] = min(max(self.cocontraction, 0.0), 1.0)


RELEASED = HandCommand(grasp=False)
"""A hand off the handle."""
