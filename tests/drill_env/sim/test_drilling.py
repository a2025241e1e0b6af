"""Drilling physics: the thrust at a controlled feed against Machinery's Handbook (and Tungaloy's
catalogue), the push that steady cutting carries, breakthrough at the sheet's thickness.

The published numbers are written here, with their page and table, and the expected thrusts are
worked out by hand from them below, not by calling the project's thrust law.

Machinery's Handbook, 31st ed., "Machining Power", pp. 1152-1153 (read in the stored copy at
online.flippingbook.com/view/954192180/1303 and /1304):

* formula, SI units (p. 1152): ``T = 0.05 K_d F_f F_T B W + 0.007 K_d D^2 J W`` [N], D in mm;
* Table 7 (p. 1152), chisel-edge factors for a drill of standard design (c/d = 0.18):
  B = 1.355, J = 0.030;
* Table 8 (p. 1153), feed factors, SI: f = 0.01 / 0.03 / 0.05 mm/rev -> F_f = 0.025 / 0.060 /
  0.091, and the rows used by the table test below;
* Table 9 (p. 1153), drill-diameter factors for thrust, SI: D = 2.40 / 3.20 mm -> F_T = 2.02 / 2.54,
  and the rows used by the table test below.

Not confirmed from the handbook here: K_d = 7000 for aluminium alloys (its Table 6 could not be
read in the stored copies; PARAMETERS.md 4.1 marks it [U]; a second-hand table, the FreeCAD
FeedsAndSpeeds project's materials list, gives 7000 for Al 6061 after the handbook's 28th ed.);
the tool-wear factor W (Table 3, not read): W = 1 is a sharp drill, the model's default, and would
scale both terms alike.

Tungaloy, technical reference for twist drills (general catalogue 2020-2021, p. L068, read in the
stored copy at docs.steelcam.org): ``T_c = 570 K D f^0.85`` [N], D in mm, f in mm/rev, K = 1.01 for
aluminium (250 MPa, 100 HB). An independent second law (PARAMETERS.md 4.1: where the two disagree,
that is the model's uncertainty band).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from drill_env.sim.cell import DrillingCell
from drill_env.sim.contact import surface_distance, tip_contact_force
from drill_env.sim.drilling import (
    HOLE_AXIS,
    HOLE_ENTRY,
    HOLE_SPINDLE,
    HOLE_STARTED,
    DrillConfig,
    drilling_force,
)
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.posture import solve_posture
from drill_env.sim.workpiece import CylinderSection
from drill_env.stability_map import APEX_ABOVE

# -- published constants (see the module docstring) --------------------------------------------
K_D_ALUMINIUM = 7000.0  # Table 6, not confirmed here (see above)
B_STANDARD = 1.355  # Table 7, c/d = 0.18
J_STANDARD = 0.030  # Table 7, c/d = 0.18
W_SHARP = 1.0
FEED_FACTOR = {0.01: 0.025, 0.03: 0.060, 0.05: 0.091, 0.08: 0.133, 0.10: 0.158, 0.15: 0.219, 0.30: 0.382}
"""Table 8, SI: feed [mm/rev] -> F_f."""
THRUST_FACTOR = {1.60: 1.46, 2.40: 2.02, 3.20: 2.54, 4.00: 3.03, 4.80: 3.51, 6.40: 4.42, 8.00: 5.28}
"""Table 9, SI: drill diameter [mm] -> F_T."""
TUNGALOY_K_ALUMINIUM = 1.01

# The worked figures, by hand from the constants above (W = 1):
#   lips = 0.05 * 7000 * F_f * F_T * 1.355, chisel = 0.007 * 7000 * D^2 * 0.030
#   D 2.40, f 0.03: 0.05*7000*0.060*2.02*1.355 = 57.48; 0.007*7000*5.76*0.030 = 8.47;  T = 65.95 N
#   D 3.20, f 0.01: 0.05*7000*0.025*2.54*1.355 = 30.11; 0.007*7000*10.24*0.030 = 15.05; T = 45.17 N
#   D 3.20, f 0.03: 0.05*7000*0.060*2.54*1.355 = 72.28;                 + 15.05;      T = 87.33 N
#   D 3.20, f 0.05: 0.05*7000*0.091*2.54*1.355 = 109.62;                + 15.05;      T = 124.67 N
# and Tungaloy's 570 * 1.01 * D * f^0.85: 70.14, 36.76, 93.52, 144.37 N for the same four.
WORKED = {(2.40, 0.03): 65.95, (3.20, 0.01): 45.17, (3.20, 0.03): 87.33, (3.20, 0.05): 124.67}
WORKED_TUNGALOY = {(2.40, 0.03): 70.14, (3.20, 0.01): 36.76, (3.20, 0.03): 93.52, (3.20, 0.05): 144.37}

SPINDLE_RPM = 3000.0
DEEP_SHEET = 0.020
"""Sheet thickness for the controlled-feed runs [m]. At a fixed feed the thrust builds up through
the servo and the sheet in series (~5e4 N/m), over 1-2 mm of cut: the cell's 2 mm sheet ends
before the cut is steady, a 20 mm one leaves 8 mm of steady cutting to measure over."""


def handbook_lips(diameter_mm: float, feed_per_rev: float) -> float:
    return (
        0.05 * K_D_ALUMINIUM * FEED_FACTOR[feed_per_rev] * THRUST_FACTOR[diameter_mm] * B_STANDARD * W_SHARP
    )


def handbook_chisel(diameter_mm: float) -> float:
    return 0.007 * K_D_ALUMINIUM * diameter_mm**2 * J_STANDARD * W_SHARP


def handbook_thrust(diameter_mm: float, feed_per_rev: float) -> float:
    return handbook_lips(diameter_mm, feed_per_rev) + handbook_chisel(diameter_mm)


def tungaloy_thrust(diameter_mm: float, feed_per_rev: float) -> float:
    return 570.0 * TUNGALOY_K_ALUMINIUM * diameter_mm * feed_per_rev**0.85


def test_worked_figures_follow_from_the_published_constants() -> None:
    """The hand-worked figures above and the formulas in this file agree (typing errors)."""
    for (diameter, feed), thrust in WORKED.items():
        assert handbook_thrust(diameter, feed) == pytest.approx(thrust, abs=0.01)
        assert tungaloy_thrust(diameter, feed) == pytest.approx(WORKED_TUNGALOY[diameter, feed], abs=0.01)


@cache
def drill_at_feed(diameter_mm: float, feed_per_rev: float) -> tuple[float, float]:
    """Feed the spinning bit into the apex of a 20 mm sheet at a fixed speed, as a drill press
    does (admittance off, the robot moved by a commanded twist), at ``feed_per_rev`` [mm/rev] and
    3000 rpm; return the feed measured from the cut depth [mm/rev] and the mean thrust [N] over
    12-19.5 mm of cut (steady: the point fully in, the thrust built up)."""
    drill = DrillConfig(diameter=diameter_mm * 1e-3, spindle_speed=SPINDLE_RPM)
    # Rigid joints: the thrust law at the feed commanded, not the springs' give as the thrust builds.
    cell = DrillingCell(
        None, workpiece=CylinderSection(thickness=DEEP_SHEET), seed=0, drill=drill, joint_elasticity=False
    )
    cell.reset(posture=solve_posture(cell.model, APEX_ABOVE))
    cell.set_admittance_enabled(False)
    speed = feed_per_rev * SPINDLE_RPM / 60.0 * 1e-3
    cell.set_commanded_twist(np.array([0.0, 0.0, -speed, 0.0, 0.0, 0.0]))
    cell.set_spindle(True)
    time, depth, thrust = [], [], []
    while not cell.hole_complete and cell.time < 60.0:
        cell.step()
        hole = cell.hole
        time.append(cell.time)
        depth.append(hole["cut_depth"])
        thrust.append(hole["thrust"])
    time, depth, thrust = np.array(time), np.array(depth), np.array(thrust)
    steady = (depth > 0.012) & (depth < DEEP_SHEET - 5e-4)
    assert steady.sum() > 2000
    feed = np.polyfit(time[steady], depth[steady], 1)[0] * 1e3 * 60.0 / SPINDLE_RPM
    return float(feed), float(thrust[steady].mean())


@pytest.mark.parametrize(("diameter", "feed"), list(WORKED))
def test_thrust_at_a_controlled_feed_matches_machinerys_handbook(diameter: float, feed: float) -> None:
    """Measured: +0.26, +0.10, +0.39, -0.32 % off the handbook for the four cases.

    The tolerance is what the tables' rounding leaves (F_f to +-0.0005, F_T to +-0.005, carried
    through the lip term: 0.7-1.5 % of T) plus 0.3 % for the simulation."""
    measured_feed, thrust = drill_at_feed(diameter, feed)
    assert measured_feed == pytest.approx(feed, rel=0.002)  # the feed is the one commanded
    lips = handbook_lips(diameter, feed)
    rounding = lips * (0.0005 / FEED_FACTOR[feed] + 0.005 / THRUST_FACTOR[diameter])
    expected = WORKED[diameter, feed]
    assert thrust == pytest.approx(expected, abs=rounding + 0.003 * expected)


@pytest.mark.parametrize(("diameter", "feed"), list(WORKED))
def test_thrust_at_a_controlled_feed_lies_in_tungaloys_band(diameter: float, feed: float) -> None:
    """The second, independent law: the simulated thrust is -6 % (2.4 mm, 0.03 mm/rev), +23 %
    (3.2 mm, 0.01), -6 % (3.2 mm, 0.03) and -14 % (3.2 mm, 0.05) off Tungaloy's; the two
    published laws differ by as much (their feed exponents are 0.8 and 0.85, and Tungaloy has no
    chisel term)."""
    _, thrust = drill_at_feed(diameter, feed)
    assert thrust == pytest.approx(WORKED_TUNGALOY[diameter, feed], rel=0.25)


def test_thrust_law_reproduces_the_handbooks_tables() -> None:
    """The law's D^0.8 and f^0.8 (DrillConfig.thrust, lip term alone) against the tabulated
    factors over Tables 8 and 9 (1.6-8 mm, 0.01-0.30 mm/rev): measured within 0.87 % (largest at
    f = 0.03 mm/rev, where 0.03^0.8 = 0.0605 and Table 8 gives 0.060)."""
    for diameter, thrust_factor in THRUST_FACTOR.items():
        drill = DrillConfig(diameter=diameter * 1e-3, spindle_speed=SPINDLE_RPM)
        for feed, feed_factor in FEED_FACTOR.items():
            speed = feed * SPINDLE_RPM / 60.0 * 1e-3
            published = 0.05 * K_D_ALUMINIUM * feed_factor * thrust_factor * B_STANDARD * W_SHARP
            assert drill.thrust(speed, chisel=0.0) == pytest.approx(published, rel=0.01), (diameter, feed)
        assert drill.chisel_threshold == pytest.approx(handbook_chisel(diameter), rel=1e-9)


def drill_at_apex(push: float, seconds: float) -> dict[str, np.ndarray]:
    """Push the spinning bit down at the cylinder's apex, motion along z only; log the hole."""
    cell = DrillingCell(ScriptedWrench([0.0, 0.0, -push, 0.0, 0.0, 0.0]), seed=0)
    cell.reset(posture=solve_posture(cell.model, APEX_ABOVE))
    cell.set_damping(1000.0, 50.0)
    cell.admittance.constrain_to_axis(np.array([0.0, 0.0, 1.0]))
    cell.set_spindle(True)
    log = {key: [] for key in ("cut_depth", "thrust", "feed_rate", "time")}
    for _ in range(round(seconds / cell.dt)):
        cell.step()
        hole = cell.hole
        for key in ("cut_depth", "thrust", "feed_rate"):
            log[key].append(hole[key])
        log["time"].append(cell.time)
        if hole["complete"]:
            break
    return {key: np.array(value) for key, value in log.items()} | {"cell": cell}


