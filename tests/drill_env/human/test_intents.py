"""The person's intents against the paper's protocol (III-C): with guidance reach, let go while the
robot aligns, push to drill, retract; without, reach, align by eye from the error bars, approach
the mark, push to drill, retract; patience relaxes the alignment tolerance (twice it after 20 s)."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.human import HELD_OUT_SEED_START, HumanOperator, OperatorParameters, sample_operator
from drill_env.human.intents import Intent, Intentions
from drill_env.human.perception import Perceived
from drill_env.session import DrillingTask
from drill_env.task.guidance import Display, Phase
from drill_env.task.targets import Target, make_target
from tests.held_tool import HeldTool

TARGET = make_target(np.array([0.6, 0.0, 0.2]), np.array([0.0, 0.0, 1.0]), 20.0, 30.0)
CALM = OperatorParameters(perception_noise=0.0, endpoint_noise=0.0, orientation_noise=0.0)
"""A person whose eyes and hands are exact, so that each step of the protocol is certain."""
FAR = TARGET.point + np.array([-0.3, 0.2, 0.25])
SIDE_HANDLE = FAR + np.array([0.0, 0.1, 0.0])
SMALL = (np.deg2rad(0.5), np.deg2rad(-0.5))
LARGE = (np.deg2rad(10.0), 0.0)


def bit_along(axis: np.ndarray) -> np.ndarray:
    """A tip frame whose z (the bit) points along ``-axis``, into the sheet."""
    z = -axis / np.linalg.norm(axis)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


BIT_ON_AXIS = bit_along(TARGET.axis)


class Walk:
    """Show a person display states and tool poses one decision at a time; keep their intents."""

    def __init__(self, params: OperatorParameters = CALM, guided: bool = False, seed: int = 0) -> None:
        self.person = Intentions(params, np.random.default_rng(seed))
        self.guided = guided
        self.intents: list[Intent] = []

    def show(
        self,
        time: float,
        tip: np.ndarray,
        phase: Phase,
        errors: tuple[float, float] | None = None,
        index: int = 0,
        rotation: np.ndarray = BIT_ON_AXIS,
        target: Target = TARGET,
    ) -> bool:
        display = Display(phase, self.guided, index, target, angle_errors=None if self.guided else errors)
        seen = Perceived(time, tip, rotation, np.zeros(3), tip, rotation, display)
        holds = self.person.decide(seen, display, time, 0.02)
        if not self.intents or self.intents[-1] != self.person.intent:
            self.intents.append(self.person.intent)
        return holds

    def movement_end(self) -> float:
        movement = self.person.movement
        assert movement is not None
        return movement.start_time + movement.duration


def test_with_guidance_the_person_reaches_lets_go_pushes_and_retracts() -> None:
    walk = Walk(guided=True)
    assert walk.show(0.0, FAR, Phase.FREE)
    assert walk.show(0.5, 0.5 * (FAR + TARGET.point), Phase.NEAR)
    assert not walk.show(2.0, TARGET.point_on_axis(0.05), Phase.ALIGN)  # hands off the robot
    assert walk.show(6.0, TARGET.point_on_axis(0.05), Phase.DRILL)
    assert walk.show(12.0, TARGET.point - 0.003 * TARGET.axis, Phase.RETRACT)
    assert walk.intents == [Intent.REACH, Intent.HANDS_OFF, Intent.PUSH, Intent.RETRACT]


def test_without_guidance_the_person_reaches_aligns_approaches_pushes_and_retracts() -> None:
    walk = Walk()
    walk.show(0.0, FAR, Phase.FREE)
    goal = walk.person.movement.goal_tip
    out = goal - TARGET.point  # the reach ends a little out from the mark, on the axis
    assert 0.0 < out @ TARGET.axis < 0.05 and np.linalg.norm(np.cross(out, TARGET.axis)) < 1e-12
    walk.show(0.5 * walk.movement_end(), 0.5 * (FAR + goal), Phase.NEAR, LARGE)
    assert walk.person.intent == Intent.REACH  # still on its way
    walk.show(walk.movement_end() + 0.1, goal, Phase.NEAR, LARGE)
    turn = walk.person.movement
    np.testing.assert_array_equal(turn.goal_tip, goal)  # aligning turns about the tip
    tilt_now = np.arccos(-BIT_ON_AXIS[:, 2] @ TARGET.normal)
    tilt_aimed = np.arccos(-turn.goal_rotation()[:, 2] @ TARGET.normal)
    assert tilt_aimed < tilt_now  # against the polar error the bar shows
    walk.show(walk.movement_end() + 0.1, goal, Phase.NEAR, SMALL)
    assert np.linalg.norm(walk.person.movement.goal_tip - TARGET.point) < 0.003  # onto the mark
    walk.show(walk.movement_end() + 0.1, TARGET.point, Phase.NEAR, SMALL)
    walk.show(30.0, TARGET.point, Phase.DRILL)
    walk.show(40.0, TARGET.point - 0.003 * TARGET.axis, Phase.RETRACT)
    back = walk.person.movement.goal_tip - (TARGET.point - 0.003 * TARGET.axis)
    assert back @ TARGET.axis > 0.05 and np.linalg.norm(np.cross(back, TARGET.axis)) < 1e-12
    walk.show(45.0, TARGET.point_on_axis(0.08), Phase.FREE, index=1)
    assert walk.intents == [
        Intent.REACH,
        Intent.FINE_ALIGN,
        Intent.APPROACH,
        Intent.PUSH,
        Intent.RETRACT,
        Intent.REACH,
    ]


def aligning_walk(errors: tuple[float, float]) -> tuple[Walk, float]:
    """A person done reaching and reading the bars for the first time, and when that was."""
    walk = Walk()
    walk.show(0.0, FAR, Phase.FREE)
    goal = walk.person.movement.goal_tip
    start = walk.movement_end() + 0.1
    walk.show(start, goal, Phase.NEAR, errors)
    return walk, start


def test_patience_accepts_twice_the_tolerance_after_20_seconds_not_before() -> None:
    errors = (1.95 * CALM.alignment_tolerance, 0.0)
    walk, start = aligning_walk(errors)
    goal = walk.person.movement.goal_tip
    for waited in (9.0, 18.0):
        walk.show(start + waited, goal, Phase.NEAR, errors)
        assert walk.person.intent == Intent.FINE_ALIGN
    walk.show(start + 20.0, goal, Phase.NEAR, errors)
    assert walk.person.intent == Intent.APPROACH


def test_a_bit_that_skids_off_the_mark_before_it_bites_is_aimed_again() -> None:
    walk, _ = aligning_walk(SMALL)
    pushing = walk.movement_end() + 0.1
    walk.show(pushing, TARGET.point, Phase.NEAR, SMALL)
    assert walk.person.intent == Intent.PUSH
    sideways = np.array([1.0, 0.0, 0.0])
    walk.show(pushing + 0.5, TARGET.point + 0.003 * sideways, Phase.NEAR, SMALL)
    assert walk.person.intent == Intent.PUSH  # 3 mm off: still on the mark
    assert walk.person.push.force > 0.0
    walk.show(pushing + 1.0, TARGET.point + 0.012 * sideways, Phase.NEAR, SMALL)
    assert walk.person.intent != Intent.PUSH and walk.person.push.force == 0.0
    assert np.linalg.norm(walk.person.movement.goal_tip - TARGET.point) < 0.003  # back to the mark


def test_a_rough_alignment_is_off_the_axis_by_the_persons_error_on_average() -> None:
    params = OperatorParameters(
        endpoint_noise=0.0, orientation_noise=0.0, rough_alignment_error=np.deg2rad(5.0)
    )
    walk = Walk(params, guided=True, seed=3)
    tilts = []
    for index in range(400):
        walk.show(float(index), FAR, Phase.FREE, index=index)
        bit = walk.person.movement.goal_rotation()[:, 2]
        tilts.append(np.arccos(np.clip(-bit @ TARGET.axis, -1.0, 1.0)))
    assert np.mean(tilts) == pytest.approx(params.rough_alignment_error, rel=0.05)


def test_the_person_stiffens_the_arm_while_aiming_by_hand_only() -> None:
    walk, _ = aligning_walk(LARGE)
    assert walk.person.aiming  # aligning by eye
    guided = Walk(guided=True)
    guided.show(0.0, FAR, Phase.FREE)
    assert not guided.person.aiming
    guided.show(5.0, TARGET.point_on_axis(0.05), Phase.DRILL)
    assert not guided.person.aiming  # the robot holds the axis: pushing, not aiming


def test_the_operator_holds_still_without_a_display_and_lets_go_once_it_sees_done() -> None:
    operator = HumanOperator(CALM)
    operator.reset(np.random.default_rng(0))
    tool = HeldTool(time=0.0, tip_position=FAR.copy(), handle_position=SIDE_HANDLE.copy())
    holding = operator.act(tool, None)
    assert holding.grasp
    np.testing.assert_array_equal(holding.position, tool.handle_position)
    np.testing.assert_array_equal(holding.feedforward, np.zeros(6))
    done = Display(Phase.DONE, False, 3, None)
    tool.time = 1.0
    assert operator.act(tool, done).grasp  # not seen yet
    tool.time = 1.0 + CALM.reaction_delay
    assert not operator.act(tool, done).grasp


def test_the_same_person_with_the_same_seed_decides_the_same() -> None:
    def commands(seed: int) -> list[np.ndarray]:
        operator = sample_operator(5)
        operator.reset(np.random.default_rng(seed))
        tool = HeldTool(tip_position=FAR.copy(), handle_position=SIDE_HANDLE.copy())
        out = []
        for k in range(50):
            tool.time = 0.02 * k
            command = operator.act(tool, Display(Phase.FREE, False, 0, TARGET))
            out.append(np.concatenate([command.position, command.tremor.ravel()]))
        return out

    first, again, other = commands(1), commands(1), commands(2)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)


@pytest.mark.parametrize(
    ("guidance", "expected"),
    [
        (True, [Intent.REACH, Intent.HANDS_OFF, Intent.PUSH, Intent.RETRACT]),
        (False, [Intent.REACH, Intent.FINE_ALIGN, Intent.APPROACH, Intent.PUSH, Intent.RETRACT]),
    ],
)
def test_in_a_session_the_first_hole_takes_the_papers_steps(guidance: bool, expected: list[Intent]) -> None:
    operator = sample_operator(HELD_OUT_SEED_START + 3)
    task = DrillingTask(operator=operator, guidance=guidance, seed=5, joint_elasticity=False)
    intents: list[Intent] = []
    while task.guidance.target_index == 0 and not task.done and not task.timed_out:
        task.step()
        if not intents or intents[-1] != operator.intent:
            intents.append(operator.intent)
    assert task.guidance.target_index == 1 and intents == expected
