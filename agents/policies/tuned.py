"""A family of damping schedules that holds the paper's Table I as one point.

The paper fixes the admittance damping by guidance phase (free motion, near the target, aligned and
drilling), with 1 s linear ramps between the values. This family keeps that structure and frees
every number an optimiser could sensibly move:

* translational and rotational damping for each phase (free, near, align, drill, retract as its
  own phase, and the near zone without guidance);
* the length of the ramp into each phase;
* the near radius at which the near damping starts (the policy's own, read from the observed
  distance; the guidance still locks at its own 5 cm);
* the virtual mass for each phase (optional; needs the env's ``control_mass=True``, and the env
  lets a mass rise only as fast as passivity allows, ``dm/dt <= 2 b``);
* one continuous law beyond the paper: in free motion the translational damping falls with the
  operator's speed, ``b = max(floor, b_free - speed_gain * |v|)``, bounded below. Variable
  admittance of this kind (Duchaine and Gosselin, WHC 2007; Lecours, Mayer-St-Onge and Gosselin,
  ICRA 2012) lowers the resistance when the operator clearly wants to move and keeps it when they
  slow down to place the tool: a fast movement costs less, a fine one stays damped;
* the near zone without guidance split by the tip's height above the target (the contact law):
  an air level while the person aligns the bit by hand above the sheet, and a contact level once
  the tip is within a height plus what it covers in a contact time at its speed, so that the
  sheet is met at the contact level however fast the bit comes (0 height: the paper's one level).

A :class:`ScheduleParameters` is a point of the family; :class:`TunedSchedule` is the policy that
plays it, with ``PaperSchedule``'s (stable-baselines3's) ``predict`` interface, from the observation
alone. A schedule may have its own point for each condition: one tuned with haptic guidance, one
without (``without_guidance``), chosen by the observation's ``haptic_guidance``; studies tune one
condition each, ``python -m tuning.combine`` joins them in one file. Saved and loaded as JSON
(``save_schedule`` / ``load_schedules``), and by ``agents.load_policy("tuned:PATH")``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from agents.policies.ramp import RampedSchedule
from drill_env.checks import check_array, check_number
from drill_env.errors import BadValueError
from drill_env.rl.actions import (
    ROTATIONAL_MASS_BOUNDS,
    TRANSLATIONAL_MASS_BOUNDS,
    action_from_damping,
    action_from_mass,
)
from drill_env.rl.observation import OBSERVATION_NAMES
from drill_env.task.guidance import GuidanceConfig, Phase

SCHEDULE_PHASES = ("free", "near", "align", "drill", "retract")
"""The phases with their own damping, ramp and mass. DONE (all holes drilled) uses ``free``."""

FILE_KIND = "drill_env damping schedule"
FILE_VERSION = 2
"""Version 2 may hold a second point for the condition without guidance; version 1 files (one
point for both conditions) are read as before."""
READABLE_VERSIONS = (1, 2)

_INDEX = {name: i for i, name in enumerate(OBSERVATION_NAMES)}
_PHASES = [_INDEX[f"phase_{phase.name.lower()}"] for phase in Phase]
_VELOCITY = [_INDEX[name] for name in ("tip_vx", "tip_vy", "tip_vz")]
_HEIGHT = _INDEX["tip_z"]

_PAPER_DRILL = (1000.0, 20.0)
PAPER_MASS = (50.0, 10.0)
"""The paper's virtual mass (kg, kg m^2), which a schedule without masses leaves."""
GUIDANCE_NEAR_RADIUS = GuidanceConfig().near_radius