@pytest.mark.parametrize("push", [30.0, 80.0])
def test_push_is_carried_by_thrust_and_damping_in_steady_cutting(push: float) -> None:
    """Statics of the admittance, driven by the interaction sensor: at a steady feed v the push
    is the sheet's thrust plus b v (b = 1000 N s/m). Measured: -0.01 % (30 N), -0.9 % (80 N, whose
    feed is still rising over the 1 mm of steady cut the 2 mm sheet leaves)."""
    drill = DrillConfig()
    log = drill_at_apex(push, 15.0)
    steady = (log["cut_depth"] > drill.tip_length + 2e-4) & (log["cut_depth"] < drill.thickness - 2e-4)
    assert steady.sum() > 200
    feed = np.polyfit(log["time"][steady], log["cut_depth"][steady], 1)[0]
    thrust = log["thrust"][steady].mean()
    assert thrust + 1000.0 * feed == pytest.approx(push, rel=0.02)


def test_breakthrough_at_the_sheet_thickness() -> None:
    """The chisel edge leaves the sheet when the cut reaches its thickness: the bit speeds up
    there; the thrust then collapses as the lips leave, within the point's length."""
    drill = DrillConfig()
    log = drill_at_apex(50.0, 15.0)
    assert log["cell"].hole["complete"]
    depth, thrust, feed = log["cut_depth"], log["thrust"], log["feed_rate"]
    steady = (depth > drill.tip_length) & (depth < drill.thickness - 1e-4)
    speeding = np.flatnonzero((feed > 1.5 * feed[steady].mean()) & (depth > drill.tip_length))[0]
    assert depth[speeding] == pytest.approx(drill.thickness, abs=1e-4)
    assert log["cell"].hole["breakthrough_time"] == pytest.approx(log["time"][speeding], abs=0.05)
    collapse = np.flatnonzero((thrust < 0.5 * thrust[steady].mean()) & (depth > drill.tip_length))[0]
    assert drill.thickness < depth[collapse] < drill.thickness + drill.tip_length + 5e-4


