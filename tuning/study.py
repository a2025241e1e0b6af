"""Tune the damping schedule with Optuna on training operators; judge it on held-out ones.

    python -m tuning.study [--n-trials 100] [--sampler tpe] [--pruner median] [--n-jobs 2]
                           [--operators 8] [--objectives effort] [--space full] [--out DIR]
                           [--storage URL] [--study-name NAME] [--held-out 20]

Every trial plays a schedule of the family (``agents.policies.tuned``) on the same ``--operators``
training operators and episode seeds (``tuning.objective``); the paper's schedule is the first
trial, scored like the others. ``--n-jobs`` worker processes share the study's storage
(``agents.optuna_backend``: a journal file in ``--out`` by default; any Optuna URL, e.g. PostgreSQL, for
several machines). Running the same command again adds ``--n-trials`` trials to the same study;
the trials of a killed worker are failed and run again.

When the trials are done, the ``--candidates`` cheapest feasible trials are played, cheapest first,
by ``--safety-people`` validation people (``tuning.selection``): the first with no stop is named
``best_schedule.json``; none, if none passes. The named schedule (``effort``) or each Pareto
schedule (``pareto``) is then re-scored on ``--held-out`` validation operators (seeds from
1 000 000), two episodes each, paired with the paper's schedule on the same operators and seeds.
Written to ``--out``: ``best_schedule.json`` (and ``pareto/*.json``, ``candidates/*.json``,
``safety/``), ``trials.csv``, ``history.png``, ``importances.png``, ``pareto.png`` and
``pareto_front.csv`` (effort, instability and time, the paper a point; ``tuning.pareto``),
``held_out.csv``, ``summary.md``, ``study.yml`` and the run's ``command.txt``/``args.yml``/``run.yml``.

Same ``--seed``, same study with ``--n-jobs 1``; with several workers the order in which trials
finish, and so what the sampler learns from, depends on timing.
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
import time
from pathlib import Path

import optuna
import yaml

import drill_env
from agents.evaluation.episodes import run_episodes, training_episodes
from agents.evaluation.safety import SAFETY_PEOPLE
from agents.optuna_backend import PRUNERS, SAMPLERS, StorageError, describe, recover_dead_trials
from agents.policies.paper import PaperSchedule
from agents.policies.tuned import load_schedule
from drill_env.errors import BadValueError
from drill_env.runinfo import write_run_info
from tuning.objective import OBJECTIVES, Objective, PaperReference
from tuning.report import write_report
from tuning.space import CONTACT_SPACES, SPACES, holds_paper, paper_point, schedule_point
from tuning.stored_study import load_study, open_study

DEFAULT_STUDY = "drill-schedule"
IDENTITY = (
    "study_name",
    "storage",
    "space",
    "guidance",
    "objectives",
    "operators",
    "seed",
    "max_time_increase",
)
"""What a run folder's ``study.yml`` pins: a rerun must name the same study, scored the same way."""


class UsageError(Exception):
    """A bad flag or an unusable folder or storage: reported in one line, exit code 2."""


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m tuning.study", description=__doc__.split("\n\n")[0])
    parser.add_argument("--n-trials", type=int, default=100, help="trials to add in this run (all workers)")
    parser.add_argument("--sampler", default="tpe", help=f"one of {', '.join(SAMPLERS)}")
    parser.add_argument("--pruner", default="median", help=f"one of {', '.join(PRUNERS)} (effort only)")
    parser.add_argument(
        "--storage", default=None, help="Optuna storage URL or journal path (default: journal in --out)"
    )
    parser.add_argument("--study-name", default=DEFAULT_STUDY)
    parser.add_argument("--n-jobs", type=int, default=1, help="worker processes on this machine")
    parser.add_argument("--seed", type=int, default=0, help="sampler seed and the draw of training operators")
    parser.add_argument("--operators", type=int, default=8, help="training operators per trial")
    parser.add_argument("--guidance", default="true", help="true (WH) or false (WOH)")
    parser.add_argument("--objectives", default="effort", help=f"one of {', '.join(OBJECTIVES)}")
    parser.add_argument("--space", default="full", help=f"one of {', '.join(SPACES)}")
    parser.add_argument(
        "--max-time-increase",
        type=float,
        default=0.05,
        help="allowed rise of t_tot over the paper's (fraction)",
    )
    parser.add_argument(
        "--safety-people",
        type=int,
        default=SAFETY_PEOPLE,
        help="validation people a candidate must complete without a stop before it is named (0: no check)",
    )
    parser.add_argument(
        "--candidates", type=int, default=3, help="feasible trials, cheapest first, checked for safety"
    )
    parser.add_argument(
        "--enqueue",
        type=Path,
        nargs="*",
        default=[],
        metavar="SCHEDULE.json",
        help="schedules found before, tried after the paper's when the study is created (any space "
        "but paper; the approach spaces take only their reach and near zone)",
    )
    parser.add_argument(
        "--held-out", type=int, default=20, help="held-out operators for the final check (0: none)"
    )
    parser.add_argument("--out", type=Path, default=None, help="run folder (default: runs/tuning/STUDY_NAME)")
    args = parser.parse_args(argv)
    try:
        _check(args)
    except UsageError as error:
        parser.error(str(error))
    return args


