"""Sub-movements of the simulated person against Flash & Hogan's minimum-jerk profile
(PARAMETERS.md 3.3): x(t) = x0 + (xf - x0)(10 tau^3 - 15 tau^4 + 6 tau^5), v_peak = 1.875 D/T."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.human.movement import (
    Movement,
    aim_with_noise,
    plan_correction,
    plan_movement,
    stalled,
    stalled_off_goal,
)
from drill_env.rotations import rotation_from_vector
from tests.held_tool import HeldTool

START_TIME = 2.0
DURATION = 1.5
START = np.array([0.1, -0.2, 0.3])
DIRECTION = np.array([1.0, 2.0, -2.0]) / 3.0
DISTANCE = 0.2


def straight_reach() -> Movement:
    return Movement(START_TIME, DURATION, START.copy(), START + DISTANCE * DIRECTION, np.eye(3), np.zeros(3))


def handle_path(movement: Movement, tool: HeldTool, times: np.ndarray) -> np.ndarray:
    return np.array([movement.handle_target(tool, float(t)).position for t in times])


def test_the_tip_follows_the_flash_hogan_polynomial_on_a_straight_line() -> None:
    tool = HeldTool()  # handle at the tip: the handle's path is the tip's
    tau = np.linspace(0.0, 1.0, 41)
    path = handle_path(straight_reach(), tool, START_TIME + tau * DURATION)
    flash_hogan = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    np.testing.assert_allclose(path, START + np.outer(flash_hogan, DISTANCE * DIRECTION), atol=1e-12)


def test_peak_speed_is_1875_distance_over_duration_at_mid_time() -> None:
    dt = 1e-4
    times = START_TIME + np.arange(0.0, DURATION + dt / 2, dt)
    path = handle_path(straight_reach(), HeldTool(), times)
    speed = np.linalg.norm(np.diff(path, axis=0), axis=1) / dt
    middle = 0.5 * (times[1:] + times[:-1])
    assert speed.max() == pytest.approx(1.875 * DISTANCE / DURATION, rel=1e-6)
    assert middle[np.argmax(speed)] - START_TIME == pytest.approx(DURATION / 2, abs=dt)
    # It starts and ends at rest, without a jump in acceleration (jerk is minimal, not infinite).
    assert speed[0] < 1e-6 and speed[-1] < 1e-6
    acceleration = np.diff(speed) / dt
    assert abs(acceleration[0]) < 1e-3 and abs(acceleration[-1]) < 1e-3


def test_the_commanded_velocity_is_the_rate_of_the_commanded_position() -> None:
    movement, tool, dt = straight_reach(), HeldTool(), 1e-6
    for tau in (0.1, 0.35, 0.5, 0.8):
        t = START_TIME + tau * DURATION
        before, after = handle_path(movement, tool, np.array([t - dt, t + dt]))
        rate = (after - before) / (2 * dt)
        np.testing.assert_allclose(movement.handle_target(tool, t).velocity, rate, atol=1e-8)


def test_the_movement_holds_its_ends_outside_its_time() -> None:
    movement, tool = straight_reach(), HeldTool()
    before, after = handle_path(movement, tool, np.array([START_TIME - 1.0, START_TIME + DURATION + 1.0]))
    np.testing.assert_array_equal(before, movement.start_tip)
    np.testing.assert_allclose(after, movement.goal_tip, atol=1e-15)


def test_a_turn_about_the_tip_swings_the_handle_on_a_circle_round_it() -> None:
    tip = np.array([0.5, 0.1, 0.2])
    offset = np.array([0.0, 0.12, -0.05])  # the side handle, seen from the tip
    angle = np.deg2rad(30.0)
    turn = Movement(0.0, 1.0, tip.copy(), tip.copy(), np.eye(3), np.array([angle, 0.0, 0.0]))
    tool = HeldTool(tip_position=tip, handle_position=tip + offset)
    dt = 1e-6
    for tau in (0.0, 0.25, 0.5, 0.75, 1.0):
        target = turn.handle_target(tool, tau)
        lever = target.position - tip
        assert np.linalg.norm(lever) == pytest.approx(np.linalg.norm(offset), rel=1e-12)
        turned = np.arctan2(np.linalg.norm(np.cross(offset, lever)), offset @ lever)
        assert turned == pytest.approx(angle * (10 * tau**3 - 15 * tau**4 + 6 * tau**5), abs=1e-12)
        if 0.0 < tau < 1.0:
            before, after = (turn.handle_target(tool, t).position for t in (tau - dt, tau + dt))
            np.testing.assert_allclose(target.velocity, (after - before) / (2 * dt), atol=1e-7)


@pytest.mark.parametrize(
    ("distance", "times_movement_time"),
    [(0.2, 1.0), (0.4, np.sqrt(2.0)), (0.1, np.sqrt(0.5)), (0.02, 0.4), (5.0, 1.6)],
)
def test_a_02m_reach_takes_the_movement_time_others_as_the_square_root_within_04_to_16_times(
    distance: float, times_movement_time: float
) -> None:
    movement = plan_movement(np.zeros(3), np.eye(3), np.array([distance, 0.0, 0.0]), np.eye(3), 0.0, 1.5)
    assert movement.duration == pytest.approx(1.5 * times_movement_time, rel=1e-12)


def test_a_30_degree_turn_takes_the_movement_time() -> None:
    turned = rotation_from_vector(np.array([0.0, np.deg2rad(30.0), 0.0]))
    movement = plan_movement(np.zeros(3), np.eye(3), np.zeros(3), turned, 0.0, 1.5)
    assert movement.duration == pytest.approx(1.5, rel=1e-12)
    np.testing.assert_allclose(movement.goal_rotation(), turned, atol=1e-12)


def test_done_when_its_time_is_over_and_stalled_when_the_tool_rests_off_goal() -> None:
    movement = straight_reach()
    end = START_TIME + DURATION
    assert not movement.done(end - 1e-9) and movement.done(end)
    resting, moving = np.array([0.004, 0.0, 0.0]), np.array([0.006, 0.0, 0.0])
    assert not stalled(movement, resting, end - 0.01)
    assert stalled(movement, resting, end) and not stalled(movement, moving, end)
    sideways = np.array([0.0, 1.0, 0.0])
    near, far = movement.goal_tip + 0.014 * sideways, movement.goal_tip + 0.016 * sideways
    assert not stalled_off_goal(movement, near, resting, movement.goal_tip, end)
    assert stalled_off_goal(movement, far, resting, movement.goal_tip, end)
    assert stalled(None, resting, 0.0)  # no movement at all: nothing under way


def test_a_correction_starts_at_the_intent_and_overshoots_by_the_lag() -> None:
    previous = straight_reach()
    lag = np.array([0.0, -0.01, 0.02])
    seen_tip = previous.goal_tip - lag  # the tool hangs back behind where the hand meant it to be
    correction = plan_correction(
        previous, seen_tip, np.eye(3), previous.goal_tip, np.eye(3), now=5.0, movement_time=1.5
    )
    np.testing.assert_array_equal(correction.start_tip, previous.goal_tip)
    np.testing.assert_allclose(correction.goal_tip, previous.goal_tip + lag, atol=1e-15)
    assert correction.start_time == 5.0 and correction.duration == pytest.approx(0.75)


def test_endpoint_noise_scatters_the_goal_by_the_persons_spread() -> None:
    rng = np.random.default_rng(4)
    tips, tilts = [], []
    for _ in range(4000):
        tip, rotation = aim_with_noise(np.zeros(3), np.eye(3), rng, 0.005, np.deg2rad(2.0))
        tips.append(tip)
        tilts.append(np.arccos(np.clip(rotation[2, 2], -1.0, 1.0)))
    np.testing.assert_allclose(np.std(tips, axis=0), 0.005, rtol=0.05)
    # The tilt of the bit is the length of a 2-D normal vector (Rayleigh): its RMS is sqrt(2) sigma.
    assert np.sqrt(np.mean(np.square(tilts))) == pytest.approx(np.sqrt(2.0) * np.deg2rad(2.0), rel=0.05)
