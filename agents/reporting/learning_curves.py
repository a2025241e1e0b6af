"""The learning curve of a run folder (``learning_curve.png``): return, effort and safety against
training steps, the training episodes (a running mean of ``monitor/train_*.monitor.csv``) beside
each validation evaluation (``evaluations.npz``), with the paper's schedule on the same validation
people (``validation_reference.yml``) as the line to beat. ``python -m agents.curves`` draws
several runs in one figure.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

WINDOW = 50
"""Training episodes in the running mean."""


def training_episodes(run: Path) -> dict[str, np.ndarray]:
    """Every training episode of the run, in the order they ended across the workers, with the
    total training steps at its end (each worker's steps times the number of workers)."""
    files = sorted((run / "monitor").glob("train_*.monitor.csv"))
    if not files:
        return {}
    import csv

    rows = []
    for file in files:
        steps = 0
        with open(file) as handle:
            lines = [line for line in handle if not line.startswith("#")]
        for row in csv.DictReader(lines):
            steps += int(row["l"])
            rows.append(
                (
                    float(row["t"]),
                    steps * len(files),
                    float(row["r"]),
                    float(row["E_tot"]),
                    float(row["safety_stop"]),
                    float(row["holes_drilled"]),
                )
            )
    rows.sort(key=lambda row: row[1])
    columns = np.array(rows, dtype=float).reshape(-1, 6)
    return {
        "steps": columns[:, 1],
        "return": columns[:, 2],
        "E_tot": columns[:, 3],
        "safety_stop": columns[:, 4],
        "holes_drilled": columns[:, 5],
    }


def _running_mean(values: np.ndarray) -> np.ndarray:
    if values.size < WINDOW:
        return np.cumsum(values) / np.arange(1, values.size + 1)
    kernel = np.ones(WINDOW) / WINDOW
    head = np.cumsum(values[: WINDOW - 1]) / np.arange(1, WINDOW)
    return np.concatenate([head, np.convolve(values, kernel, mode="valid")])


def plot_learning_curve(run: Path, title: str) -> Path | None:
    """Draw ``learning_curve.png`` in ``run``; ``None`` when there is nothing to draw yet."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = Path(run)
    train = training_episodes(run)
    evaluations = run / "evaluations.npz"
    validation = dict(np.load(evaluations)) if evaluations.is_file() else {}
    reference_file = run / "validation_reference.yml"
    reference = yaml.safe_load(reference_file.read_text()) if reference_file.is_file() else {}
    if not train and not validation:
        return None
    panels = (
        ("return", "return per episode"),
        ("E_tot", "effort E_tot [J]"),
        ("safety_stop", "safety stops"),
    )
    figure, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for axis, (name, label) in zip(axes, panels, strict=True):
        if train:
            axis.plot(train["steps"], train[name], ".", color="0.8", markersize=2, label="training episodes")
            axis.plot(
                train["steps"],
                _running_mean(train[name]),
                color="tab:blue",
                label=f"training, mean of {WINDOW}",
            )
        key = "results" if name == "return" else name
        if validation and key in validation and len(validation["timesteps"]):
            values = np.asarray(validation[key], dtype=float)
            mean, spread = values.mean(axis=1), values.std(axis=1)
            axis.errorbar(
                validation["timesteps"],
                mean,
                yerr=spread,
                color="tab:orange",
                marker="o",
                markersize=3,
                capsize=2,
                label="validation people (mean +- sd)",
            )
        if name in reference:
            axis.axhline(
                reference[name],
                color="tab:green",
                linestyle="--",
                label="paper's schedule, validation people",
            )
        if name in reference.get("base", {}):
            axis.axhline(
                reference["base"][name],
                color="tab:purple",
                linestyle=":",
                label="the residual's base schedule, validation people",
            )
        axis.set_xlabel("training steps")
        axis.xaxis.set_major_formatter(_thousands)
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower right")
    figure.suptitle(title)
    figure.tight_layout()
    path = run / "learning_curve.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def plot_runs(runs: list[Path], out: Path) -> Path:
    """Several runs in one figure (e.g. the residual action against the direct one): each run's
    training running mean and validation means of return, effort and safety stops."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (
        ("return", "return per episode"),
        ("E_tot", "effort E_tot [J]"),
        ("safety_stop", "safety stops"),
    )
    figure, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for index, run in enumerate(runs):
        color = f"C{index}"
        train = training_episodes(run)
        evaluations = run / "evaluations.npz"
        validation = dict(np.load(evaluations)) if evaluations.is_file() else {}
        for axis, (name, label) in zip(axes, panels, strict=True):
            if train:
                axis.plot(
                    train["steps"],
                    _running_mean(train[name]),
                    color=color,
                    alpha=0.6,
                    label=f"{run.name}: training, mean of {WINDOW}",
                )
            key = "results" if name == "return" else name
            if validation and key in validation and len(validation["timesteps"]):
                axis.plot(
                    validation["timesteps"],
                    np.asarray(validation[key], dtype=float).mean(axis=1),
                    color=color,
                    marker="o",
                    linestyle="--",
                    label=f"{run.name}: validation",
                )
            axis.set_xlabel("training steps")
            axis.xaxis.set_major_formatter(_thousands)
            axis.set_ylabel(label)
            axis.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(out, dpi=110)
    plt.close(figure)
    return out


def _thousands(steps: float, _position: int) -> str:
    """Tick labels in thousands of steps: full numbers of six digits run into each other."""
    return f"{steps / 1000:.0f}k" if steps else "0"
