"""Join the schedules of two studies, one tuned with haptic guidance and one without, into the one
file that a user plays in both conditions.

    python -m tuning.combine --with-guidance results/tuned_damping/WH/best_schedule.json \\
        --without-guidance results/tuned_damping/WOH/best_schedule.json \\
        --out results/tuned_damping/schedule.json

A study tunes one condition (``tuning.study --guidance true|false``); the policy reads the
condition from its observation (``agents.policies.tuned.TunedSchedule``). Each input must be a
one-point file made by a study of its condition (its ``source.condition``, when it names one);
the output keeps both inputs' sources and the hash of each file.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

from agents.policies.tuned import load_schedules, save_schedule
from drill_env.errors import BadValueError


def _source(path: Path) -> dict:
    document = json.loads(path.read_text())
    return {
        "file": str(path),
        "sha256": hashlib.sha256(path.read_bytes()).hexdigest()[:16],
        **(document.get("source") or {}),
    }


def _one_point(path: Path, condition: str):
    parameters, without = load_schedules(path)
    if without is not None:
        raise BadValueError(f"{path} already holds a point per condition; give a study's one-point file")
    recorded = (json.loads(path.read_text()).get("source") or {}).get("condition")
    if recorded is not None and recorded != condition:
        raise BadValueError(f"{path} was tuned for {recorded}, given as the {condition} schedule")
    return parameters


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tuning.combine", description=__doc__.split("\n\n")[0])
    parser.add_argument("--with-guidance", type=Path, required=True, help="the schedule tuned with guidance")
    parser.add_argument("--without-guidance", type=Path, required=True, help="the schedule tuned without")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    try:
        with_guidance = _one_point(args.with_guidance, "WH")
        without_guidance = _one_point(args.without_guidance, "WOH")
    except BadValueError as error:
        parser.error(str(error))
    save_schedule(
        args.out,
        with_guidance,
        without_guidance,
        with_guidance_source=_source(args.with_guidance),
        without_guidance_source=_source(args.without_guidance),
        command=" ".join(["python -m tuning.combine", *(sys.argv[1:] if argv is None else argv)]),
    )
    print(f"wrote {args.out}: WH from {args.with_guidance}, WOH from {args.without_guidance}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
