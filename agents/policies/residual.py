"""The residual action: the policy scales a known schedule (the paper's, or a tuned one) instead of
replacing it.

A policy that sets the damping outright starts from a random schedule: early in training it
drills at a few hundred N s/m, under the stability boundary of the sheet (~780 N s/m,
docs/stability.md), and most of its first episodes end in an oscillation stop. The residual
policy starts from the paper's schedule (action 0 is exactly ``PaperSchedule``) and can move each
value only within a bounded factor, so that what it learns is a correction of a schedule known to
drill every hole, and its worst case stays near it.

The base may instead be a tuned schedule (``agents.train --residual-base FILE``): action 0 is then
exactly that schedule, passed by the population's safety check, and the learner has to find what
it does not already do. A learned policy compared with the tuned schedule then starts level with
it rather than from the paper's, and any saving it reports is its own.

With a residual action ``r`` in [-1, 1] per entry the env is asked for

    damping = schedule's damping * damping_factor ** r      (translational, rotational)
    mass    = schedule's virtual mass * mass_factor ** r    (with ``control_mass``)

so that ``r = -1`` divides by the factor, ``r = 1`` multiplies by it, and each decade of the
factor gets the same share of the action, as in the env's own log-uniform damping map. The env
clips what it is asked for to its bounds and lets a mass rise only as fast as passivity allows.

The schedule's virtual mass is the paper's 50 kg and 10 kg m^2 unless the base sets masses of its
own (a tuned schedule of the mass extension, ``results/tuned_mass/schedule.json``); such a base
needs ``control_mass``, since a policy that could not set the mass would drill at the paper's and
be compared with a schedule it does not play.

In the spec's ``floor_phases`` the factor may raise the base but not lower it (``r`` is clipped to
[0, 1] there). The base is what the population's safety check passed, so a floor keeps the policy
at or above it in phases where lowering it saves nothing; a learned policy's saving lies in the
free motion, the approach and the retraction. How far that reaches is in docs/learning.md: the
learned policy's stop at a lock was set by how the person arrived there, and a floor on the
alignment and the cut did not remove it. Above the spec's ``speed_shield`` (a tip speed) the same
clip holds in every phase: the person who moves fast under a lowered damping is the one who
arrives at the lock or the sheet faster than any the base was checked on.

The schedule follows its own ramps: it is shown the damping it asked for itself, not the scaled
damping the env applied, so that a factor is not compounded into the next ramp's start.

:class:`ResidualSchedule` is the mapping for one episode, :class:`ResidualAction` the Gymnasium
wrapper that trains through it, and :class:`ResidualPolicy` the loaded model that acts through it
(``agents.load_policy``), both from the same :class:`ResidualSpec` saved with the model.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from agents.policies.paper import PaperSchedule
from agents.policies.tuned import ScheduleParameters, TunedSchedule, load_schedules
from drill_env.checks import check_bool, check_number
from drill_env.errors import BadValueError
from drill_env.rl.actions import (
    DAMPING_ACTIONS,
    MASS_ACTIONS,
    action_from_damping,
    action_from_mass,
    damping_from_action,
    mass_from_action,
)
from drill_env.rl.observation import OBSERVATION_NAMES
from drill_env.task.guidance import PHASE_NAMES

PAPER_VIRTUAL_MASS = (50.0, 10.0)
"""The paper's virtual mass (translational [kg], rotational [kg m^2]), the base of a mass residual."""

_PHASE_ENTRY = {name: OBSERVATION_NAMES.index(f"phase_{name}") for name in PHASE_NAMES}
"""Where each guidance phase's one-hot entry sits in the observation."""

_TIP_VELOCITY = slice(OBSERVATION_NAMES.index("tip_vx"), OBSERVATION_NAMES.index("tip_vz") + 1)
"""The tip's linear velocity in the observation (world axes)."""

_APPLIED_DAMPING = [OBSERVATION_NAMES.index("log_damping"), OBSERVATION_NAMES.index("log_rotational_damping")]


