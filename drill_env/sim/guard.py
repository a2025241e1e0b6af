"""A stability guard around any damping policy: extra admittance damping the moment the
interaction force starts to oscillate, relaxed back to the policy's damping afterwards.

A damping schedule made by hand (the paper's) or tuned is trusted to stay on the stable side of
the stiff-contact boundary (``docs/stability.md``: 784 N s/m on the default sheet); a learned
policy gives no such promise. The guard runs inside the cell's 1 kHz tick (``drill_env.sim.tick``,
after the oscillation measure), so it acts within milliseconds of an onset whatever the policy's
rate, and it wraps every policy alike, at training and at evaluation.

**Why this law.** Of the three on-line schemes of the literature (PARAMETERS.md 5.2, 5.3):

- a passivity observer/controller (Hannaford and Ryu 2002) watches the energy at one port; here
  the loop that goes unstable closes through the sheet's stiffness *and* the hand, with a 5 ms
  delay and a compliant servo between the admittance and the tip, so no single port's energy sums
  the loop, and the hand's own work (E_tot) would be mistaken for the robot's activity;
- an energy tank (Ferraguti et al. 2015) keeps a time-varying admittance passive, which varying
  only the damping already is (PARAMETERS.md 5.1: b >= 0 is passive); the instability here comes
  from the delay and the servo, which a tank on the admittance does not see;
- a frequency-domain instability index of the interaction force (Dimeas and Aspragathos 2016,
  "Online stability in human-robot cooperation with admittance control", IEEE Trans. Haptics)
  measures the symptom itself, whatever causes it, and their remedy is the one this cell needs:
  raise the damping while the index is high.

The guard follows Dimeas and Aspragathos, with the project's one measure of instability as its
index: the 3-20 Hz band power of the filtered interaction force, from the band-pass of
``drill_env.sim.oscillation`` (the same filter; no second one runs). Their index is a ratio of the
high-frequency share of a 128-sample FFT times an RMS, smoothed with lambda = 0.99 (PARAMETERS.md
5.2); here the band power is smoothed over ``index_time`` (30 ms: a few periods of a 20-100 Hz
ripple, a fraction of a 4-20 Hz cycle), and the share test is the measure's own (the band must hold
more than ``ratio`` of band + slow power, so that a push or a release, whose power lies below 3 Hz,
does not count). The measure itself waits ``sustain`` (0.15 s) before it counts a tick as
oscillating, and its stop judges a 1 s mean; the guard must act before either, so it has its own,
faster detector:

    index I = band power averaged over ``index_time``                          [N^2]
    onset   = I > ``threshold`` and I > ``ratio`` (I + slow power), for ``onset`` seconds
    floor   = min(``gain`` (sqrt(I) - sqrt(``threshold``)), ``max_floor``) at an onset [N s/m]
    added   = floor - b_policy at once if that is more (fast attack); else the added damping
              decays with time constant ``release_time`` (slow release), and is 0 below 1 N s/m.

The floor is a damping the index asks for, so that a policy already damped above it (the paper's
1000 N s/m while it drills) gets nothing: the guard is transparent where the loop is stable.
``added`` [N s/m] is put on the translational damping the admittance filters run with (and
``rotational_share`` of it on the rotational), *bypassing* the policy's 1 s ramp: the policy's own
damping keeps ramping as it asked, underneath, and is what the env reports and observes, so the
policy sees its own action, and when the guard has let go nothing of it is left. Adding damping
keeps the env's passivity rule for a varying virtual mass (``dm/dt <= 2 b``, PARAMETERS.md 5.1,
``drill_env.rl.actions.passive_mass``): it only raises ``b``; the mass rule is still checked on the
policy's damping, the lower of the two, so it holds with the guard a fortiori.

Switched off (the default), the tick takes the path it took before, untouched: the runs are bit
for bit those of a cell without the guard.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numba
import numpy as np

from drill_env.checks import check_number, shown
from drill_env.errors import BadValueError
from drill_env.sim.admittance import (
    AXIS_ROW,
    DAMPING_ROW,
    MASS_ROW,
    RATE_ROW,
    TARGET_ROW,
    VELOCITY_ROW,
    admittance_update,
    ramp_damping,
)

# Offsets in the packed parameters.
ENABLED, INDEX_ALPHA, THRESHOLD, RATIO, ONSET_TICKS, GAIN, MAX_FLOOR = range(7)
RELEASE_DECAY, ROTATIONAL_SHARE = range(7, 9)
PACKED_SIZE = 9
# Offsets in the guard's state: the index, how long it has passed its tests, the damping it adds.
INDEX, RUN_TICKS, ADDED = range(3)
STATE_SIZE = 3
RELAXED = 1.0
"""Added damping below this is let go entirely [N s/m]: the release is exponential, and the guard
counts as active only while it adds something that matters."""


@dataclass(frozen=True)
class StabilityGuard:
    """The guard's parameters (see the module docstring for the law).

    Calibrated on training operators only, never on the held-out ones its tests judge it on:
    population seeds 0-7, with guidance, one session each (``DrillingTask``, seed = 100 x the
    operator), the paper's schedule and the same with its drilling damping at 600 and 300 N s/m.
    With these values the paper's schedule is never touched on the eight (guard time 0, the same
    E_tot), and at 600 N s/m five of the eight finish every hole where none did unguarded.
    """

    index_time: float = 0.03
    """Time constant of the index's running average [s]: fast enough to see a 4-20 Hz cycle
    within its first period, slow enough to smooth the ripple of the squared band."""
    threshold: float = 50.0
    """Index above which the guard may act [N^2] (7 N RMS in 3-20 Hz): 22x the measure's floor
    (1.5 N RMS), below the 100 N^2 of the oscillation stop."""
    ratio: float = 0.5
    """Least share of the band in band + slow power for an onset (the measure's share test, here
    stricter: a push or a release puts its power below 3 Hz)."""
    onset: float = 0.12
    """How long the index must pass both tests before the guard acts [s]: under the measure's
    ``sustain`` (0.15 s) and a period of the slowest cycle of the band (4 Hz: 0.25 s), longer than
    the ringing of a retraction or a breakthrough on the training operators."""
    gain: float = 400.0
    """Damping floor per newton RMS of the index above the threshold [N s/m per N]: a 10 N RMS
    cycle (100 N^2) asks for 1170 N s/m, above the sheet's simulated boundary (784 N s/m)."""
    max_floor: float = 3000.0
    """Highest damping the guard raises the damping to [N s/m]: the top of the action's range
    (``drill_env.rl.actions``), 3.8x the sheet's boundary: an established limit cycle, unlike
    an onset, is not stopped at 1000 (measured on training operators at 600 N s/m)."""
    release_time: float = 2.0
    """Time constant of the release back to the policy's damping [s]: slow, so that a cycle just
    damped does not restart at once (the paper's ramps take 1 s)."""
    rotational_share: float = 0.02
    """Rotational damping added per translational [N m s/rad per N s/m]: the paper's drilling
    ratio, 20 N m s/rad to 1000 N s/m."""

    def __post_init__(self) -> None:
        for name in ("index_time", "threshold", "gain", "max_floor", "release_time"):
            check_number(f"stability_guard {name}", getattr(self, name), positive=True)
        check_number("stability_guard ratio", self.ratio, low=0.0, below=1.0)
        check_number("stability_guard onset", self.onset, low=0.0)
        check_number("stability_guard rotational_share", self.rotational_share, low=0.0)

    def packed(self, dt: float) -> np.ndarray:
        """The parameters as the tick reads them, for a tick of ``dt`` seconds."""
        packed = np.zeros(PACKED_SIZE)
        packed[ENABLED] = 1.0
        packed[INDEX_ALPHA] = 1.0 - np.exp(-dt / self.index_time)
        packed[THRESHOLD] = self.threshold
        packed[RATIO] = self.ratio
        packed[ONSET_TICKS] = float(round(self.onset / dt))
        packed[GAIN] = self.gain
        packed[MAX_FLOOR] = self.max_floor
        packed[RELEASE_DECAY] = np.exp(-dt / self.release_time)
        packed[ROTATIONAL_SHARE] = self.rotational_share
        return packed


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


