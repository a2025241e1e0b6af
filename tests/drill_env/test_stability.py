"""Stiff contact: the paper's free-motion damping oscillates on the sheet, its drilling damping not."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.sim.cell import DrillingCell
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.posture import solve_posture
from drill_env.stability import LinearLoop, linear_critical_damping, oscillation_energy
from drill_env.stability_map import APEX_ABOVE, main, press_on_sheet


@pytest.fixture(scope="module")
def pressed() -> dict[float, np.ndarray]:
    cell = DrillingCell(ScriptedWrench([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]), seed=0)
    assert cell.contact_config.stiffness == pytest.approx(1e5)
    posture = solve_posture(cell.model, APEX_ABOVE)
    return {b: press_on_sheet(cell, posture, b, duration=3.0) for b in (100.0, 1000.0)}


def test_low_damping_oscillates_in_stiff_contact_and_high_damping_does_not(pressed) -> None:
    energy = {b: oscillation_energy(force[1500:], 0.001) for b, force in pressed.items()}
    assert energy[100.0] > 10.0 * energy[1000.0]
    assert energy[100.0] > 10.0  # a sustained oscillation, tens of newtons
    assert energy[1000.0] < 0.1  # settled: what is left is sensor noise through the loop


def test_stable_contact_settles_at_the_push(pressed) -> None:
    settled = pressed[1000.0][2000:]
    assert settled.mean() == pytest.approx(20.0, abs=0.5)
    assert settled.std() < 0.5


def test_oscillation_energy_of_known_signals() -> None:
    t = np.arange(2000) * 0.001
    assert oscillation_energy(2.0 * np.sin(2 * np.pi * 8.0 * t), 0.001) == pytest.approx(2.0, rel=0.05)
    assert oscillation_energy(2.0 * np.sin(2 * np.pi * 1.0 * t), 0.001) < 0.05
    with pytest.raises(ValueError, match="force"):
        oscillation_energy(np.array([1.0, np.nan] * 20), 0.001)


@pytest.mark.parametrize(
    ("stiffness", "delay", "published"),
    # PARAMETERS.md 5.1: exact continuous-time b_crit, m = 50 kg, M_h = B_h = 0.
    [
        (1e3, 0.005, 5),
        (3e3, 0.02, 60),
        (1e4, 0.05, 467),
        (1e5, 0.005, 496),
        (1e5, 0.01, 970),
        (1e5, 0.02, 1812),
        (1e6, 0.005, 4671),
        (1e6, 0.05, 32766),
    ],
)
def test_linear_boundary_matches_the_published_table(
    stiffness: float, delay: float, published: float
) -> None:
    loop = LinearLoop(latency=delay, servo_frequency=None, filter_length=1, tick=0.0)
    assert linear_critical_damping(stiffness, loop) == pytest.approx(published, rel=0.01)


def test_linear_boundary_grows_with_lag() -> None:
    ideal = linear_critical_damping(1e5, LinearLoop(servo_frequency=None, filter_length=1, tick=0.0))
    with_servo = linear_critical_damping(1e5, LinearLoop())
    assert with_servo > ideal
    with pytest.raises(ValueError, match="stiffness"):
        linear_critical_damping(-1.0)


def test_stability_map_command_writes_its_results(tmp_path) -> None:
    main(["--stiffness", "3e4", "--duration", "1.5", "--out", str(tmp_path)])
    rows = (tmp_path / "boundary.csv").read_text().splitlines()
    assert rows[0].startswith("stiffness,simulated")
    simulated = float(rows[1].split(",")[1])
    assert 50.0 < simulated < 5000.0
    assert (tmp_path / "boundary.png").stat().st_size > 10_000
    assert "stability_map" in (tmp_path / "command.txt").read_text()
