"""Map how low a virtual mass the cell renders stably with a person holding the handle.

For each admittance damping and each grasp stiffness of a person (the arm's stiffness K_h over the
population's range, PARAMETERS.md 3.1, with its mass and damping ratio), the hand holds the handle
around an intent 5 mm off along one axis, and the cell runs ``--duration`` seconds in free space
at the home posture. A run counts as unstable when the interaction force along the axis keeps more
than ``--threshold`` N^2 of power in 3-20 Hz over its last half, or the simulation diverges.
Bisection on log virtual mass gives the smallest stable mass, written beside the linear model's
(``drill_env.coupled_loop``) for the same cell, reduced to the axis.

    python -m drill_env.coupled_stability --out results/coupled_stability
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from tqdm import tqdm

from drill_env.coupled_loop import CoupledLoop
from drill_env.errors import SimulationDivergedError
from drill_env.runinfo import write_run_info
from drill_env.sim.cell import DrillingCell
from drill_env.sim.elasticity import (
    JointElasticity,
    add_joint_arguments,
    joints_of,
    link_joint_inertia,
    locked_rotor_frequencies,
    rigid_joint_inertia,
)
from drill_env.sim.hand import HandCommand
from drill_env.sim.operator_protocol import ToolState
from drill_env.stability import oscillation_energy

AXES = {"x": 0, "y": 1, "z": 2}
MASS_RANGE = (5.0, 100.0)
"""The virtual masses the map spans [kg] (the issue's range)."""


@dataclass
class GraspedHand:
    """A person holding the handle still: an arm of ``stiffness`` [N/m], ``damping_ratio`` and
    ``mass`` [kg] around an intent ``offset`` [m] from where the handle starts, the wrist
    holding the handle's orientation. No voluntary motion, no force cap: the arm's impedance
    alone, as Keemink et al.'s Z_h."""

    stiffness: float
    mass: float = 1.5
    damping_ratio: float = 0.3
    offset: np.ndarray | None = None
    rotational_stiffness: float = 10.0
    rotational_damping: float = 0.2

    def reset(self, rng: np.random.Generator) -> None:
        self._command: HandCommand | None = None

    def act(self, tool: ToolState, display: object | None) -> HandCommand:
        if self._command is None:
            offset = np.zeros(3) if self.offset is None else self.offset
            self._command = HandCommand(
                position=tool.handle_position + offset,
                orientation=tool.handle_rotation.copy(),
                stiffness=self.stiffness,
                damping=2.0 * self.damping_ratio * np.sqrt(self.stiffness * self.mass),
                mass=self.mass,
                rotational_stiffness=self.rotational_stiffness,
                rotational_damping=self.rotational_damping,
            )
        return self._command


def axis_parameters(cell: DrillingCell, axis: int) -> dict[str, float]:
    """The cell reduced to the tool tip along world ``axis`` in its current posture, the other
    five directions held: masses (J M^-1 J^T)^-1 with and without the rotors, and the servo's
    and springs' Cartesian stiffness and damping (J X^-1 J^T)^-1 of their joint values X."""
    model, data = cell.model, cell.data
    position = np.zeros((3, model.nv))
    rotation = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, position, rotation, model.site("drill_tip").id)
    jacobian = np.vstack([position, rotation])[:, :7]

    def along(joint_matrix: np.ndarray) -> float:
        return float(np.linalg.inv(jacobian @ np.linalg.solve(joint_matrix, jacobian.T))[axis, axis])

    total, link = along(rigid_joint_inertia(model, data)), along(link_joint_inertia(model, data))
    parameters = {
        "rotor_mass": total - link,
        "link_mass": link,
        "servo_stiffness": along(np.diag(model.actuator_gainprm[:7, 0])),
        "servo_damping": along(np.diag(-model.actuator_biasprm[:7, 2])),
        "spring_stiffness": float("inf"),
        "spring_damping": 0.0,
    }
    if cell.joint_elasticity is not None:
        parameters["spring_stiffness"] = along(np.diag(model.tendon_stiffness))
        parameters["spring_damping"] = along(np.diag(np.maximum(model.tendon_damping, 1e-12)))
    return parameters


