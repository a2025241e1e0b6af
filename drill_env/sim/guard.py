"""A stability guard around any damping policy: a damping floor at the sheet, an impact speed
limit near it, and a raised floor at an oscillation's onset, held while the tip is at the sheet.

A damping schedule made by hand (the paper's) or tuned is trusted to stay on the stable side of
the stiff-contact boundary (``docs/stability.md``: 784 N s/m on the default sheet); a learned
policy gives no such promise. The guard runs inside the cell's 1 kHz tick (``drill_env.sim.tick``,
after the oscillation measure), so it acts within milliseconds whatever the policy's rate, and it
wraps every policy alike, at training and at evaluation.

**The law (v7: v6 with a higher contact floor while the spindle is still, where nothing is cut;
v6: v4 of 5590a4a, whose impact limit and contact floor leave alone an approach the guidance's
lock will stop first (v5, b2f4492), and whose onset at the face waits 0.25 s; v4: v3 of 99b346d
with a contact floor armed by the time to contact, and an impact limit that predicts the speed at
contact)**, with d the tip's signed distance to the sheet's surface (the cell's
closed-form sheet, ``drill_env.sim.contact.surface_distance``; a real cell has it from its plane
fit; negative inside a hole), v_n its speed toward it, F_n the interaction force along the normal,
b the translational damping the admittance runs with and m its virtual mass:

    near     = d < contact_distance;  at the face = near and the bit not in a finished hole
    onset    = the oscillation measure's own condition (band share and RMS, on its 0.25 s
               averages) has held ``onset`` s at the face (``free_onset`` s elsewhere), the fast
               index (band power over ``index_time``) is above ``threshold``, the last onset was at
               least as long ago, and the measure's band average is at least ``onset_power`` (a
               first onset) or at least what it was at the last onset (a repeated one: the
               condition has held since, and the cycle is not dying)
    held     = at an onset, min(step x max(held, b, contact_floor), max_floor);
               kept while near, released with ``release_time`` once away      (Dimeas and
               Aspragathos 2016: raise the damping while the loop oscillates)
    lock     = with guidance, before the alignment: the tip is in the lock sphere around the
               target, or both its path along its velocity and along the force it is pushed by
               enter the sphere before the sheet (``lock_comes_first``): the robot will lock,
               admittance off, before the tip can meet the sheet under the admittance
    impact   = unless lock, while 0 <= d < contact_distance + braking_time v_n, v_n > 0, and
               the admittance at b under F_n would meet the sheet faster than contact_speed
               (its steady speed F_n/b is above it, or slowing to it takes more than d:
               ``impact_too_fast``): at once at least |F_n| / contact_speed, and if
               v_n > contact_speed at least (|F_n| + m (v_n - contact_speed) / braking_time) / v_n
               (the momentum braked to the contact speed in braking_time); else released with
               ``release_time``
                                                                                 (ISO/TS 15066)
    armed    = unless lock, from when the tip, near and outside a finished hole, would reach the
               sheet within ``arm_time`` at v_n (d < arm_time v_n), or touches it, until it is
               not near
    touch    = while d < 0 outside a finished hole, the highest b since the tip touched: in
               contact the damping does not fall (a policy switching it at its own rate drives the
               stiff contact at that rate); 0 once the tip is off the sheet
    still    = the spindle is still and the bit not in a finished hole: nothing is cut, and the
               sheet is the bare spring of ``drill_env.sim.contact``
    floor    = max(held, impact, touch, if armed: still_spindle_floor if still, else
               contact_floor), at most max_floor
    added    = floor - policy damping if that is at least 1 N s/m, else 0

**The impact limit is a speed limit, not a stability law.** At 300 N s/m the bit reaches the sheet
at F/b ~ 0.15-0.2 m/s and the force rises 200 N in ~16 ms, before any oscillation: no damping
raised after contact can act in time (5 ms latency, 12 Hz servo, 50 kg virtual mass), so the
guard limits the speed toward the sheet before it, as ISO/TS 15066 limits a cobot's speed toward
a body it may meet: the floor F/v_c makes the admittance's steady speed F/b the contact speed.

**Why not the energy flow.** The design asked to tell a limit cycle from a jolt by the sign of the
band power flow at the robot's port (Hannaford and Ryu 2002, passivity observer): F_band . v at the
interaction sensor, negative when the robot generates. Measured on training operator 0
(``StabilityGuard``'s docstring): with the raw tip velocity its sign follows the plunge, not the
cycle (the breakthroughs' ringing scores -0.3 to -0.6 W, like the 600 N s/m cycle's -0.1 to -0.4);
with the velocity band-passed too, the breakthroughs score +0.02 to +0.1 W, but so does the cycle
(+0.006 to +0.017 W: the robot and the sheet absorb, the simulated hand supplies), while free motion
under guidance scores -0.07 to -0.4 W. The sign convention checks (the full-band F . v averages
+0.5 W: a damper's), so at this port the sign does not tell them apart, and the law does not use
it. It tells them apart by *where* (at the face, not in a finished hole; the paper's longest jolts
are retractions and free motion) and by *how long* the measure's own condition holds.

Adding damping keeps the env's passivity rule for a varying virtual mass (``dm/dt <= 2 b``,
PARAMETERS.md 5.1): it only raises ``b``. ``added`` [N s/m] goes on the translational damping the
admittance filters run with (``rotational_share`` of it on the rotational), bypassing the policy's
ramp: the policy's own damping keeps ramping underneath and is what the env reports and observes.

Switched off (the default), the tick takes the path it took before, untouched: the runs are bit
for bit those of a cell without the guard.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numba
import numpy as np

from drill_env.checks import check_number, shown
from drill_env.errors import BadValueError

# Offsets in the packed parameters.
ENABLED, INDEX_ALPHA, THRESHOLD, ONSET_TICKS, FREE_ONSET_TICKS, STEP, MAX_FLOOR = range(7)
RELEASE_DECAY, ROTATIONAL_SHARE, CONTACT_DISTANCE, CONTACT_SPEED, CONTACT_FLOOR, BRAKING_TIME = range(7, 13)
ONSET_POWER, ARM_TIME, STILL_SPINDLE_FLOOR = 13, 14, 15
PACKED_SIZE = 16
# Offsets in the guard's state: the index, ticks since the last onset, the damping it adds, the
# floor an onset raised (held at the sheet), the impact floor, the tip's distance to the sheet, the
# band average at the last onset, the highest damping while touching, whether the contact floor is
# armed, and the guidance's lock sphere (centre, radius; radius 0: none), which the task sets.
INDEX, SINCE_ONSET, ADDED, HELD_FLOOR, IMPACT_FLOOR, DISTANCE = range(6)
ONSET_BAND, TOUCH_FLOOR, ARMED = range(6, 9)
LOCK_CENTER = slice(9, 12)
LOCK_RADIUS = 12
STATE_SIZE = 13
LAW_VERSION = 7
"""The law's version (the module docstring's), shown where the guard's results are."""
RELAXED = 1.0
"""Added damping below this is let go entirely [N s/m]: the release is exponential, and the guard
counts as active only while it adds something that matters."""


