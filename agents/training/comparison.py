"""A learned policy judged on held-out people beside the paper's schedule (and any other policy).

    python -m agents.held_out --policy ppo:results/learned/best/best_model.zip
                              [--compare tuned:results/tuned/best_schedule.json ...] [--operators 20]
                              [--env-kwargs key=value ...] [--jobs 2] [--out results/learned]

(``python -m agents.train --held-out N`` runs the same at the end of training.)

Every policy runs the same held-out episodes (operators from ``HELD_OUT_SEED_START`` on, two
episodes each, the same episode seeds), each in the env it needs (its ``env_kwargs``, e.g.
``control_mass``). The paired unit is the operator: each operator's mean over its episodes, so
that the confidence interval counts people, not the episodes of one person twice.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from agents.evaluation.episodes import held_out_episodes, paired_difference, run_episodes
from agents.policies.loading import load_policy

COMPARED = ("E_tot", "t_tot", "instability")
"""The metrics paired against the paper's schedule in the table."""


@dataclass(frozen=True)
class PolicyFactory:
    """``load_policy(spec, **options)`` in a worker process (picklable)."""

    spec: str
    options: dict = field(default_factory=dict)

    def __call__(self):
        return load_policy(self.spec, **self.options)


def policy_env_kwargs(spec: str, common: dict) -> tuple[PolicyFactory, dict]:
    """The factory for ``spec`` and the env keywords it runs in: ``common`` (guidance, policy_hz,
    ...) with what the policy itself needs (``control_mass`` only if it sets the mass: the shape
    of its action). The paper's schedule runs in the paper's env, its ramps at the env's rate."""
    shared = {key: value for key, value in common.items() if key != "control_mass"}
    if spec == "baseline":
        return PolicyFactory("baseline", {"policy_hz": common.get("policy_hz", 10.0)}), shared
    policy = load_policy(spec)
    return PolicyFactory(spec), {**shared, **getattr(policy, "env_kwargs", {})}


def compare_on_held_out(
    specs: dict[str, str],
    common_env_kwargs: dict,
    n_operators: int,
    out: Path,
    jobs: int = 1,
    command: str = "",
) -> str:
    """Run every policy of ``specs`` (name -> load_policy spec; "paper" is added) on
    ``n_operators`` held-out operators, two episodes each; write ``held_out.csv`` (one row per
    policy and episode) and ``held_out.md`` in ``out``; return the table's text."""
    specs = {"paper": "baseline", **specs}
    episodes = held_out_episodes(n_operators, episodes_per_operator=2)
    records: dict[str, list[dict]] = {}
    for name, spec in specs.items():
        factory, env_kwargs = policy_env_kwargs(spec, common_env_kwargs)
        records[name] = run_episodes(factory, episodes, env_kwargs, jobs=jobs, progress=f"held out: {name}")
    with open(out / "held_out.csv", "w", newline="") as handle:
        fieldnames = ["policy", *records["paper"][0].keys()]
        writer = csv.DictWriter(handle, fieldnames=fieldnames)
        writer.writeheader()
        for name, rows in records.items():
            for row in rows:
                writer.writerow({"policy": name, **row})
    text = held_out_table(records, n_operators)
    if command:
        text = f"`{command}`\n\n{text}"
    (out / "held_out.md").write_text(text)
    return text


def per_operator(rows: list[dict], metric: str) -> np.ndarray:
    """Each operator's mean of ``metric`` over its episodes, in operator order."""
    operators = sorted({row["operator"] for row in rows})
    return np.array([np.mean([r[metric] for r in rows if r["operator"] == op]) for op in operators])


def held_out_table(records: dict[str, list[dict]], n_operators: int) -> str:
    """The markdown table: each policy's means, holes and stops, and its paired difference from
    the paper's schedule (mean, 95 % CI, percent, Wilcoxon p) for each compared metric."""
    lines = [
        f"Held-out operators: {n_operators} (seeds from 1 000 000), two episodes each; paired by operator "
        "(each operator's mean), against the paper's schedule on the same people and episode seeds.",
        "",
        "| policy | E_tot [J] | t_tot [s] | instability [N^2] | holes drilled | safety stops | "
        "E_tot vs paper (95 % CI) | t_tot vs paper | instability minus paper [N^2] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    paper = records["paper"]
    for name, rows in records.items():
        holes = sum(r["holes_drilled"] for r in rows)
        total = sum(r["holes_total"] for r in rows)
        stops = int(sum(r["stopped"] for r in rows))
        means = [float(np.mean([r[m] for r in rows])) for m in COMPARED]
        if name == "paper":
            versus = ["", "", ""]
        else:
            versus = []
            for metric in COMPARED:
                d = paired_difference(per_operator(rows, metric), per_operator(paper, metric))
                if metric == "E_tot":
                    versus.append(
                        f"{d['percent']:+.1f} % ({d['ci_low']:+.2f} to {d['ci_high']:+.2f} J, "
                        f"p = {d['p_wilcoxon']:.3g})"
                    )
                elif metric != "instability" and np.isfinite(d["percent"]):
                    versus.append(f"{d['percent']:+.1f} % ({d['ci_low']:+.3g} to {d['ci_high']:+.3g})")
                else:  # the difference itself: a percent of a mean near zero says nothing
                    versus.append(f"{d['difference']:+.3g} ({d['ci_low']:+.3g} to {d['ci_high']:+.3g})")
        lines.append(
            f"| {name} | {means[0]:.2f} | {means[1]:.1f} | {means[2]:.3g} | {holes:.0f}/{total:.0f} "
            f"| {stops} | " + " | ".join(versus) + " |"
        )
    return "\n".join(lines) + "\n"
