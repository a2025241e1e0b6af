"""The guard's predictions about the approach to the sheet, compiled: will the admittance meet
the sheet too fast (:func:`impact_too_fast`), and will the guidance's lock stop it first
(:func:`lock_comes_first`)? Both are closed forms the kernel evaluates every tick near the sheet;
the tests check them against the admittance integrated numerically and the path walked in steps.
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.compiled import tick_kernel
from drill_env.sim.guard.packed import LOCK_CENTER, LOCK_RADIUS

RELAXED = 1.0
"""Added damping below this is let go entirely [N s/m]: the release is exponential, and the guard
counts as active only while it adds something that matters. Also the least damping the impact
prediction divides by."""


@tick_kernel(inline=True)
def impact_too_fast(
    speed: float, normal_force: float, damping: float, mass: float, distance: float, contact_speed: float
) -> bool:
    """Would the tip, ``distance`` above the sheet and approaching it at ``speed``, meet it faster
    than ``contact_speed`` at the damping the admittance runs with now, under the force it feels
    now? The admittance m dv/dt + b v = F relaxes to the steady speed F/b with time constant m/b;
    from u0 = v - F/b to u = v_c - F/b it covers (m/b) (u0 - u + (F/b) ln(u0/u)). Too fast if
    the steady speed is above the contact speed, or if slowing to it needs more than ``distance``."""
    damping = max(damping, RELAXED)
    steady = normal_force / damping
    if steady > contact_speed:
        return True
    if speed <= contact_speed:
        return False
    excess_now = speed - steady
    excess_then = max(contact_speed - steady, 1.0e-9)
    slowing = (mass / damping) * (excess_now - excess_then + steady * np.log(excess_now / excess_then))
    return slowing > distance


@tick_kernel(inline=True)
def _ray_meets_lock_first(
    tip: np.ndarray,
    direction: np.ndarray,
    normal: np.ndarray,
    distance: float,
    center: np.ndarray,
    radius: float,
) -> bool:
    """Does the straight path from ``tip`` along ``direction`` enter the lock sphere before it
    reaches the sheet (``distance`` above it along ``normal``)? A path not toward the sheet never
    meets it."""
    length = np.sqrt(direction[0] ** 2 + direction[1] ** 2 + direction[2] ** 2)
    if length < 1.0e-12:
        return False
    toward = 0.0
    along = 0.0
    offset_squared = 0.0
    for i in range(3):
        unit = direction[i] / length
        toward -= normal[i] * unit
        offset = tip[i] - center[i]
        along += unit * offset
        offset_squared += offset * offset
    if toward <= 0.0:
        return True
    path_to_sheet = max(distance, 0.0) / toward
    discriminant = along * along - (offset_squared - radius * radius)
    if discriminant < 0.0:
        return False
    path_to_lock = -along - np.sqrt(discriminant)
    return 0.0 <= path_to_lock < path_to_sheet


@tick_kernel(inline=True)
def lock_comes_first(
    state: np.ndarray,
    tip: np.ndarray,
    velocity: np.ndarray,
    force: np.ndarray,
    normal: np.ndarray,
    distance: float,
) -> bool:
    """Will the guidance's lock stop the admittance before the tip reaches the sheet?

    With haptic guidance the robot locks (admittance off, automatic alignment) as the tip enters
    the lock sphere around the target, which lies on the sheet: an approach that enters the sphere
    first never meets the sheet under the admittance, whatever its damping. True if the tip is in
    the sphere already (``state``'s lock, none at radius 0), or if both the straight path along its
    velocity and the one along the force it is pushed by (where the admittance's velocity turns)
    enter the sphere before the sheet. The paths' order does not depend on the speed along them,
    so there is nothing to tune. The guidance looks once per operator period, so the lock may come
    up to 20 ms after the tip enters the sphere (``docs/guard.md``, what it does not do)."""
    radius = state[LOCK_RADIUS]
    if radius <= 0.0 or not np.isfinite(distance):
        return False
    center = state[LOCK_CENTER]
    inside = 0.0
    for i in range(3):
        inside += (tip[i] - center[i]) ** 2
    if inside < radius * radius:
        return True
    return _ray_meets_lock_first(tip, velocity, normal, distance, center, radius) and _ray_meets_lock_first(
        tip, force, normal, distance, center, radius
    )
