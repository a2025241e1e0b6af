"""The linear model of a person holding the admittance-controlled cell along one axis.

Keemink, van der Kooij and Stienen 2018 (PARAMETERS.md 1.4) judge an admittance loop by its
passivity and by its stability coupled with a human limb Z_h = m_h s + b_h + k_h / s. This is that
coupled loop with the cell's own parts, along one axis of the tool, in discrete time at the cell's
1 kHz tick so that the latency, the filter and the sample-and-hold enter exactly as the tick runs
them (``drill_env.sim.tick``):

* the robot as two masses: the rotors' share ``rotor_mass`` driven by the servo
  ``servo_stiffness (x_ref - x_m) - servo_damping v_m`` (a position actuator's law), tied to the
  links and the tool, ``link_mass``, by the joints' springs ``spring_stiffness`` and
  ``spring_damping``; rigid joints (``spring_stiffness=inf``) are one mass. Continuous, and
  discretised exactly over a tick with the servo's reference and the hand's force held;
* the hand on the handle, ``F_h = k_h (x_d - x_l) - b_h v_l - m_h a_l``: its mass moving with the
  links (``physical_hand_mass``, environment v2), or its mass term a force on the handle's
  acceleration of the tick before (as v0's and v1's hand law reads its accelerometer);
* the interaction sensor, reading the hand's force of the tick before, averaged over
  ``filter_length`` ticks;
* the admittance ``1/(m_v s + b_v)`` as the cell's exact discrete filter, its twist waiting
  ``latency_ticks`` before the inverse kinematics integrates it into the servo's reference.

The loop is linear, so one tick is a matrix A (found by applying the tick to each unit state), and
the loop is stable when A's spectral radius is below one. The masses, stiffnesses and dampings
along the axis are the cell's, reduced to the tool in its posture with the tool's other five
directions held (:func:`drill_env.coupled_stability.axis_parameters`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from drill_env.errors import BadValueError


@dataclass(frozen=True)
class CoupledLoop:
    """The cell and a hand along one axis (see the module docstring); SI units."""

    rotor_mass: float
    link_mass: float
    servo_stiffness: float
    servo_damping: float
    spring_stiffness: float
    """``inf`` for rigid joints."""
    spring_damping: float
    hand_mass: float
    hand_damping: float
    hand_stiffness: float
    latency_ticks: int = 5
    filter_length: int = 5
    dt: float = 0.001
    physical_hand_mass: bool = True

    def __post_init__(self) -> None:
        for name in ("rotor_mass", "link_mass", "servo_stiffness", "spring_stiffness", "dt"):
            if not getattr(self, name) > 0.0:
                raise BadValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        for name in ("servo_damping", "spring_damping", "hand_mass", "hand_damping", "hand_stiffness"):
            if not getattr(self, name) >= 0.0:
                raise BadValueError(f"{name} must be non-negative, got {getattr(self, name)!r}")
        if self.latency_ticks < 0 or self.filter_length < 1:
            raise BadValueError("latency_ticks must be >= 0 and filter_length >= 1")

    @property
    def rigid(self) -> bool:
        return bool(np.isinf(self.spring_stiffness))

    def _mechanics(self) -> tuple[np.ndarray, np.ndarray]:
        """The robot over one tick, exactly: states (x_m, v_m, x_l, v_l), or (x, v) when rigid;
        inputs the servo's reference and the hand's force, held over the tick as the cell holds
        ``ctrl`` and the applied wrench."""
        ks, ds = self.servo_stiffness, self.servo_damping
        link_mass = self.link_mass + (self.hand_mass if self.physical_hand_mass else 0.0)
        if self.rigid:
            m = self.rotor_mass + link_mass
            a = np.array([[0.0, 1.0], [-ks / m, -ds / m]])
            b = np.array([[0.0, 0.0], [ks / m, 1.0 / m]])
        else:
            mm, ml, kc, dc = self.rotor_mass, link_mass, self.spring_stiffness, self.spring_damping
            a = np.array(
                [
                    [0.0, 1.0, 0.0, 0.0],
                    [-(ks + kc) / mm, -(ds + dc) / mm, kc / mm, dc / mm],
                    [0.0, 0.0, 0.0, 1.0],
                    [kc / ml, dc / ml, -kc / ml, -dc / ml],
                ]
            )
            b = np.array([[0.0, 0.0], [ks / mm, 0.0], [0.0, 0.0], [0.0, 1.0 / ml]])
        n = a.shape[0]
        block = np.zeros((n + 2, n + 2))
        block[:n, :n], block[:n, n:] = a * self.dt, b * self.dt
        exponential = linalg.expm(block)
        return exponential[:n, :n], exponential[:n, n:]

    def tick_matrix(self, virtual_mass: float, virtual_damping: float) -> np.ndarray:
        """One tick of the whole loop as a matrix on its state: mechanics, servo reference,
        admittance twist, the latency ring, the sensor's past readings, the handle's last speed."""
        phi, gamma = self._mechanics()
        n_mech = phi.shape[0]
        link = n_mech - 2  # index of the handle's position; its speed follows
        n_ring, n_filter = self.latency_ticks, self.filter_length
        # State layout: mechanics | x_ref | v_adm | ring (oldest last) | F_h of the ticks before | v_l before
        x_ref, v_adm = n_mech, n_mech + 1
        ring = slice(n_mech + 2, n_mech + 2 + n_ring)
        forces = slice(ring.stop, ring.stop + n_filter)
        previous_speed = forces.stop
        size = previous_speed + 1
        delayed_mass = 0.0 if self.physical_hand_mass else self.hand_mass
        decay = np.exp(-virtual_damping * self.dt / virtual_mass)
        gain = (1.0 - decay) / virtual_damping if virtual_damping > 0.0 else self.dt / virtual_mass

        def tick(state: np.ndarray) -> np.ndarray:
            out = np.zeros(size)
            speed = state[link + 1]
            acceleration = (speed - state[previous_speed]) / self.dt
            hand_force = -self.hand_stiffness * state[link] - self.hand_damping * speed
            hand_force -= delayed_mass * acceleration
            # The sensor's readings are the hand's forces of the ticks before, newest first.
            sensed = state[forces].mean()
            twist = decay * state[v_adm] + gain * sensed
            delayed = state[ring][-1] if n_ring else twist
            reference = state[x_ref] + delayed * self.dt
            out[:n_mech] = phi @ state[:n_mech] + gamma @ np.array([reference, hand_force])
            out[x_ref] = reference
            out[v_adm] = twist
            if n_ring:
                out[ring] = np.concatenate([[twist], state[ring][:-1]])
            out[forces] = np.concatenate([[hand_force], state[forces][:-1]])
            out[previous_speed] = speed
            return out

        return np.column_stack([tick(unit) for unit in np.eye(size)])

    def spectral_radius(self, virtual_mass: float, virtual_damping: float) -> float:
        """Largest |eigenvalue| of one tick: below one, every disturbance dies out."""
        return float(np.abs(np.linalg.eigvals(self.tick_matrix(virtual_mass, virtual_damping))).max())

    def minimum_stable_mass(self, virtual_damping: float, low: float = 0.5, high: float = 1000.0) -> float:
        """The smallest virtual mass [kg] at which the loop is stable with ``virtual_damping``
        (bisection on log mass to 0.1 %); ``low`` if stable down to it, ``inf`` if not stable
        even at ``high``. The integrator mode (the hand's spring pulling the tool to rest) sits
        near one; a margin of 1e-9 keeps its rounding from counting."""

        def excess(log_mass: float) -> float:
            return self.spectral_radius(np.exp(log_mass), virtual_damping) - (1.0 + 1e-9)

        if excess(np.log(high)) > 0.0:
            return float("inf")
        if excess(np.log(low)) <= 0.0:
            return low
        return float(np.exp(optimize.brentq(excess, np.log(low), np.log(high), xtol=1e-3)))