# Inlined where the tick calls it (``drill_env.sim.tick`` says why).
@numba.njit(cache=True, inline="always")
def guard_tick(
    parameters: np.ndarray, state: np.ndarray, band_power: float, slow_power: float, policy_damping: float
) -> None:
    """One tick of the guard on this tick's band power and the measure's slow-band average
    [N^2], for a policy whose translational damping is ``policy_damping`` [N s/m]: the index, its
    onset, the damping floor it asks for, and in ``state[ADDED]`` what it adds from the next tick
    on (the floor's excess over the policy's damping, released slowly)."""
    index = state[INDEX] + parameters[INDEX_ALPHA] * (band_power - state[INDEX])
    state[INDEX] = index
    threshold = parameters[THRESHOLD]
    if index > threshold and index > parameters[RATIO] * (index + slow_power):
        state[RUN_TICKS] += 1.0
    else:
        state[RUN_TICKS] = 0.0
    wanted = 0.0
    if state[RUN_TICKS] > parameters[ONSET_TICKS]:
        floor = min(parameters[GAIN] * (np.sqrt(index) - np.sqrt(threshold)), parameters[MAX_FLOOR])
        wanted = floor - policy_damping
    added = state[ADDED] * parameters[RELEASE_DECAY]
    if wanted > added:
        added = wanted
    elif added < RELAXED:
        added = 0.0
    state[ADDED] = added


# Inlined where the tick calls it.
@numba.njit(cache=True, inline="always")
def guarded_admittance_tick(
    packed: np.ndarray, wrench: np.ndarray, enabled: bool, dt: float, added: float, rotational_share: float
) -> None:
    """``admittance_tick`` with ``added`` on the translational damping (``rotational_share`` of it
    on the rotational) for this tick: the policy's damping ramps underneath, untouched."""
    damping = packed[DAMPING_ROW]
    ramp_damping(damping, packed[TARGET_ROW], packed[RATE_ROW], dt)
    velocity = packed[VELOCITY_ROW]
    if not enabled:
        velocity[:] = 0.0
        return
    effective = np.empty(6)
    for i in range(3):
        effective[i] = damping[i] + added
        effective[3 + i] = damping[3 + i] + added * rotational_share
    admittance_update(
        packed[MASS_ROW], effective, velocity, packed[AXIS_ROW, :3], packed[AXIS_ROW, 3] != 0.0, wrench, dt
    )
