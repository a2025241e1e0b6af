"""Pushing the drill against what the parameters promise (PARAMETERS.md 7.2: a 30 N push ramped over
0.5 s, co-contraction 0 -> 0.6 within 300 ms of contact): contact felt when the bit stops under a
push, the ramp, pushing harder on a stuck bit up to what the arm gives, letting go at the
breakthrough, and a push through the bit without guidance."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.human import OperatorParameters
from drill_env.human.perception import Perceived
from drill_env.human.push import PLUNGE_PAUSE, Push
from tests.held_tool import HeldTool

PERSON = OperatorParameters()  # drilling_push 30 N, push_ramp 0.5 s, cocontraction 0.6 in 0.3 s
BIT_DOWN = np.diag([1.0, -1.0, -1.0])  # the tip frame's z, the bit, points down into the sheet
MARK = np.array([0.6, 0.0, 0.2])
PERIOD = 0.02


def seen(time: float, feed: float, tip: np.ndarray = MARK) -> Perceived:
    """The bit seen at ``tip`` moving along itself at ``feed`` [m/s]."""
    velocity = feed * BIT_DOWN[:, 2]
    return Perceived(time, tip, BIT_DOWN, velocity, tip + np.array([0.0, 0.1, 0.05]), BIT_DOWN, None)


def run(push: Push, start: float, end: float, feed: float) -> list[tuple[float, float, float]]:
    """Decide every period from ``start`` to ``end``; (time, force, co-contraction) after each."""
    trace = []
    for time in np.arange(start, end, PERIOD):
        push.update(seen(float(time), feed), MARK, float(time), PERIOD)
        trace.append((float(time), push.force, push.cocontraction))
    return trace


def pushing_on_the_sheet() -> tuple[Push, float]:
    """A push that has brought the bit onto the sheet, and when it felt it there."""
    push = Push(PERSON)
    push.begin()
    for time in np.arange(0.0, 2.0, PERIOD):
        push.update(seen(float(time), 0.0), MARK, float(time), PERIOD)
        if push.felt_contact:
            return push, float(time)
    raise AssertionError("the bit on the sheet was never felt")


def test_the_bit_stopped_under_a_push_is_felt_on_the_sheet_after_a_moment() -> None:
    push, felt = pushing_on_the_sheet()
    assert 0.3 < felt <= 0.3 + 2 * PERIOD
    assert push.force <= PERSON.drilling_push


def test_the_push_ramps_to_the_drilling_push_and_the_arm_co_contracts() -> None:
    push, felt = pushing_on_the_sheet()
    trace = np.array(run(push, felt + PERIOD, felt + 1.0, feed=0.002))  # drilling along at 2 mm/s
    since = trace[:, 0] - felt
    assert np.all(trace[since < 0.9 * PERSON.push_ramp, 1] < PERSON.drilling_push)
    np.testing.assert_allclose(trace[since >= PERSON.push_ramp, 1], PERSON.drilling_push)
    assert np.all(trace[since < 0.9 * PERSON.cocontraction_rise, 2] < PERSON.cocontraction)
    np.testing.assert_allclose(trace[since >= PERSON.cocontraction_rise, 2], PERSON.cocontraction)


def test_a_stuck_bit_is_pushed_harder_up_to_what_the_arm_can_give() -> None:
    push, felt = pushing_on_the_sheet()
    trace = np.array(run(push, felt + PERIOD, felt + 30.0, feed=0.0))
    assert trace[trace[:, 0] < felt + 1.0, 1].max() <= PERSON.drilling_push
    assert trace[-1, 1] > PERSON.drilling_push
    assert trace[:, 1].max() <= 0.9 * max(PERSON.force_cap, PERSON.drilling_push) + 1e-12


def test_the_breakthrough_stops_the_push_and_the_person_holds_still_before_leaning_in() -> None:
    push, felt = pushing_on_the_sheet()
    run(push, felt + PERIOD, felt + 1.0, feed=0.002)
    plunge = felt + 1.0
    push.update(seen(plunge, 0.02), MARK, plunge, PERIOD)  # the bit gives way
    assert push.force == 0.0 and push.cocontraction == 0.0
    pause = np.array(run(push, plunge + PERIOD, plunge + PLUNGE_PAUSE - PERIOD / 2, feed=0.0))
    assert np.all(pause[:, 1] == 0.0)
    again = np.array(run(push, plunge + PLUNGE_PAUSE, plunge + PLUNGE_PAUSE + 1.0, feed=0.002))
    assert again[-1, 1] == pytest.approx(PERSON.drilling_push)


def test_without_guidance_the_push_goes_through_the_bit_and_with_it_the_robot_takes_the_moment() -> None:
    push, _ = pushing_on_the_sheet()
    handle = MARK + np.array([0.0, 0.12, 0.08])
    tool = HeldTool(
        tip_position=MARK.copy(), tip_rotation=BIT_DOWN, handle_position=handle, handle_rotation=BIT_DOWN
    )
    lateral = np.array([1.0, 0.0, 0.0])
    by_hand = push.hand_target(tool, lateral, guided=False)
    np.testing.assert_allclose(by_hand.push, push.force * BIT_DOWN[:, 2], atol=1e-12)  # no sideways push
    moment_about_tip = by_hand.push_torque + np.cross(handle - MARK, by_hand.push)
    np.testing.assert_allclose(moment_about_tip, 0.0, atol=1e-12)
    assert push.hand_target(tool, lateral, guided=True).push_torque is None


def test_the_hand_keeps_its_place_sideways_and_follows_the_feed_a_reaction_delay_ahead() -> None:
    sideways_pusher = Push(OperatorParameters(lateral_push_fraction=0.1))
    sideways_pusher.force = 30.0
    handle = MARK + np.array([0.0, 0.12, 0.08])
    tool = HeldTool(tip_position=MARK.copy(), tip_rotation=BIT_DOWN, handle_position=handle.copy())
    first = sideways_pusher.hand_target(tool, np.array([1.0, 0.0, 0.0]), guided=True)
    np.testing.assert_array_equal(first.position, handle)  # anchored where pushing began
    np.testing.assert_allclose(first.push, [3.0, 0.0, -30.0], atol=1e-12)  # 10 % sideways
    tool.handle_position = handle + np.array([0.004, 0.0, -0.002])  # pushed aside 4 mm, fed 2 mm
    later = sideways_pusher.hand_target(tool, np.array([1.0, 0.0, 0.0]), guided=True)
    np.testing.assert_allclose(later.position, handle + np.array([0.0, 0.0, -0.002]), atol=1e-12)
    tool.handle_twist = np.array([0.0, 0.0, -0.01, 0.0, 0.0, 0.0])  # feeding at 1 cm/s
    feeding = sideways_pusher.hand_target(tool, np.array([1.0, 0.0, 0.0]), guided=True)
    ahead = 0.01 * PERSON.reaction_delay  # the intent is where the feed will be a reaction delay on
    np.testing.assert_allclose(feeding.position, handle + np.array([0.0, 0.0, -0.002 - ahead]), atol=1e-12)
    np.testing.assert_allclose(feeding.velocity, [0.0, 0.0, -0.01], atol=1e-15)


def test_the_adaptive_person_follows_the_feed_as_seen_so_the_arm_damps_it() -> None:
    """A voluntary intent can only follow what was seen a reaction delay ago: at a steady feed v the
    adaptive person's intent lags the handle by v times the delay, so the arm's stiffness pulls
    against the feed (K_h delay v, a damper). The fixed-pace person's leads it by as much, a force
    with the feed: negative damping (push.py's module doc), with which unguided sessions ended on
    the oscillation stop while the bit sat in the sheet."""
    feed, delay = 0.01, PERSON.reaction_delay
    handle = MARK + np.array([0.0, 0.1, 0.05])
    offsets = {}
    for follows_seen in (True, False):
        push = Push(PERSON, follows_seen=follows_seen)
        push.begin()
        tool = HeldTool(tip_position=MARK.copy(), tip_rotation=BIT_DOWN, handle_position=handle.copy())
        push.hand_target(tool, np.array([1.0, 0.0, 0.0]), guided=True)  # anchored here
        # One second of feeding along the bit (down), seen a reaction delay late.
        bit = BIT_DOWN[:, 2]
        now = 1.0
        tool.handle_position = handle + feed * now * bit
        tool.tip_position = MARK + feed * now * bit
        tool.handle_twist = np.concatenate([feed * bit, np.zeros(3)])
        was = seen(now - delay, feed, MARK + feed * (now - delay) * bit)
        push.update(was, MARK, now, PERIOD)
        target = push.hand_target(tool, np.array([1.0, 0.0, 0.0]), guided=True)
        offsets[follows_seen] = float((target.position - tool.handle_position) @ bit)
        np.testing.assert_allclose(target.velocity, feed * bit, atol=1e-15)  # the feed seen: steady
    assert offsets[True] == pytest.approx(-feed * delay, rel=1e-9)  # behind the feed: resists it
    assert offsets[False] == pytest.approx(feed * delay, rel=1e-9)  # ahead of it: pushes it on
