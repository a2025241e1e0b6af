"""The near zone's contact law without guidance: its air level above a height, its contact level
within it (or within reach of it at the tip's speed), and the ramps between them, against the
numbers worked out by hand from the parameters; the law's space in the tuner."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import optuna
import pytest

from agents.policies.paper import PaperSchedule
from agents.policies.tuned import PAPER_PARAMETERS, ScheduleParameters, TunedSchedule, load_schedules
from drill_env.errors import BadValueError
from drill_env.rl.actions import damping_from_action
from drill_env.rl.observation import OBSERVATION_NAMES
from tuning.space import paper_point, schedule_point, suggest

LAW = ScheduleParameters(
    near_damping_without_guidance=(1000.0, 20.0),
    near_air_damping_without_guidance=(300.0, 8.0),
    near_contact_height=0.010,
    near_contact_time=0.3,
    near_contact_ramp_time=0.0,
)


def _near(height: float, speed: float = 0.0, applied: tuple[float, float] = (1000.0, 20.0)) -> np.ndarray:
    """A near-zone observation without guidance: the tip ``height`` above the target, moving at
    ``speed`` (world x), the applied damping ``applied``."""
    observation = np.zeros(len(OBSERVATION_NAMES))
    observation[OBSERVATION_NAMES.index("phase_near")] = 1.0
    observation[OBSERVATION_NAMES.index("distance")] = max(height, 0.02)
    observation[OBSERVATION_NAMES.index("tip_z")] = height
    observation[OBSERVATION_NAMES.index("tip_vx")] = speed
    observation[OBSERVATION_NAMES.index("log_damping")] = np.log10(applied[0])
    observation[OBSERVATION_NAMES.index("log_rotational_damping")] = np.log10(applied[1])
    return observation


def _asked(policy: TunedSchedule, observations: list[np.ndarray]) -> list[tuple[float, float]]:
    state, asked = None, []
    for observation in observations:
        action, state = policy.predict(observation, state)
        asked.append(tuple(damping_from_action(action)))
    return asked


def test_air_level_above_the_height_and_contact_level_within_reach() -> None:
    """Held still at 30 mm the tip is above 10 mm + 0 s of travel: the air level (300, 8) after the
    near ramp of 1 s from the applied (1000, 20), 70 N s/m and 1.2 N m s/rad a 0.1 s step. At
    0.1 m/s the reach is 10 + 30 = 40 mm, above the tip: the contact level at once (ramp 0)."""
    policy = TunedSchedule(PAPER_PARAMETERS, without_guidance=LAW)
    asked = _asked(policy, [_near(0.030)] * 12)
    expected = [(1000 - 70 * min(k, 10), 20 - 1.2 * min(k, 10)) for k in range(1, 13)]
    np.testing.assert_allclose(asked, expected, rtol=1e-5)
    moving = _asked(policy, [_near(0.030, applied=(300.0, 8.0))] * 12 + [_near(0.030, speed=0.1)])
    np.testing.assert_allclose(moving[-1], (1000.0, 20.0), rtol=1e-5)
    # Still and below the height: the contact level, also at once.
    below = _asked(policy, [_near(0.030, applied=(300.0, 8.0))] * 12 + [_near(0.008)])
    np.testing.assert_allclose(below[-1], (1000.0, 20.0), rtol=1e-5)


def test_contact_ramp_and_guided_observations() -> None:
    """A contact ramp of 0.5 s from the air level 300 climbs 140 N s/m a step. With guidance, or
    with the height at 0 (the paper), the near zone is its one level whatever the height."""
    slow = TunedSchedule(
        PAPER_PARAMETERS,
        without_guidance=ScheduleParameters(**{**LAW.to_dict(), "near_contact_ramp_time": 0.5}),
    )
    asked = _asked(slow, [_near(0.030)] * 12 + [_near(0.005, applied=(300.0, 8.0))] * 3)
    np.testing.assert_allclose([a[0] for a in asked[-3:]], [440.0, 580.0, 720.0], rtol=1e-5)
    guided = _near(0.030)
    guided[OBSERVATION_NAMES.index("haptic_guidance")] = 1.0
    law_everywhere = TunedSchedule(LAW)
    np.testing.assert_allclose(_asked(law_everywhere, [guided] * 12)[-1], LAW.near_damping, rtol=1e-5)
    paper = PaperSchedule()
    for height in (0.005, 0.030, 0.080):
        tuned = _asked(TunedSchedule(PAPER_PARAMETERS), [_near(height)] * 3)
        np.testing.assert_allclose(tuned, _asked(paper, [_near(height)] * 3), rtol=1e-9)


def test_bad_law_values_and_old_files(tmp_path) -> None:
    for name, value in (("near_contact_height", -0.01), ("near_contact_time", float("nan"))):
        with pytest.raises(BadValueError, match=name):
            ScheduleParameters(**{name: value})
    with pytest.raises(BadValueError, match="near_air_damping_without_guidance"):
        ScheduleParameters(near_air_damping_without_guidance=(-1.0, 5.0))
    # A file written before the law: it loads with the law off.
    document = {"kind": "drill_env damping schedule", "version": 2, "parameters": {"near_radius": 0.1}}
    path = tmp_path / "old.json"
    path.write_text(json.dumps(document))
    (loaded, without) = load_schedules(path)
    assert loaded.near_contact_height == 0.0 and without is None


def test_contact_space_holds_the_paper_and_refuses_guidance() -> None:
    """The space's paper point plays Table I (its air level is the near level, so the height does
    nothing); a schedule with the law comes back from its point; the space is for WOH only."""
    drawn = suggest(
        optuna.trial.FixedTrial(paper_point("approach_contact", False)), "approach_contact", False
    )
    paper = PaperSchedule()
    for height in (0.002, 0.030):
        observations = [_near(height, applied=(100.0, 5.0))] * 12
        np.testing.assert_allclose(
            _asked(TunedSchedule(without_guidance=drawn), observations),
            _asked(paper, observations),
            rtol=1e-9,
        )
    again = suggest(
        optuna.trial.FixedTrial(schedule_point(LAW, "approach_contact", False)), "approach_contact", False
    )
    for name in ("near_air_damping_without_guidance", "near_contact_height", "near_contact_time"):
        assert getattr(again, name) == pytest.approx(getattr(LAW, name))
    with pytest.raises(ValueError, match="without guidance"):
        suggest(optuna.trial.FixedTrial(paper_point("approach_contact", False)), "approach_contact", True)
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "tuning.study",
            "--space",
            "approach_contact",
            "--guidance",
            "true",
            "--n-trials",
            "1",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2 and "--guidance false" in result.stderr


def test_armed_space_keeps_the_contact_level_ahead_of_a_fast_approach() -> None:
    """In ``approach_armed`` every schedule reaches its contact level in time for the fastest
    first approach seen (0.29 m/s): a contact time of at least 0.3 s puts the contact level 87 mm
    ahead of the sheet's 10 mm plus height, and the ramp up to it is at most 0.2 s. A schedule of
    the unarmed space (contact time 0, ramp 0.9 s) comes back clipped into those ranges."""
    unarmed = ScheduleParameters(**{**LAW.to_dict(), "near_contact_time": 0.0, "near_contact_ramp_time": 0.9})
    armed = suggest(
        optuna.trial.FixedTrial(schedule_point(unarmed, "approach_armed", False)), "approach_armed", False
    )
    assert armed.near_contact_time == pytest.approx(0.3) and armed.near_contact_ramp_time == pytest.approx(
        0.2
    )
    policy = TunedSchedule(PAPER_PARAMETERS, without_guidance=armed)
    # 60 mm above the target at 0.29 m/s: within reach (10 + 87 mm), so the contact level, after
    # two 0.1 s steps of the 0.2 s ramp from the air level 300: 650 then 1000 N s/m.
    asked = _asked(policy, [_near(0.060)] * 12 + [_near(0.060, speed=0.29, applied=(300.0, 8.0))] * 2)
    np.testing.assert_allclose([a[0] for a in asked[-2:]], [650.0, 1000.0], rtol=1e-5)
