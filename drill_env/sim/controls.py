"""How the task and the environment drive the cell between ticks: the admittance's damping and
mode, a commanded twist, the spindle, the guard's lock sphere, the hole and the metering.

Each input writes into the arrays the compiled tick reads (``drill_env.sim.tick_arrays``) or into
the admittance controller whose packed parameters the tick runs; the tick picks it up at its next
call. :class:`CellControls` is :class:`~drill_env.sim.cell.DrillingCell`'s base for them.
"""

from __future__ import annotations

import numpy as np

from drill_env.checks import check_array, check_number
from drill_env.errors import BadValueError
from drill_env.sim import tick
from drill_env.sim.admittance import AdmittanceController
from drill_env.sim.drilling import HOLE_SPINDLE, forget_hole
from drill_env.sim.guard.packed import LOCK_CENTER, LOCK_RADIUS
from drill_env.sim.recording import N_PHASES
from drill_env.sim.tick_arrays import TickArrays


class CellControls:
    """The control inputs of :class:`~drill_env.sim.cell.DrillingCell`, its base: they write the
    cell's ``admittance`` and its tick arrays ``_arrays``."""

    admittance: AdmittanceController
    _arrays: TickArrays

    def set_damping(self, translational: float, rotational: float, ramp_time: float = 0.0) -> None:
        """Admittance damping [N s/m, N m s/rad], at once or ramped over ``ramp_time`` seconds."""
        translational = check_number("translational (damping, N s/m)", translational, low=0.0)
        rotational = check_number("rotational (damping, N m s/rad)", rotational, low=0.0)
        ramp_time = check_number("ramp_time", ramp_time, low=0.0)
        damping = np.array([translational] * 3 + [rotational] * 3, dtype=float)
        if ramp_time == 0.0:
            self.admittance.damping = damping
        else:
            self.admittance.ramp_damping(damping, ramp_time)

    def set_admittance_enabled(self, enabled: bool) -> None:
        """Switch the admittance off (the robot then moves only by the commanded twist) or on."""
        self._arrays.modes[tick.ADMITTANCE_ON] = 1 if enabled else 0

    def set_commanded_twist(self, twist: np.ndarray) -> None:
        """A twist at the tip (world axes) added to the admittance's, for guidance that moves
        the robot itself (the automatic alignment)."""
        self._arrays.commanded_twist[:] = check_array("twist", twist, (6,))

    def set_spindle(self, running: bool) -> None:
        """Start or stop the drill's motor: the bit cuts only while it runs."""
        self._arrays.hole[HOLE_SPINDLE] = 1.0 if running else 0.0

    def set_guard_lock(self, center: np.ndarray | None, radius: float = 0.0) -> None:
        """Tell the stability guard where the guidance will lock the robot (switch the admittance
        off): a sphere of ``radius`` [m] around ``center``, or ``None`` for no lock ahead. An
        approach to the sheet that enters the sphere first never meets the sheet under the
        admittance, so the guard leaves it alone (``drill_env.sim.guard.lock_comes_first``)."""
        state = self._arrays.guard_state
        if center is None:
            state[LOCK_RADIUS] = 0.0
            return
        state[LOCK_CENTER] = check_array("lock center", center, (3,))
        state[LOCK_RADIUS] = check_number("lock radius", radius, low=0.0)

    def new_hole(self) -> None:
        """Forget the current hole: the next cut starts a new one (the spindle state is kept)."""
        forget_hole(self._arrays.hole)

    def set_metrics(self, enabled: bool, phase: int = 0) -> None:
        """Accumulate the paper's metrics from now on (or stop), attributing ticks to ``phase``."""
        if not 0 <= phase < N_PHASES:
            raise BadValueError(f"phase must lie in [0, {N_PHASES}), got {phase!r}")
        self._arrays.modes[tick.METRICS_ON] = 1 if enabled else 0
        self._arrays.modes[tick.PHASE] = phase
