"""Which schedule a study names: the cheapest of its feasible trials that completes without a stop
for hundreds of validation people in the study's condition.

The training operators judge effort; they cannot judge safety: the first study's best passed its
constraints on eight people at 99 % of its speed margin and stopped a person of the population on
the limit. So the study re-scores its best ``candidates`` (cheapest first) with
``agents.evaluation.safety`` on ``safety_people`` validation people, and names the first that has
no stop; if none has, it names none. A law in which faster motion lowers the damping (the free
speed gain) is allowed in the space for this reason only: it is accepted when this check passes.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import optuna
from optuna.trial import FrozenTrial

from agents.evaluation.safety import SAFETY_PEOPLE, SAFETY_SEED_START, SafetyResult, check_safety
from agents.evaluation.sources import resolve_policies
from agents.policies.tuned import ScheduleParameters, save_schedule
from tuning.objective import PaperReference

CANDIDATES = 3
"""Feasible trials, cheapest first, that the study checks before it gives up."""


@dataclass(frozen=True)
class Candidate:
    """A trial checked for safety, and what the check found in its condition."""

    trial: FrozenTrial
    schedule_file: Path
    result: SafetyResult | None
    """None when the check was not asked for (``safety_people`` 0)."""

    @property
    def safe(self) -> bool:
        return self.result is not None and self.result.safe


def people_of(args: argparse.Namespace) -> int:
    """The study's ``--safety-people`` (a study of before the flag: the default)."""
    return getattr(args, "safety_people", SAFETY_PEOPLE)


def condition_of(args: argparse.Namespace) -> str:
    return "WH" if args.guidance else "WOH"


def save_trial(trial: FrozenTrial, path: Path, args: argparse.Namespace, reference: PaperReference) -> Path:
    """The trial's schedule as a file, with where it came from."""
    return save_schedule(
        path,
        ScheduleParameters.from_dict(trial.user_attrs["schedule"]),
        study=args.study_name,
        trial=trial.number,
        condition=condition_of(args),
        training_values=list(trial.values),
        training_constraints=dict(trial.constraints),
        paper_on_training=reference.to_dict(),
    )


def choose_safe(
    study: optuna.Study, ranked: list[FrozenTrial], args: argparse.Namespace, reference: PaperReference
) -> tuple[Candidate | None, list[Candidate]]:
    """Check ``ranked`` (cheapest first) until one is safe; that one (or None) and every one checked.
    With ``safety_people`` 0 the cheapest is named unchecked."""
    people = people_of(args)
    out: Path = args.out
    checked: list[Candidate] = []
    for trial in ranked[: getattr(args, "candidates", CANDIDATES)]:
        path = save_trial(trial, out / "candidates" / f"trial{trial.number:04d}.json", args, reference)
        if people <= 0:
            return Candidate(trial, path, None), [Candidate(trial, path, None)]
        (source,) = resolve_policies([f"trial{trial.number}=tuned:{path}"])
        condition = condition_of(args)
        result = check_safety(source, out / "safety", (condition,), people=people, jobs=args.n_jobs)[
            condition
        ]
        print(result.text())
        checked.append(Candidate(trial, path, result))
        study.set_user_attr(f"safety_trial{trial.number}", result.to_dict())
        if result.safe:
            return checked[-1], checked
    return None, checked


def safety_lines(checked: list[Candidate], people: int) -> list[str]:
    """The summary's section on the check."""
    if not checked or checked[0].result is None:
        return ["## Safety across the population", "", "Not checked (`--safety-people 0`).", ""]
    lines = [
        "## Safety across the population",
        "",
        f"Each candidate, cheapest on the training operators first, on {people} validation people "
        f"(seeds from {SAFETY_SEED_START:,}), one episode each; named only with no stop of any kind. "
        "The bound is the stop rate's one-sided 95 % upper bound (Clopper-Pearson).",
        "",
        "| trial | training E_tot [J] | people played | stops | unfinished | stop rate bound | verdict |",
        "|---|---|---|---|---|---|---|",
    ]
    for candidate in checked:
        result = candidate.result
        assert result is not None
        stops = f"{result.stops} ({result.how_stopped})" if result.stops else "0"
        verdict = "safe" if result.safe else "rejected"
        lines.append(
            f"| {candidate.trial.number} | {candidate.trial.values[0]:.2f} | {result.ran} of {result.people} "
            f"| {stops} | {result.unfinished} | < {100 * result.bound:.1f} % | {verdict} |"
        )
    return [*lines, ""]
