"""The inner loop at the edges of the workspace: joint limits and singularities as constraints.

Each case holds a scripted push at the handle for 5 s, from rest, from one of three postures, with
the workpiece moved out of reach (so that only the arm's own limits stop it). Every 10 ticks the
tip's twist (``cell.tip_twist``, from the measured joint rates) is compared with the twist the
inner loop is executing (``cell.reference_twist``, the admittance's output after the command
latency). That one, not the admittance's own velocity, is the reference: it is what the inverse
kinematics is asked to deliver at that tick, and while it rises (every push starts from rest) it
is the smaller of the two, so the check is the stricter; the tip follows it through the joint
servos. Linear velocities are compared; angular speed is checked too (the original failure turned
the tool at 0.9 rad/s with rotation locked).

The first 0.1 s are left out: at the onset of a push the hand's force deflects the joint servos
(their finite stiffness) before the admittance reference, 5 ms late and filtered, has risen. That
motion is the joint impedance's, not the inverse kinematics'.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from drill_env.sim import ik
from drill_env.sim.cell import DrillingCell
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.robot import HOME_POSTURE, POSITION_LIMITS, VELOCITY_LIMITS, InnerLoopConfig
from drill_env.sim.workpiece import WorkpiecePose

POSTURES = {
    "home": HOME_POSTURE,
    # The tip at (0.35, 0, 0.30), drill down: the elbow bent 0.5 rad more than at home.
    "bent": np.array([0.0, -0.1214, 0.0, -1.7807, 0.0, 1.4823, 0.0]),
    # Home turned 0.9 rad about joint 1: the tip at (0.28, 0.35, 0.40), drill down.
    "turned": HOME_POSTURE + np.array([0.9, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
}
OUT_OF_REACH = WorkpiecePose(position=(1.8, 1.8, 0.2))
"""Where the workpiece cannot be touched."""

DAMPING = 100.0
LOCKED = 1e4
"""Rotational damping that holds the tool's orientation [N m s/rad]."""
FREE_ROTATION = 5.0
"""The paper's free-motion rotational damping [N m s/rad]."""
SECONDS = 5.0
SAMPLE_TICKS = 10
ONSET = 0.1
"""Seconds left out at the start (see the module docstring)."""
NEAR_LIMIT = np.deg2rad(2.0)

FORCE = 25.0
DOWN_FROM_HOME_HEIGHT = 10.0
"""Pushing down from 0.4 m (home and turned) harder than 10 N takes the drill into the floor within
5 s: a collision, not a limit of the arm."""
TORQUE = 3.0


@dataclass(frozen=True)
class Case:
    posture: str
    wrench: tuple[float, ...]
    reaches_limit: bool
    """Whether some joint must come within 2 degrees of its limit (the constraint is exercised)."""

    @property
    def rotation_locked(self) -> bool:
        return not any(self.wrench[3:])

    def __str__(self) -> str:
        axis = int(np.flatnonzero(self.wrench)[0])
        sign = "+" if self.wrench[axis] > 0 else "-"
        kind = "force" if axis < 3 else "torque"
        return f"{self.posture}-{sign}{'xyz'[axis % 3]}-{kind}"


def _push(axis: int, value: float) -> tuple[float, ...]:
    wrench = [0.0] * 6
    wrench[axis] = value
    return tuple(wrench)


def _cases() -> list[Case]:
    # Which pushes take a joint to its stop within 5 s; the others end at a singularity (the
    # stretched arm, "bent" along +x and +-y), or do not get that far (down from 0.4 m at 10 N;
    # turning about the bit's axis, 108 degrees).
    limited = {
        "home": {"+x", "-x", "+y", "-y", "+z", "+Tx", "-Tx", "+Ty", "-Ty"},
        "bent": {"-x", "+z", "-z", "+Tx", "-Tx", "+Ty", "-Ty"},
        "turned": {"+x", "-x", "+y", "-y", "+z", "+Tx", "-Tx", "+Ty", "-Ty"},
    }
    cases = []
    for posture in POSTURES:
        for axis, name in enumerate("xyz"):
            for sign in (1.0, -1.0):
                label = f"{'+' if sign > 0 else '-'}{name}"
                force = DOWN_FROM_HOME_HEIGHT if label == "-z" and posture != "bent" else FORCE
                cases.append(Case(posture, _push(axis, sign * force), label in limited[posture]))
        for axis, name in enumerate("xyz"):
            for sign in (1.0, -1.0) if name != "z" else (1.0,):
                label = f"{'+' if sign > 0 else '-'}T{name}"
                cases.append(Case(posture, _push(3 + axis, sign * TORQUE), label in limited[posture]))
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def cell() -> DrillingCell:
    # Rigid joints: the tool follows the IK's reference exactly, whose bounds these tests check.
    return DrillingCell(None, seed=0, workpiece_pose=OUT_OF_REACH, joint_elasticity=False)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    cosine = a @ b / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def _rotation_angle(start: np.ndarray, end: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(start.T @ end) - 1.0) / 2.0, -1.0, 1.0))))


