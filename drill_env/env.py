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
from drill_env.checks import require
from drill_env.guidance import GuidanceConfig, Phase
from drill_env.human import Operator
from drill_env.operator import HELD_OUT_SEED_START, sample_operator
from drill_env.stability import OnlineOscillationDetector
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

OBSERVATION = (
    ("tip_x", "tip position in the target frame, along u_d", "m"),
    ("tip_y", "tip position in the target frame, along v_d", "m"),
    ("tip_z", "tip position in the target frame, along n_d (height above the target)", "m"),
    ("bit_x", "bit direction in the target frame, along u_d", "-"),
    ("bit_y", "bit direction in the target frame, along v_d", "-"),
    ("bit_z", "bit direction in the target frame, along n_d (-1: pointing into the surface)", "-"),
    ("distance", "distance from the tip to the target", "m"),
    ("axis_error", "angle between the bit and the drilling axis", "rad"),
    ("tip_vx", "tip linear velocity, world x", "m/s"),
    ("tip_vy", "tip linear velocity, world y", "m/s"),
    ("tip_vz", "tip linear velocity, world z", "m/s"),
    ("tip_wx", "tool angular velocity, world x", "rad/s"),
    ("tip_wy", "tool angular velocity, world y", "rad/s"),
    ("tip_wz", "tool angular velocity, world z", "rad/s"),
    ("interaction_fx", "filtered interaction-sensor force, world x", "N"),
    ("interaction_fy", "filtered interaction-sensor force, world y", "N"),
    ("interaction_fz", "filtered interaction-sensor force, world z", "N"),
    ("interaction_tx", "filtered interaction-sensor torque about the tip, world x", "N m"),
    ("interaction_ty", "filtered interaction-sensor torque about the tip, world y", "N m"),
    ("interaction_tz", "filtered interaction-sensor torque about the tip, world z", "N m"),
    ("human_fx", "filtered human-sensor force, world x", "N"),
    ("human_fy", "filtered human-sensor force, world y", "N"),
    ("human_fz", "filtered human-sensor force, world z", "N"),
    ("human_tx", "filtered human-sensor torque about the handle, world x", "N m"),
    ("human_ty", "filtered human-sensor torque about the handle, world y", "N m"),
    ("human_tz", "filtered human-sensor torque about the handle, world z", "N m"),
    ("phase_free", "guidance phase is FREE (one-hot)", "-"),
    ("phase_near", "guidance phase is NEAR (one-hot)", "-"),
    ("phase_align", "guidance phase is ALIGN (one-hot)", "-"),
    ("phase_drill", "guidance phase is DRILL (one-hot)", "-"),
    ("phase_retract", "guidance phase is RETRACT (one-hot)", "-"),
    ("phase_done", "guidance phase is DONE (one-hot)", "-"),
    ("log_damping", "applied translational damping, log10", "log10(N s/m)"),
    ("log_rotational_damping", "applied rotational damping, log10", "log10(N m s/rad)"),
    ("haptic_guidance", "1 with haptic guidance (WH), 0 without (WOH)", "-"),
    ("hole_progress", "cut depth of the current hole over the depth to drill", "-"),
    ("holes_done", "fraction of the targets drilled", "-"),
)
"""Every entry of the observation: name, meaning, unit (the docstring's table is made from it)."""
OBSERVATION_NAMES = tuple(name for name, _, _ in OBSERVATION)

REWARD_PARTS = ("effort", "instability", "time", "holes", "safety")


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's parts (each part in ``info["reward_parts"]`` is already weighted)."""

    effort: float = 1.0
    """Per joule of human effort, E_tot, this step."""
    instability: float = 1.0
    """Per N^2 s of interaction-force power in 3-20 Hz while it oscillates, this step."""
    time: float = 0.1
    """Per second."""
    hole: float = 10.0
    """Per hole completed."""
    safety: float = 50.0
    """Once, when a safety limit ends the episode."""

    def __post_init__(self) -> None:
        require(self, tuple(f.name for f in fields(self)), what="reward weight")


