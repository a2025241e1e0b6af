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


# -- Keemink, van der Kooij and Stienen 2018's passivity bounds (PARAMETERS.md 1.4) ---------------

KEEMINK_TABLE_1 = {
    "robot_mass": 10.0,
    "robot_damping": 5.0,
    "proportional_gain": 100.0,
    "integral_gain": 2000.0,
}
"""Their Table 1's illustrative robot: m_r 10 kg, b_r 5 N s/m, k_p 100 N s/m, k_i 2000 N/m (and
m_v 2 kg, m_ps 2 kg)."""


def test_the_feedback_only_mass_bound_is_keeminks_for_their_table_1_robot() -> None:
    """Worked by hand from Eqs. 7-8 and 11: m_r k_p / (k_p + b_r) = 10 x 100 / 105 = 9.524 kg, so
    their example's 2 kg is not passive by feedback alone; a 10 ms force filter adds
    k_p tau_f = 1 kg."""
    from drill_env.stability import VelocityLoop, minimum_passive_mass

    loop = VelocityLoop(**KEEMINK_TABLE_1)
    assert minimum_passive_mass(loop) == pytest.approx(9.5238, abs=1e-4)
    assert minimum_passive_mass(loop) > 2.0
    filtered = VelocityLoop(**KEEMINK_TABLE_1, force_filter_time=0.01)
    assert minimum_passive_mass(filtered) == pytest.approx(10.5238, abs=1e-4)


def test_the_integral_gain_bound_is_keeminks_and_virtual_damping_widens_it() -> None:
    """Section 6.4, by hand for their robot at m_v = 2 kg: b_v (k_p + b_v)(k_p + b_r) /
    (b_r m_v + b_v m_r) is 10 x 110 x 105 / (10 + 100) = 1050 N/m with b_v = 10 N s/m (below
    their k_i of 2000: not passive), 200 x 300 x 105 / (10 + 2000) = 3134 N/m with 200."""
    from drill_env.stability import VelocityLoop, largest_passive_integral_gain

    loop = VelocityLoop(**KEEMINK_TABLE_1)
    assert largest_passive_integral_gain(loop, 2.0, 10.0) == pytest.approx(1050.0, rel=1e-12)
    assert largest_passive_integral_gain(loop, 2.0, 200.0) == pytest.approx(3134.33, abs=0.01)
    assert largest_passive_integral_gain(loop, 2.0, 0.0) == 0.0


def test_a_servo_is_a_pi_velocity_loop_of_its_damping_and_stiffness() -> None:
    """By hand: 20 kg at 12 Hz and zeta 0.9 is 2 x 0.9 x 75.40 x 20 = 2714 N s/m and
    75.40^2 x 20 = 113 700 N/m; bad values are refused by name."""
    from drill_env.errors import BadValueError
    from drill_env.stability import VelocityLoop

    servo = VelocityLoop.of_servo(20.0, 12.0, 0.9)
    assert servo.proportional_gain == pytest.approx(2714.3, abs=0.1)
    assert servo.integral_gain == pytest.approx(113_700, rel=1e-4)
    with pytest.raises(BadValueError, match="robot_mass"):
        VelocityLoop(robot_mass=0.0, robot_damping=0.0, proportional_gain=1.0)
    with pytest.raises(BadValueError, match="force_filter_time"):
        VelocityLoop(robot_mass=1.0, robot_damping=0.0, proportional_gain=1.0, force_filter_time=-1.0)


def test_the_bounds_command_uses_the_cells_apparent_mass_and_writes_its_table(tmp_path) -> None:
    """The apparent mass along z is the one the stiff-contact map recorded (20.42 kg,
    results/stability_boundary/command.txt), each bound lies above its apparent mass
    (no filter lowers it), and the command writes its table and run files."""
    from drill_env import admittance_bounds

    cell = DrillingCell()
    masses = admittance_bounds.apparent_masses(cell, solve_posture(cell.model, APEX_ABOVE))
    assert masses[2] == pytest.approx(20.42, abs=0.01)
    admittance_bounds.main(["--virtual-mass", "50", "12", "--out", str(tmp_path)])
    text = (tmp_path / "bounds.md").read_text()
    for line in text.splitlines()[4:7]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        apparent, bound, lagged = float(cells[1]), float(cells[5]), float(cells[6])
        assert apparent < bound < lagged
    assert (tmp_path / "run.yml").is_file() and (tmp_path / "command.txt").is_file()