@dataclass(frozen=True)
class ScheduleParameters:
    """One damping schedule; the defaults are the paper's Table I (``PaperSchedule``).

    Dampings are (translational [N s/m], rotational [N m s/rad]); masses (translational [kg],
    rotational [kg m^2]).
    """

    free_damping: tuple[float, float] = (100.0, 5.0)
    near_damping: tuple[float, float] = (600.0, 20.0)
    align_damping: tuple[float, float] = _PAPER_DRILL
    drill_damping: tuple[float, float] = _PAPER_DRILL
    retract_damping: tuple[float, float] = _PAPER_DRILL
    near_damping_without_guidance: tuple[float, float] = _PAPER_DRILL
    """Within the near radius without guidance (the paper goes to its high value there); with
    ``near_contact_height`` set, the contact level: only within the contact law's reach of the
    target (that height plus ``near_contact_time`` of travel)."""
    near_air_damping_without_guidance: tuple[float, float] = _PAPER_DRILL
    """Without guidance, the near zone's level while the tip is more than ``near_contact_height``
    above the target: the person aligns the bit by hand there, in the air."""
    near_contact_height: float = 0.0
    """Height above the target [m] below which the near zone without guidance takes its contact
    level ``near_damping_without_guidance``; 0 keeps that level throughout the zone (the paper)."""
    near_contact_time: float = 0.0
    """With ``near_contact_height``: the contact level also applies while the tip, at its speed,
    would come within that height in this time [s], so that a fast approach meets the sheet at it."""
    near_contact_ramp_time: float = 0.0
    """Length of the ramp up to the contact level as the tip comes within ``near_contact_height``
    [s]: the sheet's contact needs its damping before the bit meets it."""
    ramp_times: dict[str, float] = field(default_factory=lambda: dict.fromkeys(SCHEDULE_PHASES, 1.0))
    """Length of the linear ramp into each phase's damping [s] (the paper: 1 s everywhere)."""
    near_radius: float = 0.10
    """Distance to the target within which the near damping applies [m]."""
    virtual_mass: dict[str, tuple[float, float]] | None = None
    """Virtual mass per phase, or None to leave the env's (the paper's 50 kg, 10 kg m^2)."""
    free_speed_gain: float = 0.0
    """How fast the free translational damping falls with the tip's speed [N s^2/m^2]."""
    free_damping_floor: float = 30.0
    """The speed law's lower bound [N s/m]: the env's smallest translational damping."""

    def __post_init__(self) -> None:
        for name in (
            "free_damping",
            "near_damping",
            "align_damping",
            "drill_damping",
            "retract_damping",
            "near_damping_without_guidance",
            "near_air_damping_without_guidance",
        ):
            value = check_array(f"{name} (translational, rotational)", getattr(self, name), (2,), low=0.0)
            object.__setattr__(self, name, (float(value[0]), float(value[1])))
        ramps = self.ramp_times
        if not isinstance(ramps, dict) or set(ramps) != set(SCHEDULE_PHASES):
            raise BadValueError(
                f"ramp_times must map each of {', '.join(SCHEDULE_PHASES)} to seconds, got {ramps!r}"
            )
        object.__setattr__(
            self,
            "ramp_times",
            {
                phase: check_number(f"ramp_times[{phase!r}]", ramps[phase], low=0.0)
                for phase in SCHEDULE_PHASES
            },
        )
        check_number("near_radius", self.near_radius, low=0.0)
        check_number("near_contact_height", self.near_contact_height, low=0.0)
        check_number("near_contact_time", self.near_contact_time, low=0.0)
        check_number("near_contact_ramp_time", self.near_contact_ramp_time, low=0.0)
        check_number("free_speed_gain", self.free_speed_gain, low=0.0)
        check_number("free_damping_floor", self.free_damping_floor, low=0.0)
        if self.virtual_mass is not None:
            masses = self.virtual_mass
            if not isinstance(masses, dict) or set(masses) != set(SCHEDULE_PHASES):
                raise BadValueError(
                    f"virtual_mass must be None or map each of {', '.join(SCHEDULE_PHASES)} to "
                    f"(kg, kg m^2), got {masses!r}"
                )
            checked = {}
            for phase in SCHEDULE_PHASES:
                pair = check_array(f"virtual_mass[{phase!r}] (kg, kg m^2)", masses[phase], (2,))
                for value, (low, high), unit in zip(
                    pair, (TRANSLATIONAL_MASS_BOUNDS, ROTATIONAL_MASS_BOUNDS), ("kg", "kg m^2"), strict=True
                ):
                    if not low <= value <= high:
                        raise BadValueError(
                            f"virtual_mass[{phase!r}] must be within the env's bounds [{low}, {high}] "
                            f"{unit}, got {value}"
                        )
                checked[phase] = (float(pair[0]), float(pair[1]))
            object.__setattr__(self, "virtual_mass", checked)

    @property
    def control_mass(self) -> bool:
        """Whether the env must be made with ``control_mass=True`` to play this schedule."""
        return self.virtual_mass is not None

    def damping(self, phase: str, haptic_guidance: bool) -> tuple[float, float]:
        """The level for a schedule phase (before ramps and the speed law)."""
        if phase == "near" and not haptic_guidance:
            return self.near_damping_without_guidance
        return getattr(self, f"{phase}_damping")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict) -> ScheduleParameters:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise BadValueError(
                f"unknown schedule parameter(s) {', '.join(map(repr, unknown))}; "
                f"known: {', '.join(sorted(known))}"
            )
        values = dict(values)
        for name in (f.name for f in fields(cls)):
            if name.endswith(("_damping", "_damping_without_guidance")):
                if name in values:
                    values[name] = tuple(values[name])
        if values.get("virtual_mass") is not None:
            values["virtual_mass"] = {k: tuple(v) for k, v in values["virtual_mass"].items()}
        return cls(**values)


