"""The drilling cell: the iiwa, its drill, the workpiece and an operator, ticking at 1 kHz.

This is the simulation without Gymnasium; the environment wraps it. One :meth:`DrillingCell.step`
is one control tick of the iiwa's FRI (1 ms): the operator's wrench goes onto the handle, the sheet
pushes back on the tip, the two F/T sensors are read, the admittance turns the interaction wrench
into a reference twist at the tip, and the inner loop (latency, IK, joint servos) moves the arm.
See ``drill_env.tick`` for the order of it all and ``drill_env.robot`` / ``drill_env.sensors`` /
``drill_env.contact`` for the models.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from drill_env import tick
from drill_env.admittance import AdmittanceController
from drill_env.contact import ContactConfig
from drill_env.human import Operator, ScriptedWrench, ToolState
from drill_env.robot import HOME_POSTURE, POSITION_LIMITS, VELOCITY_LIMITS, InnerLoopConfig
from drill_env.scene import TIMESTEP, build_scene
from drill_env.sensors import SensorConfig
from drill_env.workpiece import Shape, Workpiece, WorkpiecePose, make_shape

NOISE_BLOCK = 1024
"""Sensor noise is drawn this many ticks at a time (one numpy call instead of one per tick)."""


@dataclass(frozen=True)
class AdmittanceConfig:
    """The paper's Table I: virtual mass and the free-motion damping the cell starts with."""

    mass: float = 50.0
    """Translational virtual mass [kg]."""
    inertia: float = 10.0
    """Rotational virtual mass [kg m^2]."""
    damping: float = 100.0
    """Translational damping at start [N s/m] (free motion)."""
    rotational_damping: float = 5.0
    """Rotational damping at start [N m s/rad] (free motion)."""

    def masses(self) -> np.ndarray:
        return np.array([self.mass] * 3 + [self.inertia] * 3)

    def dampings(self) -> np.ndarray:
        return np.array([self.damping] * 3 + [self.rotational_damping] * 3)


@dataclass
class _Buffers:
    """Arrays the compiled tick reads and writes; allocated once, reset in place."""

    state: np.ndarray = field(default_factory=lambda: np.zeros(tick.STATE_SIZE))
    counters: np.ndarray = field(default_factory=lambda: np.zeros(2, dtype=np.int64))
    modes: np.ndarray = field(default_factory=lambda: np.array([1, 0], dtype=np.int64))
    commanded_twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    time: np.ndarray = field(default_factory=lambda: np.zeros(1))


