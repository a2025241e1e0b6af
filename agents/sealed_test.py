"""The final evaluation: the policies on the sealed test population, each run in the ledger.

    python -m agents.sealed_test --policies baseline tuned:results/tuned_damping/schedule.json \\
        ppo:results/learned_on_tuned_armed_shield/selected/model.zip --operators 150 --guidance both --jobs 2

The only command that draws people of the test population (``drill_env.human.TEST_SEED_START``
on, in blocks of 100 000; ``open_test_block``). It runs ``agents.evaluate``'s comparison on the
open block's first ``--operators`` people, in ``results/test_runs/block<k>/``, and appends to
``results/test_ledger.jsonl`` (and its table, ``results/test_ledger.md``) the date, the commit, the
policies with their files' hashes, the settings and the headline figures.

The protocol, which the command enforces:

* the first run takes block 0; an interrupted run, or one with an episode that raised, resumes
  in its block when run again unchanged (same commit, policies and settings);
* any other run after a finished one is a new look: it must say what changed since the last
  look (``--change``), and it takes the next block, so that no report is made on people whose
  figures have steered the work;
* a change made after a look is written in the ledger when it is made (``--note TEXT``, no run);
* the code (``drill_env``, ``agents``, ``tuning``) must be committed, so that the ledger's commit
  reproduces the run.

Selection, calibration and development never use these people: they use validation people
(``agents.evaluate``, the safety check).
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
from pathlib import Path

import drill_env
from agents.evaluate import GUIDANCE_CHOICES, run_evaluation
from agents.evaluation.sources import resolve_policies
from agents.reporting.evaluation_report import write_summary_csv
from agents.reporting.tables import markdown, summarize
from drill_env.errors import BadValueError
from drill_env.human import HELD_OUT_SEED_START, open_test_block, sealed_block_seeds
from drill_env.runinfo import git_commit, write_run_info

LEDGER = Path("results/test_ledger.jsonl")
CODE = ("drill_env", "agents", "tuning", "pyproject.toml")
HEADLINE_METRICS = ("E_tot", "t_tot", "instability", "holes_drilled", "stopped")


class LedgerError(Exception):
    """The run would break the protocol (a usage error, exit code 2)."""


def read_ledger(path: Path) -> list[dict]:
    """The ledger's entries, oldest first; a corrupt line is named, never skipped."""
    if not path.is_file():
        return []
    entries = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            entry = json.loads(line)
        except json.JSONDecodeError as error:
            raise LedgerError(
                f"{path} line {number} is not JSON ({error}); the ledger is append-only"
            ) from error
        if not isinstance(entry, dict) or "block" not in entry:
            raise LedgerError(f"{path} line {number} is not a ledger entry")
        entries.append(entry)
    return entries


def code_state() -> tuple[str | None, bool]:
    """The commit and whether the code (``CODE``, new files included) has uncommitted changes;
    outside git, no commit and changes assumed."""
    state = git_commit(CODE, untracked=True)
    return state["commit"], state["uncommitted_changes"] is not False


def identity(commit: str | None, sources, args: argparse.Namespace) -> dict:
    """What makes two runs the same run (so that one resumes the other)."""
    return {
        "commit": commit,
        "env_id": drill_env.ENV_ID,
        "policies": [{"label": s.label, "spec": s.spec, "fingerprint": s.fingerprint} for s in sources],
        "operators": args.operators,
        "trials": args.trials,
        "guidance": args.guidance,
    }


def choose_block(entries: list[dict], mine: dict, change: str | None) -> tuple[int, bool]:
    """The block this run takes and whether it resumes an unfinished run there."""
    if not entries:
        return 0, False
    last = entries[-1]
    if last.get("status") in ("started", "failed") and last.get("identity") == mine:
        return int(last["block"]), True
    if not change:
        raise LedgerError(
            f"block {last['block']} has been looked at ({last.get('status')} on {last.get('date')}, "
            f"commit {str(last.get('identity', {}).get('commit'))[:10]}): say what changed since that "
            "look with --change TEXT; the run takes the next block"
        )
    return int(last["block"]) + 1, False


