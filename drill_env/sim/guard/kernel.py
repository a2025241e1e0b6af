"""The guard's law, one tick, compiled: what damping it adds to the policy's from the next tick on.

With d the tip's signed distance to the sheet's surface (negative in a hole), v_n its speed toward
it, F_n the interaction force along the normal, b the translational damping the admittance runs
with (the policy's plus the guard's) and m its virtual mass; the names are ``StabilityGuard``'s:

    near    = d < contact_distance;  at the face: near and not in a finished hole
    onset   = the oscillation measure's condition has held ``onset`` s at the face
              (``free_onset`` elsewhere), the fast index (band power over ``index_time``) is
              above ``threshold``, the last onset is at least as long ago, and the band average
              is at least ``onset_power`` (a first onset) or at least what it was at the last
              onset (a repeated one: the cycle is not dying)
    held    = at an onset min(step max(held, b, contact_floor), max_floor); kept while near,
              released with ``release_time`` once away
    lock    = with guidance: the tip in the lock sphere, or its paths along its velocity and
              along the force both entering the sphere before the sheet (``lock_comes_first``)
    impact  = unless lock, while 0 <= d < contact_distance + braking_time v_n, v_n > 0 and the
              admittance would meet the sheet faster than contact_speed (``impact_too_fast``):
              at least |F_n| / contact_speed, and if v_n > contact_speed at least
              (|F_n| + m (v_n - contact_speed) / braking_time) / v_n; else released
    armed   = unless lock, from d < arm_time v_n (near, outside a finished hole) until not near
    touch   = while d < 0 outside a finished hole, the highest b since the touch; else 0
    still   = the spindle still and the bit not in a finished hole (nothing is cut)
    floor   = min(max(held, impact, touch, if armed: still_spindle_floor if still else
              contact_floor), max_floor)
    added   = floor - policy damping if that is at least ``RELAXED``, else 0

Why: the onset raises the damping while the loop oscillates (Dimeas and Aspragathos 2016); the
impact limit is a speed limit, not a stability law (ISO/TS 15066): a stiff contact met too fast
rings before any damping raised after it can act; the contact floor has the damping up before a
first touch, the touch hold keeps a policy from switching it on the sheet, and a still bit gets a
higher floor because the bare sheet, uncut, is the least damped contact. The evidence for each
part and value is in ``docs/guard.md``.
"""

from __future__ import annotations

import numpy as np

from drill_env.sim.admittance import DAMPING_ROW, MASS_ROW
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.contact import surface_distance
from drill_env.sim.drilling import HOLE_COMPLETE, HOLE_SPINDLE
from drill_env.sim.guard.geometry import RELAXED, impact_too_fast, lock_comes_first
from drill_env.sim.guard.packed import (
    ADDED,
    ARM_TIME,
    ARMED,
    BRAKING_TIME,
    CONTACT_DISTANCE,
    CONTACT_FLOOR,
    CONTACT_SPEED,
    DISTANCE,
    FREE_ONSET_TICKS,
    HELD_FLOOR,
    IMPACT_FLOOR,
    INDEX,
    INDEX_ALPHA,
    MAX_FLOOR,
    ONSET_BAND,
    ONSET_POWER,
    ONSET_TICKS,
    RELEASE_DECAY,
    SINCE_ONSET,
    STEP,
    STILL_SPINDLE_FLOOR,
    THRESHOLD,
    TOUCH_FLOOR,
)
from drill_env.sim.oscillation import BAND_AVERAGE, BAND_POWER, RUN_TICKS
from drill_env.sim.scratch import empty_3


