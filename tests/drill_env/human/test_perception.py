"""What the simulated person sees: the tool and the display a reaction delay late (PARAMETERS.md
3.3), and the error bars read with noise and judged by the longer one."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.human import HumanOperator, OperatorParameters
from drill_env.human.perception import DelayedPerception, DisplayReading, bar_error, read_bars
from drill_env.task.guidance import Display, Phase
from drill_env.task.targets import make_target
from tests.held_tool import HeldTool

# Times on a binary grid (operator period 1/64 s, delay 12 periods), so that "exactly" is exact.
PERIOD = 1.0 / 64.0
DELAY = 12 * PERIOD
CHANGE = 1.0


def test_a_change_of_the_tool_is_seen_exactly_the_delay_later_not_earlier() -> None:
    perception = DelayedPerception(DELAY)
    first_seen = None
    for k in range(160):
        now = k * PERIOD
        moved = now >= CHANGE
        tool = HeldTool(time=now, tip_position=np.array([0.01 if moved else 0.0, 0.0, 0.0]))
        seen = perception.sense(tool, None)
        # Always the newest record at least the delay old (the first one while the episode is younger).
        assert seen.time == max(0.0, now - DELAY)
        if first_seen is None and seen.tip[0] > 0.0:
            first_seen = now
    assert first_seen == CHANGE + DELAY


def test_the_self_paced_person_sees_motion_by_displacement_not_a_vibrations_speed() -> None:
    """Over a 0.1 s window: a 12 Hz vibration of 0.1 mm (7.5 mm/s at its peak, above the 5 mm/s
    "at rest") looks still; a steady 2 cm/s drift is seen at 2 cm/s, a reaction delay late."""
    from drill_env.human.movement import AT_REST
    from drill_env.human.perception import MOTION_WINDOW

    perception = DelayedPerception(DELAY, MOTION_WINDOW)
    instant = DelayedPerception(DELAY)
    omega = 2 * np.pi * 12.0
    seen_speeds, instant_speeds = [], []
    for k in range(200):
        now = k * PERIOD
        tip = np.array([1e-4 * np.sin(omega * now), 0.0, 0.0])
        twist = np.array([1e-4 * omega * np.cos(omega * now), 0.0, 0.0, 0.0, 0.0, 0.0])
        tool = HeldTool(time=now, tip_position=tip, tip_twist=twist)
        seen_speeds.append(np.linalg.norm(perception.sense(tool, None).tip_velocity))
        instant_speeds.append(np.linalg.norm(instant.sense(tool, None).tip_velocity))
    assert max(seen_speeds[40:]) < 0.5 * AT_REST < AT_REST < max(instant_speeds[40:])
    drifting = DelayedPerception(DELAY, MOTION_WINDOW)
    for k in range(100):
        now = k * PERIOD
        tool = HeldTool(time=now, tip_position=np.array([0.0, 0.02 * now, 0.0]))
        seen = drifting.sense(tool, None)
    assert seen.time == pytest.approx(now - DELAY)
    np.testing.assert_allclose(seen.tip_velocity, [0.0, 0.02, 0.0], rtol=1e-9, atol=1e-12)


def test_what_was_seen_stays_as_it_was_when_the_tool_moves_on() -> None:
    perception = DelayedPerception(DELAY)
    tool = HeldTool(time=0.0, tip_position=np.array([0.1, 0.2, 0.3]))
    seen = perception.sense(tool, None)
    tool.tip_position[:] = 0.0  # the cell writes its state in place
    np.testing.assert_array_equal(seen.tip, [0.1, 0.2, 0.3])


def test_the_operator_lets_go_a_reaction_delay_after_the_display_asks_it_to() -> None:
    """WH: the display switches to the robot's alignment; the hand leaves the handle when the
    person has seen it, a reaction delay later."""
    target = make_target(np.array([0.6, 0.0, 0.2]), np.array([0.0, 0.0, 1.0]), 20.0, 30.0)
    operator = HumanOperator(OperatorParameters(reaction_delay=DELAY))
    operator.reset(np.random.default_rng(0))
    tool = HeldTool(tip_position=np.array([0.3, 0.2, 0.4]), handle_position=np.array([0.3, 0.3, 0.4]))
    released_at = None
    for k in range(160):
        tool.time = k * PERIOD
        phase = Phase.ALIGN if tool.time >= CHANGE else Phase.NEAR
        command = operator.act(tool, Display(phase, True, 0, target, hands_off=phase == Phase.ALIGN))
        if not command.grasp:
            released_at = tool.time
            break
    assert released_at == CHANGE + DELAY


def test_the_longer_bar_decides_and_the_azimuth_bar_is_read_as_an_angle() -> None:
    # At a small polar angle the azimuth bar shows large numbers for small tilts; it is read as is.
    assert bar_error((np.deg2rad(1.0), np.deg2rad(-4.0))) == pytest.approx(np.deg2rad(4.0))
    assert bar_error((np.deg2rad(-2.5), np.deg2rad(0.5))) == pytest.approx(np.deg2rad(2.5))


def test_the_bars_are_read_unbiased_with_the_persons_reading_noise() -> None:
    rng = np.random.default_rng(11)
    shown = (np.deg2rad(4.0), np.deg2rad(-7.0))
    noise = np.deg2rad(1.5)
    readings = np.array([read_bars(shown, noise, rng) for _ in range(4000)])
    np.testing.assert_allclose(readings.mean(axis=0), shown, atol=4 * noise / np.sqrt(4000))
    np.testing.assert_allclose(readings.std(axis=0), noise, rtol=0.05)


def test_reading_the_bars_takes_the_reading_time_with_the_tool_at_rest() -> None:
    """The self-paced person reads the display for their reading time, counted from when the tool
    is at rest; a tool that moves starts the reading again, and a reading done starts afresh."""
    reading = DisplayReading(0.99)  # just under 50 periods, clear of rounding at 1.0
    times = np.arange(0.0, 4.0, 0.02)
    at_rest = (times < 0.5) | (times >= 0.7)  # moving between 0.5 and 0.7 s
    done = [t for t, rest in zip(times, at_rest, strict=True) if reading.done(float(t), bool(rest))]
    # Rest from 0 to 0.5 s is not enough; from 0.7 s on, done at 1.7 s; each next reading starts
    # at the next decision and takes as long.
    np.testing.assert_allclose(done, [1.7, 2.72, 3.74], atol=1e-9)
