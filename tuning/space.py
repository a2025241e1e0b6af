"""The search space of the damping-schedule family, with the reason for every range.

Nine spaces: ``paper`` moves only the numbers of the paper's Table I (free and near levels, the
drilling damping, one ramp time, the near radius), for a quick study; ``approach`` moves the
damping of the reach and of the near zone only (their levels, the ramps into them, the near radius;
the near zone's without guidance in a study without), the contact phases at the paper's: without
guidance the person spends 27 of 44 J in the near zone aligning by hand and 9 J reaching
(the paper's schedule, 100 validation people, ``results/evaluation_validation_100_v2``), and a
search over every phase spent its trials where a light contact phase oscillates; ``damping`` moves every
damping parameter of :class:`agents.policies.tuned.ScheduleParameters` (per-phase levels,
per-transition ramps, the near radius, the free-motion speed law) at the paper's virtual mass (50
kg, 10 kg m^2): the question the paper asks, and the headline's; ``damping_steady`` is
``damping`` without the free-motion speed law (its gain 0, the paper's), so that faster motion
never lowers the damping: the law the ``damping`` study chose with guidance took up to 200 N s/m off
a brisk reach, a positive feedback on a fast person that its 300-person check passed and a sealed
block's tip-speed stop rode (docs/evaluation.md); ``damping_steady_armed`` is ``damping_steady``
with the ramp into the near zone at most 0.3 s (the stability guard's arm time): the steady
study's trial 397 ramps into its near zone over 2 s, and the learned policies on it stopped
validation people whose bit met the sheet in the near zone with the damping at half its level
(docs/learning.md); ``full`` adds the per-phase virtual
masses, an extension judged only on physics that limits a low mass (environment v2);
``approach_mass`` is ``approach`` with the virtual masses of the reach and the near zone, the mass
extension of the study without guidance (the contact phases at the paper's damping and mass);
``approach_contact`` is ``approach`` without guidance with the near zone split by the tip's height
above the target (:class:`~agents.policies.tuned.ScheduleParameters`' contact law): without
guidance the person spends most of the near zone's effort aligning the bit by hand over the mark,
before it touches (an ad-hoc look, docs/tuning.md), while the near level the studies found too
light was light at the contact, where the sheet's stability needs it (a trial's stop at the
hole's start, at 708-840 N s/m). Dampings and masses are searched on a log scale: their effect on
effort and stability goes with ratios, not differences.

Ranges, and why (dampings translational [N s/m] / rotational [N m s/rad]):

* free: 30-300 / 1-20. 30 and 1 are the env's floors (below, the tool drifts on sensor noise);
  above 300 free motion costs about 3x the paper's 100.
* near: 100-2000 / 2-50: from a free-motion level to twice the paper's drilling value.
* align: 100-3000 / 2-100: the robot aligns itself; the damping sets how much a hand disturbs
  it (3000 and 100 are the env's ceilings).
* drill: 300-3000 / 2-100. Measured: at 100-300 N s/m every operator ends on the oscillation
  stop, at 850 half do (the stiff-contact boundary, ``docs/stability.md``); the constraints, not
  the range, keep the tuner off that cliff. The rotational value matters without guidance only.
* retract: 30-3000 / 1-100: the operator pulls at its force cap while retracting; the full range.
* near without guidance: as near; searched only in studies without guidance.
* ramp into each phase: 0-2 s. 0 is a step (the env still ramps over one 0.1 s step); the
  paper's 1 s; 2 s is slower than any phase change of an operator.
* near radius: 0.05-0.20 m: the guidance locks at 5 cm; 20 cm is twice the paper's 10 cm.
* virtual mass per phase: 10-100 kg / 1-20 kg m^2, the env's bounds (the paper: 50 / 10); a
  rise is limited by passivity, ``dm/dt <= 2 b``.
* free speed gain: 0-1000 N s^2/m^2. 0 is the paper (no law); 1000 takes 200 N s/m off at
  0.2 m/s, an operator's brisk reach.
* free damping floor: 30-100 N s/m: the env's floor up to the paper's free level.
* near air level (without guidance): as near.
* contact height: 3-40 mm: from the sheet's bare contact up to above where the person holds the
  bit while aligning it (up to 30 mm in the ad-hoc look).
* contact time: 0-0.6 s: at 0.3 m/s, a brisk approach, 0.6 s of travel is 18 cm, the whole
  near zone.
* contact ramp: 0-1 s: 0 is a step (rising damping only takes energy out), 1 s the paper's.
* ``approach_armed``: the same law with the contact level armed in time, a contact time of
  0.3-0.6 s (0.3 s is the stability guard's ``arm_time``) and a contact ramp of 0-0.2 s. The
  first study of ``approach_contact`` (``results/tuned_damping/WOH_contact``) chose contact times
  near 0 and ramps near 1 s, which its ten training people never punished, and its candidates
  met the sheet at 317-431 N s/m with validation people who drive the bit straight into the first
  hole at 0.26-0.29 m/s (force stops of 1 100 182 and 1 100 199): the law's protection of a fast
  approach is a range here, not a choice left to people who do not approach fast.
"""

