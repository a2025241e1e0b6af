"""Stability of the admittance loop: what to measure in a run, and what the linear model predicts.

Measured: :func:`oscillation_energy` is the power of a force signal in the band 3-20 Hz (above a
person's voluntary band, below the sensor's noise floor; PARAMETERS.md 5.3), from Welch's
periodogram: the spectral view of a recorded contact, for the stability boundary. A stable
contact settles and leaves only sensor noise there; a limit cycle puts tens to thousands of N^2
there. (The episode's ``instability``, the reward and the oscillation stop use the causal,
per-tick measure of ``drill_env.sim.oscillation``.)

Predicted: :func:`linear_critical_damping` is the smallest admittance damping for which the 1-DoF
linear loop of PARAMETERS.md 5.1 is stable,

    L(s) = k_e G_m(s) H(s) exp(-s T) / (s (m s + b)),

with ``G_m`` the joint servo as a second-order lag, ``H`` the sensor's moving average and ``T``
the command latency plus a one-tick sample-and-hold. With ``G_m = H = 1`` and no hold it reduces to
the exact continuous-time boundary whose values PARAMETERS.md tabulates (e.g. 496 N s/m for
k_e = 1e5 N/m, T = 5 ms, m = 50 kg), which a test checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

from drill_env.errors import BadValueError


def oscillation_energy(force: np.ndarray, dt: float, cutoff: float = 3.0, upper: float = 20.0) -> float:
    """Power of ``force`` between ``cutoff`` and ``upper`` Hz [N^2] (Welch, 0.5 s Hann segments,
    each detrended linearly so that slow pushes and single steps weigh little: what is left is
    oscillation, tremor and sensor noise)."""
    force = np.asarray(force, dtype=float)
    if force.ndim != 1 or force.size < 16:
        raise BadValueError(f"force must be a 1-D signal of at least 16 samples, got shape {force.shape}")
    if not np.all(np.isfinite(force)):
        raise BadValueError("force must be finite")
    if dt <= 0.0 or cutoff <= 0.0 or upper <= cutoff:
        raise BadValueError(
            f"need dt > 0 and 0 < cutoff < upper, got dt={dt!r}, cutoff={cutoff!r}, upper={upper!r}"
        )
    segment = min(force.size, round(0.5 / dt))
    frequency, power = signal.welch(force, fs=1.0 / dt, nperseg=segment, detrend="linear")
    band = (frequency > cutoff) & (frequency <= upper)
    return float(np.trapezoid(power[band], frequency[band]))


@dataclass(frozen=True)
class LinearLoop:
    """Parameters of the 1-DoF linear loop (defaults: the cell's)."""

    mass: float = 50.0
    latency: float = 0.005
    servo_frequency: float | None = 15.0
    """Natural frequency of the motion loop [Hz]; ``None`` for an ideal one (G_m = 1)."""
    servo_damping_ratio: float = 0.9
    filter_length: int = 5
    """Moving-average length [ticks]; 1 for none."""
    tick: float = 0.001
    """Control period [s]; 0 for continuous time (no hold)."""
    robot_mass: float | None = None
    """Effective mass of the robot at the tip along the contact normal [kg]. Given, the servo is
    a spring-damper of that mass pressing on the sheet (its compliance in series with k_e);
    ``None`` treats the servo as a motion source G_m, as PARAMETERS.md 5.1 does."""
    contact_damping: float = 0.0
    """Damping of the sheet, used with ``robot_mass`` [N s/m]."""

    def loop_shape(self, omega: np.ndarray, stiffness: float = 0.0) -> np.ndarray:
        """Everything in L(j omega) but k_e / (j omega (m j omega + b))."""
        s = 1j * omega
        shape = np.exp(-s * (self.latency + self.tick))
        if self.servo_frequency is not None:
            wn = 2.0 * np.pi * self.servo_frequency
            if self.robot_mass is None:
                shape = shape * wn**2 / (s**2 + 2.0 * self.servo_damping_ratio * wn * s + wn**2)
            else:
                # M x'' = K_s (x_ref - x) - D_s x' - k_e x - b_e x'  ->  F_env = k_e x.
                servo_stiffness = self.robot_mass * wn**2
                servo_damping = 2.0 * self.servo_damping_ratio * wn * self.robot_mass
                shape = (
                    shape
                    * servo_stiffness
                    / (
                        self.robot_mass * s**2
                        + (servo_damping + self.contact_damping) * s
                        + servo_stiffness
                        + stiffness
                    )
                )
        if self.filter_length > 1 and self.tick > 0.0:
            z = np.exp(s * self.tick)
            n = self.filter_length
            shape = shape * (1.0 - z**-n) / (n * (1.0 - z**-1))
        return shape


def _gain_at_phase_crossover(loop: LinearLoop, stiffness: float, damping: float) -> float:
    """|L| where the phase of L first crosses -180 degrees (> 1: unstable)."""
    omega = np.geomspace(0.01, 2.0 * np.pi * 400.0, 40000)
    shape = loop.loop_shape(omega, stiffness)
    # Phase of each factor separately, so that unwrapping starts from a known value.
    phase = -np.pi / 2.0 - np.arctan2(loop.mass * omega, damping) + np.unwrap(np.angle(shape))
    crossing = np.nonzero(phase <= -np.pi)[0]
    if crossing.size == 0:
        return 0.0
    w = omega[crossing[0]]
    return float(stiffness * np.abs(shape[crossing[0]]) / (w * np.hypot(loop.mass * w, damping)))


def linear_critical_damping(stiffness: float, loop: LinearLoop | None = None) -> float:
    """Smallest admittance damping [N s/m] that keeps the linear loop stable against ``stiffness``
    (Nyquist: the gain at the phase crossover falls to one)."""
    if not np.isfinite(stiffness) or stiffness <= 0.0:
        raise BadValueError(f"stiffness must be a positive finite number, got {stiffness!r}")
    loop = loop or LinearLoop()

    def margin(log_damping: float) -> float:
        return np.log(_gain_at_phase_crossover(loop, stiffness, np.exp(log_damping)) + 1e-300)

    low, high = np.log(1e-2), np.log(1e7)
    if margin(low) < 0.0:
        return 0.0
    return float(np.exp(optimize.brentq(margin, low, high, xtol=1e-6)))


@dataclass(frozen=True)
class VelocityLoop:
    """Keemink, van der Kooij and Stienen 2018's 1-DoF model of an admittance-controlled robot
    (PARAMETERS.md 1.4): a robot of mass ``robot_mass`` m_r [kg] and physical damping
    ``robot_damping`` b_r [N s/m] whose motion controller tracks the admittance's velocity
    reference with a PI law of gains ``proportional_gain`` K_p [N s/m] and ``integral_gain``
    K_i [N/m] (a position servo's damping and stiffness), the measured force filtered by a first
    order lag of ``force_filter_time`` tau_f [s]."""

    robot_mass: float
    robot_damping: float
    proportional_gain: float
    integral_gain: float = 0.0
    force_filter_time: float = 0.0

    def __post_init__(self) -> None:
        for name in ("robot_mass", "proportional_gain"):
            if not getattr(self, name) > 0.0:
                raise BadValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        for name in ("robot_damping", "integral_gain", "force_filter_time"):
            if not getattr(self, name) >= 0.0:
                raise BadValueError(f"{name} must be non-negative, got {getattr(self, name)!r}")

    @classmethod
    def of_servo(
        cls, apparent_mass: float, frequency: float, damping_ratio: float, force_filter_time: float = 0.0
    ) -> VelocityLoop:
        """A servo that makes the robot's ``apparent_mass`` [kg] a second-order system of natural
        ``frequency`` [Hz] and ``damping_ratio``: its damping 2 zeta omega m is K_p, its stiffness
        omega^2 m is K_i (a PD position servo is a PI velocity one); no physical damping."""
        omega = 2.0 * np.pi * frequency
        return cls(
            robot_mass=apparent_mass,
            robot_damping=0.0,
            proportional_gain=2.0 * damping_ratio * omega * apparent_mass,
            integral_gain=omega**2 * apparent_mass,
            force_filter_time=force_filter_time,
        )


def minimum_passive_mass(loop: VelocityLoop) -> float:
    """The smallest virtual mass the loop renders passively [kg] (Keemink et al. 2018, Eqs. 7-8
    and 11): m_r K_p / (K_p + b_r) + K_p tau_f. A feedback-only admittance loop cannot render
    less than about the robot's own mass; a force filter raises the bound by K_p tau_f. (The
    integral gain must also stay small enough, :func:`largest_passive_integral_gain`.)"""
    kp = loop.proportional_gain
    return loop.robot_mass * kp / (kp + loop.robot_damping) + kp * loop.force_filter_time


def largest_passive_integral_gain(loop: VelocityLoop, virtual_mass: float, virtual_damping: float) -> float:
    """The largest K_i [N/m] with which the loop renders ``virtual_mass`` [kg] and
    ``virtual_damping`` [N s/m] passively (Keemink et al. 2018, section 6.4):
    b_v (K_p + b_v)(K_p + b_r) / (b_r m_v + b_v m_r). Virtual damping widens what is passive;
    with none, no integral action is."""
    kp, br = loop.proportional_gain, loop.robot_damping
    denominator = br * virtual_mass + virtual_damping * loop.robot_mass
    if denominator == 0.0:
        return float("inf")
    return virtual_damping * (kp + virtual_damping) * (kp + br) / denominator
