"""One oscillation caught by the stability guard: interaction force, damping and index over time.

    python -m drill_env.guard_demo --out docs/figures/guard_caught.png

A training operator (population seed 0, guidance on) drills with the paper's schedule but at
600 N s/m while drilling, below the sheet's stability boundary on rigid joints (784 N s/m,
``docs/stability.md``; the robot of v1, on which the guard was set),
with the guard on (``drill_env.sim.guard``). The cell is stepped one tick at a time and the
interaction force, the damping the admittance runs with (the policy's plus the guard's), the
guard's index and each part's floor are kept; the figure shows the seconds around the moment the
guard first acts, with, in its last panel, which part of the law (contact floor, impact limit,
onset, touch hold) set the added damping. Printed: when the guard first acted, how long each part
set it over the traced seconds, how the session ended, and its guard metrics; and the same session
without the guard, for comparison.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from drill_env.human import sample_operator
from drill_env.session import DrillingTask
from drill_env.sim.guard import (
    ARMED,
    HELD_FLOOR,
    IMPACT_FLOOR,
    INDEX,
    LAW_VERSION,
    TOUCH_FLOOR,
    StabilityGuard,
)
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
        joint_elasticity=False,
        physical_hand_mass=False,
    )
    task.reset(seed=OPERATOR * 100)
    return task


PARTS = ("contact floor", "impact limit", "onset (held)", "touch hold")
"""The parts of the law whose floor can bind (``drill_env.sim.guard``), in the order of ``floors``."""


def trace(task: DrillingTask, seconds: float, guard: StabilityGuard) -> dict[str, np.ndarray]:
    """Run ``task`` a tick at a time for at most ``seconds``: time, force norm, damping, index,
    and each part's floor (``PARTS``)."""
    cell = task.cell
    state = cell._arrays.guard_state
    rows = []
    while not task.finished and cell.time < seconds:
        task.advance(1)
        rows.append(
            (
                cell.time,
                float(np.linalg.norm(cell.interaction_wrench[:3])),
                float(cell.admittance.damping[0]),
                cell.guard_damping,
                float(state[INDEX]),
                guard.contact_floor if state[ARMED] else 0.0,
                float(state[IMPACT_FLOOR]),
                float(state[HELD_FLOOR]),
                float(state[TOUCH_FLOOR]),
            )
        )
    columns = np.array(rows)
    return {
        "time": columns[:, 0],
        "force": columns[:, 1],
        "policy_damping": columns[:, 2],
        "added_damping": columns[:, 3],
        "index": columns[:, 4],
        "floors": columns[:, 5:9],
    }


def binding_part(data: dict[str, np.ndarray]) -> np.ndarray:
    """Per tick, the index in ``PARTS`` of the floor that set the added damping, -1 where none."""
    part = np.argmax(data["floors"], axis=1)
    return np.where(data["added_damping"] > 0.0, part, -1)


def plot(data: dict[str, np.ndarray], guard: StabilityGuard, out: Path, damping: float) -> float:
    """The figure around the first onset; returns the onset's time [s]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    acting = np.nonzero(data["added_damping"] > 0.0)[0]
    onset = float(data["time"][acting[0]]) if acting.size else float(data["time"][-1])
    shown = (data["time"] > onset - 1.0) & (data["time"] < onset + 2.5)
    t = data["time"][shown]
    heights = {"height_ratios": [3, 3, 3, 1]}
    figure, axes = plt.subplots(4, 1, figsize=(8, 8.5), sharex=True, gridspec_kw=heights)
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
    axes[2].legend(loc="upper right")
    part = binding_part(data)[shown]
    for k, name in enumerate(PARTS):
        acting = part == k
        axes[3].scatter(t[acting], np.full(acting.sum(), k), s=2, marker="s", label=name)
    axes[3].set_yticks(range(len(PARTS)), PARTS, fontsize=7)
    axes[3].set_ylim(-0.5, len(PARTS) - 0.5)
    axes[3].set_xlabel("time [s]")
    axes[2].set_xlabel("")
    for axis in axes:
        axis.axvline(onset, color="r", lw=0.6)
    figure.suptitle(
        f"Stability guard (law v{LAW_VERSION}): training operator {OPERATOR}, "
        f"{damping:.0f} N s/m while drilling; red: it first acts",
        fontsize=10,
    )
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=110)
    plt.close(figure)
    return onset


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/figures/guard_caught.png"))
    parser.add_argument("--damping", type=float, default=600.0, help="drilling damping [N s/m]")
    parser.add_argument("--seconds", type=float, default=20.0, help="longest simulated time traced")
    args = parser.parse_args(argv)
    guard = StabilityGuard()
    guarded = session(args.damping, guard)
    data = trace(guarded, args.seconds, guard)
    onset = plot(data, guard, args.out, args.damping)
    part = binding_part(data)
    tick = float(data["time"][1] - data["time"][0])
    acted = ", ".join(f"{name} {np.count_nonzero(part == k) * tick:.2f} s" for k, name in enumerate(PARTS))
    while not guarded.finished:
        guarded.step(10)
    bare = session(args.damping, None)
    bare.run()
    result = guarded.metrics()
    print(f"guard first acted at {onset:.3f} s; figure: {args.out}")
    print(f"in the first {data['time'][-1]:.1f} s the floor that set the added damping: {acted}")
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