from __future__ import annotations

from dataclasses import replace

import optuna

from agents.policies.tuned import PAPER_MASS, PAPER_PARAMETERS, SCHEDULE_PHASES, ScheduleParameters

CONTACT_SPACES = ("approach_contact", "approach_armed")
"""The spaces of the near zone's contact law: studies without guidance only."""
APPROACH_SPACES = ("approach", "approach_mass", *CONTACT_SPACES)
"""The spaces of the reach and the near zone only, the rest of a schedule the paper's."""
STEADY_SPACES = ("damping_steady", "damping_steady_armed")
"""The spaces whose free-motion damping does not fall with the person's speed."""
SPACES = ("paper", "damping", *STEADY_SPACES, "full", *APPROACH_SPACES)

_LEVELS = {
    "free": ((30.0, 300.0), (1.0, 20.0)),
    "near": ((100.0, 2000.0), (2.0, 50.0)),
    "align": ((100.0, 3000.0), (2.0, 100.0)),
    "drill": ((300.0, 3000.0), (2.0, 100.0)),
    "retract": ((30.0, 3000.0), (1.0, 100.0)),
}
_RAMP = (0.0, 2.0)
_NEAR_RADIUS = (0.05, 0.20)
_MASS = ((10.0, 100.0), (1.0, 20.0))
_SPEED_GAIN = (0.0, 1000.0)
_FLOOR = (30.0, 100.0)
_CONTACT_HEIGHT = (0.003, 0.04)
_CONTACT_TIME = (0.0, 0.6)
_CONTACT_RAMP = (0.0, 1.0)
_ARMED_TIME = (0.3, 0.6)
_ARMED_RAMP = (0.0, 0.2)
_ARMED_RAMP_NEAR = (0.0, 0.3)