@dataclass(frozen=True)
class ResidualSpec:
    """How a residual policy's action maps to the env's (see the module docstring).

    Args:
        damping_factor: the policy's factor on the schedule's damping lies in [1/f, f]. The default
            2 lets the free-motion damping fall to 50 N s/m and keeps the drilling damping at
            500 N s/m or more, where a stop is rare and costly enough to be learnt quickly.
        mass_factor: the same for the virtual mass (``control_mass``); 5 spans the env's whole
            translational range from the paper's 50 kg (10 kg to the 100 kg bound). On a base
            with masses of its own a small factor keeps the policy near masses the population's
            safety check has passed.
        policy_hz: the env's ``policy_hz``, for the schedule's ramps.
        control_mass: the env's ``control_mass``: the action also scales the virtual mass.
        base: the schedule the factors scale: None for the paper's, or a tuned schedule's points
            (:func:`residual_base`, from a tuned schedule file), with masses only if
            ``control_mass``. It is kept in the spec, so that a
            saved model carries the schedule it corrects and does not depend on the file.
        floor_phases: guidance phases (``PHASE_NAMES``) in which the factors are at least 1, so
            that the damping and the mass never fall below the base's there.
        speed_shield: a tip speed [m/s] above which the factors are at least 1 whatever the
            phase (0: no shield). The person answers the controller: lower damping, a faster
            person, who then meets the lock or the sheet at a speed the base's safety check never
            saw. Above the shield's speed the policy may only add damping.
        hold_phases: guidance phases in which the factors are 1, whatever the policy asks: the
            base schedule there as the population's safety check passed it. The learned
            policies' stops came at the lock and the alignment with the damping moved either way,
            which a floor does not cover; holding those phases moved the stops rather than ending
            them (docs/learning.md, after block 7).
    """

    damping_factor: float = 2.0
    mass_factor: float = 5.0
    policy_hz: float = 10.0
    control_mass: bool = False
    base: dict | None = None
    floor_phases: tuple[str, ...] = ()
    speed_shield: float = 0.0
    hold_phases: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name, kind in (("floor_phases", "floor"), ("hold_phases", "hold")):
            phases = getattr(self, name)
            if isinstance(phases, str) or not all(isinstance(p, str) for p in phases):
                raise BadValueError(f"{name} must be a list of phase names, got {phases!r}")
            unknown = [p for p in phases if p not in PHASE_NAMES]
            if unknown:
                raise BadValueError(
                    f"unknown {kind} phase(s) {unknown}; the phases are {', '.join(PHASE_NAMES)}"
                )
            object.__setattr__(self, name, tuple(phases))
        check_number("damping_factor", self.damping_factor, low=1.0)
        check_number("speed_shield (m/s, 0 for none)", self.speed_shield, low=0.0)
        check_number("mass_factor", self.mass_factor, low=1.0)
        check_number("policy_hz", self.policy_hz, positive=True)
        check_bool("control_mass", self.control_mass)
        if self.base is not None:
            self.base_schedule()  # a malformed base names itself here, not in a worker

    def base_schedule(self) -> PaperSchedule | TunedSchedule:
        """A fresh policy of the schedule the factors scale."""
        if self.base is None:
            return PaperSchedule(policy_hz=self.policy_hz, control_mass=False)
        if not isinstance(self.base, dict) or set(self.base) != set(_BASE_KEYS):
            keys = ", ".join(_BASE_KEYS)
            raise BadValueError(f"a residual base must be a dict of {keys}, got {self.base!r}")
        without = self.base["parameters_without_guidance"]
        parameters = ScheduleParameters.from_dict(self.base["parameters"])
        without = None if without is None else ScheduleParameters.from_dict(without)
        sets_masses = parameters.control_mass or (without is not None and without.control_mass)
        if sets_masses and not self.control_mass:
            raise BadValueError(
                f"the residual base {self.base['source']!r} sets virtual masses; a residual on it "
                "needs the env's control_mass=True, or a policy would drill at the paper's mass"
            )
        return TunedSchedule(parameters, policy_hz=self.policy_hz, without_guidance=without)

    def to_dict(self) -> dict:
        return {
            **asdict(self),
            "floor_phases": list(self.floor_phases),
            "hold_phases": list(self.hold_phases),
        }

    @classmethod
    def from_dict(cls, values: dict) -> ResidualSpec:
        return cls(**values)


_BASE_KEYS = ("parameters", "parameters_without_guidance", "source")


def residual_base(path: Path | str) -> dict:
    """A tuned schedule file (``agents.policies.tuned``) as a :class:`ResidualSpec` base: its
    points as plain data (lists, not tuples, so that YAML and JSON keep them) and the file's name."""
    parameters, without = load_schedules(path)
    points = {
        "parameters": parameters.to_dict(),
        "parameters_without_guidance": None if without is None else without.to_dict(),
    }
    return {**json.loads(json.dumps(points)), "source": str(path)}


