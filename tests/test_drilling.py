"""Drilling physics: the thrust law in steady cutting, breakthrough at the sheet's thickness."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.cell import DrillingCell
from drill_env.contact import DrillConfig
from drill_env.human import ScriptedWrench
from drill_env.posture import solve_posture
from drill_env.stability_map import APEX_ABOVE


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


@pytest.mark.parametrize("push", [30.0, 50.0, 80.0])
def test_thrust_follows_the_law_in_steady_cutting(push: float) -> None:
    drill = DrillConfig()
    log = drill_at_apex(push, 15.0)
    steady = (log["cut_depth"] > drill.tip_length + 2e-4) & (log["cut_depth"] < drill.thickness - 2e-4)
    assert steady.sum() > 200
    # Feed measured from the cut depth itself, thrust from the sheet's force on the bit.
    feed = np.polyfit(log["time"][steady], log["cut_depth"][steady], 1)[0]
    thrust = log["thrust"][steady].mean()
    assert thrust == pytest.approx(drill.thrust(feed), rel=0.05)
    # The push is what the thrust carries at steady state (the admittance moves at the feed rate).
    assert thrust == pytest.approx(push - 1000.0 * feed, rel=0.05)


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
