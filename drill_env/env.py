"""The Gymnasium environment: the agent sets the admittance damping of the drilling task."""

from __future__ import annotations

import numbers
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from drill_env import metrics as mx
from drill_env.checks import (
    check_angles,
    check_bool,
    check_choice,
    check_instance,
    check_integer,
    check_keys,
    check_number,
    check_seed,
    require,
    shown,
)
from drill_env.errors import BadValueError
from drill_env.guidance import GuidanceConfig, Phase
from drill_env.human import HELD_OUT_SEED_START, sample_operator
from drill_env.sim.operator_protocol import Operator
from drill_env.sim.safety import SafetyLimits
from drill_env.targets import PAPER_ANGLES, make_targets
from drill_env.task import DrillingTask

TRANSLATIONAL_DAMPING_BOUNDS = (30.0, 3000.0)
"""Log-uniform range of the translational damping action [N s/m] (the paper's 100-1000 inside)."""
ROTATIONAL_DAMPING_BOUNDS = (1.0, 100.0)
"""Log-uniform range of the rotational damping action [N m s/rad] (the paper's 5-20 inside)."""
TRANSLATIONAL_MASS_BOUNDS = (10.0, 100.0)
"""Range of the translational virtual mass when the agent sets it [kg] (the paper's 50 inside)."""
ROTATIONAL_MASS_BOUNDS = (1.0, 20.0)
"""Range of the rotational virtual mass when the agent sets it [kg m^2] (the paper's 10 inside)."""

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

REWARD_PARTS = ("effort", "instability", "time", "holes", "safety")


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's parts (each part in ``info["reward_parts"]`` is already weighted)."""

    effort: float = 1.0
    """Per joule of human effort, E_tot, this step."""
    instability: float = 1.0
    """Per N^2 s of oscillation power p (``drill_env.sim.oscillation``) integrated over this step."""
    time: float = 0.1
    """Per second."""
    hole: float = 10.0
    """Per hole completed."""
    safety: float = 50.0
    """Once, when a safety limit stops the episode (on top of the unfinished work)."""
    unfinished_hole_effort: float = 40.0
    """Effort charged per unfinished hole at a stop or truncation [J]: more than any hole took a
    simulated operator of the training population with the paper's schedule (WOH, the dearer
    condition, spends ~15 J a hole on average)."""
    unfinished_hole_time: float = 60.0
    """Time charged per unfinished hole at a stop or truncation [s] (WOH: ~23 s a hole on
    average, 40 s for the slowest)."""

    def __post_init__(self) -> None:
        require(self, tuple(f.name for f in fields(self)), what="reward weight")

    def unfinished_cost(self, holes_left: int) -> float:
        """What the unfinished holes cost at the end of an episode: each at its worth, the
        effort and the time it would have taken. Failing never pays: stopping or running out
        of time costs more than finishing the work would have."""
        per_hole = (
            self.hole + self.effort * self.unfinished_hole_effort + self.time * self.unfinished_hole_time
        )
        return holes_left * per_hole


def damping_from_action(action: np.ndarray) -> tuple[float, float]:
    """The damping an action in [-1, 1]^2 asks for (log-uniform within the bounds)."""
    a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
    values = []
    for value, (low, high) in zip(
        a[:2], (TRANSLATIONAL_DAMPING_BOUNDS, ROTATIONAL_DAMPING_BOUNDS), strict=True
    ):
        values.append(float(np.exp(np.log(low) + 0.5 * (value + 1.0) * (np.log(high) - np.log(low)))))
    return values[0], values[1]


def action_from_damping(translational: float, rotational: float) -> np.ndarray:
    """The action in [-1, 1]^2 that asks for this damping (clipped to the bounds)."""
    out = []
    for value, (low, high) in zip(
        (translational, rotational), (TRANSLATIONAL_DAMPING_BOUNDS, ROTATIONAL_DAMPING_BOUNDS), strict=True
    ):
        value = float(np.clip(value, low, high))
        out.append(2.0 * (np.log(value) - np.log(low)) / (np.log(high) - np.log(low)) - 1.0)
    return np.array(out, dtype=np.float32)


def _observation_table() -> str:
    rows = [
        f"    | {i} | `{name}` | {meaning} | {low:.3g} | {high:.3g} | {unit} |"
        for i, (name, meaning, unit, low, high) in enumerate(OBSERVATION)
    ]
    header = ["    | num | name | meaning | min | max | unit |", "    |---|---|---|---|---|---|"]
    return "\n".join([*header, *rows])


