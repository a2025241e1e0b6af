"""Map the stiff-contact stability boundary of the simulated cell: damping versus sheet stiffness.

For each contact stiffness, the drill tip starts 1 mm above the cylinder's apex, a constant 20 N
push brings it onto the sheet, and the run is called oscillating when the contact force keeps more
than ``--threshold`` N^2 of power above 3 Hz over the last half of the run. Bisection on log damping
finds the smallest stable damping. The linear-model estimates of ``drill_env.stability`` are
written beside it.

    python -m drill_env.stability_map --out results/stability_boundary
"""

from __future__ import annotations

import argparse
import csv
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from drill_env.runinfo import write_run_info
from drill_env.sim.cell import DrillingCell
from drill_env.sim.contact import ContactConfig
from drill_env.sim.elasticity import JointElasticity, add_joint_arguments, joints_of
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.posture import solve_posture, tip_apparent_masses
from drill_env.sim.robot import InnerLoopConfig
from drill_env.stability import LinearLoop, linear_critical_damping, oscillation_energy

APEX_ABOVE = np.array([0.60, 0.0, 0.201])
"""1 mm above the default cylinder's apex (workpiece frame origin at (0.60, 0, 0.20))."""


def press_on_sheet(
    cell: DrillingCell, posture: np.ndarray, damping: float, duration: float, seed: int = 0
) -> np.ndarray:
    """Contact force along z [N], one sample per tick, while the operator pushes the tip down."""
    cell.reset(seed=seed, posture=posture)
    cell.set_damping(damping, 50.0)
    force = np.empty(round(duration / cell.dt))
    for i in range(force.size):
        cell.step()
        force[i] = cell.contact_force[2]
    return force