class DrillingCell:
    """The simulated cell. ``step()`` advances one 1 kHz control tick.

    Args:
        operator: who holds the handle (an :class:`~drill_env.human.Operator`); ``None`` for
            nobody (a zero wrench).
        workpiece: ``"cylinder"`` (default), ``"saddle"``, or a shape from ``drill_env.workpiece``.
        seed: seeds the sensor noise and bias and the operator; the same seed gives the same run.
        workpiece_pose: where the workpiece frame sits.
        admittance: virtual mass and starting damping (the paper's Table I, free motion).
        inner_loop: the robot's motion loop (latency, IK, servo bandwidth).
        sensors: the F/T sensor model (noise, bias, quantisation, filter).
        contact: the sheet's stiffness and damping at the tip.
        initial_posture: joint angles at reset [rad].
    """

    def __init__(
        self,
        operator: Operator | None = None,
        workpiece: str | Shape = "cylinder",
        seed: int | None = 0,
        *,
        workpiece_pose: WorkpiecePose | None = None,
        admittance: AdmittanceConfig | None = None,
        inner_loop: InnerLoopConfig | None = None,
        sensors: SensorConfig | None = None,
        contact: ContactConfig | None = None,
        initial_posture: np.ndarray | None = None,
    ) -> None:
        if operator is None:
            operator = ScriptedWrench(np.zeros(6))
        if not isinstance(operator, Operator):
            raise ValueError(
                f"operator must have reset(rng) and wrench(tool) methods, got {type(operator).__name__}"
            )
        self.operator = operator
        self.workpiece = Workpiece(make_shape(workpiece), workpiece_pose or WorkpiecePose())
        self.admittance_config = admittance or AdmittanceConfig()
        self.inner_loop = inner_loop or InnerLoopConfig()
        self.sensor_config = sensors or SensorConfig()
        self.contact_config = contact or ContactConfig()
        self._initial_posture = _checked_posture(
            "initial_posture", HOME_POSTURE if initial_posture is None else initial_posture)

        scene = build_scene(self.workpiece, self.inner_loop)
        self.model: mujoco.MjModel = scene.model
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        self.payloads = scene.payloads
        self.joint_inertia = scene.joint_inertia
        self.dt = TIMESTEP

        self.admittance = AdmittanceController(self.admittance_config.masses(),
                                               self.admittance_config.dampings(), self.dt)
        self._buffers = _Buffers()
        self.tool = ToolState(self._buffers.state, self._buffers.time)
        self._indices = np.array([
            self.model.site("drill_tip").id, self.model.site("handle").id,
            self.model.site("interaction_ft").id, self.model.site("human_ft").id,
            self.model.body("drill").id, self.model.body("handle_body").id,
        ], dtype=np.int64)
        self._payloads = np.stack([self.payloads["interaction"].packed(),
                                   self.payloads["human"].packed()])
        self._sensor_resolution = self.sensor_config.resolution()
        self._sensor_offset = np.zeros((2, 12))
        self._filter_ring = np.zeros((self.sensor_config.filter_length, 12))
        self._latency_ring = np.zeros((self.inner_loop.latency_ticks(self.dt), 6))
        self._joint_reference = np.zeros(7)
        self._posture = self._initial_posture.copy()
        margin = self.inner_loop.joint_limit_margin
        self._joint_limits = np.stack([-POSITION_LIMITS + margin, POSITION_LIMITS - margin,
                                       VELOCITY_LIMITS])
        self._ik_parameters = np.array([self.dt, self.inner_loop.ik_damping,
                                        self.inner_loop.manipulability_threshold,
                                        self.inner_loop.nullspace_gain])
        self._surface = self.workpiece.kernel_parameters()
        self._contact = self.contact_config.kernel_parameters()
        self._noise = np.zeros((NOISE_BLOCK, 12))
        self._tick = 0
        self._check_sensor_layout()
        self.reset(seed)

    def _check_sensor_layout(self) -> None:
        expected = {
            "interaction_force": tick.SENSOR_INTERACTION, "interaction_torque": tick.SENSOR_INTERACTION + 3,
            "human_force": tick.SENSOR_HUMAN, "human_torque": tick.SENSOR_HUMAN + 3,
            "interaction_payload_linacc": tick.SENSOR_INTERACTION_ACC,
            "human_payload_linacc": tick.SENSOR_HUMAN_ACC,
            "tool_angvel": tick.SENSOR_TOOL_ANGVEL, "tool_angacc": tick.SENSOR_TOOL_ANGACC,
        }
        for name, address in expected.items():
            if self.model.sensor(name).adr[0] != address:
                raise RuntimeError(f"sensor {name} is at {self.model.sensor(name).adr[0]}, "
                                   f"the tick expects {address}")

    # -- episode ---------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, posture: np.ndarray | None = None) -> None:
        """Back to rest in the initial posture, or in ``posture`` for this episode (it is also
        the null-space posture then); re-seed if ``seed`` is given; tare the sensors."""
        self._posture[:] = (self._initial_posture if posture is None
                            else _checked_posture("posture", posture))
        if seed is not None:
            self._seed_sequence = np.random.SeedSequence(seed)
        elif not hasattr(self, "_seed_sequence"):
            self._seed_sequence = np.random.SeedSequence()
        sensor_seed, operator_seed = self._seed_sequence.spawn(2)
        self._rng = np.random.default_rng(sensor_seed)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:7] = self._posture
        self.data.ctrl[:7] = self._posture
        mujoco.mj_forward(self.model, self.data)
        self._joint_reference[:] = self._posture
        self.admittance.reset()
        self.admittance.release_axis()
        self.admittance.damping = self.admittance_config.dampings()
        buffers = self._buffers
        buffers.state[:] = 0.0
        buffers.counters[:] = 0
        buffers.modes[:] = (1, 0)
        buffers.commanded_twist[:] = 0.0
        buffers.time[0] = 0.0
        self._filter_ring[:] = 0.0
        self._latency_ring[:] = 0.0
        bias = self.sensor_config.draw_bias(self._rng)
        rest = self.data.sensordata[:12].copy()
        self._sensor_offset[0] = bias
        self._sensor_offset[1] = self.sensor_config.tare(rest, bias, self._rng)
        self._tick = 0
        self._draw_noise()
        self.operator.reset(np.random.default_rng(operator_seed))
        # The tool state the operator looks at on the first tick.
        data = self.data
        tick.tool_kinematics(data.qvel, data.site_xpos, data.xanchor, data.xaxis, self._indices,
                             np.empty((6, 7)), buffers.state)

    def _draw_noise(self) -> None:
        self._noise[:] = self._rng.standard_normal((NOISE_BLOCK, 12)) * self.sensor_config.noise_scale()

    # -- the tick --------------------------------------------------------------------------------

    def step(self, n_ticks: int = 1) -> None:
        """Advance ``n_ticks`` control ticks of ``dt`` each."""
        model, data = self.model, self.data
        for _ in range(n_ticks):
            mujoco.mj_step1(model, data)
            self._run_tick(self.operator.wrench(self.tool))
            mujoco.mj_step2(model, data)
            self._tick += 1
            self._buffers.time[0] = data.time
            if self._tick % NOISE_BLOCK == 0:
                self._draw_noise()

    def _run_tick(self, human_wrench: np.ndarray) -> None:
        data = self.data
        buffers = self._buffers
        admittance = self.admittance
        buffers.modes[1] = 1 if admittance._axis_constrained else 0
        status = tick.control_tick(
            data.qpos, data.qvel, data.ctrl, data.xfrc_applied, data.site_xpos, data.site_xmat,
            data.xanchor, data.xaxis, data.xipos, data.sensordata,
            self._indices, self._payloads, self._noise[self._tick % NOISE_BLOCK],
            self._sensor_offset, self._sensor_resolution, self._filter_ring, buffers.counters,
            admittance._mass, admittance._damping, admittance._velocity, admittance._axis,
            buffers.modes, buffers.commanded_twist, self._latency_ring, self._joint_reference,
            self._posture, self._joint_limits, self._ik_parameters,
            np.asarray(human_wrench, dtype=np.float64), self._surface, self._contact, buffers.state,
        )
        if status == tick.BAD_HUMAN_WRENCH:
            raise ValueError(f"the operator's wrench must be 6 finite numbers, got {human_wrench!r}")
        if status == tick.BAD_STATE:
            raise FloatingPointError("the reference twist became non-finite: the simulation diverged")

    # -- control inputs --------------------------------------------------------------------------

    def set_damping(self, translational: float, rotational: float) -> None:
        """Admittance damping from the next tick on [N s/m, N m s/rad] (no ramp: schedules ramp)."""
        for name, value in (("translational", translational), ("rotational", rotational)):
            if not np.isfinite(value) or value < 0.0:
                raise ValueError(f"{name} damping must be a non-negative finite number, got {value!r}")
        damping = np.array([translational] * 3 + [rotational] * 3, dtype=float)
        self.admittance.damping = damping

    def set_admittance_enabled(self, enabled: bool) -> None:
        """Switch the admittance off (the robot then moves only by the commanded twist) or on."""
        self._buffers.modes[0] = 1 if enabled else 0

    def set_commanded_twist(self, twist: np.ndarray) -> None:
        """A twist at the tip (world axes) added to the admittance's, for guidance that moves
        the robot itself (the automatic alignment)."""
        self._buffers.commanded_twist[:] = _six_vector_any("twist", twist)

    # -- readings (copies) -----------------------------------------------------------------------

    @property
    def time(self) -> float:
        return float(self.data.time)

    def _read(self, part: slice) -> np.ndarray:
        return self._buffers.state[part].copy()

    @property
    def tip_position(self) -> np.ndarray:
        """Drill tip position (world) as of the last tick [m]."""
        return self._read(tick.TIP_POSITION)

    @property
    def tip_axis(self) -> np.ndarray:
        """Unit vector along the bit, from the chuck toward the tip (world)."""
        return self.data.site_xmat[self._indices[tick.TIP_SITE]].reshape(3, 3)[:, 2].copy()

    @property
    def tip_twist(self) -> np.ndarray:
        """Drill tip twist ``[v, omega]`` (world axes) [m/s, rad/s]."""
        return self._read(tick.TIP_TWIST)

    @property
    def handle_position(self) -> np.ndarray:
        return self._read(tick.HANDLE_POSITION)

    @property
    def interaction_wrench(self) -> np.ndarray:
        """Filtered, compensated interaction sensor wrench about the tip (world axes) [N, N m]."""
        return self._read(tick.INTERACTION_WRENCH)

    @property
    def human_wrench(self) -> np.ndarray:
        """Filtered, compensated human sensor wrench about the handle (world axes) [N, N m]."""
        return self._read(tick.HUMAN_WRENCH)

    @property
    def reference_twist(self) -> np.ndarray:
        """The reference twist the inner loop is executing (after the latency)."""
        return self._read(tick.REFERENCE_TWIST)

    @property
    def contact_force(self) -> np.ndarray:
        """Force of the sheet on the drill tip (world) [N]."""
        return self._read(tick.CONTACT_FORCE)

    @property
    def penetration(self) -> float:
        """Depth of the tip below the sheet surface [m] (0 when not touching)."""
        return float(self._buffers.state[tick.PENETRATION])

    @property
    def manipulability(self) -> float:
        return float(self._buffers.state[tick.MANIPULABILITY])

    @property
    def joint_positions(self) -> np.ndarray:
        return self.data.qpos[:7].copy()

    @property
    def joint_reference(self) -> np.ndarray:
        return self._joint_reference.copy()

    def true_sensor_wrenches(self) -> np.ndarray:
        """MuJoCo's noise-free readings (sensor frames: interaction F, T, human F, T) for checks."""
        return self.data.sensordata[:12].copy()


def _checked_posture(name: str, posture: np.ndarray) -> np.ndarray:
    array = np.array(posture, dtype=float)
    if array.shape != (7,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be 7 finite joint angles, got {posture!r}")
    if np.any(np.abs(array) > POSITION_LIMITS):
        raise ValueError(f"{name} lies outside the joint limits: {array}")
    return array


def _six_vector_any(name: str, value: np.ndarray) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (6,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be 6 finite numbers, got {value!r}")
    return array