PAPER_PARAMETERS = ScheduleParameters()
"""The paper's schedule as a point of the family."""


def schedule_phase(observation: np.ndarray, near_radius: float) -> str:
    """The schedule's phase for an observation: the guidance phase, except that free and near are
    decided by the schedule's own near radius (DONE counts as free motion).

    The guidance switches to NEAR at its own 10 cm; a schedule with a larger radius goes to its
    near damping earlier (as ``PaperSchedule`` does for a FREE observation already near), one
    with a smaller radius stays at its free damping until the tip is that close.
    """
    phase = Phase(int(np.argmax(observation[_PHASES])))
    if phase in (Phase.ALIGN, Phase.DRILL, Phase.RETRACT):
        return phase.name.lower()
    if phase == Phase.DONE:
        return "free"
    close = observation[_INDEX["distance"]] < near_radius
    if phase == Phase.NEAR and near_radius >= GUIDANCE_NEAR_RADIUS:
        return "near"
    return "near" if close else "free"


class TunedSchedule(RampedSchedule):
    """A point of the family as a policy (see the module docstring).

    Args:
        parameters: the schedule (default: the paper's); with ``without_guidance``, the schedule
            with haptic guidance only.
        policy_hz: how often the policy acts (the env's ``policy_hz``), for the ramps.
        without_guidance: the schedule without guidance (default: ``parameters`` in both).
    """

    def __init__(
        self,
        parameters: ScheduleParameters | None = None,
        policy_hz: float = 10.0,
        without_guidance: ScheduleParameters | None = None,
    ) -> None:
        self.parameters = parameters if parameters is not None else PAPER_PARAMETERS
        self.without_guidance = without_guidance
        for name, value in (("parameters", self.parameters), ("without_guidance", without_guidance)):
            if value is not None and not isinstance(value, ScheduleParameters):
                raise BadValueError(f"{name} must be a ScheduleParameters, got {type(value).__name__}")
        self.dt = 1.0 / check_number("policy_hz", policy_hz, positive=True)
        self._control_mass = self.parameters.control_mass or bool(
            without_guidance and without_guidance.control_mass
        )

    def __repr__(self) -> str:
        if self.without_guidance is None:
            return f"TunedSchedule({self.parameters!r})"
        return f"TunedSchedule({self.parameters!r}, without_guidance={self.without_guidance!r})"

    @property
    def env_kwargs(self) -> dict:
        """The env keywords this schedule needs (``control_mass`` when it sets masses)."""
        return {"control_mass": True} if self._control_mass else {}

    def parameters_for(self, observation: np.ndarray) -> tuple[ScheduleParameters, bool]:
        """The point of the observation's condition, and whether the observation is guided."""
        guided = bool(observation[_INDEX["haptic_guidance"]] > 0.5)
        if guided or self.without_guidance is None:
            return self.parameters, guided
        return self.without_guidance, guided

    def wanted(self, observation: np.ndarray) -> tuple[str, np.ndarray, float]:
        """The schedule's phase, its level for this observation and the ramp into that level."""
        parameters, guided = self.parameters_for(observation)
        phase = schedule_phase(observation, parameters.near_radius)
        level, ramp = parameters.damping(phase, guided), parameters.ramp_times[phase]
        if phase == "near" and not guided and parameters.near_contact_height > 0.0:
            speed = math.sqrt(sum(float(observation[i]) ** 2 for i in _VELOCITY))
            reach = parameters.near_contact_height + speed * parameters.near_contact_time
            if observation[_HEIGHT] > reach:
                level = parameters.near_air_damping_without_guidance
            else:
                ramp = parameters.near_contact_ramp_time
        return phase, np.array(level, dtype=float), ramp

    def target(self, observation: np.ndarray) -> tuple[np.ndarray, float, str]:
        """The level of the observation's schedule phase, and the ramp into it."""
        phase, wanted, ramp = self.wanted(observation)
        return wanted, ramp, phase

    def action(self, observation: np.ndarray, damping: np.ndarray, context: str) -> np.ndarray:
        parameters = self.parameters_for(observation)[0]
        if context == "free" and parameters.free_speed_gain > 0.0:
            speed = float(np.linalg.norm(observation[_VELOCITY]))
            floor = min(parameters.free_damping_floor, damping[0])
            damping[0] = max(floor, damping[0] - parameters.free_speed_gain * speed)
        action = action_from_damping(*damping)
        if self._control_mass:
            # A condition without masses of its own keeps the paper's, as the env would.
            masses = parameters.virtual_mass[context] if parameters.virtual_mass is not None else PAPER_MASS
            action = np.concatenate([action, action_from_mass(*masses)])
        return action.astype(np.float32)


