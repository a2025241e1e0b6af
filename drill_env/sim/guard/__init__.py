"""A stability guard around any damping policy: a damping floor at the sheet, an impact speed
limit near it, and a raised floor at an oscillation's onset, held while the tip is at the sheet.

It runs inside the cell's 1 kHz tick after the oscillation measure (``drill_env.sim.tick``), so
it acts within milliseconds whatever the policy's rate. What it adds goes on the translational
damping the admittance runs with from the next tick on (``rotational_share`` of it on the
rotational), over the policy's ramp: the policy's own damping ramps underneath and is what the env
reports and observes. Switched off (the default) it adds 0, and the runs are bit for bit those of
a cell without it.

Parts: :mod:`~drill_env.sim.guard.config` (:class:`StabilityGuard`, the keyword, the packing),
:mod:`~drill_env.sim.guard.packed` (the arrays' layouts), :mod:`~drill_env.sim.guard.geometry`
(the impact prediction, the guidance's lock) and :mod:`~drill_env.sim.guard.kernel` (the law,
stated in its docstring). Its calibration and history: ``docs/guard.md``, ``CHANGELOG.md``.
"""

from drill_env.sim.guard.config import LAW_VERSION, StabilityGuard, checked_guard
from drill_env.sim.guard.geometry import RELAXED, impact_too_fast, lock_comes_first
from drill_env.sim.guard.kernel import guard_cell_tick, guard_tick
from drill_env.sim.guard.packed import (
    ADDED,
    ARMED,
    DISTANCE,
    ENABLED,
    HELD_FLOOR,
    IMPACT_FLOOR,
    INDEX,
    LOCK_CENTER,
    LOCK_RADIUS,
    ONSET_BAND,
    PACKED_SIZE,
    ROTATIONAL_SHARE,
    SINCE_ONSET,
    STATE_SIZE,
    TOUCH_FLOOR,
    guard_off,
    new_guard_state,
)

__all__ = [
    "ADDED",
    "ARMED",
    "DISTANCE",
    "ENABLED",
    "HELD_FLOOR",
    "IMPACT_FLOOR",
    "INDEX",
    "LAW_VERSION",
    "LOCK_CENTER",
    "LOCK_RADIUS",
    "ONSET_BAND",
    "PACKED_SIZE",
    "RELAXED",
    "ROTATIONAL_SHARE",
    "SINCE_ONSET",
    "STATE_SIZE",
    "TOUCH_FLOOR",
    "StabilityGuard",
    "checked_guard",
    "guard_cell_tick",
    "guard_off",
    "guard_tick",
    "impact_too_fast",
    "lock_comes_first",
    "new_guard_state",
]