def _hold(cell: DrillingCell, case: Case) -> dict[str, float]:
    """Hold the case's push for 5 s; the worst of each checked quantity."""
    cell.operator = ScriptedWrench(np.array(case.wrench))
    cell.reset(seed=0, posture=POSTURES[case.posture])
    cell.set_damping(DAMPING, LOCKED if case.rotation_locked else FREE_ROTATION)
    start = cell.tip_rotation
    worst = {
        "speed_excess": -np.inf,
        "angular_speed_excess": -np.inf,
        "direction_error": 0.0,
        "limit_margin": np.inf,
        "reference_margin": np.inf,
        "manipulability": np.inf,
        "contacts": 0.0,
        "peak_speed": 0.0,
    }
    for _ in range(round(SECONDS / cell.dt / SAMPLE_TICKS)):
        cell.step(SAMPLE_TICKS)
        worst["limit_margin"] = min(
            worst["limit_margin"], np.min(POSITION_LIMITS - np.abs(cell.joint_positions))
        )
        worst["reference_margin"] = min(
            worst["reference_margin"], np.min(POSITION_LIMITS - np.abs(cell.joint_reference))
        )
        worst["manipulability"] = min(worst["manipulability"], cell.manipulability)
        worst["contacts"] = max(worst["contacts"], float(cell.data.ncon))
        if cell.time < ONSET:
            continue
        tip, reference = cell.tip_twist, cell.reference_twist
        speed, reference_speed = np.linalg.norm(tip[:3]), np.linalg.norm(reference[:3])
        worst["peak_speed"] = max(worst["peak_speed"], speed)
        worst["speed_excess"] = max(worst["speed_excess"], speed - (1.05 * reference_speed + 0.002))
        worst["angular_speed_excess"] = max(
            worst["angular_speed_excess"],
            np.linalg.norm(tip[3:]) - (1.05 * np.linalg.norm(reference[3:]) + 0.02),
        )
        if speed > 0.01:
            worst["direction_error"] = max(worst["direction_error"], _angle(tip[:3], reference[:3]))
    worst["rotation"] = _rotation_angle(start, cell.tip_rotation)
    worst["final_speed"] = float(np.linalg.norm(cell.tip_twist[:3]))
    return worst


@pytest.mark.parametrize("case", CASES, ids=str)
def test_pushes_at_the_edges_of_the_workspace_stay_with_the_reference(cell: DrillingCell, case: Case) -> None:
    """The tip never outruns the reference, moves the way it points, no joint passes its limit,
    and with rotation locked the tool keeps its orientation, whatever stops the arm."""
    worst = _hold(cell, case)
    assert worst["contacts"] == 0, "the arm touched something: the case tests a collision, not a limit"
    assert worst["speed_excess"] <= 0.0, worst  # |v_tip| <= 1.05 |v_ref| + 2 mm/s
    assert worst["angular_speed_excess"] <= 0.0, worst  # |w_tip| <= 1.05 |w_ref| + 0.02 rad/s
    assert worst["direction_error"] <= 10.0, worst  # degrees, while the tip moves faster than 1 cm/s
    assert worst["limit_margin"] > 0.0 and worst["reference_margin"] > 0.0, worst
    assert worst["manipulability"] >= InnerLoopConfig().manipulability_threshold, worst
    if case.rotation_locked:
        assert worst["rotation"] < 1.0, worst  # degrees over the 5 s
    if case.reaches_limit:
        assert worst["limit_margin"] < NEAR_LIMIT, worst
        # Stopped at the limit, whatever the reference asks, and still within it.
        assert worst["final_speed"] < 0.005, worst
    if not case.rotation_locked:
        return
    assert worst["peak_speed"] > 0.5 * min(abs(v) for v in case.wrench if v) / DAMPING, worst


