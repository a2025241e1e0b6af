"""The evaluation's numbers: the episode table, and the comparison of each policy with the paper's.

The unit of the statistics is the operator, not the episode: an operator's trials share their
person, so each operator's metric is first averaged over their trials (as Experiment I does), and
the 95 % confidence intervals (Student's t) are over operators. Against the reference (the paper's
schedule, ``baseline``), the comparison is paired: each policy was run on the same operators with
the same episode seeds (common random numbers), an episode counts only where both policies have it
(a failed episode drops its pair; for a session's totals, :data:`FINISHED_ONLY`, so does an
episode that did not drill every hole: a session cut short by a stop or the time limit spends
less, and compared would look like a saving), and the paired difference of the operators' means is summarised
by ``agents.evaluation.episodes.paired_difference`` (mean, 95 % t CI, Wilcoxon's signed-rank p from scipy).

Two percents appear, and they are not the same thing:

* ``ratio of means`` is mean(policy) / mean(reference) over the paired operators, and its percent
  ``change %`` = 100 (ratio - 1): how much more or less the policy's average is (Fig. 8's bars);
* ``CI of change %`` is the 95 % CI of the mean paired difference, divided by the reference's mean
  (taken as known): the uncertainty of that change, not a spread of per-operator percents.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from agents.evaluation.episodes import EPISODE_METRICS, paired_difference

SUMMARY_METRICS = tuple(name for name in EPISODE_METRICS if name != "holes_total")
FINISHED_ONLY = ("E_tot", "E_F", "E_tau", "t_tot")
"""The session totals, compared only over the pairs whose episodes both drilled every hole."""
"""Every metric of an episode but the number of targets (the same for all)."""
LABELS = {
    "E_tot": "E_tot [J]",
    "E_F": "E_F [J]",
    "E_tau": "E_tau [J]",
    "t_tot": "t_tot [s]",
    "instability": "instability [N^2]",
    "peak_oscillation_power": "peak osc. power [N^2]",
    "peak_force": "peak F_int [N]",
    "peak_tip_speed": "peak tip speed [m/s]",
    "holes_drilled": "holes drilled",
    "stopped": "safety stops (fraction)",
    "eps_phi_avg": "eps_phi [deg]",
    "eps_theta_avg": "eps_theta [deg]",
    "muscle_activation_proxy": "activation proxy",
    "guard_time": "guard time [s]",
    "guard_damping_peak": "guard's peak added damping [N s/m]",
    "guard_effort": "effort while guarded [J]",
    "return": "return",
}
DIFFERENCE_ONLY = (
    "return",
    "instability",
    "peak_oscillation_power",
    "stopped",
    "guard_time",
    "guard_damping_mean",
    "guard_damping_peak",
    "guard_effort",
)
"""Metrics compared by their difference alone: their reference's mean is zero or near it (a stable
schedule's oscillation power, its stops, an unguarded policy's guard), where a ratio or a percent
of it says nothing (a change of 0.004 N^2 from 0.0005 N^2 would read +700 %), and the return,
whose mean is negative (a return 8 higher than the paper's -10 would read -80 %)."""
GUARD_METRICS = ("guard_time", "guard_damping_mean", "guard_damping_peak", "guard_effort")
CSV_IDENTITY = ("policy", "spec", "guidance", "operator", "trial", "seed", "termination", "error")


def episode_rows(documents: Sequence[dict]) -> list[dict]:
    """One row per episode for ``episodes.csv``: who, how it ended (``error`` for a failure,
    whose message is in the ``error`` column), every metric (empty for a failure)."""
    rows = []
    for document in documents:
        record = document.get("record") or {}
        row = {
            name: document.get(name) for name in ("policy", "spec", "guidance", "operator", "trial", "seed")
        }
        row["termination"] = "error" if document.get("error") else record.get("termination", "")
        row["error"] = document.get("error") or ""
        for name in EPISODE_METRICS:
            row[name] = record.get(name, math.nan) if not document.get("error") else math.nan
        rows.append(row)
    return rows


def csv_text(rows: Sequence[dict]) -> str:
    """The rows as CSV, floats in full (``repr``) so that equal runs give equal files."""
    import csv
    import io

    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=[*CSV_IDENTITY, *EPISODE_METRICS], lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if isinstance(v, float) and math.isnan(v) else v) for k, v in row.items()})
    return buffer.getvalue()


