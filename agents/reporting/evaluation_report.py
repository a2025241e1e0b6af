"""What an evaluation's run folder shows: the episode table, the summary, the figures.

From the stored episodes alone, so that the same episodes give the same files byte for byte.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from agents.evaluation.jobs import PlannedEpisode, read_document
from agents.reporting import figures, tables
from drill_env.human import HELD_OUT_SEED_START


def load_trace(path: Path) -> dict | None:
    if not path.is_file():
        return None
    with np.load(path) as data:
        return {key: data[key] for key in data.files}


def write_summary_csv(summary: list[dict], path: Path) -> None:
    names = list(dict.fromkeys(key for entry in summary for key in entry))
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        writer.writerows(summary)


def evaluation_header(
    sources,
    conditions,
    operators: int,
    trials: int,
    first: int,
    reference: str,
    population: str = "validation operators",
) -> str:
    lines = [
        f"# Evaluation on {population}",
        "",
        f"{operators} {population} (population seeds {HELD_OUT_SEED_START + first} to "
        f"{HELD_OUT_SEED_START + first + operators - 1}) x {trials} trials, the same episode seeds for "
        f"every policy; guidance: {', '.join(conditions)}; reference: {reference}.",
        "",
        "| policy | spec | env keywords |",
        "|---|---|---|",
    ]
    lines += [f"| {s.label} | `{s.spec}` | {s.env_kwargs or '-'} |" for s in sources]
    return "\n".join(lines)


def write_evaluation_report(
    plan: list[PlannedEpisode], labels: list[str], reference: str, header: str, out: Path
) -> dict:
    """Write ``episodes.csv``, ``summary.csv``, ``summary.md`` and the figures from the episodes
    stored in ``out``; the ``summary``, the ``rows``, the ``failed`` rows and the ``table``."""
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
    rows = tables.episode_rows(documents)
    (out / "episodes.csv").write_text(tables.csv_text(rows))
    summary = tables.summarize(rows, labels, reference)
    write_summary_csv(summary, out / "summary.csv")
    table = tables.markdown(summary, rows, labels, reference, header)
    (out / "summary.md").write_text(table)
    figures.plot_metrics(summary, labels, reference, out / "metrics.png")
    if len(labels) > 1:
        figures.plot_percent_difference(summary, labels, reference, out / "percent_difference.png")
    traced = [(p.source.label, p.guidance, load_trace(p.trace_path(out))) for p in plan if p.keep_trace]
    figures.plot_traces([t for t in traced if t[2] is not None], out / "traces.png")
    figures.plot_spectra(documents, labels, out / "spectra.png")
    figures.plot_effort_by_phase(documents, labels, out / "effort_by_phase.png")
    failed = [r for r in rows if r["error"]]
    return {"summary": summary, "rows": rows, "table": table, "failed": failed}
