"""The evaluation's episodes: every policy on the same held-out episodes, and the run of them.

The first episode of each policy and condition keeps its trace (for the figures).
"""

from __future__ import annotations

from pathlib import Path

from agents.evaluation.episodes import held_out_episodes, make_env
from agents.evaluation.jobs import Job, PlannedEpisode, PolicySource, run_jobs


def plan_episodes(
    sources: list[PolicySource], conditions: tuple[str, ...], operators: int, trials: int, first: int
) -> list[PlannedEpisode]:
    """Every policy on the same held-out episodes, in the order of the CSV; the first episode of
    each policy and condition is the traced one."""
    episodes = held_out_episodes(operators, trials, first)
    plan = []
    for source in sources:
        for condition in conditions:
            for index, episode in enumerate(episodes):
                plan.append(
                    PlannedEpisode(
                        source,
                        condition,
                        episode.operator,
                        episode.seed - episode.operator * 100,
                        episode.seed,
                        keep_trace=index == 0,
                    )
                )
    return plan


def _warm_up() -> None:
    """Build an env and step it once here, before the workers start: on a fresh install this
    compiles the kernels (numba) once into their on-disk cache, which the workers then load,
    instead of every worker compiling them at the same time."""
    env = make_env({"guidance": True})
    env.reset(seed=0)
    env.step(env.action_space.sample() * 0.0)


def run_planned(jobs_to_run: list[Job], out: Path, jobs: int) -> list:
    """Run the jobs not done yet in ``out`` on ``jobs`` worker processes; the jobs that failed."""
    to_run = sum(not job.done(out) for job in jobs_to_run)
    if jobs > 1 and to_run:
        _warm_up()
    return run_jobs(jobs_to_run, out, jobs)