# Inlined into guard_cell_tick, and so into the tick (``drill_env.sim.tick`` says why).
@tick_kernel(inline=True)
def guard_tick(
    parameters: np.ndarray,
    state: np.ndarray,
    band_power: float,
    band_average: float,
    measure_run: float,
    admittance_damping: float,
    policy_damping: float,
    distance: float,
    approach_speed: float,
    normal_force: float,
    hole_complete: bool,
    spindle: bool,
    mass: float,
    tip: np.ndarray,
    velocity: np.ndarray,
    force: np.ndarray,
    normal: np.ndarray,
) -> None:
    """One tick of the law (the module docstring); in ``state[ADDED]`` what it adds from the next
    tick on.

    ``band_power``: this tick's 3-20 Hz band power of the interaction force [N^2];
    ``measure_run``: ticks the oscillation measure's condition has held in a row;
    ``admittance_damping``: the translational damping the admittance ran with (the policy's plus
    the guard's) and ``policy_damping`` the policy's [N s/m]; ``distance``: the tip's signed
    distance to the sheet's surface [m]; ``approach_speed``: the tip's speed toward it [m/s];
    ``normal_force``: the interaction force along the normal, magnitude [N]; ``hole_complete``:
    the bit is in a finished hole; ``spindle``: the spindle runs (a still bit cuts nothing);
    ``mass``: the admittance's translational virtual mass [kg];
    ``tip``, ``velocity``, ``force``, ``normal``: the tip's position and velocity, the interaction
    force and the sheet's normal there, for the guidance's lock (:func:`lock_comes_first`): an
    approach the lock stops first needs neither the impact limit nor the floor.
    """
    index = state[INDEX] + parameters[INDEX_ALPHA] * (band_power - state[INDEX])
    state[INDEX] = index
    state[DISTANCE] = distance
    near = distance < parameters[CONTACT_DISTANCE]
    at_face = near and not hole_complete
    # Onset: the measure's own condition, for longer than the paper's own contacts ring (at the
    # face) or as long as it needs to count (elsewhere), with the fast index saying the cycle is
    # alive; at most one per ``onset``, so that a floor that has not stopped it is raised again.
    needed = parameters[ONSET_TICKS] if at_face else parameters[FREE_ONSET_TICKS]
    held = state[HELD_FLOOR]
    state[SINCE_ONSET] += 1.0
    # A first onset needs the band at ``onset_power``; a repeated one (the measure's condition
    # has held since the last), a cycle not dying since.
    repeated = measure_run > state[SINCE_ONSET]
    strong = band_average >= (state[ONSET_BAND] if repeated else parameters[ONSET_POWER])
    if measure_run >= needed and index > parameters[THRESHOLD] and state[SINCE_ONSET] >= needed and strong:
        base = max(held, admittance_damping, parameters[CONTACT_FLOOR])
        held = min(parameters[STEP] * base, parameters[MAX_FLOOR])
        state[SINCE_ONSET] = 0.0
        state[ONSET_BAND] = band_average
    elif not near:
        held *= parameters[RELEASE_DECAY]  # away from the sheet: let go, slowly
    state[HELD_FLOOR] = held
    # The impact limit: above the sheet and near it, no faster toward it than the contact speed
    # (at once); not inside a hole, where the bit plunges at a breakthrough.
    impact = state[IMPACT_FLOOR] * parameters[RELEASE_DECAY]
    reach = parameters[CONTACT_DISTANCE] + parameters[BRAKING_TIME] * approach_speed
    approaching = 0.0 <= distance < reach and approach_speed > 0.0
    # The lock's geometry only where its answer is used: near the sheet or approaching it.
    lock_first = (approaching or near) and lock_comes_first(state, tip, velocity, force, normal, distance)
    if approaching and not lock_first:
        if impact_too_fast(
            approach_speed, normal_force, admittance_damping, mass, distance, parameters[CONTACT_SPEED]
        ):
            impact = max(impact, normal_force / parameters[CONTACT_SPEED])
            if approach_speed > parameters[CONTACT_SPEED] and parameters[BRAKING_TIME] > 0.0:
                # Brake the virtual mass's momentum too, down to the contact speed in ``braking_time``.
                excess = mass * (approach_speed - parameters[CONTACT_SPEED]) / parameters[BRAKING_TIME]
                impact = max(impact, (normal_force + excess) / approach_speed)
    state[IMPACT_FLOOR] = impact
    floor = max(held, impact)
    # The contact floor: armed once the tip would meet the sheet within ``arm_time`` (outside a
    # finished hole), held while it stays within ``contact_distance``: the damping is up before
    # the first contact, and a bounce off the sheet does not drop it.
    if not near:
        state[ARMED] = 0.0
    elif distance < parameters[ARM_TIME] * max(approach_speed, 0.0) and not hole_complete and not lock_first:
        state[ARMED] = 1.0
    if state[ARMED] != 0.0:
        # Nothing is cut while the spindle is still: the sheet is a bare spring there.
        still = not spindle and not hole_complete
        floor = max(floor, parameters[STILL_SPINDLE_FLOOR] if still else parameters[CONTACT_FLOOR])
    # In contact with the sheet (outside a finished hole) the damping does not fall: a policy
    # switching its damping at its own rate would drive the stiff contact at that rate.
    if distance < 0.0 and not hole_complete:
        state[TOUCH_FLOOR] = max(state[TOUCH_FLOOR], admittance_damping)
        floor = max(floor, state[TOUCH_FLOOR])
    else:
        state[TOUCH_FLOOR] = 0.0
    floor = min(floor, parameters[MAX_FLOOR])
    added = floor - policy_damping
    state[ADDED] = added if added >= RELAXED else 0.0


# Inlined where the tick calls it.
@tick_kernel(inline=True)
def guard_cell_tick(
    parameters: np.ndarray,
    state: np.ndarray,
    oscillation_averages: np.ndarray,
    surface: np.ndarray,
    hole: np.ndarray,
    admittance: np.ndarray,
    tip: np.ndarray,
    tip_twist: np.ndarray,
    force: np.ndarray,
) -> None:
    """:func:`guard_tick` on the cell tick's arrays, after the oscillation measure: the tip's
    distance to the sheet and its speed toward it, the push along the normal, the policy's
    translational damping (the least of the three) and the virtual mass, the hole's state.
    ``force`` is the filtered interaction force, ``tip_twist`` the tip's (world axes)."""
    normal = empty_3()
    distance = surface_distance(surface, tip, normal)
    approach = 0.0
    pressing = 0.0
    if np.isfinite(distance):
        for i in range(3):
            approach -= normal[i] * tip_twist[i]
            pressing += normal[i] * force[i]
    policy_damping = min(admittance[DAMPING_ROW, 0], admittance[DAMPING_ROW, 1], admittance[DAMPING_ROW, 2])
    guard_tick(
        parameters,
        state,
        oscillation_averages[BAND_POWER],
        oscillation_averages[BAND_AVERAGE],
        oscillation_averages[RUN_TICKS],
        policy_damping + state[ADDED],
        policy_damping,
        distance,
        approach,
        abs(pressing),
        hole[HOLE_COMPLETE] != 0.0,
        hole[HOLE_SPINDLE] != 0.0,
        min(admittance[MASS_ROW, 0], admittance[MASS_ROW, 1], admittance[MASS_ROW, 2]),
        tip,
        tip_twist[:3],
        force,
        normal,
    )
