"""Compare damping policies on validation operators (seeds from 1 000 000), as the paper would show it.

    python -m agents.evaluate --policies baseline tuned:results/tuned/best_schedule.json \\
        ppo:results/learned/best/best_model.zip --operators 20 --trials 2 --guidance on --jobs 2 \\
        --out results/evaluation

Every policy (any ``agents.load_policy`` spec, optionally named ``LABEL=SPEC``; ``guarded:SPEC``
runs that policy with the env's stability guard, so that a policy and its guarded self compare)
runs on the same
validation operators with the same episode seeds, in ``--jobs`` worker processes, and is compared with
the reference (the paper's schedule, ``baseline``, when it is listed). Written to ``--out``:

* ``episodes/<policy>/<WH|WOH>/*.json``: each episode as it finishes; a re-run resumes, skipping
  the episodes already there for the same policy files (``agents.evaluation.jobs``); an episode that
  raises is stored as a failure and the others finish;
* ``episodes.csv``: one row per policy, guidance, operator and trial: every metric and how the
  episode ended (``error`` and its message for a failure);
* ``summary.md`` and ``summary.csv``: per metric, the mean and 95 % CI per policy, and against the
  reference the ratio of means, the 95 % CI of the paired difference and Wilcoxon's p
  (``agents.reporting.tables`` says which percent is which);
* ``metrics.png`` (Fig. 7), ``percent_difference.png`` (Fig. 8), ``traces.png``, ``spectra.png``
  and ``effort_by_phase.png`` (``agents.reporting.figures``), from ``traces/*.npz`` (one episode per policy);
* ``videos/<policy>_<WH|WOH>.mp4``: one hole with the AR display beside the damping
  (``agents.reporting.video``; ``--no-video`` skips them);
* ``command.txt``, ``args.yml``, ``run.yml``: the command, its resolved arguments, the commit.

The summary is printed. Exit code 2 for a bad flag, an unknown policy spec or an unreadable policy
file (before anything runs); 1 when an episode failed (everything else is still written).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from agents.evaluation.jobs import PolicySource
from agents.evaluation.plan import plan_episodes, run_planned
from agents.evaluation.sources import resolve_policies
from agents.reporting.evaluation_report import evaluation_header, write_evaluation_report
from agents.reporting.video import HoleVideo
from drill_env.errors import BadValueError
from drill_env.human import HELD_OUT_SEED_START
from drill_env.runinfo import write_run_info

GUIDANCE_CHOICES = {"on": ("WH",), "off": ("WOH",), "both": ("WH", "WOH")}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m agents.evaluate",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument(
        "--policies",
        nargs="+",
        default=["baseline"],
        metavar="[LABEL=]SPEC",
        help="policies: baseline, tuned:PATH, ppo:PATH, sac:PATH, each optionally named LABEL=SPEC "
        "and prefixed guarded: to run it with the env's stability guard (guarded:baseline)",
    )
    parser.add_argument(
        "--operators", type=int, default=20, help="validation operators (seeds from 1 000 000)"
    )
    parser.add_argument("--trials", type=int, default=2, help="episodes per operator and condition")
    parser.add_argument(
        "--first-operator", type=int, default=0, help="index of the first operator from seed 1 000 000"
    )
    parser.add_argument(
        "--guidance", choices=sorted(GUIDANCE_CHOICES), default="on", help="with (on), without (off) or both"
    )
    parser.add_argument(
        "--reference", default=None, help="the label compared against (default: baseline, or the first)"
    )
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--out", type=Path, default=Path("results/evaluation"))
    parser.add_argument(
        "--video", action=argparse.BooleanOptionalAction, default=True, help="a video of one hole per policy"
    )
    parser.add_argument("--video-seconds", type=float, default=40.0, help="longest simulated time of a video")
    return parser


def run_evaluation(
    sources: list[PolicySource],
    out: Path,
    conditions: tuple[str, ...] = ("WH",),
    operators: int = 20,
    trials: int = 2,
    first_operator: int = 0,
    jobs: int = 2,
    reference: str | None = None,
    video: bool = True,
    video_seconds: float = 40.0,
    population: str = "validation operators",
) -> dict:
    """Run (or resume) the evaluation and write its files; what it found (``summary``, ``rows``,
    ``failed`` episodes, ``failed_videos``, ``table``)."""
    labels = [s.label for s in sources]
    reference = reference or ("baseline" if "baseline" in labels else labels[0])
    plan = plan_episodes(sources, conditions, operators, trials, first_operator)
    videos = []
    if video:
        first = plan_episodes(sources, conditions, 1, 1, first_operator)
        videos = [HoleVideo(p.source, p.guidance, p.operator, p.seed, out, video_seconds) for p in first]
    # Longest first, so that no long job is left alone at the end: videos, then episodes without
    # guidance (longer), then with.
    order = [*videos, *[p for p in plan if p.guidance == "WOH"], *[p for p in plan if p.guidance == "WH"]]
    out.mkdir(parents=True, exist_ok=True)
    to_run = sum(not job.done(out) for job in order)
    started = time.perf_counter()
    failed_jobs = run_planned(order, out, jobs)
    elapsed = time.perf_counter() - started
    header = evaluation_header(sources, conditions, operators, trials, first_operator, reference, population)
    report = write_evaluation_report(plan, labels, reference, header, out)
    failed_videos = [job.name for job in videos if not job.done(out)]
    return {
        **report,
        "failed_videos": failed_videos,
        "failed_jobs": failed_jobs,
        "seconds": elapsed,
        "jobs_run": to_run,
        "jobs_total": len(order),
        "reference": reference,
    }


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    for name, low in (("operators", 1), ("trials", 1), ("jobs", 1), ("first_operator", 0)):
        if getattr(args, name) < low:
            parser.error(f"--{name.replace('_', '-')} must be at least {low}, got {getattr(args, name)}")
    if args.video_seconds <= 0:
        parser.error(f"--video-seconds must be positive, got {args.video_seconds}")
    try:
        sources = resolve_policies(args.policies)
    except BadValueError as error:
        parser.error(str(error))
    labels = [s.label for s in sources]
    if args.reference is not None and args.reference not in labels:
        parser.error(f"--reference {args.reference!r} is none of the policies' labels ({', '.join(labels)})")
    write_run_info(args.out, "agents.evaluate", args, sys.argv[1:] if argv is None else argv)
    try:
        result = run_evaluation(
            sources,
            args.out,
            conditions=GUIDANCE_CHOICES[args.guidance],
            operators=args.operators,
            trials=args.trials,
            first_operator=args.first_operator,
            jobs=args.jobs,
            reference=args.reference,
            video=args.video,
            video_seconds=args.video_seconds,
        )
    except KeyboardInterrupt:
        print("interrupted; the finished episodes are kept and the same command resumes", file=sys.stderr)
        return 130
    print(result["table"])
    first = HELD_OUT_SEED_START + args.first_operator
    print(
        f"These are {args.operators} validation people (seeds from {first:,}), "
        f"{args.trials} session(s) each: a quick look. The project's answer is the sealed test "
        "population's, on more people (python -m agents.sealed_test, results/test_ledger.md)."
    )
    print(
        f"Ran {result['jobs_run']} of {result['jobs_total']} episodes and videos (the others were done) in "
        f"{result['seconds']:.0f} s. The plots, episodes.csv and summary.md are in {args.out}/"
    )
    if result["failed_videos"]:
        print(
            f"warning: no video for {', '.join(result['failed_videos'])} (videos/*.json say why; "
            "--no-video skips them)",
            file=sys.stderr,
        )
    if result["failed"]:
        print(
            f"error: {len(result['failed'])} episode(s) failed; they are in episodes.csv and summary.md, "
            "and a re-run tries them again",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
