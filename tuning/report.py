"""What a study leaves in its run folder: the schedules, the trials, the plots, the safety check
across the population that names a schedule, and the validation check that says whether it is
worth using on people it was not tuned on.

``python -m tuning.study`` writes it when its trials are done; ``python -m tuning.report --out DIR``
writes it again from the study alone (after a study spread over several machines, or with another
``--held-out`` count), without running a trial.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import warnings
from functools import partial
from pathlib import Path

import numpy as np
import optuna
import yaml
from optuna.trial import FrozenTrial, TrialState

from agents.evaluation.episodes import held_out_episodes, paired_difference, run_episodes
from agents.policies.paper import PaperSchedule
from agents.policies.tuned import ScheduleParameters, TunedSchedule
from tuning.objective import CONSTRAINTS, OBJECTIVES, PaperReference
from tuning.pareto import write_front
from tuning.selection import choose_safe, people_of, safety_lines, save_trial
from tuning.stored_study import load_study

SUMMARY_METRICS = (
    ("E_tot", "J"),
    ("E_F", "J"),
    ("E_tau", "J"),
    ("t_tot", "s"),
    ("instability", "N^2"),
    ("peak_oscillation_power", "N^2"),
    ("peak_force", "N"),
    ("muscle_activation_proxy", "-"),
    ("holes_drilled", "-"),
    ("stopped", "-"),
)
MAX_PARETO_CHECKED = 5
"""At most this many Pareto schedules (the cheapest in effort) are re-scored on validation people."""


def _feasible(trial: FrozenTrial) -> bool:
    return trial.state == TrialState.COMPLETE and all(v <= 0.0 for v in trial.constraints.values())


def chosen_trials(study: optuna.Study) -> list[FrozenTrial]:
    """The best feasible trial (one objective) or the feasible Pareto front (several)."""
    try:
        if len(study.directions) == 1:
            return [study.best_trial]
        return sorted(study.best_trials, key=lambda t: t.values[0])
    except ValueError:
        return []


def write_trials_csv(study: optuna.Study, path: Path) -> None:
    """One row per trial: number, state, parameters, objectives, constraints."""
    trials = study.get_trials(deepcopy=False)
    params = sorted({name for t in trials for name in t.params})
    names = OBJECTIVES["pareto"] if len(study.directions) > 1 else OBJECTIVES["effort"]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            [
                "number",
                "state",
                "paper",
                *names,
                *CONSTRAINTS,
                "feasible",
                "episodes_run",
                "duration_s",
                *params,
            ]
        )
        for t in trials:
            values = list(t.values) if t.values is not None else [""] * len(names)
            duration = t.duration.total_seconds() if t.duration is not None else ""
            writer.writerow(
                [
                    t.number,
                    t.state.name,
                    bool(t.user_attrs.get("paper", False)),
                    *values,
                    *[t.constraints.get(c, "") for c in CONSTRAINTS],
                    _feasible(t),
                    len(t.user_attrs.get("episodes", [])),
                    duration,
                    *[t.params.get(p, "") for p in params],
                ]
            )


def _paper_trial(study: optuna.Study) -> FrozenTrial | None:
    for t in study.get_trials(deepcopy=False):
        if t.user_attrs.get("paper") and t.state == TrialState.COMPLETE:
            return t
    return None


def plot_study(study: optuna.Study, out: Path, reference: PaperReference) -> None:
    """history.png and importances.png (Optuna's matplotlib plots); the front is ``tuning.pareto``'s."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from optuna.visualization import matplotlib as optuna_plots

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        completed = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.COMPLETE]
        if completed:
            target = (lambda t: t.values[0]) if len(study.directions) > 1 else None
            axes = optuna_plots.plot_optimization_history(study, target=target, target_name="mean E_tot [J]")
            axes.figure.set_size_inches(8, 4.5)
            axes.figure.tight_layout()
            axes.figure.savefig(out / "history.png", dpi=120)
            plt.close(axes.figure)
        if len(completed) >= 3:
            try:
                axes = optuna_plots.plot_param_importances(study, target=target, target_name="mean E_tot")
                axes.figure.set_size_inches(8, max(4.0, 0.3 * len(completed[0].params)))
                axes.figure.tight_layout()
                axes.figure.savefig(out / "importances.png", dpi=120)
                plt.close(axes.figure)
            except (RuntimeError, ValueError):
                pass  # too few distinct trials for an importance estimate


