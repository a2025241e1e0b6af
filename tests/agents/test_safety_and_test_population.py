"""Safety across the population and the sealed test population: the stop-rate bound against the
binomial distribution, the check's verdicts on real episodes, the seal, and the ledger's protocol."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from agents import sealed_test
from agents.evaluation.jobs import PolicySource
from agents.evaluation.safety import SAFETY_SEED_START, check_safety, safety_episodes, stop_rate_bound
from agents.policies.paper import PaperSchedule
from agents.policies.tuned import ScheduleParameters, save_schedule
from agents.sealed_test import LedgerError, choose_block, read_ledger
from drill_env.errors import SealedPopulationError
from drill_env.human import TEST_SEED_START, open_test_block, sample_operator, sealed_block_seeds


@pytest.mark.parametrize(("stops", "people"), [(0, 300), (0, 40), (3, 100), (1, 300)])
def test_the_stop_rate_bound_is_the_rate_at_which_seeing_so_few_stops_has_5_percent_chance(
    stops: int, people: int
) -> None:
    bound = stop_rate_bound(stops, people)
    # Clopper-Pearson's upper bound p solves P(X <= stops | people, p) = 0.05: checked with the
    # binomial distribution itself, not the beta quantile the code uses.
    assert stats.binom.cdf(stops, people, bound) == pytest.approx(0.05, abs=1e-9)


def test_no_stop_in_300_bounds_the_rate_below_one_percent() -> None:
    assert stop_rate_bound(0, 300) == pytest.approx(1.0 - 0.05 ** (1.0 / 300.0), rel=1e-12)
    assert 0.0099 < stop_rate_bound(0, 300) < 0.0100
    assert stop_rate_bound(0, 0) == 1.0 and stop_rate_bound(5, 5) == 1.0


def test_the_check_plays_unused_validation_people_one_episode_each() -> None:
    source = PolicySource("paper", "baseline", PaperSchedule)
    episodes = safety_episodes(source, "WOH", 300)
    operators = [e.operator for e in episodes]
    assert operators == list(range(SAFETY_SEED_START, SAFETY_SEED_START + 300))
    assert SAFETY_SEED_START >= 1_100_000 and max(operators) < TEST_SEED_START
    assert all(e.guidance == "WOH" and e.seed == e.operator * 100 for e in episodes)


def _stopping_source() -> PolicySource:
    """The paper's schedule under a speed limit of 2 cm/s: every reach passes it within seconds."""
    limits = {"max_speed": 0.02}
    return PolicySource("slow-limit", "baseline", PaperSchedule, {"safety_limits": limits}, "limit 0.02")


@pytest.mark.slow
def test_a_policy_that_stops_is_rejected_at_the_chunk_that_found_it(tmp_path: Path) -> None:
    results = check_safety(_stopping_source(), tmp_path, ("WH", "WOH"), people=6, jobs=1, chunk=2)
    assert list(results) == ["WH"]  # unsafe with guidance: the other condition is not played
    result = results["WH"]
    assert result.ran == 2 and result.stops == 2 and not result.safe
    assert result.terminations == {"speed": 2}
    assert result.bound == 1.0  # 2 stops in 2
    # The stop comes at the tick that passes 2 cm/s: the largest speed seen is just above it.
    assert 0.02 < result.largest_tip_speed < 0.025


@pytest.mark.slow
def test_the_papers_schedule_completes_two_people_and_the_bound_says_how_little_that_proves(
    tmp_path: Path,
) -> None:
    source = PolicySource("paper", "baseline", PaperSchedule, {}, "paper")
    result = check_safety(source, tmp_path, ("WH",), people=2, jobs=1)["WH"]
    assert result.safe and result.ran == 2 and result.stops == 0
    assert result.bound == pytest.approx(1.0 - 0.05**0.5, rel=1e-9)  # 77.6 %: two people say little
    again = check_safety(source, tmp_path, ("WH",), people=2, jobs=1)["WH"]  # resumed from the files
    assert again == result


def test_the_test_population_is_sealed_outside_its_open_block() -> None:
    low, high = sealed_block_seeds(2)
    assert (low, high) == (TEST_SEED_START + 200_000, TEST_SEED_START + 300_000)
    with pytest.raises(SealedPopulationError, match="sealed test population"):
        sample_operator(low)
    with open_test_block(2):
        person = sample_operator(low)
        assert sample_operator(low).params == person.params  # the same seed, the same person
        with pytest.raises(SealedPopulationError, match="block 1"):
            sample_operator(low - 1)
    with pytest.raises(SealedPopulationError):
        sample_operator(low)  # closed again on leaving
    sample_operator(TEST_SEED_START - 1)  # the last validation person: open


def _identity(commit: str) -> dict:
    return {"commit": commit, "policies": [{"label": "baseline"}], "operators": 40}


