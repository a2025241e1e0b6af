"""Keemink et al. 2018's passivity bounds applied to the simulated cell: how low a virtual mass its
admittance loop can render passively, along each axis at the tool.

The cell's admittance sends its reference to a joint servo (``drill_env.sim.robot``): Keemink's
"feedback only" case, in which the loop is passive only down to about the robot's apparent mass
at the tool, and a force filter raises that by K_p tau_f (``drill_env.stability``). Here the
apparent mass is the arm's operational-space inertia at the drill tip (link and rotor inertias,
the drill), in the posture 1 mm above the cylinder's apex; the servo is its 2nd-order response
(``InnerLoopConfig``) taken to the tool along that axis; tau_f is the moving average's group delay,
and once more with the command latency added as a lag (Keemink et al. give delay no closed form:
that row is an estimate). With elastic joints (environment v2) the mass beyond their springs, the
links and the tool without the rotors, is Keemink's floor m_r gamma (their section 6.7): no
feedback renders a passive mass below it. Passivity of the robot alone is sufficient for stability with any
passive person, not necessary: below the bound, the coupled cell may still be stable with a
person whose arm damps it (Keemink's section 5.3), which a simulated map has to settle.

    python -m drill_env.admittance_bounds --out results/admittance_bounds
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from drill_env.runinfo import write_run_info
from drill_env.sim.cell import DrillingCell
from drill_env.sim.posture import solve_posture, tip_apparent_masses
from drill_env.sim.sensors import SensorConfig
from drill_env.stability import VelocityLoop, minimum_passive_mass

APEX_ABOVE = np.array([0.60, 0.0, 0.201])
"""1 mm above the default cylinder's apex (as ``drill_env.stability_map``)."""
AXES = ("x", "y", "z")


def apparent_masses(cell: DrillingCell, posture: np.ndarray) -> np.ndarray:
    """The arm's apparent mass at the drill tip along world x, y and z in ``posture`` [kg]
    (``drill_env.sim.posture.tip_apparent_masses``; its z is ``drill_env.stability_map``'s)."""
    cell.reset(posture=posture)
    return tip_apparent_masses(cell.model, cell.data)


def bounds(virtual_masses: list[float]) -> list[dict[str, float | str]]:
    """One row per axis: the apparent mass, the servo's gains, the bounds, and for each virtual
    mass asked whether it is above both."""
    cell = DrillingCell()
    masses = apparent_masses(cell, solve_posture(cell.model, APEX_ABOVE))
    beyond = tip_apparent_masses(cell.model, cell.data, rotors=False)
    loop = cell.inner_loop
    filter_time = (SensorConfig().filter_length - 1) / 2.0 * cell.dt
    rows: list[dict[str, float | str]] = []
    for axis, mass, floor in zip(AXES, masses, beyond, strict=True):
        servo = VelocityLoop.of_servo(mass, loop.servo_frequency, loop.servo_damping_ratio, filter_time)
        lagged = VelocityLoop.of_servo(
            mass, loop.servo_frequency, loop.servo_damping_ratio, filter_time + loop.command_latency
        )
        row: dict[str, float | str] = {
            "axis": axis,
            "apparent_mass": float(mass),
            "proportional_gain": servo.proportional_gain,
            "integral_gain": servo.integral_gain,
            "filter_time": filter_time,
            "minimum_mass": minimum_passive_mass(servo),
            "minimum_mass_with_latency": minimum_passive_mass(lagged),
            "mass_beyond_springs": float(floor),
        }
        for virtual in virtual_masses:
            row[f"passive_{virtual:g}kg"] = "yes" if virtual >= row["minimum_mass_with_latency"] else "no"
        rows.append(row)
    return rows


def table(rows: list[dict[str, float | str]], virtual_masses: list[float]) -> str:
    header = (
        "| axis | apparent mass [kg] | K_p [N s/m] | K_i [N/m] | tau_f [ms] | m_v min, filter [kg] "
        "| m_v min, filter and latency [kg] | beyond the joints' springs [kg] | "
        + " | ".join(f"{v:g} kg passive" for v in virtual_masses)
        + " |"
    )
    lines = [header, "|" + "---|" * (8 + len(virtual_masses))]
    for r in rows:
        lines.append(
            f"| {r['axis']} | {r['apparent_mass']:.1f} | {r['proportional_gain']:.0f} | "
            f"{r['integral_gain']:.0f} | {1e3 * float(r['filter_time']):.1f} | {r['minimum_mass']:.1f} | "
            f"{r['minimum_mass_with_latency']:.1f} | {r['mass_beyond_springs']:.1f} | "
            + " | ".join(str(r[f"passive_{v:g}kg"]) for v in virtual_masses)
            + " |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--virtual-mass",
        type=float,
        nargs="+",
        default=[50.0, 12.0, 10.0],
        help="virtual masses to judge [kg] (the paper's 50; the tuned schedule's 12; the learned bound 10)",
    )
    parser.add_argument("--out", type=Path, default=Path("results/admittance_bounds"))
    args = parser.parse_args(argv)
    if any(not v > 0.0 for v in args.virtual_mass):
        parser.error("--virtual-mass values must be positive")
    rows = bounds(args.virtual_mass)
    text = (
        "Keemink et al. 2018's feedback-only passivity bound, m_v >= m_r K_p / (K_p + b_r) + K_p tau_f,"
        " at the drill tip 1 mm above the apex (b_r = 0: the model's joints have no damping).\n\n"
        + table(rows, args.virtual_mass)
    )
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bounds.md").write_text(text)
    write_run_info(args.out, "drill_env.admittance_bounds", args, sys.argv[1:] if argv is None else argv)


if __name__ == "__main__":
    main()
