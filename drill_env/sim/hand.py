"""What an operator's hand does to the handle, as the 1 kHz tick evaluates it.

A person's arm is a mechanical impedance around a moving intent: the intent (where the hand means
to be) changes at the speed of voluntary control, tenths of a second late; the impedance acts at
once. So an operator decides a :class:`HandCommand` every few milliseconds (``operator_period``
of the cell) and the compiled tick turns it into a wrench every tick (PARAMETERS.md 3.1):

    F = K (x_d + v_d (t - t_0) - x) + B (v_d - v) - M_h a + F_ff + F_tremor,
    K, B scaled by (1 + c_F |F| / k_0) as the arm stiffens with force (damping by the square root,
    keeping the damping ratio), the force capped at ``force_cap``,
    T = K_r rotvec(R_d R^T) + B_r (w_d - w) + T_ff, capped at ``torque_cap``,

at the handle site, world axes. ``grasp = False`` is a hand off the handle: no wrench. The law is
:func:`hand_wrench`, compiled, called by the tick with :meth:`HandCommand.pack`'s command. In v2
(``physical_hand_mass``) M_h is mass in the handle's body, not the ``- M_h a`` above (``cell.carry_hand``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from drill_env.checks import check_array, check_bool, check_number, is_number
from drill_env.errors import BadValueError
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.layout import Layout
from drill_env.sim.scratch import empty_3

COMMAND = Layout(
    "hand command",
    "grasp",
    ("position", 3),
    ("velocity", 3),
    ("orientation", 9),
    ("angular_velocity", 3),
    ("stiffness", 9),
    ("damping", 9),
    "rotational_stiffness",
    "rotational_damping",
    "mass",
    "force_slope",
    "force_cap",
    "torque_cap",
    ("feedforward", 6),
    "start_time",
    "cocontraction",
    "carried_mass",
)
"""The packed command the tick reads: :class:`HandCommand`'s fields, matrices row by row."""
GRASP = COMMAND.index("grasp")
POSITION = COMMAND.part("position")
VELOCITY = COMMAND.part("velocity")
ORIENTATION = COMMAND.part("orientation")
ANGULAR_VELOCITY = COMMAND.part("angular_velocity")
STIFFNESS = COMMAND.part("stiffness")
DAMPING = COMMAND.part("damping")
ROTATIONAL_STIFFNESS = COMMAND.index("rotational_stiffness")
ROTATIONAL_DAMPING = COMMAND.index("rotational_damping")
MASS = COMMAND.index("mass")
FORCE_SLOPE = COMMAND.index("force_slope")
FORCE_CAP = COMMAND.index("force_cap")
TORQUE_CAP = COMMAND.index("torque_cap")
FEEDFORWARD = COMMAND.part("feedforward")
START_TIME = COMMAND.index("start_time")
COCONTRACTION = COMMAND.index("cocontraction")
CARRIED_MASS = COMMAND.index("carried_mass")  # the hand's mass in the handle's body: 0 as packed
COMMAND_SIZE = COMMAND.size
_FLOAT64 = np.dtype(np.float64)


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

    def __post_init__(self) -> None:
        # An operator makes one of these every operator period: float arrays of the right shape
        # and plain floats take a fast path; the arrays' finiteness is checked, by name, in
        # pack() (one check for all of them, when the cell takes the command).
        check_bool("grasp", self.grasp)
        for name, shape in _ARRAY_FIELDS:
            value = getattr(self, name)
            if type(value) is np.ndarray and value.dtype.kind == "f" and value.shape == shape:
                continue
            if name in ("stiffness", "damping") and is_number(value):
                check_number(name, value, low=0.0)
            else:
                check_array(name, value, shape)
        tremor = self.tremor
        if tremor is not None and not (
            type(tremor) is np.ndarray and tremor.dtype.kind == "f" and tremor.shape[1:] == (3,)
        ):
            check_array("tremor", tremor, (-1, 3))
        for name, allow_inf in _SCALAR_FIELDS:
            value = getattr(self, name)
            if not (type(value) is float and 0.0 <= value < math.inf):
                check_number(name, value, low=0.0, allow_inf=allow_inf)
        if not (type(self.start_time) is float and math.isfinite(self.start_time)):
            check_number("start_time", self.start_time)
        if not (type(self.cocontraction) is float and 0.0 <= self.cocontraction <= 1.0):
            check_number("cocontraction", self.cocontraction, low=0.0, high=1.0)

    def pack(self, out: np.ndarray) -> None:
        """Write the command in the tick's layout, checking it on the way (one finiteness check
        for all of it: this runs every operator period). A command of float64 arrays of the right
        shapes is written by one compiled call; anything else, or a command the call finds
        non-finite or negative, takes the path that names what is wrong."""
        arrays = (self.position, self.velocity, self.orientation, self.angular_velocity)
        matrices = (self.stiffness, self.damping)
        if all(
            type(a) is np.ndarray and a.dtype is _FLOAT64 for a in (*arrays, *matrices, self.feedforward)
        ) and _pack_fields(
            out,
            *arrays,
            *matrices,
            self.feedforward,
            1.0 if self.grasp else 0.0,
            float(self.rotational_stiffness),
            float(self.rotational_damping),
            float(self.mass),
            float(self.force_slope),
            float(self.force_cap),
            float(self.torque_cap),
            float(self.start_time),
            float(self.cocontraction),
        ):
            return
        self._pack_checked(out)

    def _pack_checked(self, out: np.ndarray) -> None:
        """``pack`` field by field, raising on the first field that is wrong, by name."""
        fields = (
            ("position", POSITION, self.position),
            ("velocity", VELOCITY, self.velocity),
            ("orientation", ORIENTATION, self.orientation),
            ("angular_velocity", ANGULAR_VELOCITY, self.angular_velocity),
            ("stiffness", STIFFNESS, self.stiffness),
            ("damping", DAMPING, self.damping),
            ("feedforward", FEEDFORWARD, self.feedforward),
        )
        for name, part, value in fields:
            if np.ndim(value) == 0 and name in ("stiffness", "damping"):
                value = np.eye(3) * float(value)
            flat = np.asarray(value, dtype=float).reshape(-1)
            if flat.size != part.stop - part.start:
                raise BadValueError(f"hand command {name} has the wrong shape: {value!r}")
            out[part] = flat
        out[GRASP] = 1.0 if self.grasp else 0.0
        scalars = (
            ("rotational_stiffness", ROTATIONAL_STIFFNESS, self.rotational_stiffness),
            ("rotational_damping", ROTATIONAL_DAMPING, self.rotational_damping),
            ("mass", MASS, self.mass),
            ("force_slope", FORCE_SLOPE, self.force_slope),
            ("force_cap", FORCE_CAP, self.force_cap),
            ("torque_cap", TORQUE_CAP, self.torque_cap),
        )
        for name, index, value in scalars:
            if not value >= 0.0:  # also refuses NaN
                raise BadValueError(f"hand command {name} must be non-negative, got {value!r}")
            out[index] = value
        out[START_TIME] = self.start_time
        out[COCONTRACTION] = min(max(self.cocontraction, 0.0), 1.0)
        out[CARRIED_MASS] = 0.0
        finite = np.isfinite(out)
        finite[FORCE_CAP] = finite[TORQUE_CAP] = True  # caps may be infinite
        if not finite.all():
            names = [name for name, part, _ in fields if not finite[part].all()]
            raise BadValueError(f"hand command {', '.join(names) or 'start_time'} must be finite")

    def pack_tremor(self, out: np.ndarray) -> None:
        """Write the tremor of each tick the command is held into ``out`` (ticks x 3), cycled or
        cut to its length; zeros for no tremor."""
        if self.tremor is None:
            out[:] = 0.0
            return
        tremor = self.tremor
        if type(tremor) is np.ndarray and tremor.dtype is _FLOAT64 and tremor.shape == out.shape:
            if _copy_finite(tremor, out):
                return
        tremor = np.asarray(tremor, dtype=float)
        if tremor.ndim != 2 or tremor.shape[1] != 3 or not np.all(np.isfinite(tremor)):
            raise BadValueError(f"hand command tremor must be a finite (ticks, 3) array, got {tremor.shape}")
        if tremor.shape[0] == out.shape[0]:
            out[:] = tremor
        else:
            out[:] = np.resize(tremor, out.shape)


