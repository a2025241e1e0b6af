"""The evaluation's plots, as the paper shows its results and a little more.

* ``metrics.png``: every metric's mean over operators with its 95 % CI, per policy (the paper's
  Fig. 7), a star where the paired test against the reference gives p < 0.05;
* ``percent_difference.png``: each policy's change against the reference, 100 (ratio of means - 1),
  with the 95 % CI of the paired difference over the reference's mean (the paper's Fig. 8);
* ``traces.png``: the damping and the interaction force of one episode per policy, over time,
  the guidance phases shaded;
* ``spectra.png``: the interaction force's power spectrum per policy (median over episodes and
  its interquartile band), with the oscillation band of ``drill_env.sim.oscillation`` marked: a
  ringing coupled system shows as a peak there, stability at a glance;
* ``effort_by_phase.png``: the operator's effort per guidance phase, mean over episodes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from agents.evaluation.recorded import SPECTRUM_FREQUENCIES
from agents.reporting.tables import GUARD_METRICS, LABELS, SUMMARY_METRICS
from drill_env.task.guidance import PHASE_NAMES

OSCILLATION_BAND = (3.0, 20.0)
"""The band the oscillation measure watches [Hz] (``drill_env.sim.oscillation``)."""
VOLUNTARY_BAND = 3.0
"""Below this a person moves on purpose [Hz]."""
FIGURE8_METRICS = (
    "t_tot",
    "E_F",
    "E_tau",
    "E_tot",
    "muscle_activation_proxy",
    "eps_phi_avg",
    "eps_theta_avg",
    "peak_force",
)
"""The metrics of the paper's Fig. 8 (the activation proxy for its sEMG), with stability's two."""
OFF_SCALE_PERCENT = 100.0
"""Changes beyond this are drawn cut at the axis' end, with their value written."""
PHASE_COLOURS = {
    "free": "#e8f1fa",
    "near": "#fdf1dc",
    "align": "#e6e6e6",
    "drill": "#fbe0e0",
    "retract": "#e5f5e0",
    "done": "#ffffff",
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _colours(policies: Sequence[str]) -> dict[str, str]:
    palette = ["tab:gray", "tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink"]
    return {policy: palette[i % len(palette)] for i, policy in enumerate(policies)}


def _entry(summary: Sequence[dict], condition: str, metric: str, policy: str) -> dict:
    return next(
        e for e in summary if e["guidance"] == condition and e["metric"] == metric and e["policy"] == policy
    )


def _errors(mean: float, low: float, high: float) -> tuple[float, float]:
    if not (math.isfinite(low) and math.isfinite(high)):
        return 0.0, 0.0
    return mean - low, high - mean


def plot_metrics(summary: Sequence[dict], policies: Sequence[str], reference: str, path: Path) -> None:
    """The paper's Fig. 7: bars of means with 95 % CIs, one panel per metric."""
    plt = _pyplot()
    conditions = list(dict.fromkeys(e["guidance"] for e in summary))
    colours = _colours(policies)
    # The guard's panels only where a policy ran guarded (its label says so).
    guarded = any(policy.startswith("guarded") for policy in policies)
    metrics = [m for m in SUMMARY_METRICS if guarded or m not in GUARD_METRICS]
    columns = 5
    rows = -(-len(metrics) // columns)
    figure, axes = plt.subplots(rows, columns, figsize=(2.7 * columns, 2.5 * rows), squeeze=False)
    width = 0.8 / len(policies)
    for ax, metric in zip(axes.ravel(), metrics, strict=False):
        for i, policy in enumerate(policies):
            for j, condition in enumerate(conditions):
                e = _entry(summary, condition, metric, policy)
                x = j + (i - (len(policies) - 1) / 2) * width
                low, high = _errors(e["mean"], e["ci_low"], e["ci_high"])
                value = e["mean"] if math.isfinite(e["mean"]) else 0.0
                ax.bar(
                    x,
                    value,
                    width,
                    yerr=[[low], [high]],
                    capsize=3,
                    color=colours[policy],
                    label=policy if j == 0 else None,
                )
                p = e.get("p_wilcoxon", math.nan)
                if policy != reference and math.isfinite(p) and p < 0.05:
                    ax.text(x, value + high, "*", ha="center", va="bottom", fontsize=11)
        if len(conditions) == 1:  # one condition: the bars are named by policy
            ax.set_xticks([(i - (len(policies) - 1) / 2) * width for i in range(len(policies))], policies)
            ax.tick_params(axis="x", labelrotation=30)
        else:
            ax.set_xticks(range(len(conditions)), conditions)
        ax.set_title(LABELS[metric], fontsize=9)
        ax.tick_params(labelsize=8)
    for ax in axes.ravel()[len(metrics) :]:
        ax.set_visible(False)
    if len(conditions) > 1:
        axes.ravel()[0].legend(fontsize=7)
    figure.suptitle(
        f"{' and '.join(conditions)}: means over held-out operators, 95% CI (t); "
        f"* paired Wilcoxon p < 0.05 against {reference}",
        fontsize=10,
    )
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def plot_percent_difference(
    summary: Sequence[dict], policies: Sequence[str], reference: str, path: Path
) -> None:
    """The paper's Fig. 8: each policy's change against the reference, per metric.

    A metric whose reference mean is nearly zero (the paper's schedule barely oscillates) can
    change by a million percent; drawn to scale it would flatten every other bar. So the axis
    ends at the largest change within ``OFF_SCALE_PERCENT`` and a bar beyond is cut there and
    labelled with its value.
    """
    plt = _pyplot()
    conditions = list(dict.fromkeys(e["guidance"] for e in summary))
    others = [p for p in policies if p != reference]
    colours = _colours(policies)
    figure, axes = plt.subplots(1, len(conditions), figsize=(9.0 * len(conditions), 4.4), squeeze=False)
    width = 0.8 / max(len(others), 1)
    for ax, condition in zip(axes.ravel(), conditions, strict=True):
        bars = []  # (x, value, low error, high error, p, colour, label) per policy and metric
        for i, policy in enumerate(others):
            for k, metric in enumerate(FIGURE8_METRICS):
                e = _entry(summary, condition, metric, policy)
                value = e["change_percent"] if math.isfinite(e["change_percent"]) else 0.0
                low, high = _errors(value, e["change_percent_ci_low"], e["change_percent_ci_high"])
                x = k + (i - (len(others) - 1) / 2) * width
                bars.append(
                    (x, value, low, high, e["p_wilcoxon"], colours[policy], policy if k == 0 else None)
                )
        reach = [abs(v) for _, value, low, high, *_ in bars for v in (value - low, value + high)]
        within = [r for r in reach if r <= OFF_SCALE_PERCENT]
        limit = 1.15 * max([*within, 5.0])
        for x, value, low, high, p, colour, label in bars:
            ax.bar(x, value, width, yerr=[[low], [high]], capsize=3, color=colour, label=label)
            if abs(value) > limit:
                ax.text(
                    x,
                    math.copysign(0.95 * limit, value),
                    f"{value:+.3g}%",
                    ha="center",
                    va="top" if value > 0 else "bottom",
                    rotation=90,
                    fontsize=7,
                    bbox={"facecolor": "white", "edgecolor": "none", "pad": 1.0},
                )
            elif math.isfinite(p) and p < 0.05:
                top = min(value + high, limit) if value >= 0 else max(value - low, -limit)
                ax.text(x, top, "*", ha="center", va="bottom" if value >= 0 else "top", fontsize=11)
        ax.set_ylim(-limit, limit)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xticks(range(len(FIGURE8_METRICS)), [LABELS[m] for m in FIGURE8_METRICS])
        ax.tick_params(axis="x", labelrotation=40, labelsize=8)
        ax.set_ylabel(f"change against {reference} [%]")
        ax.set_title(
            f"{condition}: 100 (ratio of means - 1), 95% CI of the paired difference / {reference}'s mean; "
            "* Wilcoxon p < 0.05",
            fontsize=9,
        )
        ax.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def plot_traces(traces: Sequence[tuple[str, str, dict]], path: Path) -> None:
    """The damping (top) and the interaction force (bottom) of one episode per policy and
    condition, over time, the guidance phases shaded (``traces``: label, condition, arrays)."""

    plt = _pyplot()
    columns = max(len(traces), 1)
    figure, axes = plt.subplots(2, columns, figsize=(4.6 * columns, 5.2), squeeze=False, sharex="col")
    for column, (label, condition, trace) in enumerate(traces):
        top, bottom = axes[0, column], axes[1, column]
        time_axis = np.asarray(trace["time"])
        phases = np.asarray(trace["phase"])
        for ax in (top, bottom):
            _shade_phases(ax, time_axis, phases, PHASE_NAMES)
        top.plot(time_axis, trace["damping"][:, 0], color="tab:blue", lw=1.2, label="translational [N s/m]")
        top.set_ylabel("b translational [N s/m]", color="tab:blue", fontsize=8)
        twin = top.twinx()
        twin.plot(time_axis, trace["damping"][:, 1], color="tab:orange", lw=1.0)
        twin.set_ylabel("b rotational [N m s/rad]", color="tab:orange", fontsize=8)
        twin.tick_params(labelsize=7)
        top.set_title(f"{label} ({condition})", fontsize=9)
        force = np.linalg.norm(np.asarray(trace["force"], dtype=float), axis=1)
        bottom.plot(trace["force_time"], force, color="tab:red", lw=0.6, label="|F_int| (robot flange)")
        bottom.plot(time_axis, trace["human_force"], color="k", lw=0.8, alpha=0.7, label="|F_h| (handle)")
        bottom.set_xlabel("time [s]", fontsize=8)
        bottom.set_ylabel("force [N]", fontsize=8)
        for ax in (top, bottom):
            ax.tick_params(labelsize=7)
        if column == 0:
            bottom.legend(fontsize=7, loc="upper right")
    handles = [plt.Rectangle((0, 0), 1, 1, color=PHASE_COLOURS[name]) for name in PHASE_NAMES[:5]]
    figure.legend(handles, PHASE_NAMES[:5], loc="lower center", ncol=5, fontsize=8, frameon=False)
    figure.tight_layout(rect=(0, 0.05, 1, 1))
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _shade_phases(ax, time_axis: np.ndarray, phases: np.ndarray, names: Sequence[str]) -> None:
    if time_axis.size == 0:
        return
    edges = np.flatnonzero(np.diff(phases)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [time_axis.size - 1]])
    for start, end in zip(starts, ends, strict=True):
        ax.axvspan(
            time_axis[start], time_axis[end], color=PHASE_COLOURS[names[phases[start]]], lw=0, zorder=0
        )


def plot_spectra(documents: Sequence[dict], policies: Sequence[str], path: Path) -> None:
    """The interaction force's spectrum per policy: the median over episodes and its quartiles."""
    plt = _pyplot()
    conditions = list(dict.fromkeys(d["guidance"] for d in documents))
    colours = _colours(policies)
    figure, axes = plt.subplots(1, len(conditions), figsize=(6.0 * len(conditions), 4.0), squeeze=False)
    for ax, condition in zip(axes.ravel(), conditions, strict=True):
        ax.axvspan(*OSCILLATION_BAND, color="#fbe0e0", lw=0, label="oscillation band")
        ax.axvspan(0.0, VOLUNTARY_BAND, color="#e8f1fa", lw=0, label="voluntary motion")
        for policy in policies:
            spectra = [
                d["spectrum"]
                for d in documents
                if d["guidance"] == condition
                and d["policy"] == policy
                and not d.get("error")
                and d.get("spectrum")
            ]
            if not spectra:
                continue
            stacked = np.maximum(np.asarray(spectra, dtype=float), 1e-12)
            low, median, high = np.percentile(stacked, [25, 50, 75], axis=0)
            ax.semilogy(
                SPECTRUM_FREQUENCIES,
                median,
                color=colours[policy],
                lw=1.3,
                label=f"{policy} ({len(spectra)})",
            )
            ax.fill_between(SPECTRUM_FREQUENCIES, low, high, color=colours[policy], alpha=0.2, lw=0)
        ax.set_xlim(0.0, SPECTRUM_FREQUENCIES[-1])
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD of F_int, x+y+z [N^2/Hz]")
        ax.set_title(
            f"{condition}: interaction-force spectrum, median and quartiles over episodes", fontsize=9
        )
        ax.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def plot_effort_by_phase(documents: Sequence[dict], policies: Sequence[str], path: Path) -> None:
    """The operator's effort per guidance phase, mean over episodes, stacked per policy."""

    plt = _pyplot()
    phases = [name for name in PHASE_NAMES if name != "done"]
    conditions = list(dict.fromkeys(d["guidance"] for d in documents))
    figure, axes = plt.subplots(
        1, len(conditions), figsize=(2.6 + 1.6 * len(policies) * len(conditions), 4.0), squeeze=False
    )
    for ax, condition in zip(axes.ravel(), conditions, strict=True):
        bottom = np.zeros(len(policies))
        means = np.zeros((len(phases), len(policies)))
        for j, policy in enumerate(policies):
            chosen = [
                d["effort_by_phase"]
                for d in documents
                if d["guidance"] == condition and d["policy"] == policy and not d.get("error")
            ]
            for i, phase in enumerate(phases):
                means[i, j] = np.mean([c.get(phase, 0.0) for c in chosen]) if chosen else 0.0
        for i, phase in enumerate(phases):
            ax.bar(policies, means[i], bottom=bottom, label=phase, color=plt.cm.tab10(i), edgecolor="white")
            bottom += means[i]
        ax.set_ylabel("effort [J], mean over episodes")
        ax.set_title(f"{condition}: effort by phase", fontsize=9)
        ax.tick_params(axis="x", labelrotation=20, labelsize=8)
        handles, names = ax.get_legend_handles_labels()  # top of the stack first, as drawn
        ax.legend(handles[::-1], names[::-1], fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