def _check(args: argparse.Namespace) -> None:
    for name in ("sampler", "pruner", "objectives", "space"):
        choices = {"sampler": SAMPLERS, "pruner": PRUNERS, "objectives": tuple(OBJECTIVES), "space": SPACES}[
            name
        ]
        if getattr(args, name) not in choices:
            raise UsageError(f"--{name} must be one of {', '.join(choices)}, got {getattr(args, name)!r}")
    for name, low in (
        ("n_trials", 1),
        ("n_jobs", 1),
        ("operators", 1),
        ("held_out", 0),
        ("safety_people", 0),
        ("candidates", 1),
    ):
        if getattr(args, name) < low:
            raise UsageError(f"--{name.replace('_', '-')} must be at least {low}, got {getattr(args, name)}")
    if not 0.0 <= args.max_time_increase <= 1.0:
        raise UsageError(f"--max-time-increase must be within [0, 1], got {args.max_time_increase}")
    if args.guidance.lower() not in ("true", "false"):
        raise UsageError(f"--guidance must be true or false, got {args.guidance!r}")
    args.guidance = args.guidance.lower() == "true"
    multi = len(OBJECTIVES[args.objectives]) > 1
    if multi and args.pruner != "none":
        raise UsageError(
            "--objectives pareto cannot be pruned (Optuna prunes single objectives): use --pruner none"
        )
    if multi and args.sampler == "cmaes":
        raise UsageError("--sampler cmaes has a single objective: use tpe, nsgaii or random with pareto")
    if args.space in CONTACT_SPACES and args.guidance:
        raise UsageError(
            f"--space {args.space} moves the near zone without guidance: use it with --guidance false"
        )
    if args.enqueue and args.space == "paper":
        raise UsageError(
            "--enqueue needs --space damping, full or one of the approach spaces "
            "(a schedule file is no point of 'paper')"
        )
    try:
        args.enqueued = [
            schedule_point(load_schedule(path), args.space, args.guidance) for path in args.enqueue
        ]
    except BadValueError as error:
        raise UsageError(f"--enqueue: {error}") from error
    if args.out is None:
        args.out = Path("runs/tuning") / args.study_name


def _identity(args: argparse.Namespace) -> dict:
    values = {name: getattr(args, name) for name in IDENTITY}
    values["storage"] = describe(args.storage, args.out)
    values["env_id"] = drill_env.ENV_ID  # a study's trials are of one person (v0's are not v1's)
    return values


def _check_folder(args: argparse.Namespace) -> None:
    """An output folder may hold this study only: its ``study.yml`` must agree."""
    path = args.out / "study.yml"
    if not path.exists():
        return
    try:
        recorded = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise UsageError(f"{path} is not valid YAML ({error}); remove it or choose another --out") from error
    mine = _identity(args)
    if not isinstance(recorded, dict):
        raise UsageError(f"{path} does not describe a study; remove it or choose another --out")
    different = [k for k in (*IDENTITY, "env_id") if recorded.get(k) != mine[k]]
    if different:
        details = ", ".join(f"{k}: {recorded.get(k)!r} there, {mine[k]!r} now" for k in different)
        raise UsageError(f"{args.out} holds another study ({details}); choose another --out")


