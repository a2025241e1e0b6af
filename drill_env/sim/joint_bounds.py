"""The box the inverse kinematics solves within: each joint's velocity bounds for this tick.

Each joint's velocity this tick must lie in ``[lower, upper]`` (the shaping of the bounds from the
joint range, velocity and acceleration limits of Flacco, De Luca and Khatib's Saturation in the
Null Space, ``drill_env.sim.ik``):

    upper = min(v_max, (q_max - q_ref) / dt, sqrt(2 a d + (a T)^2) - a T),  d = q_max - q_ref

and ``lower`` likewise toward ``q_min``, on the joint reference ``q_ref`` and the
margin-shrunk limits: the datasheet velocity, the distance to the stop in one tick (the
reference never passes it), and a braking bound, so that a joint running at its stop
decelerates at ``BRAKING_ACCELERATION`` instead of halting within a tick. The paper's braking
term is ``sqrt(2 a d)``; the taper ``T`` (``BRAKING_TAPER``) makes the deceleration fade to zero
at the stop (a final exponential approach with time constant ``T``) instead of ending in a
jolt, which the servos would turn into a sideways kick of the tool. A reference found outside
its limits (a posture given inside the margin) is brought back at no more than ``v_max``.
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.compiled import tick_kernel
from drill_env.sim.linalg import N_JOINTS

BRAKING_ACCELERATION = 5.0
"""Deceleration of a joint reference approaching its position stop [rad/s^2]. The datasheet gives
no acceleration limits; 5 rad/s^2 (with the taper below) stops a joint at the rates of hand
guidance (up to 0.5 rad/s) within 3 degrees and about 0.2 s, several time constants of the 12 Hz
joint servo (about 25 ms), which therefore follows the deceleration, and the slowest joint from its
full 98 deg/s within 22 degrees. Harder braking (20 rad/s^2) lets the servos' lag throw the tool
up to 30 degrees off the pushed direction as it stops."""

BRAKING_TAPER = 0.05
"""Time constant of a joint reference's final approach to its stop [s]: the braking deceleration
fades to zero within about ``BRAKING_ACCELERATION * BRAKING_TAPER^2`` (0.7 degree) of the stop."""


@tick_kernel(inline=True)
def joint_rate_bounds(
    joint_reference: np.ndarray, joint_limits: np.ndarray, dt: float, lower: np.ndarray, upper: np.ndarray
) -> None:
    """The bounds of the module docstring, into ``lower`` and ``upper``.

    ``joint_limits`` rows: lower and upper position limit (margin-shrunk), velocity limit."""
    braking = 2.0 * BRAKING_ACCELERATION
    taper = BRAKING_ACCELERATION * BRAKING_TAPER
    taper_sq = taper * taper
    rate = 1.0 / dt
    for j in range(N_JOINTS):
        v_max = joint_limits[2, j]
        # The braking bound is below v_max only this close to the stop.
        braking_zone = (v_max * v_max + 2.0 * v_max * taper) / braking
        room = joint_limits[1, j] - joint_reference[j]
        if room >= 0.0:
            up = min(v_max, room * rate)
            if room < braking_zone:
                up = min(up, np.sqrt(braking * room + taper_sq) - taper)
        else:
            up = max(room * rate, -v_max)
        room = joint_reference[j] - joint_limits[0, j]
        if room >= 0.0:
            low = max(-v_max, -room * rate)
            if room < braking_zone:
                low = max(low, taper - np.sqrt(braking * room + taper_sq))
        else:
            low = min(-room * rate, v_max)
        lower[j] = min(low, up)
        upper[j] = max(up, low)