def linear_loop(cell: DrillingCell, axis: int, hand: GraspedHand) -> CoupledLoop:
    """The linear model of ``cell`` held by ``hand`` along ``axis``."""
    return CoupledLoop(
        **axis_parameters(cell, axis),
        hand_mass=hand.mass,
        hand_damping=2.0 * hand.damping_ratio * np.sqrt(hand.stiffness * hand.mass),
        hand_stiffness=hand.stiffness,
        latency_ticks=cell.inner_loop.latency_ticks(cell.dt),
        filter_length=cell.sensor_config.filter_length,
        dt=cell.dt,
        physical_hand_mass=cell.physical_hand_mass,
    )


def held_energy(cell: DrillingCell, mass: float, damping: float, axis: int, duration: float) -> float:
    """Power in 3-20 Hz of the interaction force along ``axis`` over the run's last half [N^2];
    ``inf`` if the simulation diverged."""
    cell.reset(seed=0)
    cell.admittance.mass = np.array([mass] * 3 + list(cell.admittance.mass[3:]))
    cell.set_damping(damping, cell.admittance.damping[3])
    force = np.empty(round(duration / cell.dt))
    try:
        for i in range(force.size):
            cell.step()
            force[i] = cell.interaction_wrench[axis]
    except SimulationDivergedError:
        return float("inf")
    if not np.all(np.isfinite(force)) or np.abs(force).max() > 1e4:
        return float("inf")
    return oscillation_energy(force[force.size // 2 :], cell.dt)


def simulated_minimum_mass(
    cell: DrillingCell, damping: float, axis: int, duration: float, threshold: float, iterations: int = 7
) -> float:
    """The smallest virtual mass in ``MASS_RANGE`` at which the held cell does not oscillate
    (bisection on log mass, 7 steps: ~2.5 %); the range's low end if stable there, ``inf`` if
    unstable even at its high end."""
    low, high = np.log(MASS_RANGE[0]), np.log(MASS_RANGE[1])
    if held_energy(cell, MASS_RANGE[0], damping, axis, duration) <= threshold:
        return MASS_RANGE[0]
    if held_energy(cell, MASS_RANGE[1], damping, axis, duration) > threshold:
        return float("inf")
    for _ in range(iterations):
        middle = 0.5 * (low + high)
        if held_energy(cell, float(np.exp(middle)), damping, axis, duration) > threshold:
            low = middle
        else:
            high = middle
    return float(np.exp(high))


STIFFNESS_RANGE = (100.0, 20_000.0)
"""The grasp stiffnesses the second map spans [N/m]: the population's and beyond."""


def largest_stable_stiffness(
    unstable: Callable[[float], bool], iterations: int = 8, span: tuple[float, float] = STIFFNESS_RANGE
) -> float:
    """The largest grasp stiffness in ``span`` at which ``unstable(stiffness)`` is false
    (bisection on log stiffness, 8 steps: ~3.5 %); the span's high end if stable there, 0 if
    unstable even at its low end."""
    low, high = np.log(span[0]), np.log(span[1])
    if not unstable(span[1]):
        return span[1]
    if unstable(span[0]):
        return 0.0
    for _ in range(iterations):
        middle = 0.5 * (low + high)
        if unstable(float(np.exp(middle))):
            high = middle
        else:
            low = middle
    return float(np.exp(low))


def stiffness_boundary(
    mass: float, damping: float, axis: int, args: argparse.Namespace, elasticity: bool | JointElasticity
) -> dict[str, float]:
    """The largest stable grasp stiffness of the held cell at ``mass`` and ``damping``, simulated
    and by the linear model."""
    offset = np.zeros(3)
    offset[axis] = 0.005
    hand = GraspedHand(STIFFNESS_RANGE[0], args.hand_mass, args.damping_ratio, offset)
    cell = DrillingCell(hand, joint_elasticity=elasticity, seed=0)

    def simulated(stiffness: float) -> bool:
        hand.stiffness = stiffness
        return held_energy(cell, mass, damping, axis, args.duration) > args.threshold

    def linear(stiffness: float) -> bool:
        hand.stiffness = stiffness
        return linear_loop(cell, axis, hand).spectral_radius(mass, damping) > 1.0 + 1e-9

    return {
        "mass": mass,
        "damping": damping,
        "simulated": largest_stable_stiffness(simulated),
        "linear": largest_stable_stiffness(linear, iterations=20),
    }


def _plot(mass_rows: list[dict], stiffness_rows: list[dict], path: Path, axis_name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.4))
    for index, damping in enumerate(sorted({row["damping"] for row in mass_rows})):
        mine = [row for row in mass_rows if row["damping"] == damping]
        k = [row["grasp_stiffness"] for row in mine]
        shown = [min(row["simulated"], 200.0) for row in mine]
        left.plot(k, shown, "o-", color=f"C{index}", label=f"b = {damping:g} N s/m, simulated")
        left.plot(
            k, [min(row["linear"], 200.0) for row in mine], "x--", color=f"C{index}", label="linear model"
        )
    left.axhline(50.0, color="0.5", lw=0.8)
    left.axhspan(MASS_RANGE[1], 200.0, color="0.92")
    left.set_xscale("log")
    left.set_yscale("log")
    left.set_ylim(4.0, 210.0)
    stiffnesses = sorted({row["grasp_stiffness"] for row in mass_rows})
    left.set_xticks(stiffnesses, [f"{k:g}" for k in stiffnesses])
    left.set_yticks([5, 10, 20, 50, 100], ["5", "10", "20", "50", "100"])
    left.minorticks_off()
    left.set_xlabel("grasp (arm) stiffness K_h [N/m]")
    left.set_ylabel("smallest stable virtual mass [kg]")
    left.set_title("5 kg: stable down to the map's end; grey: unstable at 100 kg", fontsize=9)
    left.legend(fontsize=7)
    for index, mass in enumerate(sorted({row["mass"] for row in stiffness_rows})):
        mine = [row for row in stiffness_rows if row["mass"] == mass]
        b = [row["damping"] for row in mine]
        right.plot(
            b,
            [row["simulated"] for row in mine],
            "o-",
            color=f"C{index}",
            label=f"m = {mass:g} kg, simulated",
        )
        right.plot(b, [row["linear"] for row in mine], "x--", color=f"C{index}", label="linear model")
    right.axhspan(150.0, 4000.0, color="0.92", label="the population's grasps")
    right.set_xscale("log")
    right.set_yscale("log")
    dampings = sorted({row["damping"] for row in stiffness_rows})
    right.set_xticks(dampings, [f"{b:g}" for b in dampings])
    right.set_yticks([150, 500, 1000, 2000, 4000, 8000], ["150", "500", "1000", "2000", "4000", "8000"])
    right.minorticks_off()
    right.set_xlabel("admittance damping b [N s/m]")
    right.set_ylabel("largest stable grasp stiffness [N/m]")
    right.set_title("above a curve: the held cell oscillates", fontsize=9)
    right.legend(fontsize=7)
    figure.suptitle(f"A person holding the tool still, along {axis_name}, free space")
    figure.tight_layout()
    figure.savefig(path, dpi=130)
    plt.close(figure)


def _write(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--damping", type=float, nargs="+", default=[30.0, 300.0, 3000.0], help="[N s/m]")
    parser.add_argument(
        "--grasp-stiffness",
        type=float,
        nargs="+",
        default=[150.0, 400.0, 1000.0, 1600.0, 2500.0, 4000.0],
        help="the arm's stiffness K_h [N/m] (population 150-1500, co-contracted up to 4000)",
    )
    parser.add_argument("--boundary-mass", type=float, nargs="+", default=[5.0, 12.0, 50.0], help="[kg]")
    parser.add_argument(
        "--boundary-damping", type=float, nargs="+", default=[30.0, 60.0, 120.0], help="[N s/m]"
    )
    parser.add_argument("--axis", choices=sorted(AXES), default="z", help="world axis of the push")
    parser.add_argument("--hand-mass", type=float, default=1.5, help="M_h [kg]")
    parser.add_argument("--damping-ratio", type=float, default=0.3, help="the arm's zeta_h")
    parser.add_argument("--duration", type=float, default=3.0, help="length of each run [s]")
    parser.add_argument(
        "--threshold", type=float, default=0.1, help="power in 3-20 Hz that is oscillating [N^2]"
    )
    add_joint_arguments(parser)
    parser.add_argument("--out", type=Path, default=Path("results/coupled_stability"))
    args = parser.parse_args(argv)
    values = [*args.damping, *args.grasp_stiffness, *args.boundary_mass, *args.boundary_damping]
    if min(values) <= 0 or args.duration <= 0.5 or args.hand_mass < 0:
        parser.error("dampings, stiffnesses and masses must be positive, --duration above 0.5 s")
    elasticity = joints_of(parser, args)
    axis = AXES[args.axis]
    args.out.mkdir(parents=True, exist_ok=True)
    mass_rows = []
    offset = np.zeros(3)
    offset[axis] = 0.005
    points = [(b, k) for b in args.damping for k in args.grasp_stiffness]
    for damping, stiffness in tqdm(points, desc="smallest stable mass", unit="point", file=sys.stderr):
        hand = GraspedHand(stiffness, args.hand_mass, args.damping_ratio, offset)
        cell = DrillingCell(hand, joint_elasticity=elasticity, seed=0)
        simulated = simulated_minimum_mass(cell, damping, axis, args.duration, args.threshold)
        linear = linear_loop(cell, axis, hand).minimum_stable_mass(
            damping, low=MASS_RANGE[0], high=MASS_RANGE[1]
        )
        mass_rows.append(
            {"damping": damping, "grasp_stiffness": stiffness, "simulated": simulated, "linear": linear}
        )
    boundary = [(m, b) for m in args.boundary_mass for b in args.boundary_damping]
    stiffness_rows = [
        stiffness_boundary(mass, damping, axis, args, elasticity)
        for mass, damping in tqdm(boundary, desc="largest stable grasp", unit="point", file=sys.stderr)
    ]
    _write(args.out / "minimum_mass.csv", mass_rows)
    _write(args.out / "largest_grasp_stiffness.csv", stiffness_rows)
    _plot(mass_rows, stiffness_rows, args.out / "coupled_stability.png", args.axis)
    write_run_info(args.out, "drill_env.coupled_stability", args, sys.argv[1:] if argv is None else argv)
    home = DrillingCell(joint_elasticity=elasticity)
    parameters = axis_parameters(home, axis)
    print(f"cell along {args.axis} at home: " + ", ".join(f"{k} {v:.4g}" for k, v in parameters.items()))
    if home.joint_elasticity is not None:
        modes = locked_rotor_frequencies(home.model, home.data) / (2 * np.pi)
        print(
            "the links on their springs, rotors held, at home [Hz]: " + ", ".join(f"{f:.1f}" for f in modes)
        )
    print("smallest stable virtual mass [kg] (5: stable down to the map's end; inf: unstable at 100 kg)")
    print("damping [N s/m]  K_h [N/m]  simulated  linear")
    for row in mass_rows:
        print(
            f"{row['damping']:>15g}  {row['grasp_stiffness']:>9g}  "
            f"{row['simulated']:>9.1f}  {row['linear']:>6.1f}"
        )
    print("largest stable grasp stiffness [N/m] (20000: stable up to the map's end)")
    print("mass [kg]  damping [N s/m]  simulated  linear  linear/simulated")
    for row in stiffness_rows:
        ratio = row["linear"] / row["simulated"] if row["simulated"] > 0 else float("nan")
        print(
            f"{row['mass']:>9g}  {row['damping']:>15g}  {row['simulated']:>9.0f}  "
            f"{row['linear']:>6.0f}  {ratio:>16.2f}"
        )
    print(f"wrote {args.out}: minimum_mass.csv, largest_grasp_stiffness.csv, coupled_stability.png")


if __name__ == "__main__":
    main()
