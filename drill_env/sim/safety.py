"""Safety limits of the cell, checked by the compiled tick every tick.

A real cobot cell stops the moment a limit is passed, not at the next decision of whatever sets
its damping: the tick checks every limit each millisecond and the cell stops at the tick that
passes one (``DrillingCell.stop_reason``), whatever the agent's ``policy_hz``. The names of the
limits are what ``termination`` reports. :func:`first_limit_passed` is the check, compiled, on the
packed limits.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from drill_env.checks import check_bool, check_instance, check_keys, check_number
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.layout import Layout

STOP_NAMES = ("force", "speed", "oscillation", "collision")
"""What a safety stop reports, in the order the tick checks them."""
FORCE_STOP, SPEED_STOP, OSCILLATION_STOP, COLLISION_STOP = range(len(STOP_NAMES))
NO_STOP = -1

LIMITS = Layout("safety limits", "max_force", "max_speed", "oscillation_power", "collisions", "enabled")
"""The packed limits the tick checks."""
MAX_FORCE = LIMITS.index("max_force")
MAX_SPEED = LIMITS.index("max_speed")
OSCILLATION_POWER = LIMITS.index("oscillation_power")
COLLISIONS = LIMITS.index("collisions")
ENABLED = LIMITS.index("enabled")
PACKED_SIZE = LIMITS.size


@dataclass(frozen=True)
class SafetyLimits:
    """What stops the cell as unsafe."""

    max_force: float = 150.0
    """Largest filtered interaction force [N] (the paper's drilling thrust stays near 20-60 N)."""
    max_speed: float = 0.5
    """Largest tip speed [m/s] (ISO/TS 15066 hand-guiding speeds are of this order)."""
    oscillation_power: float = 100.0
    """Largest mean oscillation power over the measure's window (1 s) [N^2]: a 10 N RMS
    oscillation of the interaction force held for a second (``drill_env.sim.oscillation``: between
    the <= 4.7 N^2 of stable drilling and the >= 237 N^2 of limit cycles, measured on the
    training population by ``python -m drill_env.oscillation_calibration``)."""
    collisions: bool = True
    """Stop on a contact of the robot or tool (not the bit) with the workpiece, fixture or floor."""

    def __post_init__(self) -> None:
        for name in ("max_force", "max_speed", "oscillation_power"):
            # inf switches the limit off.
            check_number(f"safety {name}", getattr(self, name), positive=True, allow_inf=True)
        check_bool("safety collisions", self.collisions)

    def packed(self) -> np.ndarray:
        packed = np.empty(PACKED_SIZE)
        packed[MAX_FORCE] = self.max_force
        packed[MAX_SPEED] = self.max_speed
        packed[OSCILLATION_POWER] = self.oscillation_power
        packed[COLLISIONS] = float(self.collisions)
        packed[ENABLED] = 1.0
        return packed


def checked_safety_limits(limits: SafetyLimits | dict | None) -> SafetyLimits:
    """The ``safety_limits`` argument: limits, a dict of some of their names (the rest at their
    defaults, so that a command line can set them: ``safety_limits={max_speed: 0.4}``), or
    ``None`` for the defaults."""
    what = "a SafetyLimits or a dict"
    check_instance("safety_limits", limits, (SafetyLimits, dict), optional=True, what=what)
    if isinstance(limits, dict):
        check_keys("safety_limits", limits, tuple(f.name for f in fields(SafetyLimits)))
        limits = SafetyLimits(**limits)
    return limits or SafetyLimits()


def no_limits() -> np.ndarray:
    """Packed limits that never stop the cell (physics experiments)."""
    packed = np.zeros(PACKED_SIZE)
    packed[MAX_FORCE] = packed[MAX_SPEED] = packed[OSCILLATION_POWER] = np.inf
    return packed


# Inlined where the tick calls it (``drill_env.sim.tick`` says why).
@tick_kernel(inline=True)
def first_limit_passed(
    limits: np.ndarray,
    interaction_force: np.ndarray,
    tip_velocity: np.ndarray,
    window_power: float,
    contacts: float,
) -> int:
    """The first limit this tick passes, in the order of ``STOP_NAMES`` (its index there), or
    ``NO_STOP``: the filtered interaction force, the tip speed, the oscillation window's mean
    power and the number of contacts of robot or tool with the cell, against the packed ``limits``."""
    if limits[ENABLED] != 0.0:
        force = np.sqrt(interaction_force[0] ** 2 + interaction_force[1] ** 2 + interaction_force[2] ** 2)
        if force > limits[MAX_FORCE]:
            return FORCE_STOP
        speed = np.sqrt(tip_velocity[0] ** 2 + tip_velocity[1] ** 2 + tip_velocity[2] ** 2)
        if speed > limits[MAX_SPEED]:
            return SPEED_STOP
        if window_power > limits[OSCILLATION_POWER]:
            return OSCILLATION_STOP
        if limits[COLLISIONS] != 0.0 and contacts > 0.0:
            return COLLISION_STOP
    return NO_STOP