@dataclass(frozen=True)
class StabilityGuard:
    """The guard's parameters (see the module docstring for the law).

    Calibrated on training operators only, never on the held-out ones its tests judge it on:
    population seeds 0-7, with guidance, through the env (``drill_env/CurvedSurfaceDrilling-v0``,
    policy_hz 10, episode seed 100 x the operator, ``agents.evaluation.run_episode``) with
    ``agents.baseline.PaperSchedule`` and the same with its drilling damping at 600 and 300 N s/m,
    unguarded, logged every tick. Measured there:

    - the paper's schedule: the translational damping within 10 mm of the sheet is never below
      1000 N s/m (it ramps to its drilling 1000 before the tip gets there); the oscillation
      measure's condition (``drill_env.sim.oscillation``: band share and RMS) runs at most 0.070 s
      while drilling, 0.099 s while retracting from a finished hole and 0.095 s in free motion, so
      it never counts (its ``sustain`` is 0.15 s); the tip approaches the sheet at most at
      0.025 m/s within 15 mm of it;
    - at 600 N s/m every operator's run ends on the oscillation stop, its cycle starting at the
      sheet (the tip 1 mm above to 0.7 mm into it) in the first second of the first hole; at
      300 N s/m five of eight end on the force stop at the first contact, reached at 0.115-0.172
      m/s (at 600: 0.027-0.094 m/s), the other three on the oscillation stop;
    - the band power flow F_band . v_band at the interaction sensor during those cycles is
      *positive* (+0.006 to +0.017 W: the robot absorbs; the hand, +0.008 to +0.017 W, supplies),
      and negative in free motion under guidance: its sign does not tell a cycle from a jolt here
      (``docs/guard.md``), so the law does not use it.

    Law v3 was checked, and ``onset_power`` set, on more training operators, still never on
    held-out ones (logged every tick, which part of the law set the floor and where):

    - population seeds 8-39 with guidance, the paper's schedule guarded: the guard never acts on
      28 of 32; on 9 the paper's schedule itself ends on the oscillation stop unguarded (it meets
      the sheet at its near damping, 600 N s/m) and the guard rescues it (done, instability
      0.39 N^2); on 8 and 16 the impact limit acts (29 ms and 84 ms, the tip 14-16 mm above the
      sheet at 0.07-0.10 m/s while the schedule still ramps toward 1000) and on 11 the contact
      floor (0.67 s, the tip hovering 1.3-10 mm above the sheet at 600 N s/m): E_tot there
      within 0.1 % (8), 1.1 % (16) and 0.5 % (11). The contact floor acting only in contact
      (d < 0) would leave 11 alone, but it loses the rescue (300 N s/m, operator 6: the
      oscillation stop at the first contact; 600 N s/m, operators 0 and 1: instability 1.2 and
      3.3 N^2): the damping must
      already be up when the tip meets the sheet, and no causal signal tells, 1-10 mm above it, a
      schedule that will ramp (the paper's) from one that will not;
    - seeds 8-23 without guidance, the same: law v2 acted on 9 of 16 operators (0.1-29.7 s, its
      onsets at 1000 N s/m on the measure's long low-power runs at the face, band average
      4.7-15.9 N^2, and then raising itself again at each of its own steps), and made the
      instability worse on three (0.16 -> 0.59, 0.12 -> 0.38, 0.08 -> 0.24 N^2). ``onset_power``
      (20 N^2) lies above those runs and below the 600 N s/m cycle's 48 N^2 on training operator
      1; with it, and a repeated onset only for a cycle not dying, law v3 acts on 5 of those 9
      (8: 8.3 s, 9: rescued from the oscillation stop, 10: 0.1 s, 11: 9.6 s, 12: 0.3 s; on 8
      and 11 breakthrough cycles of 21-39 N^2 at 1000 N s/m), E_tot within 0.1 % on 10, 12 and
      the four it leaves alone, -2.3 % and -4.0 % on 8 and 11;
    - seeds 0-7 with guidance at 600 and 300 N s/m, guarded: every hole drilled, no stop,
      instability at most 0.0091 N^2 (law v2: 0.0085);
    - a seeded random policy (20 episodes, ``population="training"``, ``time_limit=30``, as the
      test does on held-out operators): unguarded 14 end on the oscillation stop and 6 on the
      force stop; law v2, 3 on the oscillation stop; law v3, 2. Every one of these starts *at the
      sheet* (0.1-1.4 mm into it, within 0.1 s of the first contact, the hand pushing 20-60 N),
      at the contact floor's 1000 N s/m or above, not in free motion; the guard raises the damping
      to 3000 N s/m within 0.2 s and the cycle goes on (or, once, dies but leaves the measure's
      0.25 s average above its condition long enough for the 1 s mean to reach 100 N^2). A faster
      onset for a strong cycle (half the time at a band of 100 N^2) changed none of them, nor did a
      rotational floor (rotational_share x the floor, tried and dropped: it raised the paper's own
      rotational damping on every operator without counting as acting): damping is not the lever
      these cycles yield to.

    Law v4 (arm_time, the predicted impact) on the same training operators, same episodes:

    - with the contact floor armed only once the tip touches (d < 0) and held while near, the
      600 N s/m runs of seeds 0 and 1 score 1.28 and 3.70 N^2 (a first contact at 600 rings
      before any floor raised there can act); armed 1 mm or 3 mm above the sheet, 0.56 and 1.58,
      0.012 and 0.17 N^2; by the time to contact, ``arm_time`` 0.2 s leaves 0.025 N^2 on seed 6,
      0.3 s at most 0.0093 N^2 at 600 and 0.0088 at 300 (every hole, no stop): 0.3 s it is, 3.6
      time constants m/b of the admittance at 600 N s/m;
    - the paper's schedule, seeds 8-39 with guidance: still acts on 8 (0.033 s), 11 (0.176 s,
      from 0.67: the tip hovers at 0.019 m/s, armed only 5.7 mm above the sheet), 16 (0.084 s),
      E_tot -0.08 %, -0.43 %, -1.11 %, and rescues 9: on 8 and 16 the tip is 10-16 mm above the
      sheet at 0.07-0.10 m/s with the schedule still at 250-400 N s/m, at which the admittance
      would meet the sheet above the contact speed (nothing the tick sees says it will ramp);
    - seeds 8-23 without guidance: acts on 3 of 16 (v3: 5): 8 (8.2 s, -2.3 %), 9 (rescued), 11
      (9.6 s, -4.0 %);
    - the random policy on training operators: 2 oscillation stops of 20, as v3.
    - ``contact_speed`` (kept at 0.05 m/s): with the impact limit off the 300 N s/m runs end on
      three force and oscillation stops of 8; at 0.08 m/s they all pass (instability at most
      0.0016 N^2) and the paper's schedule is left alone on seed 8, but the random policy stops 4
      times on oscillation and once on a collision in its 20 training episodes; 0.10 m/s passes
      the 300 N s/m runs too. The random policy's record decides: 0.05.

    Law v5 (the lock) on the same training operators, same episodes: where v4 acted on the
    paper's stable sessions with guidance (8, 11, 16) the tip was 2-16 mm above the sheet but
    outside the lock sphere, 0.03-0.18 s before the guidance locked the robot, heading into the
    sphere: the lock, not the sheet, was coming. With the lock known the guard leaves all three
    alone (guard_time 0, E_tot the unguarded one's), still rescues 9 (its first contact, in the
    near phase, lies outside the sphere's way), and gives the 600 and 300 N s/m runs and the
    random policy exactly v4's figures (their contacts are while drilling, after the lock, or
    outside its way); without guidance nothing changes (no lock). On more training operators
    (``python -m agents.guard_calibration paper --operators 40 120``) v5 acted on 7 of 80 of the
    paper's sessions, none unstable: 49, 50, 56, 62, 71, 96 and 110 (5.4-34.4 s, E_tot -2.45 to
    +4.23 %), each by an onset at the paper's own 1000 N s/m at its first contact of a hole:
    the bit bounces on the sheet (band power up to 1230 N^2, 35 N RMS, on 50, growing over two
    periods, then the tip lifts off and it dies), and the held floor of 1500 N s/m stayed for
    the rest of the hole.

    Law v6 (``onset`` 0.25 s at the face): the paper's longest run of the measure's condition at
    the face on seeds 8-119, unguarded (``python -m agents.guard_calibration paper-runs
    --operators 8 120``), is 0.199 s over the 111 sessions drilled to the end (those 7 operators
    0.137-0.199 s, the other 104 at most 0.083 s; 9 ends on the oscillation stop). At 0.25 s the
    guard acts on one of the 112, 9, which it rescues (instability 0.49 N^2); the 600 and 300
    N s/m runs score as under v5 (at most 0.0093 and 0.0088 N^2, every hole, no stop), and the
    random policy stops twice in its 20 training episodes, as before. On 60 training episodes of
    the random policy (action seed 0, episode seeds 0-59, ``random --episodes 60``) v5 ends 5 on
    the oscillation stop and 3 on a collision, v6 4 and 3: each oscillation stop is the tip
    bouncing on the sheet in free motion (the spindle off, the hand pushing 20-60 N, the damping
    at the contact floor's 1000 N s/m or above, band power past 1000 N^2 within 0.1 s of the
    touch, the stop 0.3 s after it). Tried there and not kept: ``contact_speed`` 0.035 m/s (4
    oscillation, 4 collision stops); 0.025 m/s, for all contacts or only with the spindle off,
    leaves no oscillation stop but 8 collisions: the tip is held on the sheet at up to the touch
    hold's 3000 N s/m, the tool pivots about it under the hand's torque at the policy's low
    rotational damping, and the handle's grip meets the sheet (and 0.025 m/s is the paper's own
    approach speed while drilling); with the touch hold decaying while the fast index is quiet as
    well, 3 oscillation and 8 collision stops; with a rotational floor of ``rotational_share`` x
    the floor while touching instead, 1 and 7; with no touch hold while the spindle is off
    instead, 5 and 7.

    Law v7 (``still_spindle_floor``). Those comparisons drew the random actions from one seed for
    the whole run, as the test does, so an episode ending earlier or later shifted every later
    episode's actions; with the actions reseeded at each episode (``random --episodes 60
    --seed-each-episode``) v6 ends 6 of 60 on the oscillation stop (3, 16, 30, 41, 46, 53) and 3
    on a collision (5, 31, 56). Each oscillation stop is a hop of a still bit: on episode 3 the
    first touch (the hand pushing 32 N, the damping at the contact floor's 1000 N s/m) peaks at
    68 N of contact force, the tip lifts off after 0.16 s and lands again, and the stop's 1 s mean
    passes 100 N^2 0.47 s after the first touch, before an onset's 0.25 s at the face and a
    raised floor can tell. A cut would have damped it; with the spindle still the sheet is the
    bare contact whose boundary is 784 N s/m. With the floor at 2000 N s/m while the spindle is
    still (outside a finished hole) the same first touch peaks at 40 N and the tip stays on the
    sheet; 1500 N s/m also leaves no oscillation stop, but 16, which ends on the oscillation stop
    under v6 and on a collision at 10.97 s with that stop switched off, collides there too; 2000
    and 3000 N s/m give the same 3 collisions as v6 and none else (a rotational floor of
    0.02 x the translational while the guard adds, on top, a development variant, changed none
    of them). Applied in a finished hole too, the floor acted on every session of the paper's
    schedule as it retracted (the spindle stops at the hole's end): hence outside a finished hole.
    On the paper's schedule with guidance, seeds 8-119, v7 acts on 9 alone (rescued, instability 0.39 N^2):
    with guidance the paper's spindle runs whenever it meets the sheet, except on 9, which
    touches in the near phase. Without guidance (seeds 8-23) it acts as v6 did (9 rescued, 11 for
    12.7 s), and the 600 and 300 N s/m runs score as under v6 (every hole, no stop, instability at
    most 0.0093 and 0.0088 N^2). On 60 episodes with one seed for the run (``random --episodes 60``,
    the test's way) v7 ends none on the oscillation stop and 8 on a collision (v6: 4 and 3). On
    180 reseeded episodes (``--episodes 180``) v6 ends 23 on the oscillation stop and 9 on a
    collision, v7 1 and 12: v6's 9 collisions and three episodes v6 ended on the oscillation stop
    first. The one left (75) is an impact with the spindle running before the cut starts, at
    0.045 m/s, under ``contact_speed``; at 0.04 or 0.035 m/s none is left but 16 and 92 collide.
    """

    index_time: float = 0.03
    """Time constant of the guard's fast index, the band power's running average [s]: it tells a
    cycle still alive (index above ``threshold``) from the measure's slower average lingering
    after one has been stopped."""
    threshold: float = 10.0
    """Fast index above which a cycle counts as alive for a repeated onset [N^2] (3.2 N RMS in
    3-20 Hz, 4.4x the measure's floor)."""
    onset: float = 0.25
    """How long the measure's condition must have held, at the sheet's face, for an onset [s].
    Above the paper's schedule's longest run there on training operators 8-119 with guidance
    (0.199 s, seed 49; 7 of 112 from 0.137 s, the rest at most 0.083 s): the bounce of a first
    contact at its own 1000 N s/m rings that long and dies, and is let ring. Law v5's 0.10 s
    (above the 0.070 s of seeds 0-7) acted on those 7. A cycle below the boundary at the face is
    met before its onset by the contact floor; past the measure's ``sustain`` (0.15 s) the measure
    may count a few ticks before the guard acts."""
    free_onset: float = 0.15
    """The same away from the face (free motion, a finished hole) [s]: the measure's ``sustain``
    (shorter than at the face: there the paper's own contacts ring),
    above the 0.099 s of the paper's retractions and its 0.095 s in free motion with guidance, and
    the 0.103-0.106 s of its retractions without (training seeds 11 and 12). Left there: the
    random policy's stops on training operators are all at the face, none in free motion."""
    step: float = 1.5
    """Each onset raises the held floor to this times the larger of the floor, the damping the
    admittance runs with and ``contact_floor``."""
    max_floor: float = 3000.0
    """Highest damping the guard raises the damping to [N s/m]: the top of the action's range
    (``drill_env.rl.actions``), 3.8x the sheet's boundary."""
    release_time: float = 1.0
    """Time constant of the release of a floor once the tip is away from the sheet [s] (the
    paper's ramps take 1 s)."""
    rotational_share: float = 0.02
    """Rotational damping added per translational [N m s/rad per N s/m]: the paper's drilling
    ratio, 20 N m s/rad to 1000 N s/m."""
    contact_distance: float = 0.01
    """Distance to the sheet's surface within which the tip counts as at the sheet [m]: the
    impact limit, the contact floor and the hold act there (inside a hole the distance is negative)."""
    contact_speed: float = 0.05
    """Highest speed toward the sheet within ``contact_distance`` [m/s]: 2x the paper's schedule's
    0.025 m/s on training operators 0-7 (on 8-39 it reaches 0.028 m/s within 2 mm of the sheet,
    0.10 m/s 5-20 mm above it while still ramping), below the 0.115-0.172 m/s that end the
    300 N s/m runs on a force stop."""
    contact_floor: float = 1000.0
    """Damping floor at the sheet [N s/m]: the paper's drilling damping (Table I), 1.28x the
    simulated stiff-contact boundary (784 N s/m, ``docs/stability.md``); 0 leaves the face to the
    onset detector alone. The paper's schedule runs below it within ``contact_distance`` on
    training operators 8, 9, 11 and 16 of 8-39 (with guidance), but touches the sheet below it only
    on 9, where it is unstable."""

    onset_power: float = 20.0
    """Band power the measure's 0.25 s band average must have reached for a first onset [N^2]
    (4.5 N RMS, a fifth of the oscillation stop's 100 N^2): above the 4.7-15.9 N^2 of the paper's
    long low-power runs at the face without guidance (training seeds 8-23), below the 48 N^2 of
    the 600 N s/m cycle's onset (training operator 1)."""

    braking_time: float = 0.06
    """The impact limit acts from ``contact_distance`` plus this times the speed toward the sheet
    [s]: the time the admittance needs to slow to the contact speed once its damping is raised
    (m / b = 50 kg / 1200 N s/m = 42 ms, plus the 5 ms latency and the servo's lag); measured on
    the training operators at 300 N s/m, from 10 mm alone the tip still met the sheet at 0.07
    m/s and its ringing ended the run on the oscillation stop."""

    still_spindle_floor: float = 2000.0
    """The contact floor while the spindle is still, outside a finished hole [N s/m]: 2.55x the
    simulated boundary, which is the bare contact's (``docs/stability.md``: 784 N s/m, no cut).
    A cut damps the contact (its thrust rises with the feed, ``drill_env.sim.drilling``), a still
    bit on the sheet does not: there the paper's 1000 N s/m, 1.28x the boundary, lets a first
    touch at 0.03 m/s hop on the sheet (law v7 in the class docstring). With guidance the paper's
    schedule meets the sheet with the spindle running, after the lock, on every training operator
    of 8-119 but 9, which touches in the near phase and which the guard rescues."""

    arm_time: float = 0.3
    """The contact floor arms when the tip, within ``contact_distance``, would reach the sheet in
    this time at its speed toward it [s], or touches it, and stays armed until the tip is
    ``contact_distance`` away again."""

    def __post_init__(self) -> None:
        check_number("stability_guard braking_time", self.braking_time, low=0.0)
        check_number("stability_guard arm_time", self.arm_time, low=0.0)
        names = ("index_time", "threshold", "max_floor", "release_time", "contact_distance", "contact_speed")
        for name in names:
            check_number(f"stability_guard {name}", getattr(self, name), positive=True)
        check_number("stability_guard onset", self.onset, low=0.0)
        check_number("stability_guard free_onset", self.free_onset, low=0.0)
        check_number("stability_guard step", self.step, low=1.0)
        check_number("stability_guard rotational_share", self.rotational_share, low=0.0)
        check_number("stability_guard contact_floor", self.contact_floor, low=0.0)
        check_number("stability_guard still_spindle_floor", self.still_spindle_floor, low=0.0)
        check_number("stability_guard onset_power", self.onset_power, low=0.0)

    def packed(self, dt: float) -> np.ndarray:
        """The parameters as the tick reads them, for a tick of ``dt`` seconds."""
        packed = np.zeros(PACKED_SIZE)
        packed[ENABLED] = 1.0
        packed[INDEX_ALPHA] = 1.0 - np.exp(-dt / self.index_time)
        packed[THRESHOLD] = self.threshold
        packed[ONSET_TICKS] = float(round(self.onset / dt))
        packed[FREE_ONSET_TICKS] = float(round(self.free_onset / dt))
        packed[STEP] = self.step
        packed[MAX_FLOOR] = self.max_floor
        packed[RELEASE_DECAY] = np.exp(-dt / self.release_time)
        packed[ROTATIONAL_SHARE] = self.rotational_share
        packed[CONTACT_DISTANCE] = self.contact_distance
        packed[CONTACT_SPEED] = self.contact_speed
        packed[CONTACT_FLOOR] = self.contact_floor
        packed[BRAKING_TIME] = self.braking_time
        packed[ONSET_POWER] = self.onset_power
        packed[ARM_TIME] = self.arm_time
        packed[STILL_SPINDLE_FLOOR] = self.still_spindle_floor
        return packed


