"""How a trial is scored: a schedule of the family on a fixed set of training operators.

Every trial runs on the same operators with the same episode seeds (common random numbers), one
by one. Objectives:

* ``effort``: the mean ``E_tot`` [J], one objective, under constraints;
* ``pareto``: mean ``E_tot``, mean ``instability`` [N^2] and mean completion time ``t_tot`` [s],
  all minimised, under the same constraints.

Constraints (Optuna's ``trial.set_constraint``; feasible when every value is <= 0), measured
against the paper's schedule on the same operators and seeds (``PaperReference``):

* ``unfinished_holes``: holes not drilled, summed over the episodes;
* ``safety_stops``: episodes ended by a safety limit (or a diverged simulation);
* ``instability_excess``: mean instability minus the paper's;
* ``time_excess``: mean ``t_tot`` minus ``(1 + max_time_increase)`` times the paper's;
* ``speed_margin`` / ``force_margin``: the largest tip speed / interaction force of any episode
  minus the larger of ``SAFETY_MARGIN`` (80 %) of the safety limit (0.5 m/s, 150 N) and the
  paper's own largest on the same operators (``PaperReference.speed_bound``/``force_bound``).

The margins are there because the first reference study found what an optimiser finds without
them: a schedule (light virtual mass, 44 N s/m while retracting) that took a training operator
past 90 % of the speed limit (``tests/tuning/test_study.py``) and passed; on held-out operators it
stopped 7 of 40 episodes on that limit. A schedule that brings the people it was tuned on within
20 % of a limit will push some unseen ones past it; the paper's schedule stays below 65 %
(0.32 m/s, 58 N: trial 0 of ``results/tuned/trials.csv``) on the same training operators.
Since environment v1 the people choose their own pace: on v2 one of ten training operators takes
the paper's schedule itself to 0.425 m/s, 85 % of the limit (``results/tuned_damping/WH``), and a
bound at 80 % would have made the paper's schedule, and so nearly every trial, infeasible after
that one operator. A candidate may go as far as the paper goes, no further; whether that is safe
across the population is the 300-person check's to say (``agents.evaluation.safety``).

A schedule that stops on a safety limit, leaves a hole undrilled or passes a margin is infeasible
whatever its effort, so the trial ends there: the episodes not run count as all their holes
unfinished, which keeps the constraint honest and saves the time of running a crashing schedule
on every operator.
For the pruner, each episode reports the running mean of the effort *charged* for unfinished work
(40 J per hole left, the env's ``RewardWeights.unfinished_hole_effort``), so a schedule that
crashes early does not look cheap to the pruner either.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import optuna

from agents.evaluation.episodes import Episode, run_episode
from agents.optuna_backend import claim, point_drawn, recover_dead_trials
from agents.policies.tuned import TunedSchedule
from drill_env.sim.safety import SafetyLimits
from tuning.space import suggest

OBJECTIVES = {"effort": ("E_tot",), "pareto": ("E_tot", "instability", "t_tot")}
CONSTRAINTS = (
    "unfinished_holes",
    "safety_stops",
    "instability_excess",
    "time_excess",
    "speed_margin",
    "force_margin",
)
SAFETY_MARGIN = 0.8
"""Fraction of each safety limit that no training episode may pass (see the module docstring)."""
LIMITS = SafetyLimits()
"""The env's default safety limits, which every episode of a study runs under."""
UNFINISHED_HOLE_EFFORT = 40.0
"""Effort charged per unfinished hole in the pruner's reports [J] (``RewardWeights``)."""


