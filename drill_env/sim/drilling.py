"""Drilling the sheet: the thrust law, breakthrough and the hole's hold on the bit, as explicit
forces at the tip (compiled).

MuJoCo does not cut. The thrust a one-hand push must supply and the plunge at breakthrough are what
the paper's drilling damping has to meet, so the cut follows a published thrust law (Machinery's
Handbook, :class:`DrillConfig`), quasi-statically. Before a hole starts, and where the bit walks off
one, the sheet is the contact of ``drill_env.sim.contact``: the tick calls :func:`drilling_force`
for both. The hole's state is a packed array (``HOLE_*``) that the tick updates in place.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_env.checks import check_number, require
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.contact import DAMPING as CONTACT_DAMPING
from drill_env.sim.contact import STIFFNESS as CONTACT_STIFFNESS
from drill_env.sim.contact import surface_distance, tip_contact_force
from drill_env.sim.layout import Layout
from drill_env.sim.scratch import empty_3

HOLE = Layout(
    "hole state",
    "spindle",
    "started",
    ("entry", 3),
    ("axis", 3),
    "cut_depth",
    "complete",
    "tip_depth",
    "thrust",
    "feed_rate",
    "breakthrough_time",
    "start_time",
)
"""The hole state the tick reads and writes."""
PARAMETERS = Layout(
    "drill parameters",
    "chisel_threshold",
    "cutting_coefficient",
    "spindle_speed",
    "thickness",
    "tip_length",
    "hole_depth",
    "diameter",
    "lateral_stiffness",
    "lateral_damping",
    "tilt_stiffness",
)
"""``DrillConfig.kernel_parameters``: its fields the drilling kernel reads."""
CHISEL_THRESHOLD = PARAMETERS.index("chisel_threshold")
CUTTING_COEFFICIENT = PARAMETERS.index("cutting_coefficient")
SPINDLE_SPEED = PARAMETERS.index("spindle_speed")
THICKNESS = PARAMETERS.index("thickness")
TIP_LENGTH = PARAMETERS.index("tip_length")
HOLE_DEPTH = PARAMETERS.index("hole_depth")
DIAMETER = PARAMETERS.index("diameter")
LATERAL_STIFFNESS = PARAMETERS.index("lateral_stiffness")
LATERAL_DAMPING = PARAMETERS.index("lateral_damping")
TILT_STIFFNESS = PARAMETERS.index("tilt_stiffness")
HOLE_SPINDLE = HOLE.index("spindle")
"""1 while the spindle runs (cutting possible)."""
HOLE_STARTED = HOLE.index("started")
HOLE_ENTRY = HOLE.part("entry")
HOLE_AXIS = HOLE.part("axis")
"""Unit axis of the hole, into the material (the bit's direction at the first cut)."""
HOLE_CUT_DEPTH = HOLE.index("cut_depth")
HOLE_COMPLETE = HOLE.index("complete")
HOLE_TIP_DEPTH = HOLE.index("tip_depth")
HOLE_THRUST = HOLE.index("thrust")
HOLE_FEED_RATE = HOLE.index("feed_rate")
HOLE_BREAKTHROUGH_TIME = HOLE.index("breakthrough_time")
HOLE_START_TIME = HOLE.index("start_time")
HOLE_SIZE = HOLE.size


def forget_hole(hole: np.ndarray) -> None:
    """No hole any more, the spindle's state kept: the next cut starts a new hole."""
    spindle = hole[HOLE_SPINDLE]
    hole[:] = 0.0
    hole[HOLE_SPINDLE] = spindle
    hole[HOLE_BREAKTHROUGH_TIME] = np.nan


@dataclass(frozen=True)
class DrillConfig:
    """Drilling of the sheet: a twist drill in aluminium (PARAMETERS.md 4.1-4.2, 7.3).

    The thrust law is Machinery's Handbook's, in SI: a chisel-edge threshold
    ``F0 = 0.007 K_d D^2 J W`` and a lip-cutting term ``0.05 K_d B W D^0.8 f^0.8`` with the feed per
    revolution ``f = 60 v / N`` [mm/rev, v in mm/s]. Defaults: a 3 mm bit (the small end of the 3-8 mm
    range) at 3000 rpm in a 2 mm Al 6061 sheet, so that a one-hand push of ~30-60 N feeds it at
    0.2-1 mm/s.
    """

    diameter: float = 0.003
    """Bit diameter D [m]."""
    spindle_speed: float = 3000.0
    """N [rpm]."""
    material_factor: float = 7000.0
    """K_d (aluminium alloys ~7000, ~200 HB steel ~24000)."""
    wear_factor: float = 1.0
    """W (sharp 1.0, worn 1.1-1.3)."""
    point_angle: float = np.deg2rad(118.0)
    thickness: float = 0.002
    """Sheet thickness [m]; set from the workpiece by the cell."""
    lateral_stiffness: float = 3.0e4
    """Stiffness holding the bit on the hole's axis once engaged [N/m] ([U] 1e4-1e5)."""
    lateral_damping: float = 100.0
    tilt_stiffness: float = 200.0
    """Stiffness holding the bit parallel to the hole's axis once engaged [N m/rad] ([U] 50-1000)."""
    breakthrough_margin: float = 0.0005
    """The hole is complete once the tip is this far past the exit of the full diameter [m]."""

    def __post_init__(self) -> None:
        names = ("diameter", "spindle_speed", "material_factor", "wear_factor", "thickness")
        require(self, names, positive=True, what="drill")
        names = ("lateral_stiffness", "lateral_damping", "tilt_stiffness", "breakthrough_margin")
        require(self, names, what="drill")
        check_number("drill point_angle (rad)", self.point_angle, above=0.0, below=np.pi)

    @property
    def tip_length(self) -> float:
        """Length of the drill point, (D/2) / tan(point angle / 2) [m]."""
        return 0.5 * self.diameter / np.tan(0.5 * self.point_angle)

    @property
    def chisel_threshold(self) -> float:
        """F0 [N]: the push below which the bit does not cut."""
        diameter_mm = self.diameter * 1e3
        return 0.007 * self.material_factor * diameter_mm**2 * 0.030 * self.wear_factor

    @property
    def cutting_coefficient(self) -> float:
        """C in the lip term C f^0.8 [N / (mm/rev)^0.8]."""
        return 0.05 * self.material_factor * 1.355 * self.wear_factor * (self.diameter * 1e3) ** 0.8

    @property
    def hole_depth(self) -> float:
        """Tip depth below the entry at which the hole is complete [m]."""
        return self.thickness + self.tip_length + self.breakthrough_margin

    def thrust(self, feed_rate: float, engagement: float = 1.0, chisel: float = 1.0) -> float:
        """Thrust [N] at a feed rate [m/s] (the law the tick inverts)."""
        feed_per_rev = 60.0 * feed_rate * 1e3 / self.spindle_speed
        return chisel * self.chisel_threshold + engagement * self.cutting_coefficient * feed_per_rev**0.8

    def kernel_parameters(self) -> np.ndarray:
        packed = np.empty(PARAMETERS.size)
        for name in PARAMETERS.names:
            packed[PARAMETERS.index(name)] = getattr(self, name)
        return packed


_MIN_ENGAGEMENT = 0.1
"""Engagement of the cutting edges as the point enters (the chisel edge and lip centres)."""
_HOLE_FORMING_TIME = 0.05
"""Time constant with which a shallow hole's direction follows the bit [s]."""
_CHISEL_HOLD = 0.3
"""Fraction of the in-hole lateral hold the chisel point's own dimple gives from the first cut."""


@tick_kernel
def _engagement(cut_depth: float, thickness: float, tip_length: float) -> tuple[float, float]:
    """(lip engagement, chisel in material) at a cut depth: the point ramps in over its length,
    the chisel edge leaves at the sheet's far side, the lips over the point's length after it."""
    entering = min(max(cut_depth / tip_length, 0.0), 1.0)
    leaving = min(max((thickness + tip_length - cut_depth) / tip_length, 0.0), 1.0)
    engagement = max(entering, _MIN_ENGAGEMENT) * leaving
    chisel = 1.0 if cut_depth < thickness else 0.0
    return engagement, chisel


@tick_kernel(inline=True)
def _record_sheet_contact(hole: np.ndarray, depth: float, force: np.ndarray) -> None:
    """What the hole record shows while the bit meets the plain sheet: the penetration, the
    contact force as thrust, no feed."""
    hole[HOLE_TIP_DEPTH] = depth
    hole[HOLE_THRUST] = np.sqrt(force[0] ** 2 + force[1] ** 2 + force[2] ** 2)
    hole[HOLE_FEED_RATE] = 0.0


@tick_kernel
def drilling_force(
    surface: np.ndarray,
    contact: np.ndarray,
    drill: np.ndarray,
    hole: np.ndarray,
    tip_position: np.ndarray,
    tip_velocity: np.ndarray,
    bit_axis: np.ndarray,
    time: float,
    dt: float,
    force_out: np.ndarray,
    torque_out: np.ndarray,
) -> float:
    """Force and torque of the sheet on the bit at the tip; returns the tip's penetration [m].

    Before a hole starts it is the sheet's contact (:func:`tip_contact_force`). With the spindle
    running, a push above the chisel threshold starts a hole there, along the bit. In the hole the
    sheet deflects by ``w`` under the tip (``k_e w``) and the material gives way at the feed rate at
    which the thrust law carries that force (quasi-static cutting); at breakthrough the resistance
    collapses over the point's length. As the lips cut in, a lateral spring and a tilt spring take
    hold of the bit, holding it on the hole's axis.
    """
    torque_out[:] = 0.0
    if hole[HOLE_STARTED] == 0.0:
        depth = tip_contact_force(surface, contact, tip_position, tip_velocity, force_out)
        if hole[HOLE_SPINDLE] != 0.0 and depth > 0.0 and hole[HOLE_COMPLETE] == 0.0:
            push = np.sqrt(force_out[0] ** 2 + force_out[1] ** 2 + force_out[2] ** 2)
            if push >= drill[CHISEL_THRESHOLD]:
                hole[HOLE_STARTED] = 1.0
                hole[HOLE_START_TIME] = time
                normal = empty_3()
                surface_distance(surface, tip_position, normal)
                for i in range(3):
                    hole[HOLE_ENTRY.start + i] = tip_position[i] + depth * normal[i]
                    hole[HOLE_AXIS.start + i] = bit_axis[i]
                hole[HOLE_CUT_DEPTH] = 0.0
        _record_sheet_contact(hole, depth, force_out)
        return depth

    axis = hole[HOLE_AXIS]
    entry = hole[HOLE_ENTRY]
    engaged = hole[HOLE_CUT_DEPTH] >= 0.5 * drill[DIAMETER]
    if not engaged:
        # A dimple has no direction of its own yet: the hole forms along the bit until the lips
        # have cut half a diameter deep, and keeps that direction after.
        rate = min(dt / _HOLE_FORMING_TIME, 1.0)
        norm = 0.0
        for i in range(3):
            axis[i] += rate * (bit_axis[i] - axis[i])
            norm += axis[i] * axis[i]
        norm = np.sqrt(norm)
        for i in range(3):
            axis[i] /= norm
    relative = empty_3()
    for i in range(3):
        relative[i] = tip_position[i] - entry[i]
    tip_depth = relative[0] * axis[0] + relative[1] * axis[1] + relative[2] * axis[2]
    if not engaged:
        off_axis_sq = 0.0
        for i in range(3):
            off_axis_sq += (relative[i] - tip_depth * axis[i]) ** 2
        if off_axis_sq > drill[DIAMETER] ** 2:
            # The bit walked off its start a diameter away, in the sheet or lifted above it (to
            # come down elsewhere): no hole there; the sheet again, at once. (Checked only once
            # the tip was back in the sheet, the sheet's contact would meet a bit already deep.)
            hole[HOLE_STARTED] = 0.0
            hole[HOLE_CUT_DEPTH] = 0.0
            depth = tip_contact_force(surface, contact, tip_position, tip_velocity, force_out)
            _record_sheet_contact(hole, depth, force_out)
            return depth
    axial_speed = tip_velocity[0] * axis[0] + tip_velocity[1] * axis[1] + tip_velocity[2] * axis[2]
    chisel_threshold, coefficient = drill[CHISEL_THRESHOLD], drill[CUTTING_COEFFICIENT]
    spindle_speed, thickness = drill[SPINDLE_SPEED], drill[THICKNESS]
    tip_length, hole_depth = drill[TIP_LENGTH], drill[HOLE_DEPTH]
    stiffness, damping = contact[CONTACT_STIFFNESS], contact[CONTACT_DAMPING]
    cut_depth = hole[HOLE_CUT_DEPTH]
    deflection = tip_depth - cut_depth
    thrust = 0.0
    feed_rate = 0.0
    if deflection > 0.0 and cut_depth < thickness + tip_length:
        thrust = max(stiffness * deflection + damping * axial_speed, 0.0)
        engagement, chisel = _engagement(cut_depth, thickness, tip_length)
        if hole[HOLE_SPINDLE] != 0.0 and thrust > chisel * chisel_threshold:
            per_rev = ((thrust - chisel * chisel_threshold) / (engagement * coefficient)) ** 1.25
            feed_rate = per_rev * spindle_speed / 60.0 * 1e-3
            new_cut = min(cut_depth + feed_rate * dt, tip_depth)
            if cut_depth < thickness <= new_cut:
                hole[HOLE_BREAKTHROUGH_TIME] = time
            hole[HOLE_CUT_DEPTH] = new_cut
            thrust = max(stiffness * (tip_depth - new_cut) + damping * axial_speed, 0.0)
    elif cut_depth >= thickness + tip_length:
        hole[HOLE_CUT_DEPTH] = max(cut_depth, tip_depth)
    for i in range(3):
        force_out[i] = -thrust * axis[i]
    if tip_depth >= hole_depth and hole[HOLE_CUT_DEPTH] >= thickness + tip_length:
        hole[HOLE_COMPLETE] = 1.0
    # In the hole: hold the bit on the axis and parallel to it, from the chisel's dimple at the
    # first cut to the full hold once the lips have cut half a diameter deep.
    if tip_depth > 0.0:
        hold = min(max(hole[HOLE_CUT_DEPTH] / (0.5 * drill[DIAMETER]), _CHISEL_HOLD), 1.0)
        lateral_stiffness = hold * drill[LATERAL_STIFFNESS]
        lateral_damping = hold * drill[LATERAL_DAMPING]
        tilt_stiffness = hold * drill[TILT_STIFFNESS]
        for i in range(3):
            off_axis = relative[i] - tip_depth * axis[i]
            off_axis_speed = tip_velocity[i] - axial_speed * axis[i]
            force_out[i] -= lateral_stiffness * off_axis + lateral_damping * off_axis_speed
        torque_out[0] = tilt_stiffness * (bit_axis[1] * axis[2] - bit_axis[2] * axis[1])
        torque_out[1] = tilt_stiffness * (bit_axis[2] * axis[0] - bit_axis[0] * axis[2])
        torque_out[2] = tilt_stiffness * (bit_axis[0] * axis[1] - bit_axis[1] * axis[0])
    hole[HOLE_TIP_DEPTH] = tip_depth
    hole[HOLE_THRUST] = thrust
    hole[HOLE_FEED_RATE] = feed_rate
    return max(tip_depth, 0.0)