@dataclass(frozen=True)
class SafetyLimits:
    """What ends an episode as unsafe."""

    max_force: float = 150.0
    """Largest interaction force [N]."""
    max_speed: float = 0.5
    """Largest tip speed [m/s]."""
    oscillation_power: float = 25.0
    """3-20 Hz interaction-force power of an oscillation that is dangerous (5 N RMS) [N^2]..."""
    oscillation_time: float = 0.5
    """... and how long it may last [s]."""
    collisions: bool = True
    """End on a contact of the robot or tool (not the bit) with the workpiece, fixture or floor."""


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
        f"    | {i} | `{name}` | {meaning} | {unit} |" for i, (name, meaning, unit) in enumerate(OBSERVATION)
    ]
    return "\n".join(["    | num | name | meaning | unit |", "    |---|---|---|---|", *rows])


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

    ``Box(-inf, inf, (37,), float32)``: what a real controller could know.

    OBSERVATION_TABLE

    ## Rewards

    ``reward = -effort_weight * E_step - instability_weight * P_step - time_weight * dt
    + hole_weight * holes_step - safety_weight * unsafe``, with ``E_step`` the human effort of the
    step (integral of sum_i abs(F_h,i v_i), human-sensor wrench at the handle times the handle's
    twist, world axes) [J], ``P_step`` the interaction force's 3-20 Hz power integrated over the
    ticks the online oscillation detector flags (steps such as a push or a breakthrough are not
    oscillation) [N^2 s], ``holes_step`` holes completed, ``unsafe`` 1 on a safety end.
    Weights: ``reward_weights`` (a :class:`RewardWeights` or a dict). Each part, weighted, is in
    ``info["reward_parts"]``, and they sum to the reward.

    ## Starting State

    The arm at its home posture (drill pointing down 0.2 m above the workpiece), at rest; damping
    at the paper's free-motion values (100 N s/m, 5 N m s/rad); sensors tared. The operator is
    drawn anew from the population at each reset (unless fixed), and with ``randomize_targets``
    the targets' places and angles too.

    ## Episode End

    Terminated when every target is drilled and retracted from, or when a safety limit is passed
    (``safety``: interaction force, tip speed, sustained oscillation, a collision of anything but
    the bit with the workpiece); ``info["termination"]`` says which. Truncated at ``time_limit``
    seconds of simulated time, whatever ``policy_hz``.

    ## Info

    Every step: ``phase``, ``target_index``, ``damping`` (applied, translational and rotational),
    ``human_wrench`` (the filtered human-sensor wrench about the handle, world axes) and
    ``tool_twist`` (the handle's twist, world axes: the point and frame the effort metric uses,
    so that ``sum(abs(human_wrench * tool_twist)) * dt`` over the ticks is ``E_tot``), ``time``,
    ``operator_seed``, and ``reward_parts``. At the end: ``metrics`` (``drill_env.metrics``:
    ``t_tot``, ``E_F``, ``E_tau``, ``E_tot``, ``eps_phi_avg``, ``eps_theta_avg``, ``instability``,
    ``peak_force``, ``holes_drilled``, ...) and ``holes`` (one record per target).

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
    | `safety_limits` | SafetyLimits | defaults | what ends an episode as unsafe |
    | `render_mode` | str | None | "rgb_array" or "human" |
    | `width`, `height` | int | 640, 480 | rendered frame size |

    ## Version History

    * v0: first release (iiwa 7 R800 cell, 1 kHz admittance loop, simulated operator population).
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
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        if render_mode == "human" and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            raise RuntimeError(
                "render_mode='human' opens MuJoCo's viewer and needs a display (DISPLAY is "
                "not set); use render_mode='rgb_array' offscreen"
            )
        if population not in ("training", "held_out"):
            raise ValueError(f"population must be 'training' or 'held_out', got {population!r}")
        if (
            not np.isfinite(policy_hz)
            or policy_hz <= 0.0
            or abs(1000.0 / policy_hz - round(1000.0 / policy_hz)) > 1e-9
        ):
            raise ValueError(f"policy_hz must divide the 1000 Hz control rate, got {policy_hz!r}")
        if isinstance(operator, numbers.Integral) and not isinstance(operator, bool):
            operator = int(operator)
        if operator is not None and not isinstance(operator, int | Operator):
            raise ValueError(
                f"operator must be None, an int seed or an Operator, got {type(operator).__name__}"
            )
        if isinstance(reward_weights, dict):
            reward_weights = RewardWeights(**reward_weights)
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
        )
        self.cell = self.task.cell
        size = 4 if self.control_mass else 2
        self.action_space = spaces.Box(-1.0, 1.0, (size,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (len(OBSERVATION),), dtype=np.float32)
        self._detector = OnlineOscillationDetector(self.cell.dt, strong=self.safety_limits.oscillation_power)
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None
        self._collision_geoms = self._find_collision_geoms()

    # -- Gymnasium API -------------------------------------------------------------------------

    @property
    def dt(self) -> float:
        """Time per step [s]."""
        return self.ticks_per_step * self.cell.dt

    @property
    def frame_skip(self) -> int:
        """Control ticks (1 ms each) per step."""
        return self.ticks_per_step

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
        self._detector.reset()
        self._holes_done = 0
        return self._observation(), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        action = np.asarray(action, dtype=float)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action must be finite, got {action}")
        self._apply(np.clip(action, -1.0, 1.0))
        task, cell = self.task, self.cell
        logged_before = int(cell.metric_sums[mx.TICKS])
        effort_before = self._effort()
        task.advance(self.ticks_per_step)
        forces = cell.recent_forces(int(cell.metric_sums[mx.TICKS]) - logged_before)
        power, sustained = self._detector.update(forces)
        effort = self._effort() - effort_before
        holes = sum(h.complete for h in task.holes)
        new_holes, self._holes_done = holes - self._holes_done, holes
        unsafe = self._safety(forces, sustained)
        weights = self.reward_weights
        parts = {
            "effort": -weights.effort * effort,
            "instability": -weights.instability * power,
            "time": -weights.time * self.dt,
            "holes": weights.hole * new_holes,
            "safety": -weights.safety if unsafe else 0.0,
        }
        reward = float(sum(parts.values()))
        terminated = bool(task.done or unsafe)
        truncated = bool(not terminated and task.timed_out)
        info = self._info()
        info["reward_parts"] = parts
        if unsafe:
            info["termination"] = unsafe
        elif task.done:
            info["termination"] = "done"
        if terminated or truncated:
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

    def _effort(self) -> float:
        sums = self.cell.metric_sums
        return float(sums[mx.EFFORT_FORCE] + sums[mx.EFFORT_TORQUE])

    def _safety(self, forces: np.ndarray, oscillating_for: float) -> str | None:
        limits = self.safety_limits
        if forces.shape[0] and float(np.max(np.linalg.norm(forces, axis=1))) > limits.max_force:
            return "force"
        if float(np.linalg.norm(self.cell.tip_twist[:3])) > limits.max_speed:
            return "speed"
        if oscillating_for >= limits.oscillation_time:
            return "oscillation"
        if limits.collisions and self._collided():
            return "collision"
        return None

    def _find_collision_geoms(self) -> tuple[set[int], set[int]]:
        model = self.cell.model
        environment = {model.geom(name).id for name in ("workpiece_collision", "fixture_base", "floor")}
        robot = {i for i in range(model.ngeom) if model.geom_contype[i] & 1 and i not in environment}
        return environment, robot

    def _collided(self) -> bool:
        data = self.cell.data
        environment, robot = self._collision_geoms
        for i in range(data.ncon):
            contact = data.contact[i]
            pair = {int(contact.geom1), int(contact.geom2)}
            if pair & environment and pair & robot:
                return True
        return False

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
        return observation.astype(np.float32)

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