def suggest(trial: optuna.trial.BaseTrial, space: str, guidance: bool) -> ScheduleParameters:
    """A schedule of ``space`` drawn by ``trial``."""
    if space not in SPACES:
        raise ValueError(f"unknown search space {space!r}; the spaces are {', '.join(SPACES)}")
    if space == "paper":
        return _suggest_paper(trial, guidance)
    if space in ("approach", "approach_mass"):
        return _suggest_approach(trial, guidance, masses=space == "approach_mass")
    if space in CONTACT_SPACES:
        return _suggest_contact(trial, guidance, armed=space == "approach_armed")
    levels = {}
    for phase in SCHEDULE_PHASES:
        (t_low, t_high), (r_low, r_high) = _LEVELS[phase]
        levels[phase] = (
            trial.suggest_float(f"{phase}_translational", t_low, t_high, log=True),
            trial.suggest_float(f"{phase}_rotational", r_low, r_high, log=True),
        )
    without = PAPER_PARAMETERS.near_damping_without_guidance
    if not guidance:
        (t_low, t_high), (r_low, r_high) = _LEVELS["near"]
        without = (
            trial.suggest_float("near_without_guidance_translational", t_low, t_high, log=True),
            trial.suggest_float("near_without_guidance_rotational", r_low, r_high, log=True),
        )
    ramps = {
        phase: trial.suggest_float(f"ramp_{phase}", *_ramp_range(phase, space)) for phase in SCHEDULE_PHASES
    }
    masses = None
    if space == "full":
        masses = {
            phase: (
                trial.suggest_float(f"mass_{phase}_translational", *_MASS[0], log=True),
                trial.suggest_float(f"mass_{phase}_rotational", *_MASS[1], log=True),
            )
            for phase in SCHEDULE_PHASES
        }
    return ScheduleParameters(
        free_damping=levels["free"],
        near_damping=levels["near"],
        align_damping=levels["align"],
        drill_damping=levels["drill"],
        retract_damping=levels["retract"],
        near_damping_without_guidance=without,
        ramp_times=ramps,
        near_radius=trial.suggest_float("near_radius", *_NEAR_RADIUS),
        virtual_mass=masses,
        **_speed_law(trial, space),
    )


def _ramp_range(phase: str, space: str) -> tuple[float, float]:
    """The range of the ramp into ``phase``: the near zone's armed in ``damping_steady_armed``."""
    return _ARMED_RAMP_NEAR if phase == "near" and space == "damping_steady_armed" else _RAMP


def _speed_law(trial: optuna.trial.BaseTrial, space: str) -> dict[str, float]:
    """The free-motion speed law's parameters; none in a steady space (the paper's: no law)."""
    if space in STEADY_SPACES:
        return {
            "free_speed_gain": PAPER_PARAMETERS.free_speed_gain,
            "free_damping_floor": PAPER_PARAMETERS.free_damping_floor,
        }
    return {
        "free_speed_gain": trial.suggest_float("free_speed_gain", *_SPEED_GAIN),
        "free_damping_floor": trial.suggest_float("free_damping_floor", *_FLOOR),
    }


def _suggest_approach(trial: optuna.trial.BaseTrial, guidance: bool, masses: bool) -> ScheduleParameters:
    near_name = "near" if guidance else "near_without_guidance"
    (t_low, t_high), (r_low, r_high) = _LEVELS["free"]
    free = (
        trial.suggest_float("free_translational", t_low, t_high, log=True),
        trial.suggest_float("free_rotational", r_low, r_high, log=True),
    )
    (t_low, t_high), (r_low, r_high) = _LEVELS["near"]
    near = (
        trial.suggest_float(f"{near_name}_translational", t_low, t_high, log=True),
        trial.suggest_float(f"{near_name}_rotational", r_low, r_high, log=True),
    )
    ramps = dict(PAPER_PARAMETERS.ramp_times)
    ramps["free"] = trial.suggest_float("ramp_free", *_RAMP)
    ramps["near"] = trial.suggest_float("ramp_near", *_RAMP)
    near_field = "near_damping" if guidance else "near_damping_without_guidance"
    virtual_mass = None
    if masses:
        virtual_mass = dict.fromkeys(SCHEDULE_PHASES, PAPER_MASS)
        for phase in ("free", "near"):
            virtual_mass[phase] = (
                trial.suggest_float(f"mass_{phase}_translational", *_MASS[0], log=True),
                trial.suggest_float(f"mass_{phase}_rotational", *_MASS[1], log=True),
            )
    return replace(
        PAPER_PARAMETERS,
        free_damping=free,
        ramp_times=ramps,
        near_radius=trial.suggest_float("near_radius", *_NEAR_RADIUS),
        virtual_mass=virtual_mass,
        **{near_field: near},
    )