def contact_energy(cell: DrillingCell, posture: np.ndarray, damping: float, duration: float) -> float:
    force = press_on_sheet(cell, posture, damping, duration)
    return oscillation_energy(force[force.size // 2 :], cell.dt)


def simulated_critical_damping(
    stiffness: float,
    duration: float = 3.0,
    threshold: float = 0.1,
    iterations: int = 10,
    inner_loop: InnerLoopConfig | None = None,
    joint_elasticity: bool | JointElasticity = True,
) -> float:
    """Smallest damping [N s/m] at which the pressed contact does not oscillate."""
    cell = DrillingCell(
        ScriptedWrench([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]),
        contact=ContactConfig(stiffness=stiffness),
        inner_loop=inner_loop,
        joint_elasticity=joint_elasticity,
    )
    posture = solve_posture(cell.model, APEX_ABOVE)
    low, high = np.log(10.0), np.log(1e5)
    if contact_energy(cell, posture, np.exp(high), duration) > threshold:
        return float("inf")
    for _ in range(iterations):
        middle = 0.5 * (low + high)
        if contact_energy(cell, posture, np.exp(middle), duration) > threshold:
            low = middle
        else:
            high = middle
    return float(np.exp(high))


def effective_tip_mass(cell: DrillingCell, posture: np.ndarray) -> float:
    """Operational-space inertia of the arm at the tip along world z [kg]."""
    cell.reset(posture=posture)
    return float(tip_apparent_masses(cell.model, cell.data)[2])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--stiffness",
        type=float,
        nargs="+",
        default=[1e4, 3e4, 1e5, 3e5, 1e6],
        help="contact stiffnesses to map [N/m]",
    )
    parser.add_argument("--duration", type=float, default=3.0, help="length of each press [s]")
    parser.add_argument(
        "--threshold", type=float, default=0.1, help="power above 3 Hz that counts as oscillating [N^2]"
    )
    parser.add_argument(
        "--servo-frequency",
        type=float,
        default=InnerLoopConfig.servo_frequency,
        help="joint servo bandwidth of the robot [Hz]",
    )
    parser.add_argument(
        "--latency",
        type=float,
        default=InnerLoopConfig.command_latency,
        help="command latency of the robot [s]",
    )
    add_joint_arguments(parser)
    parser.add_argument("--out", type=Path, default=Path("results/stability_boundary"))
    args = parser.parse_args(argv)
    if any(k <= 0 for k in args.stiffness):
        parser.error("--stiffness values must be positive")
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        inner_loop = InnerLoopConfig(servo_frequency=args.servo_frequency, command_latency=args.latency)
    except ValueError as error:
        parser.error(str(error))

    elasticity = joints_of(parser, args)
    probe = DrillingCell(inner_loop=inner_loop, joint_elasticity=elasticity)
    tip_mass = effective_tip_mass(probe, solve_posture(probe.model, APEX_ABOVE))
    loop = probe.inner_loop
    cell_loop = LinearLoop(
        mass=probe.admittance_config.mass,
        latency=loop.command_latency,
        servo_frequency=loop.servo_frequency,
        servo_damping_ratio=loop.servo_damping_ratio,
        filter_length=probe.sensor_config.filter_length,
        tick=probe.dt,
    )
    models = {
        "rule_of_thumb": None,
        "linear_delay_only": replace(cell_loop, servo_frequency=None, filter_length=1, tick=0.0),
        "linear_servo_as_motion_source": cell_loop,
        "linear_servo_in_series": replace(
            cell_loop, robot_mass=tip_mass, contact_damping=probe.contact_config.damping
        ),
    }
    servo_lag = 2.0 * loop.servo_damping_ratio / (2.0 * np.pi * loop.servo_frequency)
    filter_lag = (probe.sensor_config.filter_length - 1) / 2 * probe.dt
    effective_delay = loop.command_latency + filter_lag + probe.dt / 2 + servo_lag
    rows = []
    for stiffness in tqdm(args.stiffness, desc="stiffness", unit="k_e"):
        row = {
            "stiffness": stiffness,
            "simulated": simulated_critical_damping(
                stiffness,
                args.duration,
                args.threshold,
                inner_loop=inner_loop,
                joint_elasticity=elasticity,
            ),
        }
        for name, model in models.items():
            row[name] = (
                stiffness * effective_delay if model is None else linear_critical_damping(stiffness, model)
            )
        rows.append(row)
    with open(args.out / "boundary.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    write_run_info(args.out, "drill_env.stability_map", args, argv if argv is not None else sys.argv[1:])
    (args.out / "command.txt").write_text(
        "python -m drill_env.stability_map "
        + " ".join(argv if argv is not None else sys.argv[1:])
        + "\n"
        + f"effective tip mass along z at the apex: {tip_mass:.2f} kg; "
        + f"rule-of-thumb T_eff = {effective_delay * 1e3:.1f} ms\n"
    )
    _plot(rows, args.out / "boundary.png", inner_loop)
    for row in rows:
        print("  ".join(f"{key}={value:.4g}" for key, value in row.items()))
    servo_stiffness = tip_mass * (2.0 * np.pi * loop.servo_frequency) ** 2
    print(
        f"effective tip mass along z at the apex: {tip_mass:.2f} kg; rule-of-thumb T_eff = "
        f"{effective_delay * 1e3:.1f} ms; the servo's Cartesian stiffness there, M (2 pi f_n)^2: "
        f"{servo_stiffness:.3g} N/m"
    )
    print("each model over the simulated boundary:")
    for row in rows:
        print(
            f"  k_e={row['stiffness']:.4g}  "
            + "  ".join(f"{name}={row[name] / row['simulated']:.3g}x" for name in models)
        )


def _plot(rows: list[dict[str, float]], path: Path, loop: InnerLoopConfig) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    stiffness = [row["stiffness"] for row in rows]
    figure, axes = plt.subplots(figsize=(6.4, 4.4))
    styles = {
        "simulated": ("simulated cell (bisection)", "k", "o-"),
        "rule_of_thumb": ("rule of thumb k_e T_eff", "tab:gray", ":"),
        "linear_delay_only": ("linear, delay only (PARAMETERS 5.1 table)", "tab:blue", "--"),
        "linear_servo_as_motion_source": ("linear, servo as motion source", "tab:orange", "--"),
        "linear_servo_in_series": ("linear, servo compliance in series", "tab:green", "-."),
    }
    for key, (label, color, style) in styles.items():
        axes.loglog(stiffness, [row[key] for row in rows], style, color=color, label=label)
    axes.axhline(1000.0, color="tab:red", lw=0.8)
    axes.text(stiffness[-1], 1080.0, "paper's drilling damping", color="tab:red", fontsize=8, ha="right")
    axes.axhline(100.0, color="tab:purple", lw=0.8)
    axes.text(stiffness[-1], 108.0, "paper's free-motion damping", color="tab:purple", fontsize=8, ha="right")
    axes.set_xlabel("contact stiffness k_e [N/m]")
    axes.set_ylabel("smallest stable damping b [N s/m]")
    axes.set_title(
        "Stiff-contact stability boundary\n(m = 50 kg, "
        f"{loop.command_latency * 1e3:.0f} ms latency, {loop.servo_frequency:.0f} Hz servo, 20 N push)",
        fontsize=10,
    )
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=8, loc="upper left")
    figure.tight_layout()
    figure.savefig(path, dpi=130)
    plt.close(figure)


if __name__ == "__main__":
    main()