def _paper_reference(study: optuna.Study, args: argparse.Namespace) -> PaperReference:
    """The paper's schedule on the study's operators, computed once and kept in the study."""
    stored = study.user_attrs.get("paper_reference")
    if stored is not None:
        return PaperReference(**stored)
    episodes = training_episodes(args.operators, seed=args.seed)
    records = run_episodes(
        PaperSchedule, episodes, {"guidance": args.guidance}, jobs=args.n_jobs, progress="paper's schedule"
    )
    reference = PaperReference.from_records(records)
    study.set_user_attr("paper_reference", reference.to_dict())
    study.set_user_attr("paper_episodes", records)
    return reference


def _worker(args: argparse.Namespace, worker: int, n_trials: int, reference: dict) -> None:
    """One worker process: its share of the trials, on the shared storage."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = load_study(args, sampler_seed=args.seed + worker)
    objective = Objective(
        training_episodes(args.operators, seed=args.seed),
        PaperReference(**reference),
        args.space,
        args.guidance,
        args.objectives,
        args.max_time_increase,
    )
    study.optimize(objective, n_trials=n_trials, catch=(Exception,), gc_after_trial=False)


def _finished(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    return [t for t in study.get_trials(deepcopy=False) if t.state.is_finished()]


def _best_text(study: optuna.Study) -> str:
    try:
        if len(study.directions) == 1:
            return f"{study.best_value:.2f} J"
        return f"{len(study.best_trials)} on the front"
    except ValueError:
        return "none feasible yet"


def run_workers(args: argparse.Namespace, study: optuna.Study, reference: PaperReference) -> None:
    """Start ``--n-jobs`` worker processes with their shares of ``--n-trials`` and show a
    progress bar (trials done, best so far, trials per hour) until they end."""
    from tqdm import tqdm

    shares = [args.n_trials // args.n_jobs + (i < args.n_trials % args.n_jobs) for i in range(args.n_jobs)]
    context = multiprocessing.get_context("spawn")
    workers = [
        context.Process(target=_worker, args=(args, i, share, reference.to_dict()), daemon=False)
        for i, share in enumerate(shares)
        if share > 0
    ]
    done_before = len(_finished(study))
    start = time.monotonic()
    for process in workers:
        process.start()
    with tqdm(total=args.n_trials, desc="trials", unit="trial") as bar:
        try:
            while any(p.is_alive() for p in workers):
                time.sleep(2.0)
                done = len(_finished(study)) - done_before
                bar.update(max(0, min(done, args.n_trials) - bar.n))
                hours = (time.monotonic() - start) / 3600.0
                bar.set_postfix_str(f"best {_best_text(study)}, {done / hours:.0f} trials/h" if done else "")
        except KeyboardInterrupt:
            for process in workers:
                process.terminate()
            raise
        for process in workers:
            process.join()
        bar.update(max(0, min(len(_finished(study)) - done_before, args.n_trials) - bar.n))
    failed = [p.exitcode for p in workers if p.exitcode != 0]
    if failed:
        print(f"warning: {len(failed)} worker(s) ended with exit codes {failed}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    try:
        _check_folder(args)
        try:
            study, created = open_study(args, sampler_seed=args.seed)
        except StorageError as error:
            raise UsageError(str(error)) from error
    except UsageError as error:
        print(f"python -m tuning.study: error: {error}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "study.yml").write_text(yaml.safe_dump(_identity(args), sort_keys=True))
    write_run_info(args.out, "tuning.study", args, argv)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    recovered = recover_dead_trials(study)
    if recovered:
        print(f"trials {recovered} of a dead worker failed and enqueued again")
    if created:
        # A space that cannot hold the paper's schedule starts from the nearest one, not named the paper.
        tag = "paper" if holds_paper(args.space) else "nearest_to_paper"
        study.enqueue_trial(paper_point(args.space, args.guidance), user_attrs={tag: True})
        for path, point in zip(args.enqueue, args.enqueued, strict=True):
            study.enqueue_trial(point, user_attrs={"enqueued": str(path)})
    reference = _paper_reference(study, args)
    run_workers(args, study, reference)
    write_report(study, args, reference)
    return 0


if __name__ == "__main__":
    sys.exit(main())