@numba.njit(cache=True, inline="always")
def _put_vector(out: np.ndarray, start: int, vector: np.ndarray, size: int) -> bool:
    if vector.ndim != 1 or vector.shape[0] != size:
        return False
    for i in range(size):
        out[start + i] = vector[i]
    return True


@numba.njit(cache=True, inline="always")
def _put_matrix(out: np.ndarray, start: int, matrix: np.ndarray) -> bool:
    """A 3 x 3 matrix, row by row (as ``reshape(-1)`` of it)."""
    if matrix.ndim != 2 or matrix.shape[0] != 3 or matrix.shape[1] != 3:
        return False
    for i in range(3):
        for j in range(3):
            out[start + 3 * i + j] = matrix[i, j]
    return True


@numba.njit(cache=True)
def _pack_fields(
    out: np.ndarray,
    position: np.ndarray,
    velocity: np.ndarray,
    orientation: np.ndarray,
    angular_velocity: np.ndarray,
    stiffness: np.ndarray,
    damping: np.ndarray,
    feedforward: np.ndarray,
    grasp: float,
    rotational_stiffness: float,
    rotational_damping: float,
    mass: float,
    force_slope: float,
    force_cap: float,
    torque_cap: float,
    start_time: float,
    cocontraction: float,
) -> bool:
    """:meth:`HandCommand.pack`'s writes, in one call; False (and ``out`` not to be used) where a
    shape is wrong, a scalar negative or NaN, or a number not finite (the caps may be inf)."""
    if not (
        _put_vector(out, POSITION.start, position, 3)
        and _put_vector(out, VELOCITY.start, velocity, 3)
        and _put_matrix(out, ORIENTATION.start, orientation)
        and _put_vector(out, ANGULAR_VELOCITY.start, angular_velocity, 3)
        and _put_matrix(out, STIFFNESS.start, stiffness)
        and _put_matrix(out, DAMPING.start, damping)
        and _put_vector(out, FEEDFORWARD.start, feedforward, 6)
    ):
        return False
    out[GRASP] = grasp
    scalars = (rotational_stiffness, rotational_damping, mass, force_slope, force_cap, torque_cap)
    places = (ROTATIONAL_STIFFNESS, ROTATIONAL_DAMPING, MASS, FORCE_SLOPE, FORCE_CAP, TORQUE_CAP)
    for k in range(6):
        if not scalars[k] >= 0.0:
            return False
        out[places[k]] = scalars[k]
    out[START_TIME] = start_time
    out[COCONTRACTION] = min(max(cocontraction, 0.0), 1.0)
    out[CARRIED_MASS] = 0.0
    for i in range(out.shape[0]):
        if i != FORCE_CAP and i != TORQUE_CAP and not np.isfinite(out[i]):
            return False
    return True


