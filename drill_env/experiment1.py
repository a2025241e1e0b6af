"""The paper's Experiment I in simulation: haptic guidance (WH) versus none (WOH).

    python -m drill_env.experiment1 [--operators 10] [--trials 2] [--out results/experiment1]

Simulated operators drawn from the held-out part of the population (``--first-seed``), each doing
``--trials`` sessions per condition (three holes, the paper's Table II), conditions alternating.
Written to ``--out``:

* ``trials/*.json``: one file per session as it finishes; a rerun skips those already there (a
  crashed or stopped run resumes where it stopped);
* ``trials.csv``: every session's metrics; ``summary.csv``: per metric, the mean and 95 % CI of
  each condition over operators, the mean percent difference, and the repeated-measures ANOVA
  (``statsmodels.stats.anova.AnovaRM``, condition within operator, trials averaged);
* ``per_target.csv``: the alignment errors at drill start per condition and target (the paper's
  eps_phi^avg and eps_theta^avg average the three targets; at phi = 5 degrees a small sideways
  tilt is a large azimuth error, so the average is worth seeing apart), and the range of the
  per-operator averages (the paper reports its errors without guidance "between 3 and 16 degrees");
* ``metrics.png`` (as the paper's Fig. 7) and ``percent_difference.png`` (Fig. 8);
* ``table.md``: the table beside the paper's numbers, then the per-target errors;
* ``command.txt``, ``args.yml`` and ``run.yml``: the command, its resolved arguments, the
  version and the commit (``drill_env.runinfo``).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
from tqdm import tqdm

from drill_env.errors import BadValueError
from drill_env.experiment1_report import (
    CONDITIONS,
    METRICS,
    PAPER_PERCENT,
    per_target_table,
    plots,
    stops_line,
    table,
)
from drill_env.human import DEFAULT_OPERATOR_MODEL, HELD_OUT_SEED_START, OPERATOR_MODELS, sample_operator
from drill_env.runinfo import write_run_info
from drill_env.session import DrillingTask


def run_session(
    operator_seed: int, condition: str, trial: int, workpiece: str, model: str = DEFAULT_OPERATOR_MODEL
) -> dict:
    """One session: the operator of ``operator_seed`` (the person ``model``, ``drill_env.human``)
    drills the three targets."""
    task = DrillingTask(
        operator=sample_operator(operator_seed, model),
        workpiece=workpiece,
        guidance=condition == "WH",
        seed=None,
    )
    task.reset(seed=operator_seed * 100 + trial * 2 + (condition == "WOH"))
    result = task.run()
    metrics = {k: v for k, v in result["metrics"].items() if not isinstance(v, dict)}
    return {
        "operator": operator_seed,
        "operator_model": model,
        "condition": condition,
        "trial": trial,
        "metrics": metrics,
        "effort_by_phase": result["metrics"]["effort_by_phase"],
        "holes": [
            {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in hole.items()}
            for hole in result["holes"]
        ],
    }


def _session_path(folder: Path, operator: int, condition: str, trial: int) -> Path:
    return folder / f"operator{operator}_{condition}_trial{trial}.json"


def run_sessions(
    seeds: list[int],
    trials: int,
    workpiece: str,
    folder: Path,
    jobs: int,
    model: str = DEFAULT_OPERATOR_MODEL,
) -> list[dict]:
    """All sessions, resuming from the files already in ``folder`` (which must hold sessions of
    the same person ``model``)."""
    folder.mkdir(parents=True, exist_ok=True)
    plan = [
        (seed, condition, trial)
        for seed in seeds
        for trial in range(trials)
        for condition in (CONDITIONS if trial % 2 == 0 else CONDITIONS[::-1])
    ]
    todo = [p for p in plan if _load_session(_session_path(folder, *p), model) is None]
    failures = []
    with tqdm(total=len(plan), initial=len(plan) - len(todo), desc="sessions", unit="session") as bar:
        if jobs > 1 and todo:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                futures = {pool.submit(run_session, *p, workpiece, model): p for p in todo}
                for future in as_completed(futures):
                    _store(folder, futures[future], future, failures)
                    bar.update()
        else:
            for p in todo:
                _store(folder, p, None, failures, workpiece, model)
                bar.update()
    if failures:
        raise RuntimeError(f"{len(failures)} sessions failed (the others are saved): {failures[:3]}")
    return [_load_session(_session_path(folder, *p), model) for p in plan]


def _load_session(path: Path, model: str) -> dict | None:
    """A finished session's record, or None if it is not there or unreadable (then it is run
    again; the file is written atomically, so a crash leaves no half file, but a hand can). A
    session of another person ``model`` is refused: the folder belongs to another run."""
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        tqdm.write(f"session file {path} is unreadable ({error}); running that session again")
        return None
    if not isinstance(record, dict) or "metrics" not in record:
        tqdm.write(f"session file {path} holds no metrics; running that session again")
        return None
    if record.get("operator_model", "fixed") != model:
        raise BadValueError(
            f"session file {path} was made with operator model {record.get('operator_model', 'fixed')!r}, "
            f"not {model!r}: give another --out"
        )
    return record


def _store(
    folder: Path,
    plan: tuple[int, str, int],
    future,
    failures: list,
    workpiece: str = "",
    model: str = DEFAULT_OPERATOR_MODEL,
) -> None:
    try:
        record = future.result() if future is not None else run_session(*plan, workpiece, model)
    except Exception as error:
        failures.append((plan, repr(error)))
        return
    path = _session_path(folder, *plan)
    temporary = path.with_suffix(".tmp")
    temporary.write_text(json.dumps(record, indent=1, default=float))
    temporary.replace(path)


def summarize(records: list[dict]) -> list[dict]:
    """Per metric: condition means and 95 % CIs over operators, percent difference, ANOVA; over
    the operators whose every session finished (all holes) in both conditions. A session cut
    short by a safety stop spends less time and effort, and compared would look like a saving of
    the other condition's (a stop at 7 s against a 48 s session is +560 %): the stops are counted
    apart (:func:`~drill_env.experiment1_report.stops_line`)."""
    import pandas as pd
    from scipy import stats
    from statsmodels.stats.anova import AnovaRM

    rows = [
        {"operator": r["operator"], "condition": r["condition"], "trial": r["trial"], **r["metrics"]}
        for r in records
    ]
    frame = pd.DataFrame(rows)
    finished = frame.groupby("operator")["completed"].transform("all").astype(bool)
    frame = frame[finished]
    if frame.empty:
        raise BadValueError("no operator finished every session in both conditions: nothing to compare")
    per_operator = frame.groupby(["operator", "condition"])[METRICS].mean().reset_index()
    summary = []
    for metric in METRICS:
        entry: dict[str, float | str] = {"metric": metric}
        for condition in CONDITIONS:
            values = per_operator.loc[per_operator.condition == condition, metric].to_numpy(float)
            mean = float(np.mean(values))
            half = (
                float(stats.t.ppf(0.975, len(values) - 1) * stats.sem(values)) if len(values) > 1 else np.nan
            )
            entry[f"{condition}_mean"] = mean
            entry[f"{condition}_ci95"] = half
        wide = per_operator.pivot(index="operator", columns="condition", values=metric)
        # Per operator, relative to their own WOH; undefined where that is zero.
        percent = 100.0 * (wide["WH"] - wide["WOH"]) / wide["WOH"].where(wide["WOH"] != 0.0)
        entry["percent_difference_mean"] = float(percent.mean())
        entry["percent_difference_sd"] = float(percent.std(ddof=1)) if percent.count() > 1 else np.nan
        entry["operators_compared"] = int(percent.count())
        entry["paper_percent_difference"] = PAPER_PERCENT.get(metric, np.nan)
        try:
            anova = AnovaRM(
                frame[["operator", "condition", metric]].dropna(),
                depvar=metric,
                subject="operator",
                within=["condition"],
                aggregate_func="mean",
            ).fit()
            entry["F"] = float(anova.anova_table["F Value"].iloc[0])
            entry["p"] = float(anova.anova_table["Pr > F"].iloc[0])
        except ValueError:
            entry["F"], entry["p"] = np.nan, np.nan
        summary.append(entry)
    return summary


ALIGNMENT = ("eps_phi", "eps_theta", "axis_error")
"""Per-hole alignment errors [deg] (``drill_env.records.HoleRecord``), absolute values averaged."""


def _mean_ci(values: np.ndarray) -> tuple[float, float]:
    """Mean and 95 % CI half-width (t) of ``values``, NaNs left out."""
    from scipy import stats

    values = values[np.isfinite(values)]
    if len(values) == 0:
        return np.nan, np.nan
    half = float(stats.t.ppf(0.975, len(values) - 1) * stats.sem(values)) if len(values) > 1 else np.nan
    return float(np.mean(values)), half


def per_target(records: list[dict]) -> list[dict]:
    """Alignment errors at drill start per condition and target: per operator, the mean absolute
    error of its drilled holes at that target; then the mean and 95 % CI over operators and the
    range of the operators' means. A row with target ``"all"`` is the paper's average over the
    targets (as ``eps_phi_avg``, ``eps_theta_avg``)."""
    rows = []
    n_targets = max(len(r["holes"]) for r in records)
    for condition in CONDITIONS:
        chosen = [r for r in records if r["condition"] == condition]
        operators = sorted({r["operator"] for r in chosen})
        for target in [*range(n_targets), "all"]:
            entry: dict[str, float | int | str] = {"condition": condition, "target": target}
            if target != "all":
                hole = next(r["holes"][target] for r in chosen if len(r["holes"]) > target)
                entry["phi"], entry["theta"] = hole["phi"], hole["theta"]
            else:
                entry["phi"] = entry["theta"] = np.nan
            entry["holes"] = 0
            for name in ALIGNMENT:
                by_operator = []
                for operator in operators:
                    values = [
                        abs(hole[name])
                        for r in chosen
                        if r["operator"] == operator
                        for i, hole in enumerate(r["holes"])
                        if (target == "all" or i == target)
                        and hole.get("complete", True)
                        and np.isfinite(hole[name])
                    ]
                    if name == ALIGNMENT[0]:
                        entry["holes"] += len(values)
                    by_operator.append(np.mean(values) if values else np.nan)
                by_operator = np.array(by_operator, dtype=float)
                entry[f"{name}_mean"], entry[f"{name}_ci95"] = _mean_ci(by_operator)
                finite = by_operator[np.isfinite(by_operator)]
                entry[f"{name}_operator_min"] = float(finite.min()) if len(finite) else np.nan
                entry[f"{name}_operator_max"] = float(finite.max()) if len(finite) else np.nan
            rows.append(entry)
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--operators", type=int, default=10, help="simulated operators (paper: 3)")
    parser.add_argument("--trials", type=int, default=2, help="sessions per condition per operator")
    parser.add_argument(
        "--first-seed",
        type=int,
        default=HELD_OUT_SEED_START,
        help="population seed of the first operator (default: the held-out range)",
    )
    parser.add_argument("--workpiece", default="cylinder", choices=["cylinder", "saddle"])
    parser.add_argument(
        "--operator-model",
        default=DEFAULT_OPERATOR_MODEL,
        choices=OPERATOR_MODELS,
        help="the simulated person (docs/human.md)",
    )
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--out", type=Path, default=Path("results/experiment1"))
    args = parser.parse_args(argv)
    if args.operators < 2 or args.trials < 1 or args.jobs < 1:
        parser.error("need --operators >= 2, --trials >= 1, --jobs >= 1")
    seeds = list(range(args.first_seed, args.first_seed + args.operators))
    records = run_sessions(
        seeds, args.trials, args.workpiece, args.out / "trials", args.jobs, args.operator_model
    )
    with open(args.out / "trials.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=["operator", "condition", "trial", *records[0]["metrics"]])
        writer.writeheader()
        for r in records:
            writer.writerow(
                {"operator": r["operator"], "condition": r["condition"], "trial": r["trial"], **r["metrics"]}
            )
    summary = summarize(records)
    with open(args.out / "summary.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(summary[0]))
        writer.writeheader()
        writer.writerows(summary)
    targets = per_target(records)
    with open(args.out / "per_target.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(targets[0]))
        writer.writeheader()
        writer.writerows(targets)
    plots(summary, args.out)
    text = (
        table(summary, args.operators, args.trials) + stops_line(records) + "\n" + per_target_table(targets)
    )
    (args.out / "table.md").write_text(text)
    write_run_info(args.out, "drill_env.experiment1", args, sys.argv[1:] if argv is None else argv)
    print(text)


if __name__ == "__main__":
    main()
