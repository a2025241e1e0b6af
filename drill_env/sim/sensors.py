"""The two ATI Mini45 force/torque sensors as the controller sees them.

Between the true wrench of MuJoCo's ``force``/``torque`` sensors and the wrench the admittance
gets, a reading goes through (PARAMETERS.md 2):

1. a constant bias per episode, drawn within ``bias_range``, and white Gaussian noise;
2. quantisation to the resolution of the SI-290-10 calibration with a 16-bit DAQ;
3. subtraction of the tare taken at reset: the mean of ``tare_samples`` readings with the robot
   still, less the payload wrench the model predicts in that pose (the lab's code biases from its
   first 2500 samples);
4. compensation of the payload below the sensor: its weight and its inertia
   (``m (a_c - g)`` and ``I alpha + omega x I omega``), from the payload's mass properties and
   the tool's measured acceleration, so that a resting or freely moving tool reads ~0 and what is
   left is the wrench applied by the hand and the workpiece;
5. a ``filter_length``-sample moving average at 1 kHz (group delay (N - 1)/2 ms), as in the lab.

The compensated, filtered wrenches are expressed in world axes: the interaction wrench about the
drill tip (the admittance's control point), the human wrench about the handle. Steps 1, 2, 4 and 5
run in the compiled tick (:func:`filtered_wrenches`, with :func:`payload_wrench` for step 4); the
bias and the tare are drawn at reset (:class:`SensorConfig`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_env.checks import check_integer, require
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.layout import Layout
from drill_env.sim.linalg import cross
from drill_env.sim.scratch import empty_3, empty_12

SENSORDATA = Layout(
    "sensordata",
    ("interaction", 6),
    ("human", 6),
    ("interaction_acc", 3),
    ("human_acc", 3),
    ("tool_angvel", 3),
    ("tool_angacc", 3),
    "contacts",
)
"""The sensors in MuJoCo's ``sensordata``, each wrench force then torque (``drill_env.sim.scene``
builds them and checks them)."""
SENSOR_INTERACTION = SENSORDATA.offset("interaction")
SENSOR_HUMAN = SENSORDATA.offset("human")
SENSOR_INTERACTION_ACC = SENSORDATA.offset("interaction_acc")
SENSOR_HUMAN_ACC = SENSORDATA.offset("human_acc")
SENSOR_TOOL_ANGVEL = SENSORDATA.offset("tool_angvel")
SENSOR_TOOL_ANGACC = SENSORDATA.offset("tool_angacc")
SENSOR_CONTACTS = SENSORDATA.index("contacts")
"""Number of contacts of robot or tool with the environment (a ``contact`` sensor, position stage:
current at the tick, which runs after the position stage of its ``mj_step``)."""


@dataclass(frozen=True)
class SensorConfig:
    force_noise: float = 0.1
    """Standard deviation of force noise per sample [N]."""
    torque_noise: float = 0.002
    """Standard deviation of torque noise per sample [N m]."""
    force_resolution: float = 1.0 / 8.0
    """Force quantisation step [N] (SI-290-10)."""
    torque_resolution: float = 1.0 / 376.0
    """Torque quantisation step [N m] (SI-290-10, Tx/Ty; used for all three axes)."""
    bias_range: float = 0.5
    """Half-width of the uniform per-episode force bias [N]; torques get 1/50 of it [N m]."""
    tare_samples: int = 2500
    """Readings averaged for the tare at reset."""
    filter_length: int = 5
    """Length of the moving-average filter [samples]."""

    def __post_init__(self) -> None:
        require(self, ("force_noise", "torque_noise", "force_resolution", "torque_resolution", "bias_range"))
        check_integer("tare_samples", self.tare_samples, low=1)
        check_integer("filter_length", self.filter_length, low=1)

    def noise_scale(self) -> np.ndarray:
        """Per-channel noise of the 12 raw channels (interaction F, T, human F, T)."""
        f, t = self.force_noise, self.torque_noise
        return np.array([f, f, f, t, t, t] * 2)

    def resolution(self) -> np.ndarray:
        f, t = self.force_resolution, self.torque_resolution
        return np.array([f, f, f, t, t, t] * 2)

    def draw_bias(self, rng: np.random.Generator) -> np.ndarray:
        scale = np.array([1.0, 1.0, 1.0, 0.02, 0.02, 0.02] * 2) * self.bias_range
        return rng.uniform(-1.0, 1.0, 12) * scale

    def tare(self, rest_reading: np.ndarray, bias: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The offset the controller will subtract: averaged, quantised still readings less the
        payload wrench the model predicts for them (``rest_reading``)."""
        samples = rest_reading + bias + rng.standard_normal((self.tare_samples, 12)) * self.noise_scale()
        return quantise(samples, self.resolution()).mean(axis=0) - rest_reading


def quantise(values: np.ndarray, resolution: np.ndarray) -> np.ndarray:
    step = np.where(resolution > 0.0, resolution, 1.0)
    return np.where(resolution > 0.0, np.round(values / step) * step, values)