class ResidualSchedule:
    """The base schedule (the paper's, or the spec's ``base``) for one episode with the policy's
    factors on it: residual in, env action out. Call :meth:`reset` at every episode start."""

    def __init__(self, spec: ResidualSpec) -> None:
        self.spec = spec
        self.schedule = spec.base_schedule()
        self._floor_entries = [_PHASE_ENTRY[name] for name in spec.floor_phases]
        self._hold_entries = [_PHASE_ENTRY[name] for name in spec.hold_phases]
        self.reset()

    def reset(self) -> None:
        self._state: np.ndarray | None = None
        self._own_log_damping: np.ndarray | None = None

    def env_action(self, observation: np.ndarray, residual: np.ndarray) -> np.ndarray:
        """The env's action for this observation and residual action (clipped to [-1, 1], and to
        [0, 1] in the spec's ``floor_phases`` and above its ``speed_shield``, 0 in its
        ``hold_phases``)."""
        seen = np.array(observation, dtype=float)
        floored = any(seen[entry] > 0.5 for entry in self._floor_entries)
        shield = self.spec.speed_shield
        if shield > 0.0 and not floored:
            floored = math.sqrt(sum(v * v for v in seen[_TIP_VELOCITY].tolist())) > shield
        residual = np.clip(np.asarray(residual, dtype=float), 0.0 if floored else -1.0, 1.0)
        if any(seen[entry] > 0.5 for entry in self._hold_entries):
            residual = np.zeros_like(residual)
        if self._own_log_damping is not None:
            seen[_APPLIED_DAMPING] = self._own_log_damping
        base_action, self._state = self.schedule.predict(seen, self._state)
        base = np.array(damping_from_action(base_action), dtype=float)
        self._own_log_damping = np.log10(base)
        damping = base * self.spec.damping_factor ** residual[DAMPING_ACTIONS]
        action = action_from_damping(*damping)
        if self.spec.control_mass:
            # The base's own masses when it sets them (its action has a mass part), else the paper's.
            base_mass = (
                mass_from_action(base_action[MASS_ACTIONS])[[0, 3]]
                if len(base_action) > MASS_ACTIONS.start
                else np.array(PAPER_VIRTUAL_MASS)
            )
            mass = base_mass * self.spec.mass_factor ** residual[MASS_ACTIONS]
            action = np.concatenate([action, action_from_mass(*mass)])
        return action.astype(np.float32)


class ResidualAction(gym.Wrapper):
    """The env seen through a residual action: the agent's action is the factor's exponent in
    [-1, 1] per entry (same shape as the env's action), the env gets the scaled schedule."""

    def __init__(self, env: gym.Env, spec: ResidualSpec) -> None:
        super().__init__(env)
        expected = 4 if spec.control_mass else 2
        if env.action_space.shape != (expected,):
            raise ValueError(
                f"the residual spec (control_mass={spec.control_mass}) needs an env action of shape "
                f"({expected},), the env has {env.action_space.shape}"
            )
        self.residual = ResidualSchedule(spec)
        self._observation: np.ndarray | None = None

    def reset(self, **kwargs) -> tuple[np.ndarray, dict]:
        observation, info = self.env.reset(**kwargs)
        self.residual.reset()
        self._observation = observation
        return observation, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        env_action = self.residual.env_action(self._observation, action)
        observation, reward, terminated, truncated, info = self.env.step(env_action)
        self._observation = observation
        return observation, reward, terminated, truncated, info


class ResidualPolicy:
    """A loaded residual model (``agents.load_policy``): stable-baselines3's ``predict``, returning
    the env's action. ``state`` holds one :class:`ResidualSchedule` per row of the batch; pass back
    what the last call returned, and ``episode_start`` at each new episode."""

    def __init__(self, policy, spec: ResidualSpec) -> None:
        self.policy = policy
        self.spec = spec

    def predict(
        self,
        observation: np.ndarray,
        state: list[ResidualSchedule] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, list[ResidualSchedule]]:
        observation = np.asarray(observation, dtype=np.float32)
        batch = observation.reshape(-1, observation.shape[-1])
        if not isinstance(state, list) or len(state) != batch.shape[0]:
            state = [ResidualSchedule(self.spec) for _ in range(batch.shape[0])]
        if episode_start is not None:
            for schedule, start in zip(state, np.asarray(episode_start, dtype=bool).reshape(-1), strict=True):
                if start:
                    schedule.reset()
        residual, _ = self.policy.predict(batch, deterministic=deterministic)
        actions = np.stack(
            [schedule.env_action(row, r) for schedule, row, r in zip(state, batch, residual, strict=True)]
        )
        return (actions if observation.ndim > 1 else actions[0]), state
