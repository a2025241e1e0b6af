"""The paper's damping schedule as a policy: Table I with 1 s ramps, from the observation alone.

The schedule itself lives in ``drill_env.task.guidance.DampingSchedule`` (the cell's default when no
agent acts); this is its face for the Gymnasium environment, with stable-baselines3's policy
interface (and the ramp of ``agents.policies.ramp``), so that
``stable_baselines3.common.evaluation.evaluate_policy`` runs it and every schedule, hand-made,
tuned or learned, acts through the same action space.

From each observation it reads the guidance phase (one-hot), the distance to the target, whether
haptic guidance is on, and the damping applied now; it asks for the table's value for the phase,
reached by a linear ramp of ``ramp_time`` (the paper's 1 s) from the damping applied when the
table's value changed.
"""

from __future__ import annotations

import numpy as np

from agents.policies.ramp import RampedSchedule
from drill_env.checks import check_array, check_bool, check_number
from drill_env.rl.actions import action_from_damping, action_from_mass
from drill_env.rl.observation import OBSERVATION_NAMES
from drill_env.task.guidance import DampingSchedule, Phase

_INDEX = {name: i for i, name in enumerate(OBSERVATION_NAMES)}
_PHASES = [_INDEX[f"phase_{phase.name.lower()}"] for phase in Phase]


class PaperSchedule(RampedSchedule):
    """Table I of the paper as a policy (see the module docstring).

    Args:
        free_damping: (translational, rotational) far from the target [N s/m, N m s/rad].
        near_damping: within ``near_radius`` with guidance.
        drill_damping: translational while aligning, drilling and retracting (and within the near
            radius without guidance) [N s/m]; the rotational value there is ``near_damping``'s.
        ramp_time: length of the linear ramps between values [s].
        near_radius: distance of the NEAR phase [m] (the env's guidance switches phases itself;
            this is for observations whose phase is FREE but the tip is already near).
        policy_hz: how often the policy acts (the env's ``policy_hz``), for the ramps.
        control_mass: the env was made with ``control_mass=True``: also ask for the paper's virtual
            mass (50 kg, 10 kg m^2).
    """

    def __init__(
        self,
        free_damping: tuple[float, float] = (100.0, 5.0),
        near_damping: tuple[float, float] = (600.0, 20.0),
        drill_damping: float = 1000.0,
        ramp_time: float = 1.0,
        near_radius: float = 0.10,
        policy_hz: float = 10.0,
        control_mass: bool = False,
    ) -> None:
        # Checked here, by the names given, before the schedule is built from them.
        pair = "(translational, rotational)"
        free = tuple(check_array(f"free_damping {pair}", free_damping, (2,), low=0.0).tolist())
        near = tuple(check_array(f"near_damping {pair}", near_damping, (2,), low=0.0).tolist())
        drill = check_number("drill_damping", drill_damping, low=0.0)
        ramp_time = check_number("ramp_time", ramp_time, low=0.0)
        self.near_radius = check_number("near_radius", near_radius, low=0.0)
        self.dt = 1.0 / check_number("policy_hz", policy_hz, positive=True)
        self.control_mass = check_bool("control_mass", control_mass)
        self.schedule = DampingSchedule(
            free=free,
            near=near,
            drill=(drill, near[1]),
            near_without_guidance=(drill, near[1]),
            ramp_time=ramp_time,
        )

    def wanted(self, observation: np.ndarray) -> np.ndarray:
        """The table's (translational, rotational) damping for this observation's phase."""
        phase = Phase(int(np.argmax(observation[_PHASES])))
        guided = observation[_INDEX["haptic_guidance"]] > 0.5
        if phase == Phase.FREE and observation[_INDEX["distance"]] < self.near_radius:
            phase = Phase.NEAR
        return np.array(self.schedule.damping(phase, guided), dtype=float)

    def target(self, observation: np.ndarray) -> tuple[np.ndarray, float, None]:
        """The table's level for this observation, reached by the paper's ramp."""
        return self.wanted(observation), self.schedule.ramp_time, None

    def action(self, observation: np.ndarray, damping: np.ndarray, context: None) -> np.ndarray:
        action = action_from_damping(*damping)
        if self.control_mass:
            action = np.concatenate([action, _PAPER_MASS_ACTION]).astype(np.float32)
        return action


_PAPER_MASS_ACTION = action_from_mass(50.0, 10.0)
"""The action that asks for the paper's virtual mass, 50 kg and 10 kg m^2."""
