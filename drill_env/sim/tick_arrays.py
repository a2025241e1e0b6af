"""Every array the compiled tick reads or writes: allocated once per cell, reset in place.

The tick is one compiled call whose arguments are bound once (``drill_env.sim.tick``), so its arrays
must keep their identity for the cell's life: a reset writes into them rather than making new ones.
:class:`TickArrays` holds them by subsystem, in the groups and the order of ``control_tick``'s
signature, which :meth:`TickArrays.arguments` lists. What fills them each episode (the sensor bias
and tare, the noise, the operator's commands, the posture) is the cell's: it owns the randomness
and the operator.
"""

from __future__ import annotations

import mujoco
import numpy as np

from drill_env.sim.admittance import AdmittanceController
from drill_env.sim.contact import ContactConfig
from drill_env.sim.drilling import HOLE_SIZE, DrillConfig, forget_hole
from drill_env.sim.guard.config import StabilityGuard
from drill_env.sim.guard.packed import guard_off, new_guard_state
from drill_env.sim.hand import COMMAND_SIZE, RELEASED
from drill_env.sim.oscillation import OscillationMeasure, OscillationState
from drill_env.sim.recording import new_accumulators
from drill_env.sim.robot import POSITION_LIMITS, VELOCITY_LIMITS, InnerLoopConfig
from drill_env.sim.safety import SafetyLimits, no_limits
from drill_env.sim.scene import Payload
from drill_env.sim.sensors import SensorConfig
from drill_env.sim.state import STATE_SIZE
from drill_env.sim.tick import ADMITTANCE_ON, COUNTERS, MODES
from drill_env.sim.workpiece import Workpiece

NOISE_BLOCK = 1024
"""Sensor noise is drawn this many ticks at a time (one numpy call instead of one per tick)."""


class TickArrays:
    """The tick's arrays for one cell, grouped as ``control_tick`` takes them; the kernels'
    parameters come from the configurations (``workpiece`` to ``safety``).

    Args:
        data: the cell's MuJoCo data, whose arrays the tick reads and writes.
        indices: the tick's model ids (``drill_env.sim.state.model_ids``).
        payloads: the mass properties below each sensor (``drill_env.sim.scene.Scene.payloads``).
        admittance: the controller whose packed parameters the tick runs.
        posture: the null-space posture the IK pulls toward (the cell sets it each episode).
        operator_period: ticks an operator's command (and its tremor) is held.
        force_log_seconds: length of the interaction-force log [s].
        safety: the limits the tick checks; ``None`` for none.
        guard: the stability guard; ``None`` for none.
        dt: the tick [s].
    """

    def __init__(
        self,
        data: mujoco.MjData,
        indices: np.ndarray,
        *,
        workpiece: Workpiece,
        contact: ContactConfig,
        drill: DrillConfig,
        payloads: dict[str, Payload],
        sensors: SensorConfig,
        admittance: AdmittanceController,
        inner_loop: InnerLoopConfig,
        posture: np.ndarray,
        oscillation: OscillationMeasure,
        safety: SafetyLimits | None,
        operator_period: int,
        force_log_seconds: float,
        dt: float,
        guard: StabilityGuard | None = None,
    ) -> None:
        self.data = data
        # The tick's own; ``clock`` is the time the operator reads, kept by the cell.
        self.indices = indices
        self.counters = np.zeros(COUNTERS.size, dtype=np.int64)
        self.modes = np.zeros(MODES.size, dtype=np.int64)
        self.modes[ADMITTANCE_ON] = 1
        self.state = np.zeros(STATE_SIZE)
        self.clock = np.zeros(1)
        # 2. The sheet.
        self.surface = workpiece.kernel_parameters()
        self.contact = contact.kernel_parameters()
        self.drill = drill.kernel_parameters()
        self.hole = np.zeros(HOLE_SIZE)
        # 3. The hand.
        self.hand = np.zeros(COMMAND_SIZE)
        self.tremor = np.zeros((operator_period, 3))
        # 4. Sensors.
        self.payloads = np.stack([payloads["interaction"].packed(), payloads["human"].packed()])
        self.noise = np.zeros((NOISE_BLOCK, 12))
        self.sensor_offset = np.zeros((2, 12))
        self.sensor_resolution = sensors.resolution()
        self.filter_ring = np.zeros((sensors.filter_length, 12))
        # 5. Admittance.
        self.admittance = admittance.packed
        self.commanded_twist = np.zeros(6)
        # 6. Inner loop.
        self.latency_ring = np.zeros((inner_loop.latency_ticks(dt), 6))
        self.joint_reference = np.zeros(7)
        self.posture = posture.copy()
        margin = inner_loop.joint_limit_margin
        self.joint_limits = np.stack([-POSITION_LIMITS + margin, POSITION_LIMITS - margin, VELOCITY_LIMITS])
        self.ik_parameters = np.array(
            [dt, inner_loop.ik_damping, inner_loop.manipulability_threshold, inner_loop.nullspace_gain]
        )
        # 7. Oscillation.
        self.oscillation_sections = oscillation.sections(dt)
        self.oscillation = OscillationState.new(oscillation.window_ticks(dt))
        self.oscillation_parameters = oscillation.packed(dt)
        # 7. The stability guard (``guard_off``: the tick skips it).
        self.guard_parameters = guard_off() if guard is None else guard.packed(dt)
        self.guard_state = new_guard_state()
        # 8. Recording.
        self.sums = new_accumulators()
        self.force_log = np.zeros((round(force_log_seconds / dt), 3))
        # 9. Safety.
        self.safety_limits = no_limits() if safety is None else safety.packed()

    def reset(self) -> None:
        """Back to an episode's start: nothing accumulated, the hand off the handle, no hole (the
        spindle's state kept), admittance on and metrics off."""
        self.counters[:] = 0
        self.modes[:] = 0
        self.modes[ADMITTANCE_ON] = 1
        self.state[:] = 0.0
        self.clock[0] = 0.0
        forget_hole(self.hole)
        RELEASED.pack(self.hand)
        self.tremor[:] = 0.0
        self.filter_ring[:] = 0.0
        self.commanded_twist[:] = 0.0
        self.latency_ring[:] = 0.0
        self.oscillation.reset()
        self.guard_state[:] = new_guard_state()
        self.sums[:] = 0.0

    def arguments(self) -> list[np.ndarray]:
        """``control_tick``'s arguments, in its order: MuJoCo's arrays, then the groups above."""
        data = self.data
        oscillation = self.oscillation
        return [
            data.qpos, data.qvel, data.ctrl, data.xfrc_applied, data.site_xpos, data.site_xmat,
            data.xanchor, data.xaxis, data.xipos, data.sensordata,
            self.indices, self.counters, self.modes, self.state,
            self.surface, self.contact, self.drill, self.hole,
            self.hand, self.tremor,
            self.payloads, self.noise, self.sensor_offset, self.sensor_resolution, self.filter_ring,
            self.admittance, self.commanded_twist,
            self.latency_ring, self.joint_reference, self.posture, self.joint_limits, self.ik_parameters,
            self.oscillation_sections, oscillation.filter_state, oscillation.averages,
            oscillation.window_ring, self.oscillation_parameters,
            self.guard_parameters, self.guard_state,
            self.sums, self.force_log,
            self.safety_limits,
        ]  # fmt: skip