@dataclass(frozen=True)
class PaperReference:
    """The paper's schedule on the study's operators: what a tuned one must not be worse than."""

    instability: float
    t_tot: float
    E_tot: float
    peak_tip_speed: float = 0.0
    """The largest tip speed of the paper's episodes [m/s] (0: not recorded, a study of before)."""
    peak_force: float = 0.0
    """The largest interaction force of the paper's episodes [N] (0: not recorded)."""

    @classmethod
    def from_records(cls, records: list[dict]) -> PaperReference:
        return cls(
            instability=float(np.mean([r["instability"] for r in records])),
            t_tot=float(np.mean([r["t_tot"] for r in records])),
            E_tot=float(np.mean([r["E_tot"] for r in records])),
            peak_tip_speed=float(max(r["peak_tip_speed"] for r in records)),
            peak_force=float(max(r["peak_force"] for r in records)),
        )

    @property
    def speed_bound(self) -> float:
        """The largest tip speed a feasible trial may reach on the study's operators [m/s]."""
        return max(SAFETY_MARGIN * LIMITS.max_speed, self.peak_tip_speed)

    @property
    def force_bound(self) -> float:
        """The largest interaction force a feasible trial may reach on the study's operators [N]."""
        return max(SAFETY_MARGIN * LIMITS.max_force, self.peak_force)

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def constraint_values(
    records: list[dict],
    n_episodes: int,
    holes_per_episode: int,
    paper: PaperReference,
    max_time_increase: float,
) -> dict[str, float]:
    """The constraints of a trial from its episodes so far (episodes not run count as unfinished)."""
    unfinished = sum(r["holes_total"] - r["holes_drilled"] for r in records)
    unfinished += (n_episodes - len(records)) * holes_per_episode
    return {
        "unfinished_holes": float(unfinished),
        "safety_stops": float(sum(r["stopped"] for r in records)),
        "instability_excess": float(np.mean([r["instability"] for r in records])) - paper.instability,
        "time_excess": float(np.mean([r["t_tot"] for r in records]))
        - (1.0 + max_time_increase) * paper.t_tot,
        "speed_margin": max(r["peak_tip_speed"] for r in records) - paper.speed_bound,
        "force_margin": max(r["peak_force"] for r in records) - paper.force_bound,
    }


class Objective:
    """The function Optuna calls per trial (picklable, so that worker processes can run it)."""

    def __init__(
        self,
        episodes: list[Episode],
        paper: PaperReference,
        space: str,
        guidance: bool,
        objectives: str,
        max_time_increase: float,
        holes_per_episode: int = 3,
        env_options: dict | None = None,
    ) -> None:
        self.episodes = list(episodes)
        self.env_options = dict(env_options or {})
        """Env keywords every trial's episodes take besides the schedule's (e.g. ``operator_model``)."""
        self.paper = paper
        self.space = space
        self.guidance = guidance
        self.objectives = objectives
        self.max_time_increase = max_time_increase
        self.holes_per_episode = holes_per_episode

    def __call__(self, trial: optuna.Trial) -> float | tuple[float, ...]:
        recover_dead_trials(trial.study)
        claim(trial)
        parameters = suggest(trial, self.space, self.guidance)
        trial.set_user_attr("schedule", parameters.to_dict())
        point_drawn(trial)
        policy = TunedSchedule(parameters)
        env_kwargs = {**self.env_options, "guidance": self.guidance, **policy.env_kwargs}
        single = len(OBJECTIVES[self.objectives]) == 1
        records: list[dict] = []
        for step, episode in enumerate(self.episodes):
            record = run_episode(policy, episode, env_kwargs)
            records.append(record)
            infeasible = (
                record["stopped"] > 0
                or record["holes_drilled"] < record["holes_total"]
                or record["peak_tip_speed"] > self.paper.speed_bound
                or record["peak_force"] > self.paper.force_bound
            )
            if single:
                charged = [
                    r["E_tot"] + UNFINISHED_HOLE_EFFORT * (r["holes_total"] - r["holes_drilled"])
                    for r in records
                ]
                trial.report(float(np.mean(charged)), step)
                if not infeasible and trial.should_prune():
                    trial.set_user_attr("episodes", records)
                    raise optuna.TrialPruned(f"pruned after {step + 1} of {len(self.episodes)} operators")
            if infeasible:
                trial.set_user_attr(
                    "ended_early", f"infeasible after {step + 1} of {len(self.episodes)} episodes"
                )
                break
        trial.set_user_attr("episodes", records)
        for name, value in constraint_values(
            records, len(self.episodes), self.holes_per_episode, self.paper, self.max_time_increase
        ).items():
            trial.set_constraint(name, value)
        values = tuple(float(np.mean([r[name] for r in records])) for name in OBJECTIVES[self.objectives])
        return values[0] if single else values