def held_out_check(
    parameters: ScheduleParameters, n_operators: int, guidance: bool, jobs: int, label: str
) -> tuple[list[dict], list[dict]]:
    """The schedule and the paper's on the same validation operators (from 1 000 000) and seeds
    (two episodes each)."""
    episodes = held_out_episodes(n_operators, episodes_per_operator=2)
    tuned_kwargs = {"guidance": guidance, **TunedSchedule(parameters).env_kwargs}
    tuned = run_episodes(
        partial(TunedSchedule, parameters), episodes, tuned_kwargs, jobs=jobs, progress=label
    )
    paper = run_episodes(
        PaperSchedule, episodes, {"guidance": guidance}, jobs=jobs, progress="paper, held out"
    )
    return tuned, paper


def comparison_rows(tuned: list[dict], paper: list[dict]) -> list[dict]:
    rows = []
    for metric, unit in SUMMARY_METRICS:
        a = [r[metric] for r in tuned]
        b = [r[metric] for r in paper]
        rows.append({"metric": metric, "unit": unit, **paired_difference(a, b)})
    return rows


def _table(rows: list[dict], name: str) -> str:
    lines = [
        f"| metric | paper | {name} | difference (95% CI) | change | Wilcoxon p |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['metric']} [{r['unit']}] | {r['control']:.3f} | {r['treatment']:.3f} | "
            f"{r['difference']:+.3f} ({r['ci_low']:+.3f}, {r['ci_high']:+.3f}) | {_percent(r['percent'])} | "
            f"{_p(r['p_wilcoxon'])} |"
        )
    return "\n".join(lines)


def _percent(value: float) -> str:
    return "n/a" if not np.isfinite(value) else f"{value:+.1f}%"


def _p(value: float) -> str:
    return "n/a (no difference)" if not np.isfinite(value) else f"{value:.2g}"


def _training_row(trial: FrozenTrial, reference: PaperReference) -> str:
    episodes = trial.user_attrs.get("episodes", [])
    e_tot = float(np.mean([e["E_tot"] for e in episodes]))
    t_tot = float(np.mean([e["t_tot"] for e in episodes]))
    instability = float(np.mean([e["instability"] for e in episodes]))
    return (
        f"| trial {trial.number} | {e_tot:.2f} ({100 * (e_tot / reference.E_tot - 1):+.1f}%) | "
        f"{instability:.3f} | {t_tot:.2f} ({100 * (t_tot / reference.t_tot - 1):+.1f}%) |"
    )


def _front_lines(front: list[dict], reference: PaperReference) -> list[str]:
    lines = [
        "## The front of effort, instability and time (training operators, `pareto.png`)",
        "",
        "| schedule | mean E_tot [J] | mean instability [N^2] | mean t_tot [s] |",
        "|---|---|---|---|",
        f"| paper (a point) | {reference.E_tot:.2f} | {reference.instability:.3f} | {reference.t_tot:.2f} |",
    ]
    for row in front:
        name = "paper (on the front)" if row["paper"] else f"trial {row['trial']}"
        lines.append(f"| {name} | {row['E_tot']:.2f} | {row['instability']:.3f} | {row['t_tot']:.2f} |")
    return [*lines, ""]


