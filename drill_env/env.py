"""The Gymnasium environment: the agent sets the admittance damping of the drilling task.

The environment composes the parts in ``drill_env.rl`` (action, observation, reward, episode start,
info) around a :class:`~drill_env.session.DrillingTask`, and adds what Gymnasium asks for: the
spaces, the argument checks, seeding and rendering.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from drill_env.checks import (
    check_angles,
    check_bool,
    check_choice,
    check_integer,
    check_number,
)
from drill_env.human import DEFAULT_OPERATOR_MODEL, OPERATOR_MODELS, sample_operator
from drill_env.rendering import TaskRenderer, check_display, check_frame_size
from drill_env.rl.actions import action_size, apply_action, checked_action, ticks_per_action
from drill_env.rl.episode_start import (
    POPULATIONS,
    checked_guidance,
    checked_operator,
    draw_condition,
    draw_operator_seed,
    draw_targets,
    first_operator,
)
from drill_env.rl.info import end_info, step_info
from drill_env.rl.observation import OBSERVATION_HIGH, OBSERVATION_LOW, observation_table, observe
from drill_env.rl.reward import RewardWeights, checked_reward_weights, step_reward_parts, step_start
from drill_env.session import DrillingTask
from drill_env.sim.guard import StabilityGuard, checked_guard
from drill_env.sim.operator_protocol import Operator
from drill_env.sim.safety import SafetyLimits, checked_safety_limits
from drill_env.task.guidance import GuidanceConfig
from drill_env.task.targets import PAPER_ANGLES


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
    schedule (``agents.policies.paper.PaperSchedule``) is one policy among others. Inside, the cell runs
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
    the targets' places and angles too. ``population`` picks the part of the population seeds:
    "training" below 900 000 (tuning, learning), "validation" 900 000 to 999 999 (a learner's
    checks while it trains), "held_out" from 1 000 000 on (every reported evaluation).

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
    ``operator_seed``, ``guard_damping`` (the damping the stability guard adds now, N s/m; 0 without
    it) and ``reward_parts``. At the end: ``termination``, ``metrics``
    (``drill_env.metrics``: ``t_tot``, ``E_F``, ``E_tau``, ``E_tot``, ``eps_phi_avg``,
    ``eps_theta_avg``, ``instability``, ``peak_oscillation_power``, ``peak_force``,
    ``holes_drilled``, ``termination``, the guard's ``guard_time``, ``guard_damping_mean``,
    ``guard_damping_peak`` and ``guard_effort``, ...) and ``holes`` (one record per target).

    ## Arguments

    | parameter | type | default | meaning |
    |---|---|---|---|
    | `guidance` | bool, str | True | haptic guidance (WH) or not (WOH); "both": drawn at each reset |
    | `operator` | None, int, Operator | None | None: drawn anew at each reset (reset seed); int: that one |
    | `population` | str | "training" | whom `operator=None` draws: "training", "validation", "held_out" |
    | `operator_model` | str | "adaptive" | who a seed gives: "adaptive" (docs/human.md) or "fixed" (v0's) |
    | `targets` | sequence of (phi, theta) | the paper's three | drilling angles [deg] |
    | `randomize_targets` | bool | False | draw target places and azimuths at each reset (for training) |
    | `workpiece` | str | "cylinder" | "cylinder" or "saddle" |
    | `policy_hz` | float | 10 | agent decisions per second (must divide 1000) |
    | `time_limit` | float | 240 | seconds before truncation |
    | `control_mass` | bool | False | the action also sets the virtual mass |
    | `reward_weights` | RewardWeights, dict | defaults | weights of the reward's parts |
    | `safety_limits` | SafetyLimits, dict | defaults | what ends an episode as unsafe (sim.safety) |
    | `stability_guard` | bool, StabilityGuard | False | damping added at an oscillation's onset (sim.guard) |
    | `joint_elasticity` | bool | True | elastic joints (sim.elasticity); False: rigid (v0, v1) |
    | `physical_hand_mass` | bool | True | the hand's mass moves with the handle (sim.hand); False: v0, v1 |
    | `render_mode` | str | None | "rgb_array" or "human" |
    | `width`, `height` | int | 640, 480 | rendered frame size |

    ## Version History

    * v0: first release (iiwa 7 R800 cell, 1 kHz admittance loop, simulated operator population),
      safety checked every tick; later within v0: the "validation" population (900 000-999 999)
      split from "training", the stability guard (``stability_guard``, off by default),
      ``safety_limits`` as a dict, guard laws v4-v7 (CHANGELOG.md, docs/guard.md).
    * v1: the person who answers the controller (``operator_model="adaptive"``, docs/human.md).
    * v2: elastic joints (``joint_elasticity``, ``drill_env.sim.elasticity``) and the hand's mass
      as mass (``physical_hand_mass``, ``drill_env.sim.hand``): a low virtual mass meets the
      physics that limits it on the robot (docs/stability.md); the adaptive person judges motion
      over 0.1 s (so does ``-v1``'s, both off; ``-v0``, both off, fixed-pace person: as it was).
      Later within v2: ``guidance="both"`` for a learner of both conditions.
    """

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array", "human"], "render_fps": 30}

    def __init__(
        self,
        guidance: bool = True,
        operator: int | Operator | None = None,
        population: str = "training",
        operator_model: str = DEFAULT_OPERATOR_MODEL,
        targets: Sequence[tuple[float, float]] = PAPER_ANGLES,
        randomize_targets: bool = False,
        workpiece: str = "cylinder",
        policy_hz: float = 10.0,
        time_limit: float = 240.0,
        control_mass: bool = False,
        reward_weights: RewardWeights | dict | None = None,
        safety_limits: SafetyLimits | dict | None = None,
        stability_guard: bool | StabilityGuard = False,
        joint_elasticity: bool = True,
        physical_hand_mass: bool = True,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
    ) -> None:
        # Every argument is checked before the task compiles its scene; each check returns the
        # value as the environment keeps it (a bool, floats, an int).
        check_choice("render_mode", render_mode, self.metadata["render_modes"], optional=True)
        check_display(render_mode)
        self.guidance = checked_guidance(guidance)
        operator = checked_operator(operator)
        self.population = check_choice("population", population, POPULATIONS)
        self.operator_model = check_choice("operator_model", operator_model, OPERATOR_MODELS)
        self.angles = check_angles("targets", targets)
        self.randomize_targets = check_bool("randomize_targets", randomize_targets)
        self.ticks_per_step = ticks_per_action(policy_hz)
        time_limit = check_number("time_limit (s)", time_limit, positive=True)
        self.control_mass = check_bool("control_mass", control_mass)
        self.reward_weights = checked_reward_weights(reward_weights)
        self.safety_limits = checked_safety_limits(safety_limits)
        self.stability_guard = checked_guard("stability_guard", stability_guard)
        self.joint_elasticity = check_bool("joint_elasticity", joint_elasticity)
        self.physical_hand_mass = check_bool("physical_hand_mass", physical_hand_mass)
        self.width = check_integer("width", width, low=1)
        self.height = check_integer("height", height, low=1)
        self.render_mode = render_mode
        self._fixed_operator = operator
        self.operator_seed = operator if isinstance(operator, int) else None
        config = GuidanceConfig(haptic_guidance=self.guidance is not False, schedule=None)
        self.task = DrillingTask(
            operator=first_operator(operator, self.operator_model),
            workpiece=workpiece,
            guidance=config,
            angles=self.angles,
            seed=0,
            time_limit=time_limit,
            safety=self.safety_limits,
            stability_guard=self.stability_guard,
            joint_elasticity=self.joint_elasticity,
            physical_hand_mass=self.physical_hand_mass,
        )
        self.cell = self.task.cell
        check_frame_size(render_mode, self.cell.model, self.width, self.height)
        self.action_space = spaces.Box(-1.0, 1.0, (action_size(self.control_mass),), dtype=np.float32)
        self.observation_space = spaces.Box(OBSERVATION_LOW, OBSERVATION_HIGH, dtype=np.float32)
        self._renderer = None
        if render_mode:
            self._renderer = TaskRenderer(self.task, render_mode, self.width, self.height)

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
            self.operator_seed = draw_operator_seed(rng, self.population)
            self.cell.operator = sample_operator(self.operator_seed, self.operator_model)
        if self.randomize_targets:
            self.task.set_targets(draw_targets(self.cell.workpiece, self.angles, rng))
        draw_condition(rng, self.task, self.guidance)
        self.task.reset(seed=int(rng.integers(0, 2**31 - 1)))
        return observe(self.task), step_info(self.task, self.operator_seed)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        task = self.task
        apply_action(task, checked_action(action, self.action_space.shape), self.dt)
        start = step_start(task)
        task.advance(self.ticks_per_step)
        terminated = bool(task.done or task.stopped)
        truncated = bool(not terminated and task.timed_out)
        parts = step_reward_parts(self.reward_weights, task, start, truncated)
        reward = float(sum(parts.values()))
        info = step_info(task, self.operator_seed)
        info["reward_parts"] = parts
        if terminated or truncated:
            info.update(end_info(task))
        if self.render_mode == "human":
            self.render()
        return observe(self.task), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self._renderer is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()


CurvedSurfaceDrillingEnv.__doc__ = CurvedSurfaceDrillingEnv.__doc__.replace(
    "    OBSERVATION_TABLE", observation_table()
)
