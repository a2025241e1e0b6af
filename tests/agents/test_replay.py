"""``python -m agents.replay``: one person's session told phase by phase, the evaluation's own
episode, and the sealed population refused."""

from __future__ import annotations

import numpy as np
import pytest

from agents.evaluation.episodes import Episode, run_episode
from agents.policies.paper import PaperSchedule
from agents.replay import main, segments
from drill_env.task.guidance import PHASE_NAMES, Phase


def test_segments_group_the_steps_by_phase_and_count_a_hole_per_retraction() -> None:
    order = [Phase.FREE, Phase.NEAR, Phase.RETRACT, Phase.FREE, Phase.RETRACT, Phase.DONE]
    phase = np.repeat(np.array([int(p) for p in order]), 2)
    time = np.arange(len(phase)) * 0.1
    damping = np.arange(len(phase), dtype=float) * 10.0
    found = segments(time, phase, damping, damping / 100.0, damping / 10.0)
    assert [(s.phase, s.hole) for s in found] == [
        ("free", 1),
        ("near", 1),
        ("retract", 1),
        ("free", 2),
        ("retract", 2),
        ("done", 2),
    ]
    assert (found[1].start, found[1].end) == pytest.approx((0.2, 0.3))
    assert (found[1].damping_low, found[1].damping_high) == (20.0, 30.0)
    assert found[1].peak_oscillation_power == 0.3
    assert found[1].peak_contact_force == 3.0


def test_a_replay_is_the_evaluations_episode_and_walks_the_guidance_phases(capsys) -> None:
    operator = 1_100_814  # a fast, strong person: the paper's schedule rings to 35 N^2 at a lock
    assert main(["--policy", "baseline", "--operator", str(operator), "--guidance", "on"]) == 0
    text = capsys.readouterr().out
    record = run_episode(PaperSchedule(), Episode(operator, operator * 100), {"guidance": True})
    assert record["termination"] == "done"
    assert f"done at {record['t_tot']:.2f} s" in text
    assert f"E_tot {record['E_tot']:.2f} J" in text
    rows = [line.split(" | ") for line in text.splitlines() if line.startswith("| ") and "[s]" not in line]
    phases = [(row[2], int(row[3])) for row in rows]
    # With guidance every hole is approached, locked and aligned, drilled and left (the paper's Sec. III).
    holes = [(name, hole) for hole in (1, 2, 3) for name in PHASE_NAMES[:-1]]
    assert phases == [*holes, ("done", 3)]
    # Sampled at the policy's 10 Hz, the 1 s window's mean peaks within a step's change of the
    # metric's peak over every tick, and never above it.
    sampled_peak = max(float(row[5].strip(" |")) for row in rows)
    assert 0.8 * record["peak_oscillation_power"] <= sampled_peak <= record["peak_oscillation_power"] + 0.05
    # The sheet pushes on the bit only once it is there: nothing in the first reach, and while
    # drilling a thrust above the chisel edge's threshold of Machinery's Handbook for the 3 mm bit in
    # aluminium (0.007 K_d D^2 J = 0.007 * 7000 * 3^2 * 0.030 = 13.2 N) and below its thrust at
    # 0.02 mm/rev, a feed of 1 mm/s at 3000 rpm (63 N, PARAMETERS.md 4.1).
    contact = {(row[2], int(row[3])): float(row[6].strip(" |")) for row in rows}
    assert contact[("free", 1)] == 0.0
    for hole in (1, 2, 3):
        assert 13.2 < contact[("drill", hole)] < 63.0


def test_a_person_of_the_sealed_test_population_is_refused(capsys) -> None:
    assert main(["--policy", "baseline", "--operator", "10000005"]) == 2
    assert "sealed test population" in capsys.readouterr().err


def test_an_unknown_policy_and_a_trial_out_of_range_name_themselves(capsys) -> None:
    with pytest.raises(SystemExit) as exited:
        main(["--policy", "nonesuch", "--operator", "1000000"])
    assert exited.value.code == 2
    assert "nonesuch" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exited:
        main(["--policy", "baseline", "--operator", "1000000", "--trial", "100"])
    assert exited.value.code == 2
    assert "--trial in 0-99" in capsys.readouterr().err