def headline(summary: list[dict], reference: str) -> dict:
    """Per condition and policy: the mean of each headline metric, and against the reference the
    change in percent with its 95 % CI."""
    out: dict = {}
    for row in summary:
        if row["metric"] not in HEADLINE_METRICS:
            continue
        cell = {"mean": row["mean"], "n_episodes": row["n_episodes"]}
        if row["policy"] != reference and row.get("change_percent") not in (None, ""):
            cell.update(
                change_percent=row["change_percent"],
                change_percent_ci=[row.get("change_percent_ci_low"), row.get("change_percent_ci_high")],
                difference_ci=[row.get("difference_ci_low"), row.get("difference_ci_high")],
                p_wilcoxon=row.get("p_wilcoxon"),
            )
        out.setdefault(row["guidance"], {}).setdefault(row["policy"], {})[row["metric"]] = cell
    return out


def append(path: Path, entry: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as handle:
        handle.write(json.dumps(entry, default=float) + "\n")
    write_markdown(read_ledger(path), path.with_suffix(".md"))


def write_markdown(entries: list[dict], path: Path) -> None:
    """The ledger as a table a person reads (regenerated from the JSON lines)."""
    lines = [
        "# The test ledger",
        "",
        "Every run of `python -m agents.sealed_test` on the sealed test population, oldest first. A run",
        "after a look takes a fresh block and says what changed (`change`). Written by the command;",
        "the JSON lines beside it are the record.",
        "",
        "| date | block | status | commit | policies | people x trials | change "
        "| headline (E_tot against the reference) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    runs: dict[str, dict] = {}  # a run's last state: started, then complete or failed
    for entry in entries:
        runs[f"{entry['block']} {json.dumps(entry.get('identity'), sort_keys=True)}"] = entry
    for entry in runs.values():
        ident = entry.get("identity", {})
        heads = []
        for condition, policies in (entry.get("headline") or {}).items():
            for label, metrics in policies.items():
                effort, stopped = metrics.get("E_tot", {}), metrics.get("stopped", {})
                stops = stopped.get("mean", 0.0) * stopped.get("n_episodes", 0)
                if "change_percent" in effort:
                    figure = f"{effort['change_percent']:+.1f} %"
                else:
                    figure = f"{effort.get('mean', float('nan')):.2f} J"
                heads.append(f"{condition} {label} {figure} ({stops:.0f} stops)")
        for other, conditions in (entry.get("headline_against") or {}).items():
            for condition, policies in conditions.items():
                for label, metrics in policies.items():
                    effort = metrics.get("E_tot", {})
                    if "change_percent" in effort:
                        heads.append(f"{condition} {label} {effort['change_percent']:+.1f} % against {other}")
        policies = ", ".join(p["label"] for p in ident.get("policies", []))
        commit = str(ident.get("commit"))[:10]
        size = f"{ident['operators']} x {ident['trials']}" if "operators" in ident else "-"  # a note
        lines.append(
            f"| {entry.get('date')} | {entry['block']} | {entry.get('status')} | {commit} | {policies} "
            f"| {size} | {entry.get('change') or '-'} "
            f"| {'; '.join(heads) or '-'} |"
        )
    path.write_text("\n".join(lines) + "\n")


def write_note(ledger: Path, text: str, parser: argparse.ArgumentParser) -> int:
    """Record in the ledger, between two runs, what changed after a look at the last block's
    figures, so that the record says it when it happens and not only at the next run."""
    try:
        entries = read_ledger(ledger)
    except LedgerError as error:
        parser.error(str(error))
    if not entries or not text.strip():
        parser.error("--note needs a ledger with a run to follow and a text saying what changed")
    commit, uncommitted = code_state()
    append(
        ledger,
        {
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "block": entries[-1]["block"],
            "status": "note",
            "identity": {"commit": commit},
            "uncommitted_changes": uncommitted,
            "change": text,
        },
    )
    block = entries[-1]["block"]
    print(f"noted in {ledger} after block {block}; the next run takes block {block + 1}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m agents.sealed_test", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--policies", nargs="+", default=["baseline"], metavar="[LABEL=]SPEC")
    parser.add_argument("--operators", type=int, default=40, help="test people per condition")
    parser.add_argument("--trials", type=int, default=1, help="episodes per person and condition")
    parser.add_argument("--guidance", choices=sorted(GUIDANCE_CHOICES), default="both")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--change", default=None, help="what changed since the last look (a new block)")
    parser.add_argument(
        "--note",
        default=None,
        metavar="TEXT",
        help="only write in the ledger what changed after the last look (no run; the next takes a new block)",
    )
    parser.add_argument(
        "--also-against",
        nargs="*",
        default=[],
        metavar="LABEL",
        help="more references: each policy paired with these too (the learned policy with the tuned)",
    )
    parser.add_argument("--ledger", type=Path, default=LEDGER)
    parser.add_argument("--runs", type=Path, default=Path("results/test_runs"), help="where block folders go")
    parser.add_argument(
        "--allow-uncommitted", action="store_true", help="run on uncommitted code (recorded; for trying it)"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    for name in ("operators", "trials", "jobs"):
        if getattr(args, name) < 1:
            parser.error(f"--{name} must be at least 1, got {getattr(args, name)}")
    if args.note is not None:
        return write_note(args.ledger, args.note, parser)
    try:
        sources = resolve_policies(args.policies)
    except BadValueError as error:
        parser.error(str(error))
    labels = [s.label for s in sources]
    first = "baseline" if "baseline" in labels else labels[0]
    for label in args.also_against:
        if label not in labels or label == first:
            parser.error(
                f"--also-against {label!r} must be one of the policies other than the reference "
                f"{first!r}: {', '.join(x for x in labels if x != first) or 'none'}"
            )
    commit, uncommitted = code_state()
    if uncommitted and not args.allow_uncommitted:
        parser.error(
            "the code has uncommitted changes: commit them, so that the ledger's commit reproduces the run"
        )
    mine = identity(commit, sources, args)
    try:
        entries = read_ledger(args.ledger)
        block, resuming = choose_block(entries, mine, args.change)
    except LedgerError as error:
        parser.error(str(error))
    low, high = sealed_block_seeds(block)
    if args.operators > high - low:
        parser.error(f"--operators must be at most {high - low}, the block's size")
    out = args.runs / f"block{block}"
    entry = {
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "block": block,
        "seeds": [low, low + args.operators - 1],
        "identity": mine,
        "uncommitted_changes": uncommitted,
        "change": args.change,
        "out": str(out),
    }
    if not resuming:
        append(args.ledger, {**entry, "status": "started"})
    write_run_info(out, "agents.sealed_test", args, sys.argv[1:] if argv is None else argv)
    labels = [s.label for s in sources]
    reference = "baseline" if "baseline" in labels else labels[0]
    with open_test_block(block):
        result = run_evaluation(
            sources,
            out,
            conditions=GUIDANCE_CHOICES[args.guidance],
            operators=args.operators,
            trials=args.trials,
            first_operator=low - HELD_OUT_SEED_START,
            jobs=args.jobs,
            reference=reference,
            video=False,
            population=f"test people of block {block}",
        )
    status = "failed" if result["failed"] else "complete"
    against = {}
    for other in args.also_against:
        summary = summarize(result["rows"], labels, other)
        write_summary_csv(summary, out / f"summary_against_{other}.csv")
        header = f"# Block {block}, each policy paired with {other} (the same people and episode seeds)"
        table = markdown(summary, result["rows"], labels, other, header)
        (out / f"summary_against_{other}.md").write_text(table)
        against[other] = headline(summary, other)
    append(
        args.ledger,
        {
            **entry,
            "status": status,
            "finished": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "seconds": result["seconds"],
            "headline": headline(result["summary"], reference),
            **({"headline_against": against} if against else {}),
        },
    )
    print(result["table"])
    for other in against:
        print(f"each policy against {other}: {out / f'summary_against_{other}.md'}")
    print(
        f"block {block} ({status}) written to {args.ledger} and {args.ledger.with_suffix('.md')}; "
        f"episodes in {out}/"
    )
    return 1 if result["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
