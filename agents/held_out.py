"""``python -m agents.held_out``: a learned policy judged on held-out people beside the paper's
schedule and any other policy (``agents.training.comparison``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.training.comparison import compare_on_held_out
from agents.training.config import UsageError, parse_env_kwargs


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(
        prog="python -m agents.held_out",
        description="A learned policy judged on held-out people beside the paper's schedule.",
    )
    parser.add_argument(
        "--policy", required=True, help="the load_policy spec of the policy judged (ppo:PATH, ...)"
    )
    parser.add_argument(
        "--compare", nargs="*", default=[], metavar="SPEC", help="more policies for the table"
    )
    parser.add_argument("--operators", type=int, default=20, help="held-out operators, two episodes each")
    parser.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE", help="as agents.train's")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--out", type=Path, default=Path("."), help="where held_out.md and held_out.csv go")
    args = parser.parse_args(argv)
    try:
        if args.operators < 1 or args.jobs < 1:
            raise UsageError("--operators and --jobs must be at least 1")
        common = parse_env_kwargs(args.env_kwargs)
        specs = {"learned": args.policy}
        for spec in args.compare:
            specs[spec.split(":", 1)[0]] = spec
        args.out.mkdir(parents=True, exist_ok=True)
        command = " ".join(["python -m agents.held_out", *argv])
        print(compare_on_held_out(specs, common, args.operators, args.out, jobs=args.jobs, command=command))
    except (UsageError, ValueError) as error:
        print(f"{parser.prog}: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
