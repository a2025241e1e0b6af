"""The drilling cell: the iiwa, its drill, the workpiece and an operator, ticking at 1 kHz.

This is the simulation without Gymnasium or task logic; the task and the environment drive it.
One :meth:`DrillingCell.step` is one control tick of the iiwa's FRI (1 ms): the operator's hand
pushes the handle, the sheet pushes back on the bit (and is drilled when the spindle runs), the two
F/T sensors are read, the admittance turns the interaction wrench into a reference twist at the
tip, and the inner loop (latency, IK, joint servos) moves the arm. The operator decides a new hand
command every ``operator_period`` ticks. See ``drill_env.sim.tick`` for the order of it all.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np

from drill_env.checks import check_array, check_bool, check_instance, check_integer, check_number, check_seed
from drill_env.errors import BadValueError, SimulationDivergedError
from drill_env.sim import tick
from drill_env.sim.admittance import AdmittanceConfig, AdmittanceController
from drill_env.sim.contact import ContactConfig
from drill_env.sim.control_callback import TickContext, install_callback
from drill_env.sim.controls import CellControls
from drill_env.sim.drilling import DrillConfig
from drill_env.sim.elasticity import JointElasticity
from drill_env.sim.guard.config import StabilityGuard, checked_guard
from drill_env.sim.hand import CARRIED_MASS, MASS, RELEASED, HandCommand
from drill_env.sim.operator_protocol import Operator, ToolState
from drill_env.sim.oscillation import OscillationMeasure
from drill_env.sim.readout import CellReadout
from drill_env.sim.robot import HOME_POSTURE, POSITION_LIMITS, InnerLoopConfig, tool_kinematics
from drill_env.sim.safety import SafetyLimits
from drill_env.sim.scene import TIMESTEP, build_scene
from drill_env.sim.sensors import SensorConfig
from drill_env.sim.state import HANDLE_SITE, TIP_AXIS, TIP_SITE, model_ids
from drill_env.sim.tick_arrays import NOISE_BLOCK, TickArrays
from drill_env.sim.workpiece import Shape, Workpiece, WorkpiecePose, make_shape


class DrillingCell(CellReadout, CellControls):
    """The simulated cell. ``step()`` advances one 1 kHz control tick.

    Args:
        operator: who holds the handle (an :class:`~drill_env.sim.operator_protocol.Operator`); ``None`` for
            nobody.
        workpiece: ``"cylinder"`` (default), ``"saddle"``, or a shape from ``drill_env.sim.workpiece``.
        seed: seeds the sensor noise and bias and the operator; the same seed gives the same run.
        workpiece_pose: where the workpiece frame sits.
        admittance: virtual mass and starting damping (the paper's Table I, free motion).
        inner_loop: the robot's motion loop (latency, IK, servo bandwidth).
        joint_elasticity: the joints' compliance between motor and link
            (``drill_env.sim.elasticity``): ``True`` (default) for :class:`JointElasticity`'s
            defaults, a :class:`JointElasticity`, or ``False`` for rigid joints (environments v0
            and v1).
        physical_hand_mass: ``True`` (default): the hand's mass is mass in the handle's body
            while the hand holds it; ``False`` (v0, v1): a force from the handle's accelerometer
            (``drill_env.sim.hand`` says why the default changed).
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
        stability_guard: ``True`` or a :class:`~drill_env.sim.guard.StabilityGuard` adds damping
            in the tick the moment the interaction force starts to oscillate, whatever sets the
            damping (``drill_env.sim.guard``); ``False`` (default) or ``None``: no guard, the
            tick unchanged.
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
        joint_elasticity: bool | JointElasticity = True,
        physical_hand_mass: bool = True,
        sensors: SensorConfig | None = None,
        contact: ContactConfig | None = None,
        drill: DrillConfig | None = None,
        initial_posture: np.ndarray | None = None,
        operator_period: int = 20,
        force_log_seconds: float = 300.0,
        safety: SafetyLimits | None = None,
        oscillation: OscillationMeasure | None = None,
        stability_guard: bool | StabilityGuard | None = False,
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
        self.guard = checked_guard("stability_guard", stability_guard)
        """The stability guard's parameters, or ``None`` without one."""
        self.joint_elasticity = checked_elasticity(joint_elasticity)
        """The joints' compliance, or ``None`` for rigid joints."""
        self.physical_hand_mass = check_bool("physical_hand_mass", physical_hand_mass)
        if self.joint_elasticity is not None and not self.physical_hand_mass:
            raise BadValueError(
                "joint_elasticity needs physical_hand_mass=True: the hand's mass as a force from the "
                "accelerometer diverges on elastic joints (drill_env.sim.hand)"
            )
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

        scene = build_scene(self.workpiece, self.inner_loop, self.joint_elasticity)
        self.model: mujoco.MjModel = scene.model
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        self.payloads = scene.payloads
        self.joint_inertia = scene.joint_inertia
        self._rotor_positions = scene.rotor_positions
        self._handle_body = self.model.body("handle_body").id
        self._handle_mass = float(self.model.body_mass[self._handle_body])
        self.dt = TIMESTEP

        self.admittance = AdmittanceController(
            self.admittance_config.masses(), self.admittance_config.dampings(), self.dt
        )
        self._indices = model_ids(self.model)
        self._arrays = TickArrays(
            self.data,
            self._indices,
            workpiece=self.workpiece,
            contact=self.contact_config,
            drill=self.drill_config,
            payloads=self.payloads,
            sensors=self.sensor_config,
            admittance=self.admittance,
            inner_loop=self.inner_loop,
            posture=self._initial_posture,
            oscillation=self.oscillation,
            safety=safety,
            operator_period=self.operator_period,
            force_log_seconds=force_log_seconds,
            dt=self.dt,
            guard=self.guard,
        )
        site_xmat = self.data.site_xmat
        self.tool = ToolState(
            self._arrays.state,
            self._arrays.clock,
            site_xmat[self._indices[TIP_SITE]].reshape(3, 3),
            site_xmat[self._indices[HANDLE_SITE]].reshape(3, 3),
        )
        self.tool.decision_ticks = self.operator_period
        self.stop_reason: str | None = None
        """The safety limit that stopped the cell (``drill_env.sim.safety.STOP_NAMES``), or None."""
        self._command: HandCommand | None = None
        self._tick = 0
        self._context = TickContext(
            self.model, self.data, self._arrays.arguments(), self.operator_period, can_stop=safety is not None
        )
        self.reset(seed)

    # -- episode ---------------------------------------------------------------------------------

    def reset(self, seed: int | None = None, posture: np.ndarray | None = None) -> None:
        """Back to rest in the initial posture, or in ``posture`` for this episode (it is also
        the null-space posture then); re-seed if ``seed`` is given; tare the sensors."""
        seed = check_seed("seed", seed)
        arrays = self._arrays
        arrays.posture[:] = self._initial_posture if posture is None else _checked_posture("posture", posture)
        if seed is not None:
            self._seed_sequence = np.random.SeedSequence(seed)
        elif not hasattr(self, "_seed_sequence"):
            self._seed_sequence = np.random.SeedSequence()
        sensor_seed, operator_seed = self._seed_sequence.spawn(2)
        self._rng = np.random.default_rng(sensor_seed)
        model, data = self.model, self.data
        mujoco.mj_resetData(model, data)
        self._carry_hand(RELEASED)  # the model's handle as it is without a hand, before any forward
        data.qpos[:7] = arrays.posture
        if self._rotor_positions.size:
            data.qpos[self._rotor_positions] = arrays.posture
        data.ctrl[:7] = arrays.posture
        mujoco.mj_forward(model, data)
        arrays.joint_reference[:] = arrays.posture
        self.admittance.reset()
        self.admittance.release_axis()
        self.admittance.damping = self.admittance_config.dampings()
        arrays.reset()
        self._command = None
        self.stop_reason = None
        bias = self.sensor_config.draw_bias(self._rng)
        rest = data.sensordata[:12].copy()
        arrays.sensor_offset[0] = bias
        arrays.sensor_offset[1] = self.sensor_config.tare(rest, bias, self._rng)
        self._tick = 0
        self._draw_noise()
        self.display = None
        if self.operator is not None:
            self.operator.reset(np.random.default_rng(operator_seed))
        # The tool state the operator looks at on the first tick.
        tool_kinematics(
            data.qvel, data.site_xpos, data.xanchor, data.xaxis, self._indices, np.empty((6, 7)), arrays.state
        )
        arrays.state[TIP_AXIS] = data.site_xmat[self._indices[TIP_SITE]].reshape(3, 3)[:, 2]

    def _draw_noise(self) -> None:
        noise = self._rng.standard_normal((NOISE_BLOCK, 12))
        self._arrays.noise[:] = noise * self.sensor_config.noise_scale()

    # -- the tick --------------------------------------------------------------------------------

    def step(self, n_ticks: int = 1) -> None:
        """Advance ``n_ticks`` control ticks of ``dt`` each, or fewer if a safety limit stops the
        cell (``stop_reason``): a stopped cell does not move again until ``reset``.

        The ticks run inside ``mj_step`` (``drill_env.sim.control_callback``), in chunks that end
        where Python has work: the operator's next decision and the next block of sensor noise."""
        if self.stop_reason is not None:
            return
        install_callback()
        period = self.operator_period
        left = n_ticks
        while left > 0:
            if self._tick % period == 0:
                self._ask_operator()
            chunk = min(left, period - self._tick % period, NOISE_BLOCK - self._tick % NOISE_BLOCK)
            status, done = self._context.run(chunk)
            if status != tick.OK and status not in tick.STOPS:
                self._fail(status)
            self._tick += done
            left -= done
            self._arrays.clock[0] = self.data.time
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
        command.pack(self._arrays.hand)
        command.pack_tremor(self._arrays.tremor)
        self._carry_hand(command)
        self._command = command

    def _carry_hand(self, command: HandCommand) -> None:
        if self.physical_hand_mass:
            carry_hand(self.model, self._handle_body, self._handle_mass, self._arrays.hand, command)

    def _fail(self, status: int) -> None:
        if status == tick.BAD_HUMAN_WRENCH:
            raise BadValueError(f"the operator's hand wrench became non-finite: {self._command!r}")
        if status == tick.BAD_STATE:
            raise SimulationDivergedError("the reference twist became non-finite: the simulation diverged")


def carry_hand(
    model: mujoco.MjModel, body: int, own_mass: float, packed: np.ndarray, command: HandCommand
) -> None:
    """The hand's mass into the handle's ``body`` while it holds on (``physical_hand_mass``), the
    robot's gravity compensation kept to the handle's ``own_mass`` (the person's arm carries the
    hand), the law's accelerometer term off in the ``packed`` command."""
    carried = float(command.mass) if command.grasp else 0.0
    packed[MASS] = 0.0
    packed[CARRIED_MASS] = carried
    model.body_mass[body] = own_mass + carried
    model.body_gravcomp[body] = own_mass / (own_mass + carried)


def checked_elasticity(value: object) -> JointElasticity | None:
    """``joint_elasticity`` as the cell keeps it: ``None`` for rigid joints."""
    if isinstance(value, JointElasticity):
        return value
    if isinstance(value, bool):
        return JointElasticity() if value else None
    raise BadValueError(
        f"joint_elasticity must be True, False or a JointElasticity, got {type(value).__name__} {value!r}"
    )


def _checked_posture(name: str, posture: np.ndarray) -> np.ndarray:
    array = check_array(f"{name} (joint angles, rad)", posture, (7,))
    if np.any(np.abs(array) > POSITION_LIMITS):
        raise BadValueError(f"{name} lies outside the joint limits: {array}")
    return array
