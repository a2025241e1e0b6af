"""The action: the admittance damping, and with ``control_mass`` the virtual mass, in [-1, 1].

The damping spans two decades and is mapped log-uniformly, so that each decade gets the same share
of the action; the mass spans one and is mapped linearly. A mass may rise only as fast as
passivity allows (:func:`passive_mass`).
"""

from __future__ import annotations

import math

import numpy as np

from drill_env.checks import check_number
from drill_env.errors import BadValueError
from drill_env.session import DrillingTask

TRANSLATIONAL_DAMPING_BOUNDS = (30.0, 3000.0)
"""Log-uniform range of the translational damping action [N s/m] (the paper's 100-1000 inside)."""
ROTATIONAL_DAMPING_BOUNDS = (1.0, 100.0)
"""Log-uniform range of the rotational damping action [N m s/rad] (the paper's 5-20 inside)."""
TRANSLATIONAL_MASS_BOUNDS = (10.0, 100.0)
"""Range of the translational virtual mass when the agent sets it [kg] (the paper's 50 inside)."""
ROTATIONAL_MASS_BOUNDS = (1.0, 20.0)
"""Range of the rotational virtual mass when the agent sets it [kg m^2] (the paper's 10 inside)."""

DAMPING_ACTIONS = slice(0, 2)
"""Where the (translational, rotational) damping sits in the action."""
MASS_ACTIONS = slice(2, 4)
"""Where the (translational, rotational) virtual mass sits in the action (``control_mass``)."""


CONTROL_RATE = 1000.0
"""The cell's control rate [Hz]: an action holds for a whole number of its ticks."""


def ticks_per_action(policy_hz: object) -> int:
    """The control ticks one action holds for at ``policy_hz`` decisions a second; the rate must
    divide the 1000 Hz control rate, so that every step is whole ticks and lasts the same."""
    policy_hz = check_number("policy_hz", policy_hz, positive=True)
    if abs(CONTROL_RATE / policy_hz - round(CONTROL_RATE / policy_hz)) > 1e-9:
        raise BadValueError(f"policy_hz must divide the 1000 Hz control rate, got {policy_hz!r}")
    return round(CONTROL_RATE / policy_hz)


def action_size(control_mass: bool) -> int:
    return MASS_ACTIONS.stop if control_mass else DAMPING_ACTIONS.stop


def checked_action(action: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """The action as floats clipped to [-1, 1]; a wrong shape or a NaN or infinite entry is refused,
    since clipping would hide a broken policy."""
    action = np.asarray(action, dtype=float)
    if action.shape != shape:
        raise BadValueError(f"action must have shape {shape}, got {action.shape}")
    # On plain floats (a handful, every step): np.clip's values, without numpy's calls.
    values = action.reshape(-1).tolist()
    if not all(map(math.isfinite, values)):
        raise BadValueError(f"action must be finite, got {action}")
    return np.array([min(max(value, -1.0), 1.0) for value in values]).reshape(shape)


_DAMPING_LOGS = tuple(
    (math.log(low), math.log(high) - math.log(low))
    for low, high in (TRANSLATIONAL_DAMPING_BOUNDS, ROTATIONAL_DAMPING_BOUNDS)
)
"""The damping's log-uniform ranges: the logarithm of each lower bound and the span to the upper
(libm's, as numpy's ``log`` and ``exp`` here)."""


def damping_from_action(action: np.ndarray) -> tuple[float, float]:
    """The damping an action in [-1, 1]^2 asks for (log-uniform within the bounds)."""
    values = []
    wanted = np.asarray(action, dtype=float)[:2].tolist()
    for value, (log_low, span) in zip(wanted, _DAMPING_LOGS, strict=True):
        value = value if value != value else min(max(value, -1.0), 1.0)  # np.clip: NaN stays
        values.append(math.exp(log_low + 0.5 * (value + 1.0) * span))
    return values[0], values[1]


def action_from_damping(translational: float, rotational: float) -> np.ndarray:
    """The action in [-1, 1]^2 that asks for this damping (clipped to the bounds).

    On plain floats, as :func:`damping_from_action`: a schedule asks for an action every step,
    and numpy's per-call cost was most of its time."""
    out = []
    for value, (log_low, span), (low, high) in zip(
        (translational, rotational),
        _DAMPING_LOGS,
        (TRANSLATIONAL_DAMPING_BOUNDS, ROTATIONAL_DAMPING_BOUNDS),
        strict=True,
    ):
        value = float(value)
        value = value if value != value else min(max(value, low), high)  # np.clip: NaN stays
        out.append(2.0 * (math.log(value) - log_low) / span - 1.0)
    return np.array(out, dtype=np.float32)


def mass_from_action(mass_action: np.ndarray) -> np.ndarray:
    """The six virtual masses ``[m, m, m, I, I, I]`` [kg, kg m^2] that a mass action in [-1, 1]^2
    asks for (linear within the bounds)."""
    a = np.clip(np.asarray(mass_action, dtype=float), -1.0, 1.0)
    masses = []
    for value, (low, high) in zip(a[:2], (TRANSLATIONAL_MASS_BOUNDS, ROTATIONAL_MASS_BOUNDS), strict=True):
        masses.append(low + 0.5 * (value + 1.0) * (high - low))
    return np.array([masses[0]] * 3 + [masses[1]] * 3)


def action_from_mass(translational: float, rotational: float) -> np.ndarray:
    """The mass action in [-1, 1]^2 that asks for this virtual mass (clipped to the bounds)."""
    out = []
    for value, (low, high) in zip(
        (translational, rotational), (TRANSLATIONAL_MASS_BOUNDS, ROTATIONAL_MASS_BOUNDS), strict=True
    ):
        value = float(value)
        value = value if value != value else min(max(value, low), high)  # np.clip: NaN stays
        out.append(2.0 * (value - low) / (high - low) - 1.0)
    return np.array(out, dtype=np.float32)


def passive_mass(
    wanted: np.ndarray, current: np.ndarray, damping: np.ndarray, damping_target: np.ndarray, dt: float
) -> np.ndarray:
    """The virtual mass to apply for a step of ``dt`` seconds: ``wanted``, but risen by at most
    ``2 b dt``, ``b`` the lowest damping during the step (a linear ramp between ``damping`` now and
    ``damping_target``). A time-varying admittance stays passive while ``dm/dt <= 2 b``
    (PARAMETERS.md 5.1); lowering the mass is always passive."""
    lowest_damping = np.minimum(damping, damping_target)
    return np.minimum(wanted, current + 2.0 * lowest_damping * dt)


def apply_action(task: DrillingTask, action: np.ndarray, step_time: float) -> None:
    """Set what a checked action (:func:`checked_action`) asks for, for a step of ``step_time``
    seconds: the damping ramped over the step, and with a mass part the virtual mass, as far as
    passivity allows."""
    translational, rotational = damping_from_action(action[DAMPING_ACTIONS])
    task.cell.set_damping(translational, rotational, ramp_time=step_time)
    if action.shape[0] > DAMPING_ACTIONS.stop:
        wanted = mass_from_action(action[MASS_ACTIONS])
        task.set_virtual_mass(
            passive_mass(wanted, task.virtual_mass, task.damping, task.damping_target, step_time)
        )