def test_pushing_the_tool_up_from_home_stops_it_at_joint_6_without_turning_it(cell: DrillingCell) -> None:
    """The reported failure: 10 N up from home, rotation locked. The tip rose at F/b until joint 6
    reached its limit; then the clamp after the solve gave up the orientation and the tool turned
    about 40 degrees at up to 0.9 rad/s, its tip moving at 0.39 m/s, four times the reference."""
    cell.operator = ScriptedWrench(np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]))
    cell.reset(seed=0, posture=HOME_POSTURE)
    cell.set_damping(DAMPING, LOCKED)
    start = cell.tip_rotation
    speeds, turn_rates = [], []
    for _ in range(int(SECONDS / cell.dt / SAMPLE_TICKS)):
        cell.step(SAMPLE_TICKS)
        speeds.append(np.linalg.norm(cell.tip_twist[:3]))
        turn_rates.append(np.linalg.norm(cell.tip_twist[3:]))
    assert max(speeds) <= 10.0 / DAMPING * 1.05
    assert max(speeds[:140]) > 0.09  # it did rise at F/b (0.1 m/s) until 1.4 s
    assert speeds[-1] < 1e-3  # then stopped
    assert max(turn_rates[round(ONSET / cell.dt / SAMPLE_TICKS) :]) < 0.01
    assert _rotation_angle(start, cell.tip_rotation) < 0.5
    margin = np.rad2deg(POSITION_LIMITS - np.abs(cell.joint_positions))
    assert np.argmin(margin) == 5 and 0.0 < margin[5] < 2.0


def test_step_delivers_the_twist_scaled_along_itself_within_every_bound(cell: DrillingCell) -> None:
    """The compiled step on its own, at random postures (one joint near a limit) with random
    twists and the posture pull toward home: the references' twist ``J dq`` is ``s`` times the
    asked one, ``0 <= s <= 1`` (its direction kept; the posture pull stays in the null space), and
    every joint rate keeps its bounds, so no reference passes its limit. Postures below the damping
    threshold are left out: there the damped least squares, kept as the safety, is not exact."""
    rng = np.random.default_rng(0)
    config = cell.inner_loop
    margin = config.joint_limit_margin
    limits = np.stack([-POSITION_LIMITS + margin, POSITION_LIMITS - margin, VELOCITY_LIMITS])
    dt = cell.dt
    parameters = np.array([dt, config.ik_damping, config.manipulability_threshold, config.nullspace_gain])
    tip_site = cell.model.site("drill_tip").id
    checked = 0
    while checked < 300:
        q = rng.uniform(limits[0], limits[1])
        near = rng.integers(7)
        room = rng.uniform(0.0, 0.02)
        q[near] = limits[1, near] - room if rng.integers(2) else limits[0, near] + room
        cell.data.qpos[:7] = q
        mujoco.mj_kinematics(cell.model, cell.data)
        tip = cell.data.site_xpos[tip_site]
        jacobian = np.empty((6, 7))
        for j in range(7):
            jacobian[:3, j] = np.cross(cell.data.xaxis[j], tip - cell.data.xanchor[j])
            jacobian[3:, j] = cell.data.xaxis[j]
        if np.sqrt(np.linalg.det(jacobian @ jacobian.T)) < config.manipulability_threshold:
            continue
        twist = rng.normal(size=6) * rng.choice([0.05, 0.5, 5.0])
        reference = q.copy()
        ctrl = np.zeros(7)
        ik.resolved_rate_step(jacobian, twist, q, HOME_POSTURE, limits, parameters, reference, ctrl)
        rate = (reference - q) / dt
        lower, upper = np.empty(7), np.empty(7)
        ik.joint_rate_bounds(q, limits, dt, lower, upper)
        assert np.all(rate >= lower - 1e-9) and np.all(rate <= upper + 1e-9)
        assert np.all(np.abs(rate) <= limits[2] * (1.0 + 1e-12))
        assert np.all(reference >= limits[0] - 1e-12) and np.all(reference <= limits[1] + 1e-12)
        np.testing.assert_array_equal(ctrl, reference)
        delivered = jacobian @ rate
        scale = delivered @ twist / (twist @ twist)
        assert -1e-9 <= scale <= 1.0 + 1e-9
        np.testing.assert_allclose(delivered, scale * twist, atol=1e-7 * np.linalg.norm(twist) + 1e-12)
        checked += 1
    cell.reset(seed=0)