def _operator_means(
    rows: Sequence[dict], metric: str, keep: set[tuple[int, int]] | None = None
) -> dict[int, float]:
    """Each operator's mean of ``metric`` over its finite trials (those in ``keep``, if given)."""
    values: dict[int, list[float]] = {}
    for row in rows:
        value = row[metric]
        if row["error"] or not np.isfinite(value):
            continue
        if keep is not None and (row["operator"], row["trial"]) not in keep:
            continue
        values.setdefault(row["operator"], []).append(float(value))
    return {operator: float(np.mean(v)) for operator, v in values.items()}


def mean_ci(values: Sequence[float]) -> tuple[float, float, float]:
    """Mean and 95 % t confidence interval (low, high); the interval is NaN for fewer than two."""
    from scipy import stats

    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(values.mean())
    if values.size < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.975, values.size - 1) * values.std(ddof=1) / math.sqrt(values.size))
    return mean, mean - half, mean + half


def summarize(rows: Sequence[dict], policies: Sequence[str], reference: str) -> list[dict]:
    """Per guidance condition, metric and policy: the mean and 95 % CI over operators, and for a
    policy other than ``reference`` its paired comparison with it (the module docstring)."""
    summary = []
    conditions = [c for c in ("WH", "WOH") if any(r["guidance"] == c for r in rows)]
    for condition in conditions:
        by_policy = {
            p: [r for r in rows if r["guidance"] == condition and r["policy"] == p] for p in policies
        }
        for metric in SUMMARY_METRICS:
            for policy in policies:
                chosen = by_policy[policy]
                means = _operator_means(chosen, metric)
                mean, low, high = mean_ci(list(means.values()))
                entry = {
                    "guidance": condition,
                    "metric": metric,
                    "policy": policy,
                    "n_operators": len(means),
                    "n_episodes": sum(1 for r in chosen if not r["error"] and np.isfinite(r[metric])),
                    "mean": mean,
                    "ci_low": low,
                    "ci_high": high,
                }
                if policy != reference:
                    entry.update(_compare(chosen, by_policy[reference], metric))
                summary.append(entry)
    return summary


def _compare(treatment: Sequence[dict], control: Sequence[dict], metric: str) -> dict:
    """The paired comparison of one metric over the episodes both policies have."""

    def finite(rows: Sequence[dict]) -> set[tuple[int, int]]:
        return {
            (r["operator"], r["trial"])
            for r in rows
            if not r["error"]
            and np.isfinite(r[metric])
            and (metric not in FINISHED_ONLY or r["holes_drilled"] >= r["holes_total"])
        }

    both = finite(treatment) & finite(control)
    a, b = _operator_means(treatment, metric, both), _operator_means(control, metric, both)
    operators = sorted(a)
    empty = {
        "reference_mean": math.nan,
        "ratio_of_means": math.nan,
        "change_percent": math.nan,
        "difference": math.nan,
        "difference_ci_low": math.nan,
        "difference_ci_high": math.nan,
        "change_percent_ci_low": math.nan,
        "change_percent_ci_high": math.nan,
        "p_wilcoxon": math.nan,
        "n_pairs": len(operators),
    }
    if not operators:
        return empty
    paired = paired_difference([a[o] for o in operators], [b[o] for o in operators])
    control_mean = paired["control"]
    relative = control_mean != 0.0 and metric not in DIFFERENCE_ONLY
    ratio = paired["treatment"] / control_mean if relative else math.nan

    def percent(value: float) -> float:
        return 100.0 * value / control_mean if relative and math.isfinite(value) else math.nan

    bounds = (percent(paired["ci_low"]), percent(paired["ci_high"]))
    return {
        **empty,
        "reference_mean": control_mean,
        "ratio_of_means": ratio,
        "change_percent": 100.0 * (ratio - 1.0) if math.isfinite(ratio) else math.nan,
        "difference": paired["difference"],
        "difference_ci_low": paired["ci_low"] if len(operators) > 1 else math.nan,
        "difference_ci_high": paired["ci_high"] if len(operators) > 1 else math.nan,
        # Divided by a negative mean (the return), the interval's ends swap.
        "change_percent_ci_low": min(bounds) if len(operators) > 1 else math.nan,
        "change_percent_ci_high": max(bounds) if len(operators) > 1 else math.nan,
        "p_wilcoxon": paired["p_wilcoxon"],
    }


def _number(value: float, digits: int = 4) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:.{digits}g}"


def _interval(low: float, high: float, digits: int = 3) -> str:
    if not (math.isfinite(low) and math.isfinite(high)):
        return "-"
    return f"[{low:.{digits}g}, {high:.{digits}g}]"