def write_report(study: optuna.Study, args: argparse.Namespace, reference: PaperReference) -> None:
    """Every output of the run folder (see ``tuning.study``'s docstring)."""
    out: Path = args.out
    write_trials_csv(study, out / "trials.csv")
    plot_study(study, out, reference)
    front = write_front(study, out, reference, args.operators)
    chosen = chosen_trials(study)
    states = {s.name: sum(t.state == s for t in study.get_trials(deepcopy=False)) for s in TrialState}
    command = (out / "command.txt").read_text().strip()
    lines = [
        f"# Tuning study `{args.study_name}`",
        "",
        f"Made by `{command}`.",
        "",
        f"Trials: {', '.join(f'{n} {k.lower()}' for k, n in states.items() if n)}. Objective(s): "
        f"{', '.join(OBJECTIVES[args.objectives])}; {args.operators} training operators a trial, "
        f"guidance {'on' if args.guidance else 'off'}, search space `{args.space}`, "
        f"sampler `{args.sampler}`, pruner `{args.pruner}`.",
        "",
    ]
    if not chosen:
        lines += ["No feasible trial yet: every schedule tried stopped, left a hole, or was less stable."]
        (out / "summary.md").write_text("\n".join(lines) + "\n")
        return
    if len(study.directions) > 1:
        for trial in chosen:
            save_trial(trial, out / "pareto" / f"trial{trial.number:04d}.json", args, reference)
    ranked = sorted((t for t in study.get_trials(deepcopy=False) if _feasible(t)), key=lambda t: t.values[0])
    named, checked = choose_safe(study, ranked if len(study.directions) == 1 else chosen, args, reference)
    safety = safety_lines(checked, people_of(args))
    if named is None:
        (out / "best_schedule.json").unlink(missing_ok=True)
        lines += [*safety, "No candidate completed the safety check: the study names no schedule."]
        (out / "summary.md").write_text("\n".join(lines) + "\n")
        return
    save_trial(named.trial, out / "best_schedule.json", args, reference)
    # One objective: the named trial alone; a front: the named one first, then the rest of it.
    others = [t for t in chosen if t.number != named.trial.number] if len(study.directions) > 1 else []
    chosen = [named.trial, *others]
    lines += [
        "## On the training operators",
        "",
        "| schedule | mean E_tot [J] | mean instability [N^2] | mean t_tot [s] |",
        "|---|---|---|---|",
        f"| paper | {reference.E_tot:.2f} | {reference.instability:.3f} | {reference.t_tot:.2f} |",
        *[_training_row(t, reference) for t in chosen],
        "",
        *safety,
        *_front_lines(front, reference),
    ]
    if args.held_out > 0:
        checked = chosen[:MAX_PARETO_CHECKED]
        held_rows: list[dict] = []
        for trial in checked:
            parameters = ScheduleParameters.from_dict(trial.user_attrs["schedule"])
            for guidance in (args.guidance, not args.guidance):
                tuned, paper = held_out_check(
                    parameters, args.held_out, guidance, args.n_jobs, f"trial {trial.number}, held out"
                )
                condition = "WH" if guidance else "WOH"
                rows = comparison_rows(tuned, paper)
                tuned_as = "as tuned" if guidance == args.guidance else "other condition"
                lines += [
                    f"## Trial {trial.number} on {args.held_out} validation operators (from 1 000 000), "
                    f"two episodes each, {condition} ({tuned_as})",
                    "",
                    _table(rows, f"trial {trial.number}"),
                    "",
                ]
                for record_set, policy in ((tuned, f"trial{trial.number}"), (paper, "paper")):
                    for r in record_set:
                        held_rows.append({"policy": policy, "condition": condition, **r})
        with (out / "held_out.csv").open("w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(held_rows[0]))
            writer.writeheader()
            writer.writerows(held_rows)
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    (out / "best_trial.json").write_text(
        json.dumps(
            {"number": chosen[0].number, "values": chosen[0].values, "params": chosen[0].params}, indent=2
        )
        + "\n"
    )


def main(argv: list[str] | None = None) -> int:
    """``python -m tuning.report --out DIR [--held-out N] [--n-jobs J]``."""
    parser = argparse.ArgumentParser(prog="python -m tuning.report", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="the study's run folder")
    parser.add_argument(
        "--held-out", type=int, default=None, help="held-out operators (default: the study's)"
    )
    parser.add_argument("--n-jobs", type=int, default=None, help="processes for the checks")
    parser.add_argument(
        "--safety-people", type=int, default=None, help="people of the safety check (default: the study's)"
    )
    options = parser.parse_args(argv)
    recorded = options.out / "args.yml"
    if not recorded.is_file():
        parser.error(f"{recorded} not found: --out must be a folder written by python -m tuning.study")
    try:
        values = yaml.safe_load(recorded.read_text())
    except yaml.YAMLError as error:
        parser.error(f"{recorded} is not valid YAML: {error}")
    args = argparse.Namespace(**values)
    args.out = options.out
    for name, low in (("held_out", 0), ("n_jobs", 1), ("safety_people", 0)):
        value = getattr(options, name)
        if value is not None:
            if value < low:
                parser.error(f"--{name.replace('_', '-')} must be at least {low}")
            setattr(args, name, value)
    study = load_study(args, sampler_seed=args.seed)
    stored = study.user_attrs.get("paper_reference")
    if stored is None:
        print(f"python -m tuning.report: error: the study in {args.out} has no trials yet", file=sys.stderr)
        return 2
    write_report(study, args, PaperReference(**stored))
    print(f"report written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