def _suggest_contact(trial: optuna.trial.BaseTrial, guidance: bool, armed: bool) -> ScheduleParameters:
    if guidance:
        raise ValueError("the contact law's spaces are for studies without guidance (--guidance false)")
    (t_low, t_high), (r_low, r_high) = _LEVELS["near"]
    air = (
        trial.suggest_float("near_air_translational", t_low, t_high, log=True),
        trial.suggest_float("near_air_rotational", r_low, r_high, log=True),
    )
    return replace(
        _suggest_approach(trial, guidance, masses=False),
        near_air_damping_without_guidance=air,
        near_contact_height=trial.suggest_float("near_contact_height", *_CONTACT_HEIGHT),
        near_contact_time=trial.suggest_float(
            "near_contact_time", *(_ARMED_TIME if armed else _CONTACT_TIME)
        ),
        near_contact_ramp_time=trial.suggest_float(
            "near_contact_ramp", *(_ARMED_RAMP if armed else _CONTACT_RAMP)
        ),
    )


def _suggest_paper(trial: optuna.trial.BaseTrial, guidance: bool) -> ScheduleParameters:
    free = (
        trial.suggest_float("free_translational", *_LEVELS["free"][0], log=True),
        trial.suggest_float("free_rotational", *_LEVELS["free"][1], log=True),
    )
    near = (
        trial.suggest_float("near_translational", *_LEVELS["near"][0], log=True),
        trial.suggest_float("near_rotational", *_LEVELS["near"][1], log=True),
    )
    drill = (trial.suggest_float("drill_translational", *_LEVELS["drill"][0], log=True), near[1])
    ramp = trial.suggest_float("ramp", *_RAMP)
    return ScheduleParameters(
        free_damping=free,
        near_damping=near,
        align_damping=drill,
        drill_damping=drill,
        retract_damping=drill,
        near_damping_without_guidance=drill,
        ramp_times=dict.fromkeys(SCHEDULE_PHASES, ramp),
        near_radius=trial.suggest_float("near_radius", *_NEAR_RADIUS),
    )


def paper_point(space: str, guidance: bool) -> dict[str, float]:
    """The trial parameters of ``space`` that give the paper's schedule (to enqueue it)."""
    paper = PAPER_PARAMETERS
    if space == "paper":
        return {
            "free_translational": paper.free_damping[0],
            "free_rotational": paper.free_damping[1],
            "near_translational": paper.near_damping[0],
            "near_rotational": paper.near_damping[1],
            "drill_translational": paper.drill_damping[0],
            "ramp": 1.0,
            "near_radius": paper.near_radius,
        }
    return schedule_point(paper, space, guidance)  # clipped only where holds_paper says so


def holds_paper(space: str) -> bool:
    """Whether ``space`` holds the paper's schedule: not ``damping_steady_armed``, whose ramp into
    the near zone stops at 0.3 s where the paper's takes 1 s (its :func:`paper_point` is the
    nearest schedule, not the paper's, and a study must not score it as the paper's)."""
    if space not in SPACES:
        raise ValueError(f"unknown search space {space!r}; the spaces are {', '.join(SPACES)}")
    # Table I lies within every other space's ranges (the mass and contact-law spaces hold it as
    # the paper's masses and a law whose two levels are the same, which plays as the paper's).
    return space != "damping_steady_armed"


