"""One oscillation caught by the stability guard: interaction force, damping and index over time.

    python -m drill_env.guard_demo --out docs/figures/guard_caught.png

A training operator (population seed 0, guidance on) drills with the paper's schedule but at
600 N s/m while drilling, below the sheet's stability boundary (784 N s/m, ``docs/stability.md``),
with the guard on (``drill_env.sim.guard``). The cell is stepped one tick at a time and the
interaction force, the damping the admittance runs with (the policy's plus the guard's) and the
guard's index are kept; the figure shows the seconds around the guard's first onset. Printed: when
the guard first acted, how the session ended, and its guard metrics; and the same session without
the guard, for comparison.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from drill_env.human import sample_operator
from drill_env.sim.guard import INDEX, StabilityGuard
from drill_env.task import DrillingTask
from drill_env.task.guidance import DampingSchedule, GuidanceConfig

OPERATOR = 0
"""A training operator (below ``VALIDATION_SEED_START``): the guard was calibrated on these."""


def session(drill_damping: float, guard: StabilityGuard | None) -> DrillingTask:
    """The paper's schedule with ``drill_damping`` while aligning, drilling and retracting."""
    schedule = DampingSchedule(drill=(drill_damping, 20.0), near_without_guidance=(drill_damping, 20.0))
    task = DrillingTask(
        operator=sample_operator(OPERATOR),
        guidance=GuidanceConfig(haptic_guidance=True, schedule=schedule),
        seed=None,
        stability_guard=guard,
    )
    task.reset(seed=OPERATOR * 100)
    return task


def trace(task: DrillingTask, seconds: float) -> dict[str, np.ndarray]:
    """Run ``task`` a tick at a time for at most ``seconds``: time, force norm, damping, index."""
    cell = task.cell
    rows = []
    while not task.finished and cell.time < seconds:
        task.advance(1)
        rows.append(
            (
                cell.time,
                float(np.linalg.norm(cell.interaction_wrench[:3])),
                float(cell.admittance.damping[0]),
                cell.guard_damping,
                float(cell._arrays.guard_state[INDEX]),
            )
        )
    columns = np.array(rows)
    return {
        "time": columns[:, 0],
        "force": columns[:, 1],
        "policy_damping": columns[:, 2],
        "added_damping": columns[:, 3],
        "index": columns[:, 4],
    }


def plot(data: dict[str, np.ndarray], guard: StabilityGuard, out: Path) -> float:
    """The figure around the first onset; returns the onset's time [s]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    acting = np.nonzero(data["added_damping"] > 0.0)[0]
    onset = float(data["time"][acting[0]]) if acting.size else float(data["time"][-1])
    shown = (data["time"] > onset - 1.0) & (data["time"] < onset + 2.5)
    t = data["time"][shown]
    figure, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    axes[0].plot(t, data["force"][shown], lw=0.8)
    axes[0].set_ylabel("interaction force [N]")
    axes[1].plot(t, data["policy_damping"][shown], label="policy's", lw=1.2)
    axes[1].plot(
        t, (data["policy_damping"] + data["added_damping"])[shown], label="applied (with guard)", lw=1.2
    )
    axes[1].set_ylabel("damping [N s/m]")
    axes[1].legend(loc="upper right")
    axes[2].semilogy(t, np.maximum(data["index"][shown], 1e-3), lw=0.8, label="index I")
    axes[2].axhline(guard.threshold, color="k", ls="--", lw=0.8, label="threshold")
    axes[2].set_ylabel("index [N$^2$]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(loc="upper right")
    for axis in axes:
        axis.axvline(onset, color="r", lw=0.6)
    figure.suptitle(f"Guard catching a limit cycle: training operator {OPERATOR}, 600 N s/m while drilling")
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=110)
    plt.close(figure)
    return onset


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/figures/guard_caught.png"))
    parser.add_argument("--damping", type=float, default=600.0, help="drilling damping [N s/m]")
    parser.add_argument("--seconds", type=float, default=20.0, help="longest simulated time traced")
    args = parser.parse_args(argv)
    guard = StabilityGuard()
    guarded = session(args.damping, guard)
    data = trace(guarded, args.seconds)
    onset = plot(data, guard, args.out)
    while not guarded.finished:
        guarded.step(10)
    bare = session(args.damping, None)
    bare.run()
    result = guarded.metrics()
    print(f"guard first acted at {onset:.3f} s; figure: {args.out}")
    print(
        f"guarded  : {result['termination']}, {result['holes_drilled']} holes, guard_time "
        f"{result['guard_time']:.2f} s, guard_damping_peak {result['guard_damping_peak']:.0f} N s/m, "
        f"guard_effort {result['guard_effort']:.2f} J of E_tot {result['E_tot']:.2f} J"
    )
    unguarded = bare.metrics()
    print(
        f"unguarded: {unguarded['termination']} at {unguarded['t_tot']:.2f} s, "
        f"{unguarded['holes_drilled']} holes"
    )


if __name__ == "__main__":
    main()
