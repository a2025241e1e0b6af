"""Whether a policy is safe across the population: no safety stop for hundreds of validation
people in each condition (``agents.evaluation.safety``).

    python -m agents.safety_check --policy tuned:results/tuned_damping/schedule.json \\
        [--people 1000] [--guidance both] [--jobs 2] [--all] [--out runs/safety/NAME]

Prints, per condition, the stops (and how each ended), the people played and the stop rate's 95 %
upper bound, and writes them to ``--out`` (``safety.md``, ``safety.json``, the episodes). Without
``--all`` a condition ends at the first chunk of 50 people that holds a stop (the verdict is known),
and the other condition is not played. Exit code 0 when safe in every condition asked, 1 when not,
2 for a bad flag or policy. A re-run resumes from the stored episodes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.evaluate import GUIDANCE_CHOICES
from agents.evaluation.safety import SAFETY_PEOPLE, SAFETY_SEED_START, check_safety
from agents.evaluation.sources import resolve_policies
from drill_env.errors import BadValueError
from drill_env.runinfo import write_run_info


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m agents.safety_check", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--policy", required=True, metavar="[LABEL=]SPEC", help="baseline, tuned:PATH, ppo:PATH"
    )
    parser.add_argument("--people", type=int, default=SAFETY_PEOPLE, help="validation people per condition")
    parser.add_argument("--guidance", choices=sorted(GUIDANCE_CHOICES), default="both")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--all", action="store_true", help="play every person even after a stop")
    parser.add_argument("--out", type=Path, default=None, help="default: runs/safety/LABEL")
    args = parser.parse_args(argv)
    for name in ("people", "jobs"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be at least 1, got {getattr(args, name)}")
    try:
        (source,) = resolve_policies([args.policy])
    except BadValueError as error:
        parser.error(str(error))
    out = args.out or Path("runs/safety") / source.label
    write_run_info(out, "agents.safety_check", args, sys.argv[1:] if argv is None else argv)
    results = check_safety(
        source,
        out,
        GUIDANCE_CHOICES[args.guidance],
        people=args.people,
        jobs=args.jobs,
        stop_early=not args.all,
    )
    lines = [
        f"# Safety of `{source.spec}` across the population",
        "",
        f"Validation people from seed {SAFETY_SEED_START:,}, one episode each; the bound is the stop "
        "rate's one-sided 95 % upper bound (Clopper-Pearson).",
        "",
        *[f"- {result.text()}" for result in results.values()],
    ]
    if len(results) < len(GUIDANCE_CHOICES[args.guidance]):
        lines.append("- the other condition was not played: the policy is already not safe (--all plays it)")
    (out / "safety.md").write_text("\n".join(lines) + "\n")
    (out / "safety.json").write_text(
        json.dumps({c: r.to_dict() for c, r in results.items()}, indent=2) + "\n"
    )
    print("\n".join(lines[4:]))
    safe = len(results) == len(GUIDANCE_CHOICES[args.guidance]) and all(r.safe for r in results.values())
    return 0 if safe else 1


if __name__ == "__main__":
    sys.exit(main())
