"""The observation: what a real controller could know of the task, clipped to finite bounds.

:data:`OBSERVATION` is the one table of its entries; the environment's docstring table, the names
the policies index by and the observation space's bounds are all made from it, so that they cannot
drift apart. :func:`observe` reads a :class:`~drill_env.session.DrillingTask` into it.
"""

from __future__ import annotations

import math

import numpy as np

from drill_env.session import DrillingTask
from drill_env.task.guidance import Phase
from drill_env.task.pose_kernels import tip_in_frame

_REACH = 3.0
"""Bound of positions relative to the target [m]: the iiwa 7 reaches 0.8 m from its base."""
_SPEED = 5.0
"""Bound of the tip's speed [m/s]: the joint velocity limits allow ~3 m/s at full reach."""
_SPIN = 20.0
"""Bound of the tool's angular speed [rad/s]: the sum of the joint velocity limits is ~16 rad/s."""
_FORCE = 600.0
"""Bound of a sensor force [N]: the Mini45 SI-290-10 saturates at 290 N (x, y), 580 N (z)."""
_TORQUE = 60.0
"""Bound of a sensor torque about the tip or handle [N m]: the hand's force cap (at most 60 N) on
the handle's ~0.2 m lever makes 12 N m; the bound leaves room for contact transients."""

OBSERVATION = (
    ("tip_x", "tip position in the target frame, along u_d", "m", -_REACH, _REACH),
    ("tip_y", "tip position in the target frame, along v_d", "m", -_REACH, _REACH),
    ("tip_z", "tip position in the target frame, along n_d (height above the target)", "m", -_REACH, _REACH),
    ("bit_x", "bit direction in the target frame, along u_d", "-", -1.0, 1.0),
    ("bit_y", "bit direction in the target frame, along v_d", "-", -1.0, 1.0),
    ("bit_z", "bit direction in the target frame, along n_d (-1: pointing into the surface)", "-", -1.0, 1.0),
    ("distance", "distance from the tip to the target", "m", 0.0, _REACH * np.sqrt(3.0)),
    ("axis_error", "angle between the bit and the drilling axis", "rad", 0.0, np.pi),
    ("tip_vx", "tip linear velocity, world x", "m/s", -_SPEED, _SPEED),
    ("tip_vy", "tip linear velocity, world y", "m/s", -_SPEED, _SPEED),
    ("tip_vz", "tip linear velocity, world z", "m/s", -_SPEED, _SPEED),
    ("tip_wx", "tool angular velocity, world x", "rad/s", -_SPIN, _SPIN),
    ("tip_wy", "tool angular velocity, world y", "rad/s", -_SPIN, _SPIN),
    ("tip_wz", "tool angular velocity, world z", "rad/s", -_SPIN, _SPIN),
    ("interaction_fx", "filtered interaction-sensor force, world x", "N", -_FORCE, _FORCE),
    ("interaction_fy", "filtered interaction-sensor force, world y", "N", -_FORCE, _FORCE),
    ("interaction_fz", "filtered interaction-sensor force, world z", "N", -_FORCE, _FORCE),
    ("interaction_tx", "filtered interaction-sensor torque about the tip, world x", "N m", -_TORQUE, _TORQUE),
    ("interaction_ty", "filtered interaction-sensor torque about the tip, world y", "N m", -_TORQUE, _TORQUE),
    ("interaction_tz", "filtered interaction-sensor torque about the tip, world z", "N m", -_TORQUE, _TORQUE),
    ("human_fx", "filtered human-sensor force, world x", "N", -_FORCE, _FORCE),
    ("human_fy", "filtered human-sensor force, world y", "N", -_FORCE, _FORCE),
    ("human_fz", "filtered human-sensor force, world z", "N", -_FORCE, _FORCE),
    ("human_tx", "filtered human-sensor torque about the handle, world x", "N m", -_TORQUE, _TORQUE),
    ("human_ty", "filtered human-sensor torque about the handle, world y", "N m", -_TORQUE, _TORQUE),
    ("human_tz", "filtered human-sensor torque about the handle, world z", "N m", -_TORQUE, _TORQUE),
    ("phase_free", "guidance phase is FREE (one-hot)", "-", 0.0, 1.0),
    ("phase_near", "guidance phase is NEAR (one-hot)", "-", 0.0, 1.0),
    ("phase_align", "guidance phase is ALIGN (one-hot)", "-", 0.0, 1.0),
    ("phase_drill", "guidance phase is DRILL (one-hot)", "-", 0.0, 1.0),
    ("phase_retract", "guidance phase is RETRACT (one-hot)", "-", 0.0, 1.0),
    ("phase_done", "guidance phase is DONE (one-hot)", "-", 0.0, 1.0),
    ("log_damping", "applied translational damping, log10", "log10(N s/m)", -1.0, 6.0),
    ("log_rotational_damping", "applied rotational damping, log10", "log10(N m s/rad)", -1.0, 6.0),
    ("haptic_guidance", "1 with haptic guidance (WH), 0 without (WOH)", "-", 0.0, 1.0),
    ("hole_progress", "cut depth of the current hole over the depth to drill", "-", 0.0, 2.0),
    ("holes_done", "fraction of the targets drilled", "-", 0.0, 1.0),
)
"""Every entry of the observation: name, meaning, unit, min, max (the docstring's table is made
from it). Observations are clipped to the bounds, as a saturated sensor reads its range."""
OBSERVATION_NAMES = tuple(entry[0] for entry in OBSERVATION)
OBSERVATION_LOW = np.array([entry[3] for entry in OBSERVATION], dtype=np.float32)
OBSERVATION_HIGH = np.array([entry[4] for entry in OBSERVATION], dtype=np.float32)
OBSERVATION_SIZE = len(OBSERVATION)
_LOW, _HIGH = OBSERVATION_LOW.astype(float), OBSERVATION_HIGH.astype(float)
"""The bounds as the float64 observation is clipped to them (numpy casts them so every step)."""
_TWIST, _INTERACTION, _HUMAN, _PHASE, _DAMPING, _GUIDANCE = (
    OBSERVATION_NAMES.index(name)
    for name in ("tip_vx", "interaction_fx", "human_fx", "phase_free", "log_damping", "haptic_guidance")
)
"""Where the observation's parts start, in :data:`OBSERVATION`'s order."""


