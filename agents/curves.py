"""Several training runs' learning curves in one figure (``agents.reporting.learning_curves``).

python -m agents.curves RUN [RUN ...] --out FILE
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.reporting.learning_curves import plot_runs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m agents.curves", description="runs' learning curves in one figure"
    )
    parser.add_argument("runs", nargs="+", type=Path, help="run folders of agents.train")
    parser.add_argument("--out", type=Path, required=True, help="the figure's file (png)")
    args = parser.parse_args(argv)
    missing = [run for run in args.runs if not (run / "monitor").is_dir()]
    if missing:
        parser.error(f"not a run folder of agents.train: {', '.join(map(str, missing))}")
    print(plot_runs(args.runs, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