def new_guard_state() -> np.ndarray:
    """The guard's state at an episode's start: no onset for ever (so the first may come at
    once), nothing held, the sheet far."""
    state = np.zeros(STATE_SIZE)
    state[SINCE_ONSET] = 1.0e9
    state[DISTANCE] = np.inf
    state[LOCK_RADIUS] = 0.0
    return state


def guard_off() -> np.ndarray:
    """Packed parameters of a cell without the guard."""
    return np.zeros(PACKED_SIZE)


def checked_guard(name: str, value: object) -> StabilityGuard | None:
    """The guard a keyword asks for: ``False`` or ``None`` none, ``True`` the defaults, or a
    :class:`StabilityGuard`; anything else is refused, naming the keyword."""
    if value is None or value is False or (isinstance(value, np.bool_) and not value):
        return None
    if value is True or isinstance(value, np.bool_):
        return StabilityGuard()
    if isinstance(value, StabilityGuard):
        return value
    keywords = ", ".join(f.name for f in fields(StabilityGuard))
    raise BadValueError(f"{name} must be True, False or a StabilityGuard({keywords}), got {shown(value)}")


@numba.njit(cache=True, inline="always")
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


@numba.njit(cache=True, inline="always")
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


@numba.njit(cache=True, inline="always")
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
    the sphere already, or if both the straight path along its velocity and the one along the
    force it is pushed by (where the admittance's velocity turns) enter the sphere before the
    sheet. The path's order does not depend on the speed along it, so there is nothing to tune.

    Not covered: the guidance looks once per operator period (20 ms by default), so the lock
    comes up to that long after the tip enters the sphere; a path entering it less than
    speed x 20 ms (2 mm at 0.1 m/s) before the sheet could touch the sheet unguarded by the
    floor first (the touch hold and the onset still act). Of the paper's sessions examined tick
    by tick (training seeds 8, 9, 11, 16, 50, 56), only 9 touched the sheet before the lock, and
    there the floor was armed first."""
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


# Inlined where the tick calls it (``drill_env.sim.tick`` says why).
@numba.njit(cache=True, inline="always")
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
    """One tick of the guard; in ``state[ADDED]`` what it adds from the next tick on.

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