def observation_table(indent: str = "    ") -> str:
    """:data:`OBSERVATION` as a markdown table, for the environment's docstring."""
    rows = [
        f"{indent}| {i} | `{name}` | {meaning} | {low:.3g} | {high:.3g} | {unit} |"
        for i, (name, meaning, unit, low, high) in enumerate(OBSERVATION)
    ]
    header = [f"{indent}| num | name | meaning | min | max | unit |", f"{indent}|---|---|---|---|---|---|"]
    return "\n".join([*header, *rows])


def hole_progress(task: DrillingTask) -> float:
    """Cut depth of the current hole over the depth to drill: counted from NEAR on, because without
    guidance the bit starts cutting there (DRILL begins at the next operator period); 1 while
    retracting from a finished hole, 0 otherwise."""
    cell = task.cell
    if task.phase in (Phase.DRILL, Phase.NEAR):
        return cell.hole["cut_depth"] / cell.drill_config.hole_depth
    return 1.0 if task.phase == Phase.RETRACT else 0.0


def observe(task: DrillingTask) -> np.ndarray:
    """The observation of ``task`` as it is now (a fresh float32 array, clipped to the bounds)."""
    cell = task.cell
    tool = cell.tool  # the tool's state as views (copied into the observation here)
    target = task.current_target
    observation = np.empty(OBSERVATION_SIZE)
    tip_in_frame(
        target.frame(), target.point, target.axis, tool.tip_position, tool.tip_axis, observation[:_TWIST]
    )
    observation[_TWIST:_INTERACTION] = tool.tip_twist
    observation[_INTERACTION:_HUMAN] = cell.interaction_wrench
    observation[_HUMAN:_PHASE] = tool.human_wrench
    observation[_PHASE:_DAMPING] = 0.0
    observation[_PHASE + int(task.phase)] = 1.0
    damping = task.damping
    observation[_DAMPING] = _log10(damping[0])
    observation[_DAMPING + 1] = _log10(damping[3])
    observation[_GUIDANCE] = 1.0 if task.config.haptic_guidance else 0.0
    observation[_GUIDANCE + 1] = hole_progress(task)
    observation[_GUIDANCE + 2] = task.holes_drilled / len(task.targets)
    return np.clip(observation, _LOW, _HIGH).astype(np.float32)


def _log10(value: float) -> float:
    """``np.log10`` of a float (libm's, as numpy's here), -inf or NaN for what is not positive."""
    return math.log10(value) if value > 0.0 else float(np.log10(value))
