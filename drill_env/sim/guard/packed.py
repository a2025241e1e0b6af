"""The guard's arrays as the compiled tick reads them: its packed parameters and its state.

The parameters are :class:`~drill_env.sim.guard.config.StabilityGuard`'s, turned into what the
tick needs per tick (``StabilityGuard.packed``); all zeros is no guard (``ENABLED`` 0). The state
is the guard's memory from tick to tick, and the lock sphere the task sets
(``DrillingCell.set_guard_lock``).
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.layout import Layout

PARAMETERS = Layout(
    "stability guard parameters",
    "enabled",
    "index_alpha",
    "threshold",
    "onset_ticks",
    "free_onset_ticks",
    "step",
    "max_floor",
    "release_decay",
    "rotational_share",
    "contact_distance",
    "contact_speed",
    "contact_floor",
    "braking_time",
    "onset_power",
    "arm_time",
    "still_spindle_floor",
)
"""The packed parameters: ``StabilityGuard``'s fields, times as ticks or per-tick factors."""
ENABLED = PARAMETERS.index("enabled")
INDEX_ALPHA = PARAMETERS.index("index_alpha")
THRESHOLD = PARAMETERS.index("threshold")
ONSET_TICKS = PARAMETERS.index("onset_ticks")
FREE_ONSET_TICKS = PARAMETERS.index("free_onset_ticks")
STEP = PARAMETERS.index("step")
MAX_FLOOR = PARAMETERS.index("max_floor")
RELEASE_DECAY = PARAMETERS.index("release_decay")
ROTATIONAL_SHARE = PARAMETERS.index("rotational_share")
CONTACT_DISTANCE = PARAMETERS.index("contact_distance")
CONTACT_SPEED = PARAMETERS.index("contact_speed")
CONTACT_FLOOR = PARAMETERS.index("contact_floor")
BRAKING_TIME = PARAMETERS.index("braking_time")
ONSET_POWER = PARAMETERS.index("onset_power")
ARM_TIME = PARAMETERS.index("arm_time")
STILL_SPINDLE_FLOOR = PARAMETERS.index("still_spindle_floor")
PACKED_SIZE = PARAMETERS.size

STATE = Layout(
    "stability guard state",
    "index",
    "since_onset",
    "added",
    "held_floor",
    "impact_floor",
    "distance",
    "onset_band",
    "touch_floor",
    "armed",
    ("lock_center", 3),
    "lock_radius",
)
"""The guard's state: the fast index, ticks since the last onset, the damping it adds, the floor an
onset raised (held at the sheet), the impact floor, the tip's distance to the sheet, the band
average at the last onset, the highest damping while touching, whether the contact floor is armed,
and the guidance's lock sphere (centre, radius; radius 0: none)."""
INDEX = STATE.index("index")
SINCE_ONSET = STATE.index("since_onset")
ADDED = STATE.index("added")
HELD_FLOOR = STATE.index("held_floor")
IMPACT_FLOOR = STATE.index("impact_floor")
DISTANCE = STATE.index("distance")
ONSET_BAND = STATE.index("onset_band")
TOUCH_FLOOR = STATE.index("touch_floor")
ARMED = STATE.index("armed")
LOCK_CENTER = STATE.part("lock_center")
LOCK_RADIUS = STATE.index("lock_radius")
STATE_SIZE = STATE.size


def new_guard_state() -> np.ndarray:
    """The guard's state at an episode's start: no onset for ever (so the first may come at
    once), nothing held, the sheet far."""
    state = np.zeros(STATE_SIZE)
    state[SINCE_ONSET] = 1.0e9
    state[DISTANCE] = np.inf
    state[LOCK_RADIUS] = 0.0
    return state


def guard_off() -> np.ndarray:
    """Packed parameters of a cell without the guard."""
    return np.zeros(PACKED_SIZE)