class CurvedSurfaceDrillingEnv(gym.Env):
    # The docstring is completed below from OBSERVATION, so that its table cannot drift.
    """
    ## Description

    The drilling task of Madani et al. (IROS 2022) in simulation: a KUKA LBR iiwa 7 R800 carries a
    drill; a simulated operator guides it by its handle through the paper's 6-DoF admittance
    controller, to three targets on a curved aluminium sheet, and drills a hole at each, at the
    target's polar and azimuth angle. With haptic guidance the robot locks within 5 cm, aligns the
    bit in 4 s and confines motion to the drilling axis; without, the operator aligns by hand. The
    agent sets the admittance damping (and, optionally, the virtual mass): the paper's fixed
    schedule (``agents.baseline.PaperSchedule``) is one policy among others. Inside, the cell runs
    at 1 kHz like the iiwa's FRI; the agent acts ``policy_hz`` times a second.

    ## Action Space

    ``Box(-1, 1, (2,), float32)`` (``(4,)`` with ``control_mass=True``), mapped log-uniformly;
    NaN or infinite actions raise ``ValueError``, others are clipped. The damping ramps linearly to
    the asked value over the step.

    | num | action | min | max | unit |
    |---|---|---|---|---|
    | 0 | translational damping | 30 | 3000 | N s/m |
    | 1 | rotational damping | 1 | 100 | N m s/rad |
    | 2 | translational virtual mass (``control_mass``) | 10 | 100 | kg |
    | 3 | rotational virtual mass (``control_mass``) | 1 | 20 | kg m^2 |

    A virtual mass may rise only as fast as passivity allows, ``dm/dt <= 2 b`` (PARAMETERS.md 5.1).

    ## Observation Space

    ``Box(low, high, (37,), float32)``: what a real controller could know, clipped to the bounds
    below (a sensor saturates at its range).

    OBSERVATION_TABLE

    ## Rewards

    ``reward = -effort * E_step - instability * P_step - time * dt + hole * holes_step
    - end_cost``, with ``E_step`` the human effort of the step (integral of sum_i abs(F_h,i v_i),
    human-sensor wrench at the handle times the handle's twist, world axes) [J], ``P_step`` the
    oscillation power ``p`` of ``drill_env.sim.oscillation`` integrated over the step's ticks (the
    same ``p`` as the ``instability`` metric and the oscillation stop; a push or a breakthrough
    is not oscillation) [N^2 s], ``holes_step`` holes completed. ``end_cost`` is paid once, at a
    safety stop or a truncation: ``safety`` (stop only) plus, per unfinished hole, its worth
    ``hole`` and the effort and time it would have cost (``unfinished_hole_effort`` J,
    ``unfinished_hole_time`` s, at their weights). The reason: with a flat stop penalty a policy
    that crashes early pays less than one that finishes (effort and time are costs), so an
    optimiser learns to crash; charged for the work left, failing never pays. Weights:
    ``reward_weights`` (a :class:`RewardWeights` or a dict). Each part, weighted, is in
    ``info["reward_parts"]`` (the end cost under ``safety``), and they sum to the reward.

    ## Starting State

    The arm at its home posture (drill pointing down 0.2 m above the workpiece), at rest; damping
    at the paper's free-motion values (100 N s/m, 5 N m s/rad); sensors tared. The operator is
    drawn anew from the population at each reset (unless fixed), and with ``randomize_targets``
    the targets' places and angles too.

    ## Episode End

    Terminated when every target is drilled and retracted from, or when a safety limit is passed
    (``safety_limits``: interaction force, tip speed, oscillation power over 1 s, a collision of
    anything but the bit with the workpiece, fixture or floor). The limits are checked by the
    cell every 1 ms tick and the episode ends at the tick that passes one, whatever
    ``policy_hz``. Truncated at ``time_limit`` seconds of simulated time. ``info["termination"]``
    (and ``info["metrics"]["termination"]``) says how: "done", the limit's name ("force",
    "speed", "oscillation", "collision") or "time_limit".

    ## Info

    Every step: ``phase``, ``target_index``, ``damping`` (applied, translational and rotational),
    ``human_wrench`` (the filtered human-sensor wrench about the handle, world axes) and
    ``tool_twist`` (the handle's twist, world axes: the point and frame the effort metric uses,
    so that ``sum(abs(human_wrench * tool_twist)) * dt`` over the ticks is ``E_tot``), ``time``,
    ``operator_seed``, and ``reward_parts``. At the end: ``termination``, ``metrics``
    (``drill_env.metrics``: ``t_tot``, ``E_F``, ``E_tau``, ``E_tot``, ``eps_phi_avg``,
    ``eps_theta_avg``, ``instability``, ``peak_oscillation_power``, ``peak_force``,
    ``holes_drilled``, ``termination``, ...) and ``holes`` (one record per target).

    ## Arguments

    | parameter | type | default | meaning |
    |---|---|---|---|
    | `guidance` | bool | True | haptic guidance (WH) or not (WOH) |
    | `operator` | None, int, Operator | None | None: drawn anew at each reset (reset seed); int: that one |
    | `population` | str | "training" | seeds `operator=None` draws: "training" (< 1e6) or "held_out" |
    | `targets` | sequence of (phi, theta) | the paper's three | drilling angles [deg] |
    | `randomize_targets` | bool | False | draw target places and azimuths at each reset (for training) |
    | `workpiece` | str | "cylinder" | "cylinder" or "saddle" |
    | `policy_hz` | float | 10 | agent decisions per second (must divide 1000) |
    | `time_limit` | float | 240 | seconds before truncation |
    | `control_mass` | bool | False | the action also sets the virtual mass |
    | `reward_weights` | RewardWeights, dict | defaults | weights of the reward's parts |
    | `safety_limits` | SafetyLimits | defaults | what ends an episode as unsafe (``drill_env.sim.safety``) |
    | `render_mode` | str | None | "rgb_array" or "human" |
    | `width`, `height` | int | 640, 480 | rendered frame size |

    ## Version History

    * v0: first release (iiwa 7 R800 cell, 1 kHz admittance loop, simulated operator population);
      safety checked every tick, one oscillation measure for metric, reward and stop, an end cost
      for unfinished work, finite observation bounds, the IK holding joint limits.
    """

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array", "human"], "render_fps": 30}

    def __init__(
        self,
        guidance: bool = True,
        operator: int | Operator | None = None,
        population: str = "training",
        targets: Sequence[tuple[float, float]] = PAPER_ANGLES,
        randomize_targets: bool = False,
        workpiece: str = "cylinder",
        policy_hz: float = 10.0,
        time_limit: float = 240.0,
        control_mass: bool = False,
        reward_weights: RewardWeights | dict | None = None,
        safety_limits: SafetyLimits | None = None,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
    ) -> None:
        # Every argument is checked before the task compiles its scene.
        check_choice("render_mode", render_mode, self.metadata["render_modes"], optional=True)
        if render_mode == "human" and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            raise RuntimeError(
                "render_mode='human' opens MuJoCo's viewer and needs a display (DISPLAY is "
                "not set); use render_mode='rgb_array' offscreen"
            )
        guidance = check_bool("guidance", guidance)
        if operator is not None and not isinstance(operator, Operator):
            if isinstance(operator, bool | np.bool_) or not isinstance(operator, numbers.Integral):
                raise BadValueError(
                    f"operator must be None, a non-negative int seed or an Operator, got {shown(operator)}"
                )
            operator = check_seed("operator (a seed)", operator, optional=False)
        check_choice("population", population, ("training", "held_out"))
        targets = check_angles("targets", targets)
        randomize_targets = check_bool("randomize_targets", randomize_targets)
        policy_hz = check_number("policy_hz", policy_hz, positive=True)
        if abs(1000.0 / policy_hz - round(1000.0 / policy_hz)) > 1e-9:
            raise BadValueError(f"policy_hz must divide the 1000 Hz control rate, got {policy_hz!r}")
        time_limit = check_number("time_limit (s)", time_limit, positive=True)
        control_mass = check_bool("control_mass", control_mass)
        kinds, what = (RewardWeights, dict), "a RewardWeights or a dict"
        check_instance("reward_weights", reward_weights, kinds, optional=True, what=what)
        if isinstance(reward_weights, dict):
            check_keys("reward_weights", reward_weights, tuple(f.name for f in fields(RewardWeights)))
            reward_weights = RewardWeights(**reward_weights)
        check_instance("safety_limits", safety_limits, SafetyLimits, optional=True)
        width = check_integer("width", width, low=1)
        height = check_integer("height", height, low=1)
        self.reward_weights = reward_weights or RewardWeights()
        self.safety_limits = safety_limits or SafetyLimits()
        self.guidance_enabled = bool(guidance)
        self.population = population
        self.angles = tuple((float(phi), float(theta)) for phi, theta in targets)
        self.randomize_targets = bool(randomize_targets)
        self.control_mass = bool(control_mass)
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        self.ticks_per_step = round(1000.0 / policy_hz)
        self._fixed_operator = operator
        first = (
            operator
            if isinstance(operator, Operator)
            else sample_operator(operator if isinstance(operator, int) else 0)
        )
        config = GuidanceConfig(haptic_guidance=self.guidance_enabled, schedule=None)
        self.task = DrillingTask(
            operator=first,
            workpiece=workpiece,
            guidance=config,
            angles=self.angles,
            seed=0,
            time_limit=time_limit,
            safety=self.safety_limits,
        )
        self.cell = self.task.cell
        offscreen = self.cell.model.vis.global_
        for name, value, most in (
            ("width", width, offscreen.offwidth),
            ("height", height, offscreen.offheight),
        ):
            if render_mode == "rgb_array" and value > most:
                raise BadValueError(
                    f"{name} must be at most {most} (the scene's offscreen buffer), got {value}"
                )
        size = 4 if self.control_mass else 2
        self.action_space = spaces.Box(-1.0, 1.0, (size,), dtype=np.float32)
        self.observation_space = spaces.Box(OBSERVATION_LOW, OBSERVATION_HIGH, dtype=np.float32)
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None

    # -- Gymnasium API -------------------------------------------------------------------------

    @property
    def dt(self) -> float:
        """Time per step [s]."""
        return self.ticks_per_step * self.cell.dt

    @property
    def frame_skip(self) -> int:
        """Control ticks (1 ms each) per step."""
        return self.ticks_per_step

    @property
    def model(self) -> mujoco.MjModel:
        """MuJoCo's model of the cell (as Gymnasium's ``MujocoEnv.model``)."""
        return self.cell.model

    @property
    def data(self) -> mujoco.MjData:
        """MuJoCo's data of the cell (as Gymnasium's ``MujocoEnv.data``)."""
        return self.cell.data

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        rng = self.np_random
        if self._fixed_operator is None:
            low, high = (
                (0, HELD_OUT_SEED_START)
                if self.population == "training"
                else (HELD_OUT_SEED_START, 2 * HELD_OUT_SEED_START)
            )
            self.operator_seed = int(rng.integers(low, high))
            self.cell.operator = sample_operator(self.operator_seed)
        elif isinstance(self._fixed_operator, int):
            self.operator_seed = self._fixed_operator
        if self.randomize_targets:
            self._draw_targets(rng)
        self.task.reset(seed=int(rng.integers(0, 2**31 - 1)))
        self._holes_done = 0
        return self._observation(), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        action = np.asarray(action, dtype=float)
        if action.shape != self.action_space.shape:
            raise BadValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise BadValueError(f"action must be finite, got {action}")
        self._apply(np.clip(action, -1.0, 1.0))
        task, cell = self.task, self.cell
        before = cell.metric_sums
        time_before = cell.time
        task.advance(self.ticks_per_step)
        change = cell.metric_sums - before
        effort = float(change[mx.EFFORT_FORCE] + change[mx.EFFORT_TORQUE])
        holes = sum(h.complete for h in task.holes)
        new_holes, self._holes_done = holes - self._holes_done, holes
        terminated = bool(task.done or task.stopped)
        truncated = bool(not terminated and task.timed_out)
        weights = self.reward_weights
        end_cost = 0.0
        if task.stopped or truncated:
            end_cost = weights.unfinished_cost(len(task.holes) - holes)
            if task.stopped:
                end_cost += weights.safety
        parts = {
            "effort": -weights.effort * effort,
            "instability": -weights.instability * float(change[mx.OSCILLATION_ENERGY]),
            "time": -weights.time * (cell.time - time_before),
            "holes": weights.hole * new_holes,
            "safety": -end_cost,
        }
        reward = float(sum(parts.values()))
        info = self._info()
        info["reward_parts"] = parts
        if terminated or truncated:
            info["termination"] = task.termination
            info["metrics"] = task.metrics()
            info["holes"] = task.result()["holes"]
        if self.render_mode == "human":
            self.render()
        return self._observation(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self.render_mode == "human":
            return self._render_human()
        from drill_env.rendering import render_frame

        if self._renderer is None:
            try:
                self._renderer = mujoco.Renderer(self.cell.model, self.height, self.width)
            except mujoco.FatalError as error:
                raise RuntimeError(
                    "no OpenGL context for offscreen rendering: set MUJOCO_GL=egl before MuJoCo is "
                    f"imported (drill_env does so itself when imported first): {error}"
                ) from error
        return render_frame(self._renderer, self.task)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # -- inside ----------------------------------------------------------------------------------

    def _apply(self, action: np.ndarray) -> None:
        translational, rotational = damping_from_action(action)
        self.cell.set_damping(translational, rotational, ramp_time=self.dt)
        if self.control_mass:
            admittance = self.cell.admittance
            masses = []
            for value, (low, high) in zip(
                action[2:], (TRANSLATIONAL_MASS_BOUNDS, ROTATIONAL_MASS_BOUNDS), strict=True
            ):
                masses.append(low + 0.5 * (value + 1.0) * (high - low))
            wanted = np.array([masses[0]] * 3 + [masses[1]] * 3)
            # Passivity of a time-varying admittance: the mass may rise by at most 2 b dt a step.
            current = admittance.mass
            damping = np.minimum(admittance.damping, admittance.damping_target)
            admittance.mass = np.minimum(wanted, current + 2.0 * damping * self.dt)

    def _draw_targets(self, rng: np.random.Generator) -> None:
        """Targets for training: the given polar angles, azimuths within +-20 degrees, places
        jittered by up to 2 cm around the default ones."""
        from drill_env.targets import DEFAULT_LOCATIONS

        angles = tuple((phi, theta + float(rng.uniform(-20.0, 20.0))) for phi, theta in self.angles)
        locations = tuple(
            (x + float(rng.uniform(-0.02, 0.02)), y + float(rng.uniform(-0.02, 0.02)))
            for x, y in DEFAULT_LOCATIONS[: len(angles)]
        )
        self.task.set_targets(make_targets(self.cell.workpiece, angles, locations))

    def _observation(self) -> np.ndarray:
        task, cell = self.task, self.cell
        target = task.targets[min(task.guidance.target_index, len(task.targets) - 1)]
        frame = target.frame()
        tip = cell.tip_position
        bit = cell.tip_axis
        phase = np.zeros(6)
        phase[int(task.phase)] = 1.0
        damping = cell.admittance.damping
        hole = cell.hole
        progress = (
            hole["cut_depth"] / cell.drill_config.hole_depth
            if task.phase in (Phase.DRILL, Phase.NEAR)
            else (1.0 if task.phase == Phase.RETRACT else 0.0)
        )
        observation = np.concatenate(
            [
                frame.T @ (tip - target.point),
                frame.T @ bit,
                [np.linalg.norm(tip - target.point), target.axis_error(bit)],
                cell.tip_twist,
                cell.interaction_wrench,
                cell.human_wrench,
                phase,
                np.log10([damping[0], damping[3]]),
                [1.0 if self.guidance_enabled else 0.0, progress, self._holes_done / len(task.targets)],
            ]
        )
        return np.clip(observation, OBSERVATION_LOW, OBSERVATION_HIGH).astype(np.float32)

    def _info(self) -> dict:
        cell = self.cell
        damping = cell.admittance.damping
        return {
            "phase": self.task.phase.name.lower(),
            "target_index": self.task.guidance.target_index,
            "damping": np.array([damping[0], damping[3]]),
            "human_wrench": cell.human_wrench,
            "tool_twist": cell.handle_twist,
            "time": cell.time,
            "operator_seed": getattr(self, "operator_seed", None),
        }

    def _render_human(self) -> None:
        if self._viewer is None:
            import mujoco.viewer

            try:
                self._viewer = mujoco.viewer.launch_passive(self.cell.model, self.cell.data)
            except Exception as error:
                raise RuntimeError(
                    "render_mode='human' needs a display; use render_mode='rgb_array' "
                    f"(with MUJOCO_GL=egl offscreen): {error}"
                ) from error
        self._viewer.sync()
        return None


CurvedSurfaceDrillingEnv.__doc__ = CurvedSurfaceDrillingEnv.__doc__.replace(
    "    OBSERVATION_TABLE", _observation_table()
)
