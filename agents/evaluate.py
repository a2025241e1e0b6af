"""Compare damping policies on held-out simulated operators, as the paper would show it.

    python -m agents.evaluate --policies baseline tuned:results/tuned/best_schedule.json \\
        ppo:results/learned/best/best_model.zip --operators 20 --trials 2 --guidance on --jobs 2 \\
        --out results/evaluation

Every policy (any ``agents.load_policy`` spec, optionally named ``LABEL=SPEC``; ``guarded:SPEC``
runs that policy with the env's stability guard, so that a policy and its guarded self compare)
runs on the same
held-out operators with the same episode seeds, in ``--jobs`` worker processes, and is compared with
the reference (the paper's schedule, ``baseline``, when it is listed). Written to ``--out``:

* ``episodes/<policy>/<WH|WOH>/*.json``: each episode as it finishes; a re-run resumes, skipping
  the episodes already there for the same policy files (``agents.episode_runs``); an episode that
  raises is stored as a failure and the others finish;
* ``episodes.csv``: one row per policy, guidance, operator and trial: every metric and how the
  episode ended (``error`` and its message for a failure);
* ``summary.md`` and ``summary.csv``: per metric, the mean and 95 % CI per policy, and against the
  reference the ratio of means, the 95 % CI of the paired difference and Wilcoxon's p
  (``agents.report`` says which percent is which);
* ``metrics.png`` (Fig. 7), ``percent_difference.png`` (Fig. 8), ``traces.png``, ``spectra.png``
  and ``effort_by_phase.png`` (``agents.figures``), from ``traces/*.npz`` (one episode per policy);
* ``videos/<policy>_<WH|WOH>.mp4``: one hole with the AR display beside the damping
  (``agents.video``; ``--no-video`` skips them);
* ``command.txt``, ``args.yml``, ``run.yml``: the command, its resolved arguments, the commit.

The summary is printed. Exit code 2 for a bad flag, an unknown policy spec or an unreadable policy
file (before anything runs); 1 when an episode failed (everything else is still written).
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import re
import sys
import time
from pathlib import Path

from agents.episode_runs import PlannedEpisode, PolicySource, read_document, run_jobs
from agents.evaluation import held_out_episodes

GUIDANCE_CHOICES = {"on": ("WH",), "off": ("WOH",), "both": ("WH", "WOH")}
POLICY_ENV_KEYWORDS = ("policy_hz", "control_mass", "stability_guard")
"""The env keywords a policy brings: what its actions mean, how often it acts, and whether the
stability guard wraps it (a ``guarded:`` spec). Everything else
about the env (guidance, operators, targets, time limit, reward weights) is the evaluation's, the
same for every policy."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m agents.evaluate",
        description=__doc__.split("\n")[0],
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
    parser.add_argument("--operators", type=int, default=20, help="held-out operators")
    parser.add_argument("--trials", type=int, default=2, help="episodes per operator and condition")
    parser.add_argument(
        "--first-operator", type=int, default=0, help="index of the first operator in the held-out range"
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


def _file_hash(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()[:16]


def policy_files(spec: str) -> list[Path]:
    """The files a spec's policy is read from (its fingerprint's part besides the spec)."""
    from agents import split_guarded

    kind, _, path = split_guarded(spec)[1].partition(":")
    if kind not in ("tuned", "ppo", "sac") or not path:
        return []
    file = Path(path)
    files = [file]
    if kind in ("ppo", "sac"):
        # The normalisation statistics load_policy reads: vecnormalize.pkl beside the model, or
        # a checkpoint's rl_model_vecnormalize_<n>_steps.pkl.
        checkpoint = re.fullmatch(r"(.+)_(\d+)_steps\.zip", file.name)
        if checkpoint:
            files.append(
                file.with_name(f"{checkpoint.group(1)}_vecnormalize_{checkpoint.group(2)}_steps.pkl")
            )
        files.append(file.with_name("vecnormalize.pkl"))
    return [f for f in files if f.is_file()]


def recorded_env_kwargs(model_file: Path) -> dict:
    """The env keywords a training run recorded beside its model (``config.yml``, else
    ``args.yml``, as ``agents.train`` writes them), for a policy that does not carry them."""
    import yaml

    for name in ("config.yml", "args.yml"):
        path = model_file.with_name(name)
        if not path.is_file():
            continue
        try:
            document = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError):
            continue
        recorded = document.get("env_kwargs") if isinstance(document, dict) else None
        if isinstance(recorded, list):  # "key=value" pairs, as the command line took them
            pairs = (item.partition("=") for item in recorded if isinstance(item, str))
            recorded = {key.strip(): yaml.safe_load(value) for key, _, value in pairs}
        if isinstance(recorded, dict):
            return recorded
    return {}


def policy_env_kwargs(policy, spec: str) -> dict:
    """The env keywords ``policy`` needs (``POLICY_ENV_KEYWORDS`` of its ``env_kwargs``, or of
    its training record for a learned one without them); a ``guarded:`` spec's are its policy's
    with ``stability_guard=True``."""
    from agents import split_guarded

    guarded, inner = split_guarded(spec)
    if guarded:
        return {**policy_env_kwargs(policy.policy, inner), "stability_guard": True}
    given = getattr(policy, "env_kwargs", None)
    if given is None:
        kind, _, path = spec.partition(":")
        given = recorded_env_kwargs(Path(path)) if kind in ("ppo", "sac") else {}
    return {key: given[key] for key in POLICY_ENV_KEYWORDS if key in given}


def _default_label(spec: str) -> str:
    from agents import GUARDED_PREFIX

    if spec.startswith(GUARDED_PREFIX) and spec[len(GUARDED_PREFIX) :]:
        return "guarded-" + _default_label(spec[len(GUARDED_PREFIX) :])
    kind, _, path = spec.partition(":")
    return kind if path else spec


def _safe(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", label)


def resolve_policies(texts: list[str]) -> list[PolicySource]:
    """Each ``[LABEL=]SPEC`` as a ``PolicySource``, its policy loaded once here so that a bad
    spec or file is refused before anything runs (``BadValueError``, naming it)."""
    from agents import load_policy
    from drill_env.errors import BadValueError

    named = []
    for text in texts:
        label, sep, spec = text.partition("=")
        if not sep or ":" in label or "/" in label:  # no label: an '=' in a path is the path's
            label, spec = _default_label(text), text
        named.append((label.strip(), spec.strip()))
    counts: dict[str, int] = {}
    for label, _ in named:
        counts[label] = counts.get(label, 0) + 1
    sources = []
    for label, spec in named:
        if counts[label] > 1:  # two tuned schedules: told apart by their files' names
            label = f"{label}-{Path(spec.partition(':')[2]).stem}" if ":" in spec else label
        try:
            policy = load_policy(spec)
        except ImportError as error:
            raise BadValueError(
                f"policy {spec!r} needs a package that is not installed ({error}); "
                "pip install -e '.[learn]' for learned policies"
            ) from error
        env_kwargs = policy_env_kwargs(policy, spec)
        # What a stored episode must have been made with to be reused: the spec, its files'
        # contents, and the env keywords the policy brought.
        hashes = "".join(f" {f.name}:{_file_hash(f)}" for f in policy_files(spec))
        fingerprint = f"{spec}{hashes} {sorted(env_kwargs.items())}"
        sources.append(
            PolicySource(
                label=_safe(label),
                spec=spec,
                factory=functools.partial(load_policy, spec),
                env_kwargs=env_kwargs,
                fingerprint=fingerprint,
            )
        )
    labels = [s.label for s in sources]
    if len(set(labels)) != len(labels):
        raise BadValueError(f"policy labels must differ, got {', '.join(labels)}; name them LABEL=SPEC")
    return sources


def plan_episodes(
    sources: list[PolicySource], conditions: tuple[str, ...], operators: int, trials: int, first: int
) -> list[PlannedEpisode]:
    """Every policy on the same held-out episodes, in the order of the CSV; the first episode of
    each policy and condition is the traced one."""
    episodes = held_out_episodes(operators, trials, first)
    plan = []
    for source in sources:
        for condition in conditions:
            for index, episode in enumerate(episodes):
                plan.append(
                    PlannedEpisode(
                        source,
                        condition,
                        episode.operator,
                        episode.seed - episode.operator * 100,
                        episode.seed,
                        keep_trace=index == 0,
                    )
                )
    return plan


def _warm_up() -> None:
    """Build an env and step it once here, before the workers start: on a fresh install this
    compiles the kernels (numba) once into their on-disk cache, which the workers then load,
    instead of every worker compiling them at the same time."""
    from agents.recorded_episode import make_env

    env = make_env({"guidance": True})
    env.reset(seed=0)
    env.step(env.action_space.sample() * 0.0)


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
) -> dict:
    """Run (or resume) the evaluation and write its files; what it found (``summary``, ``rows``,
    ``failed`` episodes, ``failed_videos``, ``table``)."""
    from agents import figures, report

    labels = [s.label for s in sources]
    reference = reference or ("baseline" if "baseline" in labels else labels[0])
    plan = plan_episodes(sources, conditions, operators, trials, first_operator)
    videos = []
    if video:
        from agents.video import HoleVideo

        first = plan_episodes(sources, conditions, 1, 1, first_operator)
        videos = [HoleVideo(p.source, p.guidance, p.operator, p.seed, out, video_seconds) for p in first]
    # Longest first, so that no long job is left alone at the end: videos, then episodes without
    # guidance (longer), then with.
    order = [*videos, *[p for p in plan if p.guidance == "WOH"], *[p for p in plan if p.guidance == "WH"]]
    out.mkdir(parents=True, exist_ok=True)
    to_run = sum(not job.done(out) for job in order)
    if jobs > 1 and to_run:
        _warm_up()
    started = time.perf_counter()
    failed_jobs = run_jobs(order, out, jobs)
    elapsed = time.perf_counter() - started
    documents = []
    for planned in plan:
        document = read_document(planned.path(out)) or {"error": "no result stored"}
        documents.append(
            {
                **document,
                "policy": planned.source.label,
                "spec": planned.source.spec,
                "guidance": planned.guidance,
                "operator": planned.operator,
                "trial": planned.trial,
                "seed": planned.seed,
            }
        )
    rows = report.episode_rows(documents)
    (out / "episodes.csv").write_text(report.csv_text(rows))
    summary = report.summarize(rows, labels, reference)
    _write_summary_csv(summary, out / "summary.csv")
    header = _header(sources, conditions, operators, trials, first_operator, reference)
    table = report.markdown(summary, rows, labels, reference, header)
    (out / "summary.md").write_text(table)
    figures.plot_metrics(summary, labels, reference, out / "metrics.png")
    if len(labels) > 1:
        figures.plot_percent_difference(summary, labels, reference, out / "percent_difference.png")
    traced = [(p.source.label, p.guidance, _load_trace(p.trace_path(out))) for p in plan if p.keep_trace]
    figures.plot_traces([t for t in traced if t[2] is not None], out / "traces.png")
    figures.plot_spectra(documents, labels, out / "spectra.png")
    figures.plot_effort_by_phase(documents, labels, out / "effort_by_phase.png")
    failed_videos = [job.name for job in videos if not job.done(out)]
    failed = [r for r in rows if r["error"]]
    return {
        "summary": summary,
        "rows": rows,
        "table": table,
        "failed": failed,
        "failed_videos": failed_videos,
        "failed_jobs": failed_jobs,
        "seconds": elapsed,
        "jobs_run": to_run,
        "jobs_total": len(order),
        "reference": reference,
    }


def _load_trace(path: Path) -> dict | None:
    import numpy as np

    if not path.is_file():
        return None
    with np.load(path) as data:
        return {key: data[key] for key in data.files}


def _write_summary_csv(summary: list[dict], path: Path) -> None:
    import csv

    names = list(dict.fromkeys(key for entry in summary for key in entry))
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        writer.writerows(summary)


def _header(sources, conditions, operators: int, trials: int, first: int, reference: str) -> str:
    from drill_env.human import HELD_OUT_SEED_START

    lines = [
        "# Evaluation on held-out operators",
        "",
        f"{operators} held-out operators (population seeds {HELD_OUT_SEED_START + first} to "
        f"{HELD_OUT_SEED_START + first + operators - 1}) x {trials} trials, the same episode seeds for "
        f"every policy; guidance: {', '.join(conditions)}; reference: {reference}.",
        "",
        "| policy | spec | env keywords |",
        "|---|---|---|",
    ]
    lines += [f"| {s.label} | `{s.spec}` | {s.env_kwargs or '-'} |" for s in sources]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from drill_env.errors import BadValueError
    from drill_env.runinfo import write_run_info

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