def save_schedule(
    path: Path | str,
    parameters: ScheduleParameters,
    without_guidance: ScheduleParameters | None = None,
    **source: object,
) -> Path:
    """Write a schedule as JSON (one point, or one per condition), with ``source`` (study, trial,
    scores) kept beside it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    control_mass = parameters.control_mass or bool(without_guidance and without_guidance.control_mass)
    document = {
        "kind": FILE_KIND,
        "version": FILE_VERSION,
        "env_kwargs": {"control_mass": control_mass},
        "parameters": parameters.to_dict(),
    }
    if without_guidance is not None:
        document["parameters_without_guidance"] = without_guidance.to_dict()
    document["source"] = _plain(source)
    path.write_text(json.dumps(document, indent=2, sort_keys=False) + "\n")
    return path


def load_schedule(path: Path | str) -> ScheduleParameters:
    """The point of a schedule file for guided drilling (the file's only point, or its first)."""
    return load_schedules(path)[0]


def load_schedules(path: Path | str) -> tuple[ScheduleParameters, ScheduleParameters | None]:
    """Read a schedule written by :func:`save_schedule`: its point (with guidance, or for both)
    and its point without guidance (None when the file has one point); a missing or malformed
    file names itself."""
    path = Path(path)
    if not path.is_file():
        raise BadValueError(f"schedule file {path} does not exist or is not a file")
    try:
        document = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise BadValueError(f"schedule file {path} is not valid JSON: {error}") from error
    if not isinstance(document, dict) or document.get("kind") != FILE_KIND:
        raise BadValueError(f"schedule file {path} is not a {FILE_KIND!r} file (no matching 'kind')")
    if document.get("version") not in READABLE_VERSIONS:
        raise BadValueError(
            f"schedule file {path} has version {document.get('version')!r}; this code reads "
            f"{', '.join(map(str, READABLE_VERSIONS))}"
        )
    try:
        without = document.get("parameters_without_guidance")
        return (
            ScheduleParameters.from_dict(document["parameters"]),
            None if without is None else ScheduleParameters.from_dict(without),
        )
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        raise BadValueError(f"schedule file {path} holds a malformed schedule: {error}") from error


def _plain(value: object) -> object:
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return value
