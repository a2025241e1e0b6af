"""The drilling cell: the iiwa, its drill, the workpiece and an operator, ticking at 1 kHz.

This is the simulation without Gymnasium or task logic; the task and the environment drive it.
One :meth:`DrillingCell.step` is one control tick of the iiwa's FRI (1 ms): the operator's hand
pushes the handle, the sheet pushes back on the bit (and is drilled when the spindle runs), the two
F/T sensors are read, the admittance turns the interaction wrench into a reference twist at the
tip, and the inner loop (latency, IK, joint servos) moves the arm. The operator decides a new hand
command every ``operator_period`` ticks. See ``drill_env.sim.tick`` for the order of it all.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from drill_env import metrics
from drill_env.checks import check_array, check_instance, check_integer, check_number, check_seed, require
from drill_env.errors import BadValueError, SimulationDivergedError
from drill_env.sim import drilling as hole_layout
from drill_env.sim import hand as hand_layout
from drill_env.sim import tick
from drill_env.sim.admittance import AdmittanceController
from drill_env.sim.contact import ContactConfig
from drill_env.sim.drilling import DrillConfig
from drill_env.sim.hand import RELEASED, HandCommand
from drill_env.sim.operator_protocol import Operator, ToolState
from drill_env.sim.oscillation import WINDOW_SUM, OscillationMeasure, OscillationState
from drill_env.sim.robot import HOME_POSTURE, POSITION_LIMITS, VELOCITY_LIMITS, InnerLoopConfig
from drill_env.sim.safety import SafetyLimits, no_limits
from drill_env.sim.scene import TIMESTEP, build_scene
from drill_env.sim.sensors import SensorConfig
from drill_env.sim.workpiece import Shape, Workpiece, WorkpiecePose, make_shape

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

    def __post_init__(self) -> None:
        require(self, ("mass", "inertia"), positive=True, what="admittance")
        require(self, ("damping", "rotational_damping"), what="admittance")

    def masses(self) -> np.ndarray:
        return np.array([self.mass] * 3 + [self.inertia] * 3)

    def dampings(self) -> np.ndarray:
        return np.array([self.damping] * 3 + [self.rotational_damping] * 3)


@dataclass
class _Buffers:
    """Small arrays the compiled tick reads and writes; allocated once, reset in place."""

    state: np.ndarray = field(default_factory=lambda: np.zeros(tick.STATE_SIZE))
    counters: np.ndarray = field(default_factory=lambda: np.zeros(3, dtype=np.int64))
    modes: np.ndarray = field(default_factory=lambda: np.array([1, 0, 0], dtype=np.int64))
    commanded_twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    time: np.ndarray = field(default_factory=lambda: np.zeros(1))
    hand: np.ndarray = field(default_factory=lambda: np.zeros(hand_layout.COMMAND_SIZE))
    hole: np.ndarray = field(default_factory=lambda: np.zeros(hole_layout.HOLE_SIZE))
    sums: np.ndarray = field(default_factory=metrics.new_accumulators)


class DrillingCell:
    """The simulated cell. ``step()`` advances one 1 kHz control tick.

    Args:
        operator: who holds the handle (an :class:`~drill_env.sim.operator_protocol.Operator`); ``None`` for
            nobody.
        workpiece: ``"cylinder"`` (default), ``"saddle"``, or a shape from ``drill_env.sim.workpiece``.
        seed: seeds the sensor noise and bias and the operator; the same seed gives the same run.
        workpiece_pose: where the workpiece frame sits.
        admittance: virtual mass and starting damping (the paper's Table I, free motion).
        inner_loop: the robot's motion loop (latency, IK, servo bandwidth).
        sensors: the F/T sensor model (noise, bias, quantisation, filter).
        contact: the sheet's stiffness and damping at the tip.
        drill: the bit and the thrust law (its sheet thickness is taken from the workpiece).
        initial_posture: joint angles at reset [rad].
        operator_period: ticks between two decisions of the operator (20: 50 Hz, well above the
            bandwidth of voluntary control; the arm's impedance acts every tick).
        force_log_seconds: length of the interaction-force log kept for the stability metrics [s].
        safety: limits that stop the cell at the tick that passes one (``stop_reason``); ``None``
            (the default here, for physics experiments) never stops. The task and the
            environment pass their limits.
        oscillation: the instability measure's parameters (``drill_env.sim.oscillation``).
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
        drill: DrillConfig | None = None,
        initial_posture: np.ndarray | None = None,
        operator_period: int = 20,
        force_log_seconds: float = 300.0,
        safety: SafetyLimits | None = None,
        oscillation: OscillationMeasure | None = None,
    ) -> None:
        if operator is not None and not isinstance(operator, Operator):
            raise BadValueError(
                "operator must be None or an Operator, with reset(rng) and act(tool, display) "
                f"methods, got {type(operator).__name__}"
            )
        check_seed("seed", seed)
        operator_period = check_integer("operator_period (ticks)", operator_period, low=1)
        force_log_seconds = check_number("force_log_seconds", force_log_seconds, low=0.0)
        for name, value, kind in (
            ("workpiece_pose", workpiece_pose, WorkpiecePose),
            ("admittance", admittance, AdmittanceConfig),
            ("inner_loop", inner_loop, InnerLoopConfig),
            ("sensors", sensors, SensorConfig),
            ("contact", contact, ContactConfig),
            ("drill", drill, DrillConfig),
            ("safety", safety, SafetyLimits),
            ("oscillation", oscillation, OscillationMeasure),
        ):
            check_instance(name, value, kind, optional=True)
        self.operator = operator
        self.operator_period = int(operator_period)
        self.safety = safety
        self.oscillation = oscillation or OscillationMeasure()
        self.workpiece = Workpiece(make_shape(workpiece), workpiece_pose or WorkpiecePose())
        self.admittance_config = admittance or AdmittanceConfig()
        self.inner_loop = inner_loop or InnerLoopConfig()
        self.sensor_config = sensors or SensorConfig()
        self.contact_config = contact or ContactConfig()
        self.drill_config = replace(drill or DrillConfig(), thickness=self.workpiece.shape.thickness)
        self._initial_posture = _checked_posture(
            "initial_posture", HOME_POSTURE if initial_posture is None else initial_posture
        )
        self.display: object | None = None
        """What the guidance shows the operator; set by the task, passed to ``operator.act``."""

        scene = build_scene(self.workpiece, self.inner_loop)
        self.model: mujoco.MjModel = scene.model
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        self.payloads = scene.payloads
        self.joint_inertia = scene.joint_inertia
        self.dt = TIMESTEP

        self.admittance = AdmittanceController(
            self.admittance_config.masses(), self.admittance_config.dampings(), self.dt
        )
        self._buffers = _Buffers()
        site_xmat = self.data.site_xmat
        self.tool = ToolState(
            self._buffers.state,
            self._buffers.time,
            site_xmat[self.model.site("drill_tip").id].reshape(3, 3),
            site_xmat[self.model.site("handle").id].reshape(3, 3),
        )
        self.tool.decision_ticks = self.operator_period
        self._indices = np.array(
            [
                self.model.site("drill_tip").id,
                self.model.site("handle").id,
                self.model.site("interaction_ft").id,
                self.model.site("human_ft").id,
                self.model.body("drill").id,
                self.model.body("handle_body").id,
            ],
            dtype=np.int64,
        )
        self._payloads = np.stack([self.payloads["interaction"].packed(), self.payloads["human"].packed()])
        self._sensor_resolution = self.sensor_config.resolution()
        self._sensor_offset = np.zeros((2, 12))
        self._filter_ring = np.zeros((self.sensor_config.filter_length, 12))
        self._latency_ring = np.zeros((self.inner_loop.latency_ticks(self.dt), 6))
        self._joint_reference = np.zeros(7)
        self._posture = self._initial_posture.copy()
        margin = self.inner_loop.joint_limit_margin
        self._joint_limits = np.stack([-POSITION_LIMITS + margin, POSITION_LIMITS - margin, VELOCITY_LIMITS])
        self._ik_parameters = np.array(
            [
                self.dt,
                self.inner_loop.ik_damping,
                self.inner_loop.manipulability_threshold,
                self.inner_loop.nullspace_gain,
            ]
        )
        self._surface = self.workpiece.kernel_parameters()
        self._contact = self.contact_config.kernel_parameters()
        self._drill = self.drill_config.kernel_parameters()
        self._force_log = np.zeros((round(force_log_seconds / self.dt), 3))
        self._noise = np.zeros((NOISE_BLOCK, 12))
        self._tremor = np.zeros((self.operator_period, 3))
        self._oscillation_sections = self.oscillation.sections(TIMESTEP)
        self._oscillation_parameters = self.oscillation.packed(TIMESTEP)
        self._oscillation_state = OscillationState.new(self.oscillation.window_ticks(TIMESTEP))
        self._safety_limits = no_limits() if safety is None else safety.packed()
        self.stop_reason: str | None = None
        """The safety limit that stopped the cell (``drill_env.sim.safety.STOP_NAMES``), or None."""
        self._command: HandCommand | None = None
        self._tick = 0
        self._check_sensor_layout()
        self._arguments = self._tick_arguments()
        self.reset(seed)

    def _check_sensor_layout(self) -> None:
        expected = {
            "interaction_force": tick.SENSOR_INTERACTION,
            "interaction_torque": tick.SENSOR_INTERACTION + 3,
            "human_force": tick.SENSOR_HUMAN,
            "human_torque": tick.SENSOR_HUMAN + 3,
            "interaction_payload_linacc": tick.SENSOR_INTERACTION_ACC,
            "human_payload_linacc": tick.SENSOR_HUMAN_ACC,
            "tool_angvel": tick.SENSOR_TOOL_ANGVEL,
            "tool_angacc": tick.SENSOR_TOOL_ANGACC,
            "robot_contacts": tick.SENSOR_CONTACTS,
        }
        for name, address in expected.items():
            if self.model.sensor(name).adr[0] != address:
                raise RuntimeError(
                    f"sensor {name} is at {self.model.sensor(name).adr[0]}, the tick expects {address}"
                )

    # -- episode ---------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, posture: np.ndarray | None = None) -> None:
        """Back to rest in the initial posture, or in ``posture`` for this episode (it is also
        the null-space posture then); re-seed if ``seed`` is given; tare the sensors."""
        seed = check_seed("seed", seed)
        self._posture[:] = self._initial_posture if posture is None else _checked_posture("posture", posture)
        if seed is not None:
            self._seed_sequence = np.random.SeedSequence(seed)
        elif not hasattr(self, "_seed_sequence"):
            self._seed_sequence = np.random.SeedSequence()
        sensor_seed, operator_seed = self._seed_sequence.spawn(2)
        self._rng = np.random.default_rng(sensor_seed)
        model, data = self.model, self.data
        mujoco.mj_resetData(model, data)
        data.qpos[:7] = self._posture
        data.ctrl[:7] = self._posture
        mujoco.mj_forward(model, data)
        self._joint_reference[:] = self._posture
        self.admittance.reset()
        self.admittance.release_axis()
        self.admittance.damping = self.admittance_config.dampings()
        buffers = self._buffers
        buffers.state[:] = 0.0
        buffers.counters[:] = 0
        buffers.modes[:] = (1, 0, 0)
        buffers.commanded_twist[:] = 0.0
        buffers.time[0] = 0.0
        buffers.sums[:] = 0.0
        self.new_hole()
        RELEASED.pack(buffers.hand)
        self._command = None
        self._tremor[:] = 0.0
        self._oscillation_state.reset()
        self.stop_reason = None
        self._filter_ring[:] = 0.0
        self._latency_ring[:] = 0.0
        bias = self.sensor_config.draw_bias(self._rng)
        rest = data.sensordata[:12].copy()
        self._sensor_offset[0] = bias
        self._sensor_offset[1] = self.sensor_config.tare(rest, bias, self._rng)
        self._tick = 0
        self._draw_noise()
        self.display = None
        if self.operator is not None:
            self.operator.reset(np.random.default_rng(operator_seed))
        # The tool state the operator looks at on the first tick.
        tick.tool_kinematics(
            data.qvel,
            data.site_xpos,
            data.xanchor,
            data.xaxis,
            self._indices,
            np.empty((6, 7)),
            buffers.state,
        )
        buffers.state[tick.TIP_AXIS] = data.site_xmat[self._indices[tick.TIP_SITE]].reshape(3, 3)[:, 2]

    def _draw_noise(self) -> None:
        self._noise[:] = self._rng.standard_normal((NOISE_BLOCK, 12)) * self.sensor_config.noise_scale()

    # -- the tick --------------------------------------------------------------------------------

    def step(self, n_ticks: int = 1) -> None:
        """Advance ``n_ticks`` control ticks of ``dt`` each, or fewer if a safety limit stops the
        cell (``stop_reason``): a stopped cell does not move again until ``reset``."""
        if self.stop_reason is not None:
            return
        model, data = self.model, self.data
        period = self.operator_period
        step1, step2, control_tick = mujoco.mj_step1, mujoco.mj_step2, tick.control_tick
        arguments, clock = self._arguments, self._buffers.time
        for _ in range(n_ticks):
            if self._tick % period == 0:
                self._ask_operator()
            step1(model, data)
            status = control_tick(*arguments)
            if status != tick.OK and status not in tick.STOPS:
                self._fail(status)
            step2(model, data)
            self._tick += 1
            clock[0] = data.time
            if self._tick % NOISE_BLOCK == 0:
                self._draw_noise()
            if status != tick.OK:
                self.stop_reason = tick.STOPS[status]
                return

    def _ask_operator(self) -> None:
        command = RELEASED if self.operator is None else self.operator.act(self.tool, self.display)
        if command is self._command:
            return
        if not isinstance(command, HandCommand):
            raise BadValueError(
                f"the operator's act() must return a HandCommand, got {type(command).__name__}"
            )
        command.pack(self._buffers.hand)
        tremor = getattr(command, "tremor", None)
        if tremor is None:
            self._tremor[:] = 0.0
        else:
            tremor = np.asarray(tremor, dtype=float)
            if tremor.ndim != 2 or tremor.shape[1] != 3 or not np.all(np.isfinite(tremor)):
                raise BadValueError(
                    f"hand command tremor must be a finite (ticks, 3) array, got {tremor.shape}"
                )
            if tremor.shape[0] == self.operator_period:
                self._tremor[:] = tremor
            else:
                self._tremor[:] = np.resize(tremor, (self.operator_period, 3))
        self._command = command

    def _tick_arguments(self) -> list:
        """The compiled tick's arguments, bound once: all arrays it reads and writes in place."""
        data = self.data
        buffers = self._buffers
        return [
            data.qpos, data.qvel, data.ctrl, data.xfrc_applied, data.site_xpos, data.site_xmat,
            data.xanchor, data.xaxis, data.xipos, data.sensordata,
            self._indices, self._payloads, self._noise,
            self._sensor_offset, self._sensor_resolution, self._filter_ring, buffers.counters,
            self.admittance.packed, buffers.modes, buffers.commanded_twist, self._latency_ring,
            self._joint_reference, self._posture, self._joint_limits, self._ik_parameters,
            buffers.hand, self._tremor,
            self._surface, self._contact, self._drill, buffers.hole,
            buffers.sums, self._force_log,
            self._oscillation_sections, self._oscillation_state.filter_state,
            self._oscillation_state.averages, self._oscillation_state.window_ring,
            self._oscillation_parameters, self._safety_limits,
            buffers.state,
        ]  # fmt: skip

    def _fail(self, status: int) -> None:
        if status == tick.BAD_HUMAN_WRENCH:
            raise BadValueError(f"the operator's hand wrench became non-finite: {self._command!r}")
        if status == tick.BAD_STATE:
            raise SimulationDivergedError("the reference twist became non-finite: the simulation diverged")

    # -- control inputs --------------------------------------------------------------------------

    def set_damping(self, translational: float, rotational: float, ramp_time: float = 0.0) -> None:
        """Admittance damping [N s/m, N m s/rad], at once or ramped over ``ramp_time`` seconds."""
        translational = check_number("translational (damping, N s/m)", translational, low=0.0)
        rotational = check_number("rotational (damping, N m s/rad)", rotational, low=0.0)
        ramp_time = check_number("ramp_time", ramp_time, low=0.0)
        damping = np.array([translational] * 3 + [rotational] * 3, dtype=float)
        if ramp_time == 0.0:
            self.admittance.damping = damping
        else:
            self.admittance.ramp_damping(damping, ramp_time)

    def set_admittance_enabled(self, enabled: bool) -> None:
        """Switch the admittance off (the robot then moves only by the commanded twist) or on."""
        self._buffers.modes[tick.ADMITTANCE_ON] = 1 if enabled else 0

    def set_commanded_twist(self, twist: np.ndarray) -> None:
        """A twist at the tip (world axes) added to the admittance's, for guidance that moves
        the robot itself (the automatic alignment)."""
        self._buffers.commanded_twist[:] = check_array("twist", twist, (6,))

    def set_spindle(self, running: bool) -> None:
        """Start or stop the drill's motor: the bit cuts only while it runs."""
        self._buffers.hole[hole_layout.HOLE_SPINDLE] = 1.0 if running else 0.0

    def new_hole(self) -> None:
        """Forget the current hole: the next cut starts a new one (the spindle state is kept)."""
        spindle = self._buffers.hole[hole_layout.HOLE_SPINDLE]
        self._buffers.hole[:] = 0.0
        self._buffers.hole[hole_layout.HOLE_SPINDLE] = spindle
        self._buffers.hole[hole_layout.HOLE_BREAKTHROUGH_TIME] = np.nan

    def set_metrics(self, enabled: bool, phase: int = 0) -> None:
        """Accumulate the paper's metrics from now on (or stop), attributing ticks to ``phase``."""
        if not 0 <= phase < metrics.N_PHASES:
            raise BadValueError(f"phase must lie in [0, {metrics.N_PHASES}), got {phase!r}")
        self._buffers.modes[tick.METRICS_ON] = 1 if enabled else 0
        self._buffers.modes[tick.PHASE] = phase

    # -- readings (copies) -----------------------------------------------------------------------

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def ticks(self) -> int:
        return self._tick

    def _read(self, part: slice) -> np.ndarray:
        return self._buffers.state[part].copy()

    @property
    def tip_position(self) -> np.ndarray:
        """Drill tip position (world) as of the last tick [m]."""
        return self._read(tick.TIP_POSITION)

    @property
    def tip_axis(self) -> np.ndarray:
        """Unit vector along the bit, from the chuck toward the tip (world)."""
        return self._read(tick.TIP_AXIS)

    @property
    def tip_rotation(self) -> np.ndarray:
        """Orientation of the tip frame (z along the bit), as of the last physics step."""
        return self.data.site_xmat[self._indices[tick.TIP_SITE]].reshape(3, 3).copy()

    @property
    def tip_twist(self) -> np.ndarray:
        """Drill tip twist ``[v, omega]`` (world axes) [m/s, rad/s]."""
        return self._read(tick.TIP_TWIST)

    @property
    def handle_position(self) -> np.ndarray:
        return self._read(tick.HANDLE_POSITION)

    @property
    def handle_twist(self) -> np.ndarray:
        return self._read(tick.HANDLE_TWIST)

    @property
    def interaction_wrench(self) -> np.ndarray:
        """Filtered, compensated interaction sensor wrench about the tip (world axes) [N, N m]."""
        return self._read(tick.INTERACTION_WRENCH)

    @property
    def human_wrench(self) -> np.ndarray:
        """Filtered, compensated human sensor wrench about the handle (world axes) [N, N m]."""
        return self._read(tick.HUMAN_WRENCH)

    @property
    def applied_hand_wrench(self) -> np.ndarray:
        """The wrench the hand actually applied this tick (ground truth, about the handle)."""
        return self._read(tick.APPLIED_HAND_WRENCH)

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
        """Depth of the tip below the sheet surface (or the hole's entry) [m]; 0 when clear."""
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

    @property
    def hole(self) -> dict[str, float | bool | np.ndarray]:
        """The current hole: started, entry point, axis (into the sheet), cut depth, tip depth,
        thrust, feed rate, complete, breakthrough and start times."""
        h = self._buffers.hole
        return {
            "spindle": bool(h[hole_layout.HOLE_SPINDLE]),
            "started": bool(h[hole_layout.HOLE_STARTED]),
            "entry": h[hole_layout.HOLE_ENTRY].copy(),
            "axis": h[hole_layout.HOLE_AXIS].copy(),
            "cut_depth": float(h[hole_layout.HOLE_CUT_DEPTH]),
            "tip_depth": float(h[hole_layout.HOLE_TIP_DEPTH]),
            "thrust": float(h[hole_layout.HOLE_THRUST]),
            "feed_rate": float(h[hole_layout.HOLE_FEED_RATE]),
            "complete": bool(h[hole_layout.HOLE_COMPLETE]),
            "start_time": float(h[hole_layout.HOLE_START_TIME]),
            "breakthrough_time": float(h[hole_layout.HOLE_BREAKTHROUGH_TIME]),
        }

    @property
    def hole_complete(self) -> bool:
        return bool(self._buffers.hole[hole_layout.HOLE_COMPLETE])

    @property
    def hole_started(self) -> bool:
        return bool(self._buffers.hole[hole_layout.HOLE_STARTED])

    @property
    def stopped(self) -> bool:
        """A safety limit stopped the cell (see ``stop_reason``)."""
        return self.stop_reason is not None

    @property
    def oscillation_window_power(self) -> float:
        """Mean oscillation power over the measure's last window [N^2] (``drill_env.sim.oscillation``)."""
        averages = self._oscillation_state.averages
        return float(averages[WINDOW_SUM] / self._oscillation_state.window_ring.size)

    @property
    def metric_sums(self) -> np.ndarray:
        return self._buffers.sums.copy()

    def force_log(self) -> np.ndarray:
        """The interaction force (world, at the tip) of every metered tick, oldest first."""
        ticks = int(self._buffers.sums[metrics.TICKS])
        capacity = self._force_log.shape[0]
        if ticks <= capacity:
            return self._force_log[:ticks].copy()
        start = ticks % capacity
        return np.concatenate([self._force_log[start:], self._force_log[:start]])

    def true_sensor_wrenches(self) -> np.ndarray:
        """MuJoCo's noise-free readings (sensor frames: interaction F, T, human F, T) for checks."""
        return self.data.sensordata[:12].copy()


def _checked_posture(name: str, posture: np.ndarray) -> np.ndarray:
    array = check_array(f"{name} (joint angles, rad)", posture, (7,))
    if np.any(np.abs(array) > POSITION_LIMITS):
        raise BadValueError(f"{name} lies outside the joint limits: {array}")
    return array
