"""The guard's parameters (:class:`StabilityGuard`), the keyword that asks for one
(:func:`checked_guard`), and their packing into the array the compiled tick reads.

The values were calibrated on training operators only, through the env with the paper's schedule,
the same schedule at 600 and 300 N s/m and a seeded random policy; each field says what it sets
and why in a line or two, ``docs/guard.md`` gives the measurements behind it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from drill_env.checks import check_number, shown
from drill_env.errors import BadValueError
from drill_env.sim.guard.packed import (
    ARM_TIME,
    BRAKING_TIME,
    CONTACT_DISTANCE,
    CONTACT_FLOOR,
    CONTACT_SPEED,
    ENABLED,
    FREE_ONSET_TICKS,
    INDEX_ALPHA,
    MAX_FLOOR,
    ONSET_POWER,
    ONSET_TICKS,
    PACKED_SIZE,
    RELEASE_DECAY,
    ROTATIONAL_SHARE,
    STEP,
    STILL_SPINDLE_FLOOR,
    THRESHOLD,
)

LAW_VERSION = 7
"""The law's version (``CHANGELOG.md`` and ``docs/guard.md`` say what each changed), shown where
the guard's results are."""


@dataclass(frozen=True)
class StabilityGuard:
    """The guard's parameters (the law: ``drill_env.sim.guard.kernel``).

    A schedule made by hand or tuned stays on the stable side of the stiff-contact boundary
    (``docs/stability.md``: 784 N s/m on the default sheet, rigid joints); a learned policy gives no such
    promise. The guard runs in the cell's 1 kHz tick, so it acts within milliseconds whatever the
    policy's rate, and wraps every policy alike. It only raises the damping, which keeps the env's
    passivity rule for a varying virtual mass (``dm/dt <= 2 b``, PARAMETERS.md 5.1).
    """

    index_time: float = 0.03
    """Time constant of the fast index, the band power's running average [s]: it tells a cycle
    still alive from the measure's slower average lingering after one has been stopped."""
    threshold: float = 10.0
    """Fast index above which a cycle counts as alive for an onset [N^2] (3.2 N RMS in 3-20 Hz,
    4.4x the measure's floor)."""
    onset: float = 0.25
    """How long the measure's condition must have held at the sheet's face for an onset [s]:
    above the paper's schedule's longest run there (0.199 s), so the ring of a first contact that
    dies is let ring; a cycle below the boundary is met before by the contact floor."""
    free_onset: float = 0.15
    """The same away from the face (free motion, a finished hole) [s]: the measure's ``sustain``,
    above the paper's retractions and free motion (at most 0.106 s)."""
    step: float = 1.5
    """Each onset raises the held floor to this times the larger of the floor, the damping the
    admittance runs with and ``contact_floor``."""
    max_floor: float = 3000.0
    """Highest damping the guard raises the damping to [N s/m]: the top of the action's range
    (``drill_env.rl.actions``), 3.8x the sheet's boundary."""
    release_time: float = 1.0
    """Time constant of a floor's release once the tip is away from the sheet [s] (the paper's
    ramps take 1 s)."""
    rotational_share: float = 0.02
    """Rotational damping added per translational [N m s/rad per N s/m]: the paper's drilling
    ratio, 20 N m s/rad to 1000 N s/m."""
    contact_distance: float = 0.01
    """Distance to the sheet's surface within which the tip counts as at the sheet [m]: the
    impact limit, the contact floor and the hold act there (inside a hole it is negative)."""
    contact_speed: float = 0.05
    """Highest speed toward the sheet near it [m/s]: 2x the paper's approach (0.025 m/s), below
    the 0.115-0.172 m/s at which the 300 N s/m runs meet it and stop on the force limit."""
    contact_floor: float = 1000.0
    """Damping floor at the sheet [N s/m]: the paper's drilling damping (Table I), 1.28x the
    simulated stiff-contact boundary (784 N s/m); 0 leaves the face to the onset alone."""
    onset_power: float = 20.0
    """Band average a first onset needs [N^2] (4.5 N RMS): above the paper's long low-power runs
    at the face without guidance (at most 15.9 N^2), below a 600 N s/m cycle's onset (48 N^2)."""
    braking_time: float = 0.06
    """The impact limit acts from ``contact_distance`` plus this times the speed toward the sheet
    [s]: what the admittance needs to slow to the contact speed once its damping is raised
    (m / b = 50 kg / 1200 N s/m = 42 ms, plus the 5 ms latency and the servo's lag)."""
    still_spindle_floor: float = 2000.0
    """The contact floor while the spindle is still, outside a finished hole [N s/m]: 2.55x the
    bare contact's boundary; a cut damps the contact, a still bit on the sheet does not, and at
    1000 N s/m a first touch at 0.03 m/s hops on the sheet."""
    arm_time: float = 0.3
    """The contact floor arms when the tip, within ``contact_distance``, would reach the sheet in
    this time at its speed toward it [s] (3.6 time constants m/b at 600 N s/m), or touches it, and
    stays armed until the tip is ``contact_distance`` away again."""

    def __post_init__(self) -> None:
        check_number("stability_guard braking_time", self.braking_time, low=0.0)
        check_number("stability_guard arm_time", self.arm_time, low=0.0)
        names = ("index_time", "threshold", "max_floor", "release_time", "contact_distance", "contact_speed")
        for name in names:
            check_number(f"stability_guard {name}", getattr(self, name), positive=True)
        check_number("stability_guard onset", self.onset, low=0.0)
        check_number("stability_guard free_onset", self.free_onset, low=0.0)
        check_number("stability_guard step", self.step, low=1.0)
        check_number("stability_guard rotational_share", self.rotational_share, low=0.0)
        check_number("stability_guard contact_floor", self.contact_floor, low=0.0)
        check_number("stability_guard still_spindle_floor", self.still_spindle_floor, low=0.0)
        check_number("stability_guard onset_power", self.onset_power, low=0.0)

    def packed(self, dt: float) -> np.ndarray:
        """The parameters as the tick reads them, for a tick of ``dt`` seconds."""
        packed = np.zeros(PACKED_SIZE)
        packed[ENABLED] = 1.0
        packed[INDEX_ALPHA] = 1.0 - np.exp(-dt / self.index_time)
        packed[THRESHOLD] = self.threshold
        packed[ONSET_TICKS] = float(round(self.onset / dt))
        packed[FREE_ONSET_TICKS] = float(round(self.free_onset / dt))
        packed[STEP] = self.step
        packed[MAX_FLOOR] = self.max_floor
        packed[RELEASE_DECAY] = np.exp(-dt / self.release_time)
        packed[ROTATIONAL_SHARE] = self.rotational_share
        packed[CONTACT_DISTANCE] = self.contact_distance
        packed[CONTACT_SPEED] = self.contact_speed
        packed[CONTACT_FLOOR] = self.contact_floor
        packed[BRAKING_TIME] = self.braking_time
        packed[ONSET_POWER] = self.onset_power
        packed[ARM_TIME] = self.arm_time
        packed[STILL_SPINDLE_FLOOR] = self.still_spindle_floor
        return packed


def checked_guard(name: str, value: object) -> StabilityGuard | None:
    """The guard a keyword asks for: ``False`` or ``None`` none, ``True`` the defaults, or a
    :class:`StabilityGuard`; anything else is refused, naming the keyword."""
    if value is None or value is False or (isinstance(value, np.bool_) and not value):
        return None
    if value is True or isinstance(value, np.bool_):
        return StabilityGuard()
    if isinstance(value, StabilityGuard):
        return value
    keywords = ", ".join(f.name for f in fields(StabilityGuard))
    raise BadValueError(f"{name} must be True, False or a StabilityGuard({keywords}), got {shown(value)}")