@numba.njit(cache=True)
def _copy_finite(source: np.ndarray, out: np.ndarray) -> bool:
    """``out[:] = source`` (same shape) if every number is finite; False, ``out`` untouched, if not."""
    for i in range(source.shape[0]):
        for j in range(source.shape[1]):
            if not np.isfinite(source[i, j]):
                return False
    for i in range(source.shape[0]):
        for j in range(source.shape[1]):
            out[i, j] = source[i, j]
    return True


_ARRAY_FIELDS = (
    ("position", (3,)),
    ("velocity", (3,)),
    ("orientation", (3, 3)),
    ("angular_velocity", (3,)),
    ("stiffness", (3, 3)),
    ("damping", (3, 3)),
    ("feedforward", (6,)),
)
"""HandCommand's array fields and their shapes (stiffness and damping may also be a scalar)."""
_SCALAR_FIELDS = (
    ("rotational_stiffness", False),
    ("rotational_damping", False),
    ("mass", False),
    ("force_slope", False),
    ("force_cap", True),
    ("torque_cap", True),
)
"""HandCommand's non-negative scalar fields, and whether each may be infinite."""

RELEASED = HandCommand(grasp=False)
"""A hand off the handle."""


@tick_kernel
def hand_wrench(
    command: np.ndarray,
    tremor: np.ndarray,
    time: float,
    handle: np.ndarray,
    handle_rotation: np.ndarray,
    handle_twist: np.ndarray,
    handle_proper_acceleration: np.ndarray,
    previous_force: float,
    out: np.ndarray,
) -> None:
    """The operator's wrench at the handle this tick from the packed ``command`` (the module
    docstring's law), into ``out`` (world axes, about the handle); ``previous_force`` is the
    magnitude of the last tick's force, by which the arm stiffens."""
    if command[GRASP] == 0.0:
        out[:] = 0.0
        return
    elapsed = time - command[START_TIME]
    stiffness = command[STIFFNESS]
    base = (stiffness[0] + stiffness[4] + stiffness[8]) / 3.0
    scale = 1.0
    if base > 0.0:
        scale = 1.0 + command[FORCE_SLOPE] * previous_force / base
    damping_scale = np.sqrt(scale)
    error = empty_3()
    rate_error = empty_3()
    for i in range(3):
        error[i] = command[POSITION.start + i] + command[VELOCITY.start + i] * elapsed - handle[i]
        rate_error[i] = command[VELOCITY.start + i] - handle_twist[i]
    mass = command[MASS]
    force = empty_3()
    for i in range(3):
        f = command[FEEDFORWARD.start + i] + tremor[i]
        for j in range(3):
            f += scale * stiffness[3 * i + j] * error[j]
            f += damping_scale * command[DAMPING.start + 3 * i + j] * rate_error[j]
        acceleration = handle_proper_acceleration[i] + (-9.81 if i == 2 else 0.0)
        force[i] = f - mass * acceleration
    cap = command[FORCE_CAP]
    norm = np.sqrt(force[0] ** 2 + force[1] ** 2 + force[2] ** 2)
    if norm > cap:
        for i in range(3):
            force[i] *= cap / norm
    # Wrist: rotation vector from the handle's frame to the intended one (small-angle form).
    intended = command[ORIENTATION]
    rotation_error = empty_3()
    for i in range(3):
        rotation_error[i] = 0.0
    for c in range(3):
        a0, a1, a2 = handle_rotation[c], handle_rotation[3 + c], handle_rotation[6 + c]
        b0, b1, b2 = intended[c], intended[3 + c], intended[6 + c]
        rotation_error[0] += 0.5 * (a1 * b2 - a2 * b1)
        rotation_error[1] += 0.5 * (a2 * b0 - a0 * b2)
        rotation_error[2] += 0.5 * (a0 * b1 - a1 * b0)
    torque = empty_3()
    for i in range(3):
        torque[i] = (
            command[FEEDFORWARD.start + 3 + i]
            + command[ROTATIONAL_STIFFNESS] * rotation_error[i]
            + command[ROTATIONAL_DAMPING] * (command[ANGULAR_VELOCITY.start + i] - handle_twist[3 + i])
        )
    cap = command[TORQUE_CAP]
    norm = np.sqrt(torque[0] ** 2 + torque[1] ** 2 + torque[2] ** 2)
    if norm > cap:
        for i in range(3):
            torque[i] *= cap / norm
    for i in range(3):
        out[i] = force[i]
        out[3 + i] = torque[i]
    if command[CARRIED_MASS] != 0.0:
        out[2] += command[CARRIED_MASS] * 9.81  # the arm holds up its own hand
