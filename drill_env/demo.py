"""A short tour of the simulation core, printing what it measures.

    python -m drill_env.demo

1. Free-space guiding: 20 N at the handle, admittance damping 100 N s/m: the tip's steady speed
   against F/b, and the interaction sensor's reading against the 20 N applied; with no wrench,
   how far the tip drifts in 10 s over 24 seeds (the tare's residual through 1/b).
2. Stiff contact: the tip pressed on the sheet (k_e = 1e5 N/m) at the paper's free-motion damping
   (100 N s/m) and drilling damping (1000 N s/m): power of the contact force above 3 Hz.
3. Speed: the full 1 kHz loop against raw mj_step (drill_env.bench).
"""

from __future__ import annotations

import numpy as np

from drill_env import bench
from drill_env.sim.cell import DrillingCell
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.posture import solve_posture
from drill_env.stability import oscillation_energy
from drill_env.stability_map import APEX_ABOVE, press_on_sheet


def free_space_guiding(force: float = 20.0, damping: float = 100.0, duration: float = 2.5) -> None:
    cell = DrillingCell(ScriptedWrench([-force, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=0)
    cell.set_damping(damping, 1e4)
    cell.step(round(duration / cell.dt))
    speed = float(np.linalg.norm(cell.tip_twist[:3]))
    print(
        f"  tip speed after {duration} s: {speed:.4f} m/s   F/b = {force / damping:.4f} m/s "
        f"({100 * (speed / (force / damping) - 1):+.2f}%)"
    )
    print(f"  interaction sensor, x: {cell.interaction_wrench[0]:+.2f} N (applied {-force:+.1f} N)")


def drift_without_wrench(damping: float = 100.0, duration: float = 10.0, seeds: int = 24) -> None:
    cell = DrillingCell(ScriptedWrench(np.zeros(6)), seed=0)
    drift = []
    for seed in range(seeds):
        cell.reset(seed=seed)
        cell.set_damping(damping, 5.0)
        start = cell.tip_position
        cell.step(round(duration / cell.dt))
        drift.append(np.linalg.norm(cell.tip_position - start))
    drift = np.array(drift) * 1e3
    print(
        f"  no wrench, {duration:.0f} s: drift {np.median(drift):.2f} mm median, "
        f"{drift.min():.2f}-{drift.max():.2f} mm over seeds 0-{seeds - 1} (tests/test_figures.py)"
    )


def stiff_contact(duration: float = 3.0) -> None:
    cell = DrillingCell(ScriptedWrench([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]), seed=0)
    posture = solve_posture(cell.model, APEX_ABOVE)
    energies = {}
    for damping in (100.0, 1000.0):
        force = press_on_sheet(cell, posture, damping, duration)
        tail = force[force.size // 2 :]
        energies[damping] = oscillation_energy(tail, cell.dt)
        print(
            f"  b = {damping:6.0f} N s/m: contact force {tail.mean():6.2f} +- {tail.std():6.2f} N, "
            f"peak {force.max():6.1f} N, power above 3 Hz {energies[damping]:.3g} N^2"
        )
    print(f"  ratio of oscillation power, b = 100 over b = 1000: {energies[100.0] / energies[1000.0]:.3g}")


def main() -> None:
    print("1. Free-space guiding (20 N at the handle, b = 100 N s/m)")
    free_space_guiding()
    drift_without_wrench()
    print("2. Stiff contact (20 N push, k_e = 1e5 N/m)")
    stiff_contact()
    print("3. Speed of the 1 kHz loop")
    bench.main(["--ticks", "10000", "--rounds", "3", "--env-steps", "0"])


if __name__ == "__main__":
    main()
