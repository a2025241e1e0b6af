"""The study's trade-off as a researcher reads it: the Pareto front of effort, instability and
time over the schedules tried, with the paper's schedule as a point.

A study of one objective (effort) treats instability and time as constraints against the paper;
the front shows what the constraints hide: which schedules buy effort with time or with a less
quiet tool, and where the paper's schedule sits among them. A trial is on the front when no other
trial that completed every episode (no stop, every hole drilled) is at least as good in all three
means on the training operators and better in one.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import optuna
from optuna.trial import FrozenTrial, TrialState

from tuning.objective import PaperReference

FRONT_METRICS = ("E_tot", "instability", "t_tot")
UNITS = {"E_tot": "J", "instability": "N^2", "t_tot": "s"}


def non_dominated(points: np.ndarray) -> np.ndarray:
    """A mask of the rows of ``points`` (n x objectives, all minimised) that no other row
    dominates (no worse in every column, better in one)."""
    points = np.asarray(points, dtype=float)
    keep = np.ones(len(points), dtype=bool)
    for i, point in enumerate(points):
        no_worse = np.all(points <= point, axis=1)
        better = np.any(points < point, axis=1)
        keep[i] = not np.any(no_worse & better)
    return keep


def completed_means(trial: FrozenTrial, n_episodes: int) -> dict[str, float] | None:
    """The trial's means over its episodes, if it played all ``n_episodes`` of them to the last
    hole without a stop (a trial that ended early has no comparable means)."""
    episodes = trial.user_attrs.get("episodes", [])
    if trial.state != TrialState.COMPLETE or len(episodes) != n_episodes:
        return None
    if any(e["stopped"] or e["holes_drilled"] < e["holes_total"] for e in episodes):
        return None
    return {name: float(np.mean([e[name] for e in episodes])) for name in FRONT_METRICS}


def write_front(study: optuna.Study, out: Path, reference: PaperReference, n_episodes: int) -> list[dict]:
    """``pareto_front.csv`` (the front's trials and their means) and ``pareto.png`` (effort
    against instability and against time: every completed trial, the front, the paper); the
    front's rows, cheapest first."""
    rows = []
    for trial in study.get_trials(deepcopy=False):
        means = completed_means(trial, n_episodes)
        if means is not None:
            rows.append({"trial": trial.number, "paper": bool(trial.user_attrs.get("paper")), **means})
    front: list[dict] = []
    if rows:
        mask = non_dominated(np.array([[r[m] for m in FRONT_METRICS] for r in rows]))
        front = sorted((r for r, on in zip(rows, mask, strict=True) if on), key=lambda r: r["E_tot"])
    with (out / "pareto_front.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=["trial", "paper", *FRONT_METRICS])
        writer.writeheader()
        writer.writerows(front)
    _plot(rows, front, reference, out / "pareto.png")
    return front


def _plot(rows: list[dict], front: list[dict], reference: PaperReference, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharex=True)
    for axis, metric in zip(axes, ("instability", "t_tot"), strict=True):
        if rows:
            axis.scatter(
                [r["E_tot"] for r in rows], [r[metric] for r in rows], c="0.7", s=14, label="completed"
            )
        if front:
            on_front = ([r["E_tot"] for r in front], [r[metric] for r in front])
            axis.scatter(*on_front, c="tab:blue", s=30, label="Pareto front")
        axis.scatter(
            [reference.E_tot],
            [getattr(reference, metric)],
            c="tab:red",
            marker="*",
            s=220,
            zorder=5,
            label="paper's schedule",
        )
        axis.set_xlabel("mean E_tot on the training operators [J]")
        axis.set_ylabel(f"mean {metric} [{UNITS[metric]}]")
    axes[0].set_title("effort against instability")
    axes[1].set_title("effort against time")
    axes[0].legend()
    figure.suptitle("the front of effort, instability and time (all three minimised)")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
