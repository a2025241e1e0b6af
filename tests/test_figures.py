"""Figures of README.md and docs/*.md that no other test asserts, each against what it should be
independently of the code (a closed form, a hand calculation) where there is one.

Each test names the figure it backs; the docs name the test beside the figure.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from drill_env.sim.cell import DrillingCell
from drill_env.sim.contact import ContactConfig
from drill_env.sim.drilling import DrillConfig
from drill_env.sim.elasticity import rotor_dofs
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.posture import solve_posture
from drill_env.sim.sensors import SensorConfig
from drill_env.stability_map import APEX_ABOVE, contact_energy, effective_tip_mass
from drill_env.task.targets import make_target

RESULTS = Path(__file__).resolve().parents[1] / "results"


def test_drift_without_a_wrench_is_the_tares_residual_through_the_damping() -> None:
    """docs/verification.md "No wrench: drift": 10 s at b = 100 N s/m, 24 seeds.

    Closed form, per axis: the tare (mean of 2500 readings) leaves a constant force error of
    sigma_q / sqrt(2500), sigma_q^2 = noise^2 + step^2 / 12 (0.1 N, 1/8 N), which the admittance
    turns into a speed error / b for the t - m/b = 9.5 s after its lag; the noise itself adds a
    random walk of variance sigma_q^2 dt t / b^2. That is 0.228 mm RMS an axis, so |drift| has the
    chi-3 distribution: median 1.538 x 0.228 = 0.351 mm. Measured: 0.210 mm RMS an axis (-8 %,
    within the 8 % sampling error of 72 draws), median 0.32 mm, range 0.06-0.64 mm."""
    sensors = SensorConfig()
    damping, duration, mass = 100.0, 10.0, 50.0
    sigma = np.hypot(sensors.force_noise, sensors.force_resolution / np.sqrt(12.0))
    tare_part = sigma / np.sqrt(sensors.tare_samples) * (duration - mass / damping) / damping
    noise_part = sigma * np.sqrt(0.001 * duration) / damping
    per_axis = np.hypot(tare_part, noise_part)
    assert per_axis == pytest.approx(0.228e-3, rel=0.01)  # the figure worked out above

    cell = DrillingCell(ScriptedWrench(np.zeros(6)), seed=0)
    drift = []
    for seed in range(24):
        cell.reset(seed=seed)
        cell.set_damping(damping, 5.0)
        start = cell.tip_position
        cell.step(round(duration / cell.dt))
        drift.append(cell.tip_position - start)
    drift = np.array(drift)
    assert np.sqrt(np.mean(drift**2)) == pytest.approx(per_axis, rel=0.25)
    assert np.median(np.linalg.norm(drift, axis=1)) == pytest.approx(1.538 * per_axis, rel=0.25)


def test_plunge_after_breakthrough_in_experiment_one() -> None:
    """docs/verification.md "plunge after breakthrough": the tip's depth past the complete hole in the holes'
    records of ``python -m drill_env.experiment1`` (``results/experiment1/trials/``), drilling
    damping 1000 N s/m. Measured: mean 6.8 mm, 3.4-9.3 mm over the 120 holes (v1's person, whose
    arm lags the feed it saw, and so resists the plunge; v0's: mean 8.9 mm, 5.2-11.3 mm).

    Its order, by hand: a 20-60 N push moves the bit at F / b = 20-60 mm/s once the sheet gives
    way, for the person's 120-250 ms reaction and the admittance's m / b = 50 ms: 3-18 mm."""
    plunges = []
    for path in sorted((RESULTS / "experiment1" / "trials").glob("*.json")):
        for hole in json.loads(path.read_text())["holes"]:
            if hole["complete"]:
                plunges.append(hole["plunge"])
    plunges = np.array(plunges)
    assert plunges.size >= 100 and np.all(np.isfinite(plunges))
    assert plunges.mean() == pytest.approx(6.8, abs=0.5)
    assert plunges.min() > 3.2 and plunges.max() < 9.5
    assert 3.0 < plunges.min() and plunges.max() < 18.0


def _boundary(
    contact: ContactConfig, low: float = 600.0, high: float = 1300.0, elastic: bool = False
) -> float:
    """Smallest stable damping on the sheet, as ``drill_env.stability_map`` finds it (20 N push,
    3 s, > 0.1 N^2 above 3 Hz in the last half oscillates), bisected inside [low, high]; rigid
    joints (v1) unless ``elastic`` (v2)."""
    cell = DrillingCell(
        ScriptedWrench([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]), contact=contact, joint_elasticity=elastic
    )
    posture = solve_posture(cell.model, APEX_ABOVE)
    assert contact_energy(cell, posture, low, 3.0) > 0.1
    assert contact_energy(cell, posture, high, 3.0) <= 0.1
    low, high = np.log(low), np.log(high)
    for _ in range(7):  # to 0.6 %
        middle = 0.5 * (low + high)
        if contact_energy(cell, posture, np.exp(middle), 3.0) > 0.1:
            low = middle
        else:
            high = middle
    return float(np.exp(high))


def test_stiff_contact_boundary_on_elastic_joints() -> None:
    """docs/stability.md and docs/verification.md: 429 N s/m on the default sheet with v2's
    elastic joints (429 in results/stability_boundary/boundary.csv, the command's 10-step
    bisection over 10-1e5), the paper's drilling damping 2.3 times above it."""
    assert _boundary(ContactConfig(), low=300.0, high=700.0, elastic=True) == pytest.approx(429.0, rel=0.02)


def test_stiff_contact_boundary_and_what_slow_friction_adds() -> None:
    """Rigid joints (v1; results/stability_boundary_rigid): docs/stability.md "784 N s/m" (784 in
    boundary.csv: the command's 10-step bisection over 10-1e5) and "raised the boundary at 1e5 N/m
    to ~930 N s/m" with the friction regularised below 1 mm/s. Measured: 783 and 927 N s/m."""
    assert _boundary(ContactConfig()) == pytest.approx(784.0, rel=0.02)
    assert _boundary(ContactConfig(friction_speed=0.001)) == pytest.approx(930.0, rel=0.02)
    # docs/stability.md: regularised so, friction is a 0.3 * 20 N / 1 mm/s = 6000 N s/m damper.
    assert ContactConfig().friction * 20.0 / 0.001 == pytest.approx(6000.0)


def test_contact_damping_ratio_and_the_arms_mass_at_the_tip() -> None:
    """docs/model.md "local stiffness, damping ... ratio": zeta = b_e / (2 sqrt(k_e M)), by hand
    100 / (2 sqrt(1e5 x 20.42)) = 0.035 against the arm's operational-space mass at the tip
    along z at the apex (docs/stability.md "20.4 kg"), 100 / (2 sqrt(1e5 x 2.054)) = 0.110
    against the tool below the interaction sensor alone."""
    cell = DrillingCell()
    contact = cell.contact_config
    tip_mass = effective_tip_mass(cell, solve_posture(cell.model, APEX_ABOVE))
    tool_mass = cell.payloads["interaction"].mass
    assert tip_mass == pytest.approx(20.4, abs=0.05)
    assert tool_mass == pytest.approx(2.05, abs=0.01)
    assert contact.damping / (2.0 * np.sqrt(contact.stiffness * tip_mass)) == pytest.approx(0.035, abs=0.0005)
    assert contact.damping / (2.0 * np.sqrt(contact.stiffness * tool_mass)) == pytest.approx(
        0.110, abs=0.0005
    )


def test_tool_and_robot_figures_of_the_model_page() -> None:
    """docs/model.md: link masses 23.9 kg in all, rotor inertias 1.4-4.5 kg m^2, F/T sensors
    0.0917 kg, 1.5 kg housing and motor, 0.2 kg chuck, handle 0.25 kg; the bit's body 5 mm x
    80 mm (12 g) while the drilling model's bit is 3 mm; the chisel threshold by hand
    0.007 x 7000 x 3^2 x 0.030 = 13.2 N and the point length 1.5 mm / tan 59 deg = 0.90 mm."""
    model = DrillingCell().model
    links = sum(model.body(f"iiwa_link_{i}").mass[0] for i in range(8))
    assert links == pytest.approx(23.9, abs=0.05)
    rotors = model.dof_armature[rotor_dofs(model)]  # elastic joints: the rotors carry it
    assert rotors.min() == pytest.approx(1.4, abs=0.05)
    assert rotors.max() == pytest.approx(4.5, abs=0.05)
    assert np.all(model.dof_armature[:7] == 0.0)
    assert model.body("drill").mass[0] == pytest.approx(1.5 + 0.2 + 0.012, rel=1e-6)  # housing, chuck, bit
    assert model.body("handle_body").mass[0] == pytest.approx(0.25, rel=1e-6)
    for body in ("interaction_ft_body", "human_ft_body"):
        assert model.body(body).mass[0] == pytest.approx(0.0917, rel=1e-6)
    radius, half_length = model.geom("drill_bit").size[:2]
    assert (2.0 * radius, 2.0 * half_length) == pytest.approx((0.005, 0.080))
    drill = DrillConfig()
    assert drill.diameter == pytest.approx(0.003)
    assert drill.chisel_threshold == pytest.approx(13.2, abs=0.05)
    assert drill.tip_length == pytest.approx(0.90e-3, abs=0.005e-3)


def test_a_small_tilt_is_a_large_azimuth_error_at_five_degrees() -> None:
    """docs/experiment1.md "a 0.4 degree tilt can be a ... azimuth error" at phi = 5 degrees: a tilt d across
    the plane of the normal and the axis turns the azimuth by ~d / sin(phi), by hand
    0.4 / sin 5 deg = 4.6 degrees; a 10 degree azimuth error takes a 0.88 degree tilt (the
    exact: 4.58 and 10.00 degrees)."""
    normal = np.array([0.0, 0.0, 1.0])
    target = make_target(np.zeros(3), normal, 5.0, 0.0)
    across = np.cross(normal, target.axis)
    across /= np.linalg.norm(across)
    for tilt, azimuth in [(0.4, 4.6), (0.88, 10.0)]:
        tilted = np.cos(np.radians(tilt)) * target.axis + np.sin(np.radians(tilt)) * across
        eps_phi, eps_theta = np.degrees(target.angle_errors(-tilted))
        assert np.degrees(target.axis_error(-tilted)) == pytest.approx(tilt, abs=1e-6)
        assert abs(eps_theta) == pytest.approx(azimuth, abs=0.05)
        assert abs(eps_phi) < 0.1  # second order in the tilt


def test_the_readme_answer_is_the_ledgers_last_complete_run() -> None:
    """README "The answer so far": every mean, change, hole count and stop count in its tables is
    what the last complete run of the sealed test (``results/test_ledger.jsonl``) wrote to its
    ``summary.csv`` (so that the table cannot drift from the run)."""
    import csv
    import json

    root = Path(__file__).resolve().parents[1]
    entries = [
        json.loads(line) for line in (root / "results/test_ledger.jsonl").read_text().splitlines() if line
    ]
    last = [e for e in entries if e["status"] == "complete"][-1]
    with open(root / last["out"] / "summary.csv") as handle:
        summary = {(r["guidance"], r["metric"], r["policy"]): r for r in csv.DictReader(handle)}
    readme = (root / "README.md").read_text()
    section = readme[readme.index("## The answer so far") :]
    section = section[: section.index("\n## ", 1)]
    assert f"block {last['block']}" in section.split("\n\n")[1]
    tables = [block for block in section.split("\n\n") if block.startswith("| metric | with guidance:")]
    assert tables, "the answer has no table"
    checked = set()
    for table in tables:
        checked |= _check_answer_table(table, summary)
    assert {("WH", "tuned"), ("WOH", "tuned")} <= checked, checked


def _check_answer_table(table: str, summary: dict) -> set[tuple[str, str]]:
    """One table of the answer against the run's summary; the (condition, policy) columns it has."""
    # The header names the columns: "with guidance: paper | tuned | ... | without guidance: paper | ...".
    columns, condition = [], None
    for cell in (c.strip() for c in table.splitlines()[0].strip("|").split("|")[1:]):
        if ":" in cell:
            named, cell = cell.split(": ")
            condition = {"with guidance": "WH", "without guidance": "WOH"}[named]
        columns.append((condition, "baseline" if cell == "paper" else cell))
    cells = {}
    for line in table.splitlines()[2:]:
        label, *values = (cell.strip() for cell in line.strip("|").split("|"))
        cells[label] = dict(zip(columns, values, strict=True))
    for metric, label in (("E_tot", "E_tot [J]"), ("t_tot", "t_tot [s]")):
        for column in columns:
            entry = summary[(*column[:1], metric, column[1])]
            assert cells[label][column].startswith(f"{float(entry['mean']):.2f}"), (metric, column)
            if column[1] != "baseline":
                assert f"{float(entry['change_percent']):+.1f} %" in cells[label][column], (metric, column)
    for column in columns:
        episodes = int(summary[(column[0], "holes_drilled", column[1])]["n_episodes"])
        holes = round(float(summary[(column[0], "holes_drilled", column[1])]["mean"]) * episodes)
        assert cells["holes drilled"][column] == f"{holes} of {3 * episodes}"
        stops = round(float(summary[(column[0], "stopped", column[1])]["mean"]) * episodes)
        assert cells["safety stops"][column].startswith(f"{stops} of {episodes}")
    return set(columns)