def _p(value: float) -> str:
    if not math.isfinite(value):
        return "-"
    return "<0.001" if value < 0.001 else f"{value:.3f}"


def terminations(rows: Sequence[dict], policies: Sequence[str]) -> dict[tuple[str, str], dict[str, int]]:
    """How the episodes of each (guidance, policy) ended: counts by termination."""
    counts: dict[tuple[str, str], dict[str, int]] = {}
    for row in rows:
        key = (row["guidance"], row["policy"])
        counts.setdefault(key, {})
        counts[key][row["termination"]] = counts[key].get(row["termination"], 0) + 1
    return {
        k: dict(sorted(v.items()))
        for k, v in sorted(counts.items(), key=lambda kv: (kv[0][0], policies.index(kv[0][1])))
    }


def markdown(
    summary: Sequence[dict], rows: Sequence[dict], policies: Sequence[str], reference: str, header: str
) -> str:
    """``summary.md``: per condition, the means table, then each policy against the reference."""
    lines = [header, ""]
    # The guard's rows only where a policy ran guarded: for the others they are zeros by design.
    guarded = any(str(row.get("spec", "")).startswith("guarded:") for row in rows)
    metrics = [m for m in SUMMARY_METRICS if guarded or m not in GUARD_METRICS]
    conditions = list(dict.fromkeys(entry["guidance"] for entry in summary))
    ended = terminations(rows, policies)
    for condition in conditions:
        entries = [e for e in summary if e["guidance"] == condition]
        name = "with haptic guidance (WH)" if condition == "WH" else "without haptic guidance (WOH)"
        lines += [
            f"## {name}",
            "",
            "Mean and [95% CI] over operators (each operator's mean over its trials).",
            "",
        ]
        lines.append("| metric | " + " | ".join(policies) + " |")
        lines.append("|---|" + "---|" * len(policies))
        for metric in metrics:
            cells = []
            for policy in policies:
                e = next(x for x in entries if x["metric"] == metric and x["policy"] == policy)
                if math.isfinite(e["mean"]):
                    cells.append(f"{_number(e['mean'])} {_interval(e['ci_low'], e['ci_high'])}")
                else:
                    cells.append("-")
            lines.append(f"| {LABELS.get(metric, metric)} | " + " | ".join(cells) + " |")
        lines += [
            "",
            "Episodes ended: "
            + "; ".join(
                f"{policy}: " + ", ".join(f"{k} {v}" for k, v in ended.get((condition, policy), {}).items())
                for policy in policies
            ),
            "",
        ]
        for policy in policies:
            if policy == reference:
                continue
            lines += [
                f"### {policy} against {reference} ({condition})",
                "",
                f"Paired over operators. ratio = mean({policy}) / mean({reference}); "
                "change % = 100 (ratio - 1); difference = mean paired difference (policy - reference) "
                "with its 95% t CI; CI of change % = that CI / the reference's mean; "
                "p = Wilcoxon signed-rank (scipy), two-sided.",
                "",
                "| metric | ratio of means | change % | CI of change % | difference [95% CI] | p "
                "| operators |",
                "|---|---|---|---|---|---|---|",
            ]
            for metric in metrics:
                e = next(x for x in entries if x["metric"] == metric and x["policy"] == policy)
                change = f"{e['change_percent']:+.1f}%" if math.isfinite(e["change_percent"]) else "-"
                change_ci = (
                    f"[{e['change_percent_ci_low']:+.1f}%, {e['change_percent_ci_high']:+.1f}%]"
                    if math.isfinite(e["change_percent_ci_low"])
                    else "-"
                )
                lines.append(
                    f"| {LABELS.get(metric, metric)} | {_number(e['ratio_of_means'], 3)} | {change} | "
                    f"{change_ci} | "
                    f"{_number(e['difference'], 3)} "
                    f"{_interval(e['difference_ci_low'], e['difference_ci_high'])} | "
                    f"{_p(e['p_wilcoxon'])} | {e['n_pairs']} |"
                )
            lines.append("")
    failures = [r for r in rows if r["error"]]
    if failures:
        lines += [
            f"## Failed episodes ({len(failures)})",
            "",
            "Left out of the statistics (with their pairs):",
            "",
        ]
        lines += [
            f"- {r['policy']} {r['guidance']} operator {r['operator']} trial {r['trial']}: {r['error']}"
            for r in failures
        ]
        lines.append("")
    return "\n".join(lines)