@tick_kernel(inline=True)
def payload_wrench(
    reading: np.ndarray,
    rotation: np.ndarray,
    sensor_origin: np.ndarray,
    payload: np.ndarray,
    proper_acceleration: np.ndarray,
    angular_velocity: np.ndarray,
    angular_acceleration: np.ndarray,
    reference_point: np.ndarray,
    out: np.ndarray,
) -> None:
    """External wrench on a payload (world axes, about ``reference_point``) from the wrench its
    parent exerts on it (``reading``, sensor axes) and its motion.

    Newton-Euler for the payload: parent wrench + external wrench + weight = rate of momentum, so
    external = m (a_c - g) - F_parent and, about the sensor, I alpha + w x I w + (c - s) x m(a_c - g)
    - T_parent. ``proper_acceleration`` is a_c - g at the centre of mass, what an accelerometer
    there reads (MuJoCo's ``framelinacc`` includes gravity so). ``payload`` is mass, centre of mass
    and inertia (row-major, about the centre of mass), both in the sensor's frame.
    """
    mass = payload[0]
    force_parent = empty_3()
    torque_parent = empty_3()
    lever = empty_3()
    for i in range(3):
        force_parent[i] = (
            rotation[3 * i] * reading[0] + rotation[3 * i + 1] * reading[1] + rotation[3 * i + 2] * reading[2]
        )
        torque_parent[i] = (
            rotation[3 * i] * reading[3] + rotation[3 * i + 1] * reading[4] + rotation[3 * i + 2] * reading[5]
        )
        lever[i] = (
            rotation[3 * i] * payload[1] + rotation[3 * i + 1] * payload[2] + rotation[3 * i + 2] * payload[3]
        )
    inertial_force = empty_3()
    for i in range(3):
        inertial_force[i] = mass * proper_acceleration[i]
    # World inertia I_w = R I R^T applied to alpha and omega.
    body_alpha = empty_3()
    body_omega = empty_3()
    for i in range(3):
        body_alpha[i] = (
            rotation[i] * angular_acceleration[0]
            + rotation[3 + i] * angular_acceleration[1]
            + rotation[6 + i] * angular_acceleration[2]
        )
        body_omega[i] = (
            rotation[i] * angular_velocity[0]
            + rotation[3 + i] * angular_velocity[1]
            + rotation[6 + i] * angular_velocity[2]
        )
    body_moment = empty_3()
    body_momentum = empty_3()
    for i in range(3):
        body_moment[i] = 0.0
        body_momentum[i] = 0.0
    for i in range(3):
        for j in range(3):
            body_moment[i] += payload[4 + 3 * i + j] * body_alpha[j]
            body_momentum[i] += payload[4 + 3 * i + j] * body_omega[j]
    gyroscopic = empty_3()
    cross(body_omega, body_momentum, gyroscopic)
    lever_moment = empty_3()
    cross(lever, inertial_force, lever_moment)
    transport = empty_3()
    for i in range(3):
        out[i] = inertial_force[i] - force_parent[i]
        transport[i] = sensor_origin[i] - reference_point[i]
    moment_arm = empty_3()
    cross(transport, out[:3], moment_arm)
    for i in range(3):
        body_term = (
            rotation[3 * i] * (body_moment[0] + gyroscopic[0])
            + rotation[3 * i + 1] * (body_moment[1] + gyroscopic[1])
            + rotation[3 * i + 2] * (body_moment[2] + gyroscopic[2])
        )
        out[3 + i] = body_term + lever_moment[i] - torque_parent[i] + moment_arm[i]


# Inlined where the tick calls it (``drill_env.sim.tick`` says why).
@tick_kernel(inline=True)
def filtered_wrenches(
    sensordata: np.ndarray,
    noise: np.ndarray,
    offset: np.ndarray,
    resolution: np.ndarray,
    payloads: np.ndarray,
    interaction_rotation: np.ndarray,
    interaction_origin: np.ndarray,
    human_rotation: np.ndarray,
    human_origin: np.ndarray,
    tip: np.ndarray,
    handle: np.ndarray,
    filter_ring: np.ndarray,
    slot: int,
    out: np.ndarray,
) -> int:
    """The two sensors' wrenches as the controller gets them this tick (the module docstring's
    steps), into ``out``: interaction wrench about ``tip``, then human wrench about ``handle``
    (world axes, 12 numbers). Returns the filter ring's next slot.

    ``noise`` is this tick's 12 noise samples; ``offset`` the per-episode bias, then the tare
    (2 x 12); ``payloads`` the packed payload of each sensor (``drill_env.sim.scene.Payload``);
    ``interaction_*`` and ``human_*`` the sensor sites' rotation (row-major) and position.
    """
    reading = empty_12()
    for i in range(12):
        raw = sensordata[i] + offset[0, i] + noise[i]
        if resolution[i] > 0.0:
            raw = np.round(raw / resolution[i]) * resolution[i]
        reading[i] = raw - offset[1, i]
    compensated = empty_12()
    angular_velocity = sensordata[SENSOR_TOOL_ANGVEL : SENSOR_TOOL_ANGVEL + 3]
    angular_acceleration = sensordata[SENSOR_TOOL_ANGACC : SENSOR_TOOL_ANGACC + 3]
    # payload_wrench is compiled into this (twice): as calls, with their nine array arguments, the
    # two cost the tick 20-30 ns.
    payload_wrench(
        reading[0:6],
        interaction_rotation,
        interaction_origin,
        payloads[0],
        sensordata[SENSOR_INTERACTION_ACC : SENSOR_INTERACTION_ACC + 3],
        angular_velocity,
        angular_acceleration,
        tip,
        compensated[0:6],
    )
    payload_wrench(
        reading[6:12],
        human_rotation,
        human_origin,
        payloads[1],
        sensordata[SENSOR_HUMAN_ACC : SENSOR_HUMAN_ACC + 3],
        angular_velocity,
        angular_acceleration,
        handle,
        compensated[6:12],
    )
    n_filter = filter_ring.shape[0]
    for i in range(12):
        filter_ring[slot, i] = compensated[i]
    for i in range(12):
        out[i] = 0.0
    for k in range(n_filter):
        for i in range(12):
            out[i] += filter_ring[k, i]
    for i in range(12):
        out[i] /= n_filter
    return (slot + 1) % n_filter