def test_the_ledger_gives_a_fresh_block_after_every_look() -> None:
    assert choose_block([], _identity("a"), None) == (0, False)
    started = [{"block": 0, "status": "started", "identity": _identity("a")}]
    assert choose_block(started, _identity("a"), None) == (0, True)  # an interrupted run resumes
    looked = [*started, {"block": 0, "status": "complete", "identity": _identity("a")}]
    with pytest.raises(LedgerError, match="--change"):
        choose_block(looked, _identity("b"), None)
    with pytest.raises(LedgerError, match="--change"):
        choose_block(looked, _identity("a"), None)  # the same run again is a second look too
    assert choose_block(looked, _identity("b"), "the WOH schedule retuned") == (1, False)
    with pytest.raises(LedgerError, match="--change"):  # a started run of other code is no resume
        choose_block(started, _identity("b"), None)


def test_a_corrupt_ledger_line_is_named(tmp_path: Path) -> None:
    ledger = tmp_path / "ledger.jsonl"
    ledger.write_text(json.dumps({"block": 0, "status": "started"}) + "\n{not json\n")
    with pytest.raises(LedgerError, match="line 2"):
        read_ledger(ledger)


@pytest.mark.slow
def test_a_test_run_writes_the_ledger_and_refuses_a_second_look_without_a_change(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    ledger = tmp_path / "ledger.jsonl"
    argv = ["--policies", "baseline", "--operators", "1", "--guidance", "on", "--jobs", "1"]
    argv += ["--ledger", str(ledger), "--runs", str(tmp_path / "runs"), "--allow-uncommitted"]
    assert sealed_test.main(argv) == 0
    entries = read_ledger(ledger)
    assert [e["status"] for e in entries] == ["started", "complete"]
    assert entries[-1]["block"] == 0 and entries[-1]["seeds"] == [TEST_SEED_START, TEST_SEED_START]
    effort = entries[-1]["headline"]["WH"]["baseline"]["E_tot"]["mean"]
    episode = json.loads(next((tmp_path / "runs" / "block0").rglob("operator*.json")).read_text())
    assert episode["operator"] == TEST_SEED_START
    assert np.isclose(effort, episode["record"]["E_tot"])
    assert "| 0 | complete |" in ledger.with_suffix(".md").read_text()
    with pytest.raises(SystemExit):
        sealed_test.main(argv)
    assert "--change" in capsys.readouterr().err
    # A change after the look, noted between runs: in the ledger at once, and the next run still
    # needs its --change and takes block 1.
    assert sealed_test.main(["--note", "the schedule retuned", "--ledger", str(ledger)]) == 0
    assert read_ledger(ledger)[-1]["status"] == "note" and read_ledger(ledger)[-1]["block"] == 0
    assert "the schedule retuned" in ledger.with_suffix(".md").read_text()
    with pytest.raises(SystemExit):
        sealed_test.main(argv)
    assert choose_block(read_ledger(ledger), {}, "retuned") == (1, False)


def test_a_test_run_pairs_each_policy_with_a_second_reference_too(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    # The paper's point of the tuned family plays the paper's schedule to the bit: against it, the
    # paper's schedule changes nothing.
    schedule = save_schedule(tmp_path / "paper_point.json", ScheduleParameters())
    ledger = tmp_path / "ledger.jsonl"
    argv = ["--policies", "baseline", f"tuned:{schedule}", "--operators", "1", "--guidance", "on"]
    argv += ["--jobs", "1", "--ledger", str(ledger), "--runs", str(tmp_path / "runs"), "--allow-uncommitted"]
    with pytest.raises(SystemExit):
        sealed_test.main([*argv, "--also-against", "learned"])
    assert "must be one of the policies other than the reference 'baseline': tuned" in capsys.readouterr().err
    assert not ledger.exists()  # refused before the ledger was touched
    assert sealed_test.main([*argv, "--also-against", "tuned"]) == 0
    entry = read_ledger(ledger)[-1]
    against = entry["headline_against"]["tuned"]["WH"]
    assert against["baseline"]["E_tot"]["change_percent"] == 0.0
    assert against["tuned"]["E_tot"]["mean"] == entry["headline"]["WH"]["baseline"]["E_tot"]["mean"]
    assert (tmp_path / "runs" / "block0" / "summary_against_tuned.csv").is_file()
    assert "WH baseline +0.0 % against tuned" in ledger.with_suffix(".md").read_text()


def test_the_sealed_seeds_are_refused_by_every_other_command_path() -> None:
    from agents.evaluation.episodes import Episode, run_episode

    with pytest.raises(SealedPopulationError):
        run_episode(PaperSchedule(), Episode(TEST_SEED_START + 5, 7), {"guidance": True})


def test_a_runs_evaluations_rank_best_return_first_and_skip_any_with_a_stop(tmp_path: Path) -> None:
    from agents.select_model import ranked_evaluations

    np.savez(
        tmp_path / "evaluations.npz",
        timesteps=[40_000, 80_000, 120_000, 160_000],
        results=[[-30.0, -32.0], [-20.0, -22.0], [-10.0, -500.0], [-25.0, -25.0]],
        safety_stop=[[0, 0], [0, 0], [0, 1], [0, 0]],
    )
    assert ranked_evaluations(tmp_path) == [(80_000, -21.0), (160_000, -25.0), (40_000, -31.0)]
