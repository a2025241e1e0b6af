"""What the cell shows of itself: copies of what the last tick left in its arrays and in MuJoCo.

The tick writes its results into packed arrays (``drill_env.sim.state``, the hole's state of
``drill_env.sim.drilling``, the sums of ``drill_env.sim.recording``); the task, the environment
and the tests read them by name. :class:`CellReadout` names them, as copies, so that no caller
holds a view the next tick overwrites (the operator's ``ToolState`` holds views on purpose).
"""

from __future__ import annotations

import mujoco
import numpy as np

from drill_env.sim import drilling
from drill_env.sim.contact import surface_distance
from drill_env.sim.guard.packed import ADDED
from drill_env.sim.oscillation import RUN_TICKS, WINDOW_SUM
from drill_env.sim.recording import TICKS
from drill_env.sim.state import (
    APPLIED_HAND_WRENCH,
    CONTACT_FORCE,
    HANDLE_POSITION,
    HANDLE_TWIST,
    HUMAN_WRENCH,
    INTERACTION_WRENCH,
    MANIPULABILITY,
    PENETRATION,
    REFERENCE_TWIST,
    TIP_AXIS,
    TIP_POSITION,
    TIP_SITE,
    TIP_TWIST,
)
from drill_env.sim.tick_arrays import TickArrays


class CellReadout:
    """The read-outs of :class:`~drill_env.sim.cell.DrillingCell`, its base: they read the cell's
    ``data``, its tick arrays ``_arrays``, its tick count ``_tick`` and its ``stop_reason``."""

    data: mujoco.MjData
    dt: float
    _arrays: TickArrays
    _tick: int
    stop_reason: str | None

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def ticks(self) -> int:
        return self._tick

    @property
    def stopped(self) -> bool:
        """A safety limit stopped the cell (see ``stop_reason``)."""
        return self.stop_reason is not None

    def _read(self, part: slice) -> np.ndarray:
        return self._arrays.state[part].copy()

    @property
    def tip_position(self) -> np.ndarray:
        """Drill tip position (world) as of the last tick [m]."""
        return self._read(TIP_POSITION)

    @property
    def tip_axis(self) -> np.ndarray:
        """Unit vector along the bit, from the chuck toward the tip (world)."""
        return self._read(TIP_AXIS)

    @property
    def tip_rotation(self) -> np.ndarray:
        """Orientation of the tip frame (z along the bit), as of the last physics step."""
        return self.data.site_xmat[self._arrays.indices[TIP_SITE]].reshape(3, 3).copy()

    @property
    def tip_twist(self) -> np.ndarray:
        """Drill tip twist ``[v, omega]`` (world axes) [m/s, rad/s]."""
        return self._read(TIP_TWIST)

    @property
    def handle_position(self) -> np.ndarray:
        return self._read(HANDLE_POSITION)

    @property
    def handle_twist(self) -> np.ndarray:
        return self._read(HANDLE_TWIST)

    @property
    def interaction_wrench(self) -> np.ndarray:
        """Filtered, compensated interaction sensor wrench about the tip (world axes) [N, N m]."""
        return self._read(INTERACTION_WRENCH)

    @property
    def human_wrench(self) -> np.ndarray:
        """Filtered, compensated human sensor wrench about the handle (world axes) [N, N m]."""
        return self._read(HUMAN_WRENCH)

    @property
    def applied_hand_wrench(self) -> np.ndarray:
        """The wrench the hand actually applied this tick (ground truth, about the handle)."""
        return self._read(APPLIED_HAND_WRENCH)

    @property
    def reference_twist(self) -> np.ndarray:
        """The reference twist the inner loop is executing (after the latency)."""
        return self._read(REFERENCE_TWIST)

    @property
    def contact_force(self) -> np.ndarray:
        """Force of the sheet on the drill tip (world) [N]."""
        return self._read(CONTACT_FORCE)

    @property
    def penetration(self) -> float:
        """Depth of the tip below the sheet surface (or the hole's entry) [m]; 0 when clear."""
        return float(self._arrays.state[PENETRATION])

    @property
    def manipulability(self) -> float:
        return float(self._arrays.state[MANIPULABILITY])

    @property
    def joint_positions(self) -> np.ndarray:
        return self.data.qpos[:7].copy()

    @property
    def joint_reference(self) -> np.ndarray:
        return self._arrays.joint_reference.copy()

    @property
    def hole(self) -> dict[str, float | bool | np.ndarray]:
        """The current hole: started, entry point, axis (into the sheet), cut depth, tip depth,
        thrust, feed rate, complete, breakthrough and start times."""
        h = self._arrays.hole
        return {
            "spindle": bool(h[drilling.HOLE_SPINDLE]),
            "started": bool(h[drilling.HOLE_STARTED]),
            "entry": h[drilling.HOLE_ENTRY].copy(),
            "axis": h[drilling.HOLE_AXIS].copy(),
            "cut_depth": float(h[drilling.HOLE_CUT_DEPTH]),
            "tip_depth": float(h[drilling.HOLE_TIP_DEPTH]),
            "thrust": float(h[drilling.HOLE_THRUST]),
            "feed_rate": float(h[drilling.HOLE_FEED_RATE]),
            "complete": bool(h[drilling.HOLE_COMPLETE]),
            "start_time": float(h[drilling.HOLE_START_TIME]),
            "breakthrough_time": float(h[drilling.HOLE_BREAKTHROUGH_TIME]),
        }

    @property
    def hole_complete(self) -> bool:
        return bool(self._arrays.hole[drilling.HOLE_COMPLETE])

    @property
    def hole_started(self) -> bool:
        return bool(self._arrays.hole[drilling.HOLE_STARTED])

    @property
    def oscillation_window_power(self) -> float:
        """Mean oscillation power over the measure's last window [N^2] (``drill_env.sim.oscillation``)."""
        oscillation = self._arrays.oscillation
        return float(oscillation.averages[WINDOW_SUM] / oscillation.window_ring.size)

    @property
    def oscillation_run_time(self) -> float:
        """How long the oscillation measure's condition (band share and RMS) has held without a
        break [s]: what the stability guard's onset waits on."""
        return float(self._arrays.oscillation.averages[RUN_TICKS]) * self.dt

    @property
    def guard_damping(self) -> float:
        """The translational damping the stability guard adds now [N s/m] (0 without it)."""
        return float(self._arrays.guard_state[ADDED])

    @property
    def sheet_distance(self) -> float:
        """The tip's signed distance to the sheet's surface [m], negative inside it or a hole
        (the closed-form sheet the contact and the stability guard use)."""
        return float(surface_distance(self._arrays.surface, self.tip_position, np.empty(3)))

    @property
    def metric_sums(self) -> np.ndarray:
        return self._arrays.sums.copy()

    def force_log(self) -> np.ndarray:
        """The interaction force (world, at the tip) of every metered tick, oldest first."""
        ticks = int(self._arrays.sums[TICKS])
        log = self._arrays.force_log
        capacity = log.shape[0]
        if ticks <= capacity:
            return log[:ticks].copy()
        start = ticks % capacity
        return np.concatenate([log[start:], log[:start]])

    def true_sensor_wrenches(self) -> np.ndarray:
        """MuJoCo's noise-free readings (sensor frames: interaction F, T, human F, T) for checks."""
        return self.data.sensordata[:12].copy()