def schedule_point(parameters: ScheduleParameters, space: str, guidance: bool) -> dict[str, float]:
    """The trial parameters of ``space`` (any but ``paper``) nearest to a schedule, each clipped
    into its range: to start a study from a schedule found before (``--enqueue``). A schedule
    without masses takes the paper's in ``full`` and ``approach_mass``; ``damping`` and
    ``approach`` drop its masses (what a study at the paper's mass makes of a schedule that also
    set them); ``approach`` and ``approach_mass`` keep only the reach and the near zone of the
    condition, the rest of their schedules being the paper's."""
    if space not in SPACES or space == "paper":
        raise ValueError(f"a schedule is a point of the damping, full or approach spaces, not of {space!r}")
    if space in APPROACH_SPACES:
        return _approach_point(parameters, space, guidance)
    point: dict[str, float] = {}
    for phase in SCHEDULE_PHASES:
        (t_range, r_range), (translational, rotational) = _LEVELS[phase], parameters.damping(phase, True)
        point[f"{phase}_translational"] = _clip(translational, t_range)
        point[f"{phase}_rotational"] = _clip(rotational, r_range)
    if not guidance:
        (t_range, r_range) = _LEVELS["near"]
        translational, rotational = parameters.near_damping_without_guidance
        point["near_without_guidance_translational"] = _clip(translational, t_range)
        point["near_without_guidance_rotational"] = _clip(rotational, r_range)
    for phase in SCHEDULE_PHASES:
        point[f"ramp_{phase}"] = _clip(parameters.ramp_times[phase], _ramp_range(phase, space))
        if space == "full":
            masses = parameters.virtual_mass[phase] if parameters.virtual_mass is not None else PAPER_MASS
            point[f"mass_{phase}_translational"] = _clip(masses[0], _MASS[0])
            point[f"mass_{phase}_rotational"] = _clip(masses[1], _MASS[1])
    point["near_radius"] = _clip(parameters.near_radius, _NEAR_RADIUS)
    if space not in STEADY_SPACES:  # a steady space drops a schedule's speed law
        point["free_speed_gain"] = _clip(parameters.free_speed_gain, _SPEED_GAIN)
        point["free_damping_floor"] = _clip(parameters.free_damping_floor, _FLOOR)
    return point


def _approach_point(parameters: ScheduleParameters, space: str, guidance: bool) -> dict[str, float]:
    near_name = "near" if guidance else "near_without_guidance"
    near = parameters.near_damping if guidance else parameters.near_damping_without_guidance
    (free_t, free_r), (near_t, near_r) = _LEVELS["free"], _LEVELS["near"]
    point = {
        "free_translational": _clip(parameters.free_damping[0], free_t),
        "free_rotational": _clip(parameters.free_damping[1], free_r),
        f"{near_name}_translational": _clip(near[0], near_t),
        f"{near_name}_rotational": _clip(near[1], near_r),
        "ramp_free": _clip(parameters.ramp_times["free"], _RAMP),
        "ramp_near": _clip(parameters.ramp_times["near"], _RAMP),
        "near_radius": _clip(parameters.near_radius, _NEAR_RADIUS),
    }
    if space == "approach_mass":
        for phase in ("free", "near"):
            masses = parameters.virtual_mass[phase] if parameters.virtual_mass is not None else PAPER_MASS
            point[f"mass_{phase}_translational"] = _clip(masses[0], _MASS[0])
            point[f"mass_{phase}_rotational"] = _clip(masses[1], _MASS[1])
    if space in CONTACT_SPACES:
        armed = space == "approach_armed"
        # A schedule without the contact law is its near level in the air too (at any height).
        law = parameters.near_contact_height > 0.0
        air = parameters.near_air_damping_without_guidance if law else near
        point["near_air_translational"] = _clip(air[0], near_t)
        point["near_air_rotational"] = _clip(air[1], near_r)
        point["near_contact_height"] = _clip(parameters.near_contact_height, _CONTACT_HEIGHT)
        point["near_contact_time"] = _clip(
            parameters.near_contact_time, _ARMED_TIME if armed else _CONTACT_TIME
        )
        ramp = parameters.near_contact_ramp_time if law else parameters.ramp_times["near"]
        point["near_contact_ramp"] = _clip(ramp, _ARMED_RAMP if armed else _CONTACT_RAMP)
    return point


def _clip(value: float, bounds: tuple[float, float]) -> float:
    return float(min(max(value, bounds[0]), bounds[1]))