def test_no_cutting_below_the_chisel_threshold_or_without_spindle() -> None:
    drill = DrillConfig()
    log = drill_at_apex(0.8 * drill.chisel_threshold, 3.0)
    # Landing on the sheet may bite a little (the impact's force peak); a steady push does not cut.
    assert log["cut_depth"].max() < 2e-4
    assert log["cut_depth"][-1] == log["cut_depth"][-2000]
    cell = DrillingCell(ScriptedWrench([0.0, 0.0, -60.0, 0.0, 0.0, 0.0]), seed=0)
    cell.reset(posture=solve_posture(cell.model, APEX_ABOVE))
    cell.set_damping(1000.0, 50.0)
    cell.step(2000)
    assert not cell.hole_started
    assert cell.contact_force[2] == pytest.approx(60.0, rel=0.02)


def test_drill_parameters_are_checked() -> None:
    with pytest.raises(ValueError, match="diameter"):
        DrillConfig(diameter=-0.003)
    with pytest.raises(ValueError, match="point_angle"):
        DrillConfig(point_angle=4.0)
    assert DrillConfig().thrust(0.0) == pytest.approx(DrillConfig().chisel_threshold)


def test_a_bit_lifted_off_its_dimple_and_set_down_elsewhere_meets_the_plain_sheet() -> None:
    """A hole started (a dimple, not yet half a diameter deep) is abandoned as soon as the bit is
    a diameter off its axis, above the sheet as in it: set down 5 mm away, the bit meets the sheet
    as if no hole had ever started (the sheet's contact force at that point, from zero depth on).
    Found as a force stop when a person lifted the bit off its dimple and set it down elsewhere:
    the abandoned hole was checked only once the tip was deep in the sheet again."""
    cell = DrillingCell(ScriptedWrench([0.0] * 6), seed=0)
    arrays = cell._arrays  # the kernel's own inputs, as the tick passes them
    surface, contact, drill = arrays.surface, arrays.contact, arrays.drill
    normal = np.empty(3)
    apex = APEX_ABOVE.copy()
    apex[2] -= surface_distance(surface, apex, normal)  # onto the sheet
    down = np.array([0.0, 0.0, -1.0])
    hole = np.zeros_like(arrays.hole)
    hole[HOLE_SPINDLE] = 1.0
    hole[HOLE_STARTED] = 1.0
    hole[HOLE_ENTRY] = apex
    hole[HOLE_AXIS] = down
    force, torque, still = np.empty(3), np.empty(3), np.zeros(3)
    sideways = np.array([0.0, 0.005, 0.0])
    # Lifted 1 mm off the dimple and moved 5 mm sideways (the bit is 3.2-8 mm across): no hole.
    drilling_force(
        surface, contact, drill, hole, apex + sideways + [0, 0, 0.001], still, down, 0.0, 1e-3, force, torque
    )
    assert hole[HOLE_STARTED] == 0.0 and np.all(force == 0.0)
    # Set down 0.2 mm into the sheet there: the sheet's own contact force, nothing more.
    point = apex + sideways
    point[2] -= surface_distance(surface, point, normal) + 0.0002
    drilling_force(surface, contact, drill, hole, point, still, down, 0.001, 1e-3, force, torque)
    sheet = np.empty(3)
    tip_contact_force(surface, contact, point, still, sheet)
    np.testing.assert_allclose(force, sheet, rtol=1e-12)
    assert 0.0 < np.linalg.norm(sheet) < 50.0
