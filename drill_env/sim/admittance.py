"""The paper's admittance controller Y(s) = 1 / (m s + b), six decoupled filters.

Each degree of freedom turns the interaction wrench into a reference twist through a first-order
lag. The discretisation is exact for a wrench held over one tick (zero-order hold):

    v[k+1] = a v[k] + (1 - a) F[k] / b,     a = exp(-b dt / m),

so the step response is exactly ``F/b (1 - exp(-b t / m))`` at every tick, whatever ``b dt / m``
is (explicit Euler would need ``dt < 2 m / b``). With ``b = 0`` the filter is a pure integrator,
``v += F dt / m``. Damping may change between ticks (the paper's schedule ramps it); the virtual
mass may too, but only slowly enough to stay passive (``dm/dt <= 2 b``, PARAMETERS.md 5.1), which is
the caller's to respect.

In the axis-constrained mode (the paper's drilling phase, haptic guidance) only motion along a
given unit axis is kept: the wrench is projected onto the axis and drives a single filter whose mass
and damping are those of the three translational filters seen along the axis, ``sum a_i^2 m_i``;
rotation is held at zero.

The update itself is a ``numba`` function so that the 1 kHz loop of the cell can call it in its
compiled tick without a round trip through Python: :func:`admittance_tick` on the controller's
packed parameters. It takes a damping added on top of the controller's for the tick (the stability
guard's, ``drill_env.sim.guard``; 0 without it): the filters run with ``b + added`` while the
controller's own damping ramps underneath, untouched. :class:`AdmittanceConfig` holds the paper's
values the cell starts from.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_env.checks import check_array, check_number, is_number, require
from drill_env.errors import BadValueError
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.layout import Layout

ROWS = Layout("admittance rows", "mass", "damping", "target", "rate", "velocity", "axis", "exponent", "decay")
"""Rows of ``AdmittanceController.packed`` (what the cell's tick reads), each a 6-vector over the
degrees of freedom; the axis row holds ``AXIS_ROW_FIELDS``; the last two, the filters' last
``exp`` arguments and values (:func:`_decay`)."""
MASS_ROW = ROWS.index("mass")
DAMPING_ROW = ROWS.index("damping")
TARGET_ROW = ROWS.index("target")
RATE_ROW = ROWS.index("rate")
VELOCITY_ROW = ROWS.index("velocity")
AXIS_ROW = ROWS.index("axis")
EXPONENT_ROW = ROWS.index("exponent")
DECAY_ROW = ROWS.index("decay")
AXIS_ROW_FIELDS = Layout("admittance axis row", ("axis", 3), "constrained")
"""The axis row: the unit axis, then the axis-constrained flag (0/1); the rest is unused."""
AXIS = AXIS_ROW_FIELDS.part("axis")
CONSTRAINED = AXIS_ROW_FIELDS.index("constrained")
DEGREES_OF_FREEDOM = 6


@dataclass(frozen=True)
class AdmittanceConfig:
    """The paper's Table I: virtual mass and the free-motion damping the cell starts with."""

    mass: float = 50.0
    """Translational virtual mass [kg]."""
    inertia: float = 10.0
    """Rotational virtual mass [kg m^2]."""
    damping: float = 100.0
    """Translational damping at start [N s/m] (free motion)."""
    rotational_damping: float = 5.0
    """Rotational damping at start [N m s/rad] (free motion)."""

    def __post_init__(self) -> None:
        require(self, ("mass", "inertia"), positive=True, what="admittance")
        require(self, ("damping", "rotational_damping"), what="admittance")

    def masses(self) -> np.ndarray:
        return np.array([self.mass] * 3 + [self.inertia] * 3)

    def dampings(self) -> np.ndarray:
        return np.array([self.damping] * 3 + [self.rotational_damping] * 3)


@tick_kernel(inline=True)
def _decay(exponent: float, exponents: np.ndarray, decays: np.ndarray, k: int) -> float:
    """``np.exp(exponent)``, remembered in slot ``k`` of ``exponents`` and ``decays``: a filter's
    decay changes only with its damping or mass, so that a tick with neither moved (most ticks,
    between the ramps) skips the six ``exp`` calls. A slot holds an argument and its ``exp``, so
    whatever slot an argument finds, equal to it, holds its ``exp`` (to the bit: the same call
    made it); a NaN never equals and is computed each time."""
    if exponent != exponents[k]:
        exponents[k] = exponent
        decays[k] = np.exp(exponent)
    return decays[k]


@tick_kernel
def admittance_update(
    mass: np.ndarray,
    damping: np.ndarray,
    velocity: np.ndarray,
    axis: np.ndarray,
    axis_constrained: bool,
    wrench: np.ndarray,
    dt: float,
    added: float,
    rotational_added: float,
    exponents: np.ndarray,
    decays: np.ndarray,
) -> None:
    """Advance the six filters by one tick, in place on ``velocity``, with ``added`` on each
    translational damping and ``rotational_added`` on each rotational one; ``exponents`` and
    ``decays`` remember the ``exp`` of each filter (:func:`_decay`)."""
    if axis_constrained:
        m_axis = 0.0
        b_axis = 0.0
        f_axis = 0.0
        v_axis = 0.0
        for i in range(3):
            w = axis[i] * axis[i]
            m_axis += w * mass[i]
            b_axis += w * (damping[i] + added)
            f_axis += axis[i] * wrench[i]
            v_axis += axis[i] * velocity[i]
        if b_axis > 0.0:
            decay = _decay(-b_axis * dt / m_axis, exponents, decays, 0)
            v_axis = decay * v_axis + (1.0 - decay) * f_axis / b_axis
        else:
            v_axis += f_axis * dt / m_axis
        for i in range(3):
            velocity[i] = v_axis * axis[i]
            velocity[3 + i] = 0.0
        return
    for i in range(6):
        b = damping[i] + (added if i < 3 else rotational_added)
        if b > 0.0:
            decay = _decay(-b * dt / mass[i], exponents, decays, i)
            velocity[i] = decay * velocity[i] + (1.0 - decay) * wrench[i] / b
        else:
            velocity[i] += wrench[i] * dt / mass[i]


@tick_kernel
def ramp_damping(damping: np.ndarray, target: np.ndarray, rate: np.ndarray, dt: float) -> None:
    """Move ``damping`` toward ``target`` by at most ``rate * dt`` per axis, in place."""
    for i in range(damping.shape[0]):
        step = rate[i] * dt
        gap = target[i] - damping[i]
        damping[i] += min(max(gap, -step), step)


# Inlined where the tick calls it (``drill_env.sim.tick`` says why).
@tick_kernel(inline=True)
def admittance_tick(
    packed: np.ndarray,
    wrench: np.ndarray,
    enabled: bool,
    dt: float,
    added: float,
    rotational_added: float,
) -> None:
    """One tick of a controller from its packed parameters (``AdmittanceController.packed``): the
    damping ramps toward its target, then the filters run on ``wrench`` with ``added`` on the
    translational damping and ``rotational_added`` on the rotational for this tick (0 and 0: the
    controller's own; ``b + 0.0`` is ``b`` to the bit); switched off (``enabled`` false), the
    reference twist is held at zero, so that switching on starts at rest."""
    damping = packed[DAMPING_ROW]
    ramp_damping(damping, packed[TARGET_ROW], packed[RATE_ROW], dt)
    velocity = packed[VELOCITY_ROW]
    if enabled:
        axis_row = packed[AXIS_ROW]
        admittance_update(
            packed[MASS_ROW],
            damping,
            velocity,
            axis_row[AXIS],
            axis_row[CONSTRAINED] != 0.0,
            wrench,
            dt,
            added,
            rotational_added,
            packed[EXPONENT_ROW],
            packed[DECAY_ROW],
        )
    else:
        velocity[:] = 0.0


def _six_vector(name: str, value: float | np.ndarray, allow_zero: bool) -> np.ndarray:
    """A 6-vector from a scalar or a 6-sequence, refusing what no admittance can have."""
    if is_number(value):
        if allow_zero:
            return np.full(6, check_number(name, value, low=0.0))
        return np.full(6, check_number(name, value, positive=True))
    if allow_zero:
        return check_array(f"{name} (a number or a 6-vector)", value, (6,), low=0.0)
    return check_array(f"{name} (a number or a 6-vector)", value, (6,), positive=True)


class AdmittanceController:
    """Six decoupled exact discrete-time ``1/(m s + b)`` filters, wrench in, twist out.

    Args:
        mass: virtual mass, a scalar or ``[m_x, m_y, m_z, I_x, I_y, I_z]`` [kg, kg m^2]; positive.
        damping: virtual damping, a scalar or a 6-vector [N s/m, N m s/rad]; non-negative.
        dt: control period [s]; positive.

    The wrench and twist are ``[Fx, Fy, Fz, Tx, Ty, Tz]`` and ``[vx, vy, vz, wx, wy, wz]`` in one
    frame of the caller's choosing (the cell uses world axes at the drill tip).
    """

    def __init__(self, mass: float | np.ndarray, damping: float | np.ndarray, dt: float) -> None:
        self.dt = check_number("dt", dt, positive=True)
        # One array, so that the compiled tick takes it in one argument; named views into it.
        self.packed = np.zeros((ROWS.size, DEGREES_OF_FREEDOM))
        self._mass = self.packed[MASS_ROW]
        self._damping = self.packed[DAMPING_ROW]
        self._damping_target = self.packed[TARGET_ROW]
        self._damping_rate = self.packed[RATE_ROW]
        self._velocity = self.packed[VELOCITY_ROW]
        self._axis_row = self.packed[AXIS_ROW]
        self.packed[DECAY_ROW] = 1.0  # exp(0): each slot an argument and its exp from the start
        self._axis = self._axis_row[AXIS]
        self._mass[:] = _six_vector("mass", mass, allow_zero=False)
        self.damping = damping
        self._axis[:] = (0.0, 0.0, 1.0)

    @property
    def mass(self) -> np.ndarray:
        return self._mass.copy()

    @mass.setter
    def mass(self, value: float | np.ndarray) -> None:
        """Set the virtual mass; keeping a time-varying mass passive (dm/dt <= 2 b) is the
        caller's to respect."""
        self._mass[:] = _six_vector("mass", value, allow_zero=False)

    @property
    def damping(self) -> np.ndarray:
        return self._damping.copy()

    @damping.setter
    def damping(self, value: float | np.ndarray) -> None:
        """Set the damping at once (no ramp)."""
        self._damping[:] = _six_vector("damping", value, allow_zero=True)
        self._damping_target[:] = self._damping
        self._damping_rate[:] = np.inf

    @property
    def damping_target(self) -> np.ndarray:
        return self._damping_target.copy()

    def ramp_damping(self, target: float | np.ndarray, ramp_time: float) -> None:
        """Ramp linearly from the current damping to ``target`` over ``ramp_time`` seconds (the
        paper's 1 s ramps); a later call starts a new ramp from wherever the damping is then."""
        target = _six_vector("target", target, allow_zero=True)
        ramp_time = check_number("ramp_time", ramp_time, low=0.0)
        self._damping_target[:] = target
        gap = np.abs(target - self._damping)
        self._damping_rate[:] = np.inf if ramp_time == 0.0 else gap / ramp_time

    @property
    def twist(self) -> np.ndarray:
        """The current reference twist (a copy)."""
        return self._velocity.copy()

    @property
    def axis(self) -> np.ndarray | None:
        """The unit axis motion is confined to, or ``None`` in the free 6-DoF mode."""
        return self._axis.copy() if self.axis_constrained else None

    @property
    def axis_constrained(self) -> bool:
        return bool(self._axis_row[CONSTRAINED])

    def constrain_to_axis(self, axis: np.ndarray) -> None:
        """Keep only translation along ``axis`` (normalised here) from now on."""
        axis = check_array("axis", axis, (3,))
        norm = np.linalg.norm(axis)
        if norm < 1e-9:
            raise BadValueError("axis must not be the zero vector")
        self._axis[:] = axis / norm
        self._axis_row[CONSTRAINED] = 1.0
        along = self._axis @ self._velocity[:3]
        self._velocity[:3] = along * self._axis
        self._velocity[3:] = 0.0

    def release_axis(self) -> None:
        """Back to the free 6-DoF mode."""
        self._axis_row[CONSTRAINED] = 0.0

    def reset(self) -> None:
        """Zero the reference twist (mass, damping and mode are kept)."""
        self._velocity[:] = 0.0

    def step(self, wrench: np.ndarray) -> np.ndarray:
        """Advance one tick under ``wrench`` held over it; return the new reference twist."""
        wrench = check_array("wrench", wrench, (DEGREES_OF_FREEDOM,))
        admittance_tick(self.packed, wrench, True, self.dt, 0.0, 0.0)
        return self._velocity.copy()
