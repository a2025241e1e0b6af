"""The tables and figures of Experiment I (``drill_env.experiment1``): the condition table beside
the paper's numbers, the per-target alignment errors, and the paper's Fig. 7 and Fig. 8."""

from __future__ import annotations

from pathlib import Path

import numpy as np

LABELS = {
    "t_tot": "t_tot [s]",
    "s_lin_avg": "s_lin [m/s]",
    "s_ang_avg": "s_ang [rad/s]",
    "muscle_activation_proxy": "activation proxy",
    "E_F": "E_F [J]",
    "E_tau": "E_tau [J]",
    "E_tot": "E_tot [J]",
    "eps_phi_avg": "eps_phi [deg]",
    "eps_theta_avg": "eps_theta [deg]",
    "axis_error_avg": "axis error [deg]",
    "instability": "instability [N^2]",
    "peak_force": "peak F [N]",
    "muscle_activation_integral": "activation x grip time [s]",
}
"""Each metric of the experiment (in its order) and its label in the tables and figures."""
METRICS = list(LABELS)
FIGURE8_METRICS = METRICS[:9]
"""The metrics of the paper's Fig. 8 (with the activation proxy for its sEMG)."""
PAPER_PERCENT = {"t_tot": -26.0, "E_tot": -16.0, "muscle_activation_proxy": -27.0}
"""The paper's headline differences, WH relative to WOH (abstract and Fig. 8)."""
CONDITIONS = ("WH", "WOH")


def per_target_table(rows: list[dict]) -> str:
    lines = [
        "Alignment errors at drill start [deg], per target: mean +- 95% CI over operators (each "
        "operator's mean over its sessions), and the range of the operators' means.",
        "",
        "| condition | target (phi, theta) | holes | eps_phi | eps_theta | axis error | "
        "eps_phi range | eps_theta range |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for e in rows:
        where = (
            "all (paper's average)"
            if e["target"] == "all"
            else (f"{int(e['target']) + 1} ({e['phi']:.0f}, {e['theta']:.0f})")
        )
        lines.append(
            f"| {e['condition']} | {where} | {e['holes']} | "
            f"{e['eps_phi_mean']:.3g} +- {e['eps_phi_ci95']:.2g} | "
            f"{e['eps_theta_mean']:.3g} +- {e['eps_theta_ci95']:.2g} | "
            f"{e['axis_error_mean']:.3g} +- {e['axis_error_ci95']:.2g} | "
            f"{e['eps_phi_operator_min']:.3g}-{e['eps_phi_operator_max']:.3g} | "
            f"{e['eps_theta_operator_min']:.3g}-{e['eps_theta_operator_max']:.3g} |"
        )
    return "\n".join(lines) + "\n"


def plots(summary: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = -(-len(summary) // 2)
    figure, axes = plt.subplots(2, columns, figsize=(2.5 * columns, 5.6))
    for ax in axes.ravel()[len(summary) :]:
        ax.set_visible(False)
    for ax, entry in zip(axes.ravel(), summary, strict=False):
        means = [entry["WH_mean"], entry["WOH_mean"]]
        errors = [entry["WH_ci95"], entry["WOH_ci95"]]
        ax.bar(CONDITIONS, means, yerr=errors, capsize=5, color=["tab:blue", "tab:orange"])
        ax.set_title(LABELS[entry["metric"]], fontsize=9)
        if np.isfinite(entry["p"]) and entry["p"] < 0.05:
            label = "p<0.001" if entry["p"] < 0.001 else f"p={entry['p']:.3f}"
            ax.text(0.5, 0.92, f"* {label}", transform=ax.transAxes, ha="center", fontsize=8)
        ax.tick_params(labelsize=8)
    figure.suptitle("Experiment I in simulation: means over operators, 95% CI", fontsize=11)
    figure.tight_layout()
    figure.savefig(out / "metrics.png", dpi=120)
    plt.close(figure)

    figure, ax = plt.subplots(figsize=(8.5, 4.2))
    shown = [e for e in summary if e["metric"] in FIGURE8_METRICS]
    names = [LABELS[e["metric"]] for e in shown]
    values = [e["percent_difference_mean"] for e in shown]
    spread = [e["percent_difference_sd"] for e in shown]
    ax.bar(
        names, values, yerr=spread, capsize=4, color="tab:blue", label="simulation (mean, SD over operators)"
    )
    paper = [e["paper_percent_difference"] for e in shown]
    ax.scatter(names, paper, color="tab:red", marker="D", zorder=3, label="paper (Madani et al. 2022)")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_ylabel("WH relative to WOH [%]")
    ax.set_title("Percent difference with haptic guidance (as the paper's Fig. 8)")
    ax.tick_params(axis="x", labelrotation=45, labelsize=8)
    ax.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(out / "percent_difference.png", dpi=120)
    plt.close(figure)


def stops_line(records: list[dict]) -> str:
    """The sessions that did not finish, per condition, with how they ended, and the one-sided 95 %
    upper bound on the rate of such sessions (Clopper-Pearson; 3/n for none of n)."""
    from scipy import stats

    parts = []
    for condition in CONDITIONS:
        mine = [r for r in records if r["condition"] == condition]
        ended = [r["metrics"]["termination"] for r in mine if not r["metrics"]["completed"]]
        finished = len(mine) - len(ended)
        bound = float(stats.beta.ppf(0.95, len(ended) + 1, finished)) if finished else 1.0
        how = f" ({', '.join(sorted(set(ended)))})" if ended else ""
        parts.append(f"{condition} {len(ended)} of {len(mine)}{how}, rate below {100 * bound:.1f} % at 95 %")
    return "\nSessions not finished: " + "; ".join(parts) + ".\n"


def table(summary: list[dict], n_operators: int, trials: int) -> str:
    compared = summary[0]["operators_compared"]
    lines = [
        f"Simulated Experiment I: {n_operators} operators, {trials} sessions per condition each; "
        f"means and differences over the {compared} whose every session finished in both conditions.",
        "",
        "| metric | WH mean +- 95% CI | WOH mean +- 95% CI | WH vs WOH | paper | ANOVA p |",
        "|---|---|---|---|---|---|",
    ]
    for e in summary:
        paper = f"{e['paper_percent_difference']:+.0f}%" if np.isfinite(e["paper_percent_difference"]) else ""
        lines.append(
            f"| {LABELS[e['metric']]} | {e['WH_mean']:.4g} +- {e['WH_ci95']:.2g} | "
            f"{e['WOH_mean']:.4g} +- {e['WOH_ci95']:.2g} | {e['percent_difference_mean']:+.1f}% | "
            f"{paper} | {e['p']:.3g} |"
        )
    return "\n".join(lines) + "\n"
