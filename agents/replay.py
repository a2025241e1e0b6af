"""One person's session played again, told phase by phase: where and when a stop came, what
damping the policy ran with up to it, and how hard the sheet pushed on the bit.

    python -m agents.replay --policy ppo:results/learned_on_tuned_f15_t025/selected/model.zip \\
        --operator 1100814 --guidance on [--trial 0]

The episode is the evaluation's own (``agents.evaluation.recorded``, the seed ``operator * 100 +
trial``), so a stop that a safety check or an evaluation stored replays here exactly, and its
phase can be read rather than guessed from the session's time. People of the sealed test
population are refused, as everywhere outside ``agents.sealed_test``.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

import numpy as np

from agents.evaluation.episodes import Episode
from agents.evaluation.jobs import policy_of
from agents.evaluation.recorded import run_recorded_episode
from agents.evaluation.sources import resolve_policies
from drill_env.errors import BadValueError, SealedPopulationError
from drill_env.task.guidance import PHASE_NAMES


@dataclass(frozen=True)
class Segment:
    """A stretch of the session in one guidance phase of one hole."""

    phase: str
    hole: int
    start: float
    end: float
    damping_low: float
    damping_high: float
    peak_oscillation_power: float
    peak_contact_force: float


def segments(
    time: np.ndarray,
    phase: np.ndarray,
    damping: np.ndarray,
    oscillation_power: np.ndarray,
    contact_force: np.ndarray,
) -> list[Segment]:
    """The trace's policy steps grouped into phases; the next hole starts with the free motion
    after a retraction."""
    found: list[Segment] = []
    start, hole = 0, 1
    for i in range(1, len(time) + 1):
        if i < len(time) and phase[i] == phase[start]:
            continue
        name = PHASE_NAMES[int(phase[start])]
        hole += bool(found) and found[-1].phase == "retract" and name != "done"
        part, power, contact = damping[start:i], oscillation_power[start:i], contact_force[start:i]
        found.append(
            Segment(
                name,
                hole,
                float(time[start]),
                float(time[i - 1]),
                part.min(),
                part.max(),
                power.max(),
                contact.max(),
            )
        )
        start = i
    return found


def describe(label: str, condition: str, operator: int, result: dict) -> str:
    """The replay as text: how the session ended, then its phases."""
    record, trace = result["record"], result["trace"]
    parts = segments(
        trace["time"],
        trace["phase"],
        trace["damping"][:, 0],
        trace["oscillation_power"],
        trace["contact_force"],
    )
    last = parts[-1]
    ended = record["termination"]
    holes = int(record["holes_total"])
    where = f" in {last.phase} of hole {last.hole} of {holes}" if record["stopped"] else ""
    lines = [
        f"{label} {condition}, operator {operator} (seed {record['seed']}): "
        f"{ended} at {record['t_tot']:.2f} s{where}",
        f"E_tot {record['E_tot']:.2f} J, holes drilled {int(record['holes_drilled'])} of {holes}, "
        f"peak oscillation power {record['peak_oscillation_power']:.1f}, "
        f"peak force {record['peak_force']:.1f} N, peak tip speed {record['peak_tip_speed']:.3f} m/s",
        "",
        "| from [s] | to [s] | phase | hole | translational damping [N s/m] | peak oscillation power [N^2] "
        "| peak sheet contact [N] |",
        "|---|---|---|---|---|---|---|",
    ]
    for part in parts:
        lines.append(
            f"| {part.start:.1f} | {part.end:.1f} | {part.phase} | {part.hole} | "
            f"{part.damping_low:.0f}-{part.damping_high:.0f} | {part.peak_oscillation_power:.1f} | "
            f"{part.peak_contact_force:.1f} |"
        )
    lines += ["", "Both peaks are sampled at the policy's steps: the 1 kHz tick between them can go higher."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.replay", description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--policy", required=True, metavar="[LABEL=]SPEC", help="baseline, tuned:PATH, ppo:PATH"
    )
    parser.add_argument("--operator", type=int, required=True, help="the person's population seed")
    parser.add_argument("--guidance", choices=("on", "off"), default="on")
    parser.add_argument("--trial", type=int, default=0, help="the episode seed is operator * 100 + trial")
    args = parser.parse_args(argv)
    if args.operator < 0 or not 0 <= args.trial < 100:
        parser.error("--operator must be non-negative and --trial in 0-99 (the evaluation's episode seeds)")
    try:
        (source,) = resolve_policies([args.policy])
    except BadValueError as error:
        parser.error(str(error))
    condition = "WH" if args.guidance == "on" else "WOH"
    env_kwargs = {**source.env_kwargs, "guidance": args.guidance == "on"}
    episode = Episode(args.operator, args.operator * 100 + args.trial)
    try:
        result = run_recorded_episode(policy_of(source), episode, env_kwargs, keep_trace=True)
    except (BadValueError, SealedPopulationError) as error:  # a sealed or malformed person
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(describe(source.label, condition, args.operator, result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
