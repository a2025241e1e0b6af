"""Safety as a property of the population: a policy completes without a safety stop for hundreds
of validation people per condition, or it is not accepted.

A mean over eight or twenty people says little about the one person in a hundred whom a schedule
takes past a limit: the first tuned schedule passed its training constraints at 99 % of its speed
margin and then stopped a fast, strong person of the population on that limit. So every candidate
that a study or a learner would name is first played by ``people`` validation operators (seeds
from :data:`SAFETY_SEED_START` on, one episode each, the same people for every policy) in each
condition, and accepted only with no stop of any kind (a safety limit, the oscillation stop, a
diverged simulation). The stop rate's one-sided 95 % upper bound (Clopper-Pearson) is reported
with it: 0 stops in 300 bounds the rate below 1.0 %, 0 in 1000 below 0.3 %.

The default is 1000 people, not the 300 that bound a rate below 1 %: a gate of 300 cannot see the
rates that matter here. The tuned schedule of the sealed blocks 3-5 with guidance passed 0 of 300
and then stopped 3 of 1000 validation people (``results/safety/tuned_WH_1000``), a rate of about
0.3 %, which 300 people pass 4 times in 10 (0.997^300 = 0.41) and a block of 150 catches about a
third of the time (1 - 0.997^150 = 0.36): blocks 3 and 5 did. 1000 people pass it 5 times in 100
(0.997^1000 = 0.05).

The episodes run in chunks: a candidate that stops is rejected at the end of the chunk that found
the stop, without playing the rest; each episode is a file (``agents.evaluation.jobs``), so that an
interrupted check resumes.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

from scipy import stats

from agents.evaluation.episodes import held_out_episodes
from agents.evaluation.jobs import CONDITIONS, PlannedEpisode, PolicySource, read_document
from agents.evaluation.plan import run_planned
from drill_env.human import HELD_OUT_SEED_START

SAFETY_PEOPLE = 1000
"""Validation people per condition a candidate must complete without a stop (bound < 0.3 %)."""
SAFETY_SEED_START = HELD_OUT_SEED_START + 100_000
"""The first person of the check: seeds 1 100 000 onwards, validation people that no report,
calibration or development run has used."""
CONFIDENCE = 0.95


def stop_rate_bound(stops: int, people: int, confidence: float = CONFIDENCE) -> float:
    """The one-sided upper confidence bound of a stop rate seen as ``stops`` in ``people``
    (Clopper-Pearson: exact, for a binomial count; ``1 - 0.05 ** (1 / n)`` at no stop)."""
    if people <= 0 or stops >= people:
        return 1.0
    return float(stats.beta.ppf(confidence, stops + 1, people - stops))


@dataclass(frozen=True)
class SafetyResult:
    """One condition's check: how many people ran, how many stopped and how."""

    policy: str
    condition: str
    people: int
    """People asked for."""
    ran: int
    """People played (fewer than ``people`` when the check ended at a stop)."""
    stops: int
    terminations: dict[str, int]
    """How each stopped episode ended (``speed``, ``force``, ``oscillation``, ``diverged`` ...)."""
    failed: int
    """Episodes that raised (counted as not completed, so never safe)."""
    unfinished: int = 0
    """Episodes that ended without a stop but with a hole left (the time limit)."""
    largest_force: float = 0.0
    """The largest interaction force of any person played [N]: how near the limit the check came."""
    largest_tip_speed: float = 0.0
    """The largest tip speed of any person played [m/s]."""

    @property
    def bound(self) -> float:
        """The stop rate's 95 % upper bound over the people played (a failure counts as a stop)."""
        return stop_rate_bound(self.stops + self.failed, self.ran)

    @property
    def safe(self) -> bool:
        return self.ran == self.people and self.stops == 0 and self.failed == 0

    @property
    def how_stopped(self) -> str:
        """The stops by how they ended ("1 oscillation, 2 force"), or "" without a stop."""
        return ", ".join(f"{n} {kind}" for kind, n in sorted(self.terminations.items()))

    def to_dict(self) -> dict:
        return {**asdict(self), "bound": self.bound, "safe": self.safe}

    def text(self) -> str:
        verdict = "safe" if self.safe else "NOT safe"
        stopped = f"{self.stops} stop(s) ({self.how_stopped})" if self.stops else "0 stops"
        failed = f", {self.failed} failed" if self.failed else ""
        failed += f", {self.unfinished} unfinished (time limit)" if self.unfinished else ""
        return (
            f"{self.policy} {self.condition}: {stopped}{failed} in {self.ran} of {self.people} people, "
            f"stop rate < {100 * self.bound:.1f} % (95 %): {verdict}; largest force "
            f"{self.largest_force:.1f} N, largest tip speed {self.largest_tip_speed:.3f} m/s"
        )


def safety_episodes(source: PolicySource, condition: str, people: int) -> list[PlannedEpisode]:
    """The check's episodes: ``people`` validation operators from :data:`SAFETY_SEED_START`, one
    episode each."""
    episodes = held_out_episodes(people, 1, first=SAFETY_SEED_START - HELD_OUT_SEED_START)
    return [PlannedEpisode(source, condition, e.operator, 0, e.seed) for e in episodes]


def check_safety(
    source: PolicySource,
    out: Path,
    conditions: tuple[str, ...] = tuple(CONDITIONS),
    people: int = SAFETY_PEOPLE,
    jobs: int = 2,
    chunk: int = 50,
    stop_early: bool = True,
) -> dict[str, SafetyResult]:
    """Play ``source`` on the check's people in each condition (episodes stored under ``out``);
    with ``stop_early`` a condition ends at the chunk that found its first stop, and the other
    conditions are not played once one is unsafe."""
    results: dict[str, SafetyResult] = {}
    for condition in conditions:
        if condition not in CONDITIONS:
            raise ValueError(f"unknown condition {condition!r}; the conditions are {', '.join(CONDITIONS)}")
        if stop_early and any(not r.safe for r in results.values()):
            break
        planned = safety_episodes(source, condition, people)
        played: list[PlannedEpisode] = []
        for start in range(0, len(planned), chunk):
            part = planned[start : start + chunk]
            run_planned(part, out, jobs)
            played.extend(part)
            result = results[condition] = _tally(source.label, condition, people, played, out)
            if stop_early and (result.stops or result.failed):
                break
    return results


def _tally(label: str, condition: str, people: int, played: list[PlannedEpisode], out: Path) -> SafetyResult:
    stops, failed, unfinished, terminations = 0, 0, 0, {}
    largest_force, largest_tip_speed = 0.0, 0.0
    for episode in played:
        document = read_document(episode.path(out))
        if document is None or document.get("error") is not None:
            failed += 1
            continue
        record = document["record"]
        largest_force = max(largest_force, float(record["peak_force"]))
        largest_tip_speed = max(largest_tip_speed, float(record["peak_tip_speed"]))
        if record["stopped"]:
            stops += 1
            terminations[record["termination"]] = terminations.get(record["termination"], 0) + 1
        elif record["holes_drilled"] < record["holes_total"]:
            unfinished += 1
    return SafetyResult(
        label,
        condition,
        people,
        len(played),
        stops,
        terminations,
        failed,
        unfinished,
        largest_force,
        largest_tip_speed,
    )
