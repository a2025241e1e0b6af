"""Scoring a damping policy on simulated operators, and comparing two on the same ones.

Every comparison in the project (a tuning trial against the paper's schedule, the held-out check of
a tuned or learned schedule) runs each policy on the same operators with the same episode seeds
(common random numbers), so that the difference between two policies is not drowned by the
difference between two draws of people. The paired difference is then summarised by its mean, its
95 % confidence interval (Student's t) and a paired test (Wilcoxon's signed-rank, scipy).

Operators come from disjoint parts of the population (``drill_env.human``): tuning and
learning draw from the training part below ``VALIDATION_SEED_START``, learning validates on
``[VALIDATION_SEED_START, HELD_OUT_SEED_START)``, and every reported evaluation uses the held-out
part from ``HELD_OUT_SEED_START`` on, never seen while tuning or learning.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import drill_env
from drill_env.env import CurvedSurfaceDrillingEnv
from drill_env.errors import SimulationDivergedError
from drill_env.human import HELD_OUT_SEED_START, VALIDATION_SEED_START

EPISODE_METRICS = (
    "E_tot",
    "E_F",
    "E_tau",
    "t_tot",
    "instability",
    "peak_oscillation_power",
    "peak_force",
    "peak_tip_speed",
    "holes_drilled",
    "holes_total",
    "stopped",
    "eps_phi_avg",
    "eps_theta_avg",
    "muscle_activation_proxy",
    "guard_time",
    "guard_damping_peak",
    "guard_effort",
    "return",
)
"""What :func:`run_episode` returns for an episode (besides its identity and termination)."""


@dataclass(frozen=True)
class Episode:
    """Who drills and with which noise: an operator of the population and an episode seed."""

    operator: int
    seed: int

    @property
    def held_out(self) -> bool:
        return self.operator >= HELD_OUT_SEED_START


def training_episodes(n_operators: int, seed: int = 0, episodes_per_operator: int = 1) -> list[Episode]:
    """``n_operators`` distinct operators of the training part (below the validation range),
    drawn with ``seed``, each with ``episodes_per_operator`` episode seeds."""
    rng = np.random.default_rng(seed)
    operators = rng.choice(VALIDATION_SEED_START, size=n_operators, replace=False)
    return [
        Episode(int(operator), int(operator) * 100 + trial)
        for operator in operators
        for trial in range(episodes_per_operator)
    ]


def held_out_episodes(n_operators: int, episodes_per_operator: int = 2, first: int = 0) -> list[Episode]:
    """The held-out operators ``HELD_OUT_SEED_START + first ...`` each with
    ``episodes_per_operator`` episodes (the paper: two trials of the task)."""
    return [
        Episode(HELD_OUT_SEED_START + first + i, (HELD_OUT_SEED_START + first + i) * 100 + trial)
        for i in range(n_operators)
        for trial in range(episodes_per_operator)
    ]


_ENVS: dict[tuple, CurvedSurfaceDrillingEnv] = {}


def make_env(env_kwargs: dict) -> CurvedSurfaceDrillingEnv:
    """One env per set of keywords per process, shared by every runner of episodes here: building
    the scene and compiling the kernels is the dear part, a reset is cheap."""
    key = tuple(sorted((k, repr(v)) for k, v in env_kwargs.items()))
    if key not in _ENVS:
        if len(_ENVS) >= 4:
            _ENVS.pop(next(iter(_ENVS))).close()
        _ENVS[key] = gym.make(drill_env.ENV_ID, **env_kwargs).unwrapped
    return _ENVS[key]


def run_episode(policy, episode: Episode, env_kwargs: dict | None = None) -> dict:
    """One episode of ``policy`` by ``episode``'s operator; its metrics (``EPISODE_METRICS``).

    A simulation that diverges counts as a stop: a schedule that breaks the simulation is unsafe,
    never cheap.
    """
    env = make_env({**dict(env_kwargs or {}), "operator": episode.operator})
    return play_episode(env, policy, episode)[0]


def play_episode(
    env: CurvedSurfaceDrillingEnv,
    policy,
    episode: Episode,
    on_step: Callable[[dict], None] | None = None,
) -> tuple[dict, dict]:
    """``policy`` acting deterministically in ``env`` from ``episode``'s seed to the episode's
    end, ``on_step`` called with every step's info; the episode's record and the task's metrics.
    A simulation that diverges ends the episode as a stop ("diverged")."""
    observation, _ = env.reset(seed=episode.seed)
    state, total, info = None, 0.0, {}
    start = np.ones((1,), dtype=bool)
    try:
        while True:
            action, state = policy.predict(observation, state, episode_start=start, deterministic=True)
            start = np.zeros((1,), dtype=bool)
            observation, reward, terminated, truncated, info = env.step(action)
            total += reward
            if on_step is not None:
                on_step(info)
            if terminated or truncated:
                break
        metrics = info["metrics"]
        termination = str(info["termination"])
    except SimulationDivergedError:
        metrics = env.task.metrics()
        termination = "diverged"
    return episode_record(env, episode, metrics, termination, total), metrics


def episode_record(
    env: CurvedSurfaceDrillingEnv, episode: Episode, metrics: dict, termination: str, total: float
) -> dict:
    """What an episode scored: who, how it ended, its return, every metric of
    :data:`EPISODE_METRICS` (the holes counted from the task: a diverged episode has no such
    metrics of its own)."""
    record = {
        "operator": episode.operator,
        "seed": episode.seed,
        "termination": termination,
        "holes_total": float(len(env.task.holes)),
        "holes_drilled": float(sum(hole.complete for hole in env.task.holes)),
        "stopped": float(termination not in ("done", "time_limit")),
        "return": float(total),
    }
    for name in EPISODE_METRICS:
        record.setdefault(name, float(metrics.get(name, np.nan)))
    return record


def run_episodes(
    make_policy: Callable[[], object],
    episodes: Sequence[Episode],
    env_kwargs: dict | None = None,
    jobs: int = 1,
    progress: str | None = None,
) -> list[dict]:
    """Every episode of ``episodes`` with a policy from ``make_policy`` (a picklable callable, for
    worker processes), in order; ``jobs`` processes; a progress bar when ``progress`` names it."""
    from tqdm import tqdm

    if jobs <= 1:
        policy = make_policy()
        iterator = tqdm(episodes, desc=progress, leave=False) if progress else episodes
        return [run_episode(policy, episode, env_kwargs) for episode in iterator]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # Spawned, not forked: the parent may already hold a learned policy's torch, whose thread
    # pool a forked child inherits locked, and waits on forever. Each worker builds its policy
    # once, as the single-process path does, with one torch thread (one core per worker).
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        max_workers=jobs, mp_context=context, initializer=_worker_start, initargs=(make_policy,)
    ) as pool:
        futures = [pool.submit(_run_one, episode, env_kwargs) for episode in episodes]
        iterator = tqdm(futures, desc=progress, leave=False) if progress else futures
        return [future.result() for future in iterator]


_worker_policy: object | None = None


def one_thread_per_worker() -> None:
    """Each worker process is one core's: a learned policy's torch (imported later, with its
    policy) must not spread its threads over the others."""
    import os

    for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")


def _worker_start(make_policy: Callable[[], object]) -> None:
    one_thread_per_worker()
    global _worker_policy
    _worker_policy = make_policy()


def _run_one(episode: Episode, env_kwargs: dict | None) -> dict:
    return run_episode(_worker_policy, episode, env_kwargs)


def paired_difference(treatment: Sequence[float], control: Sequence[float]) -> dict[str, float]:
    """Mean of each, the mean paired difference (treatment - control) with its 95 % CI, the
    percent change of the means, and Wilcoxon's signed-rank p value (two-sided)."""
    from scipy import stats

    a = np.asarray(treatment, dtype=float)
    b = np.asarray(control, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"paired samples must be 1-D and of equal length, got {a.shape} and {b.shape}")
    difference = a - b
    n = difference.size
    mean = float(np.mean(difference))
    if n > 1:
        half = float(stats.t.ppf(0.975, n - 1) * np.std(difference, ddof=1) / math.sqrt(n))
    else:
        half = math.inf
    p_value = math.nan
    if n > 1 and np.any(difference != 0.0):
        p_value = float(stats.wilcoxon(a, b).pvalue)
    control_mean = float(np.mean(b))
    return {
        "treatment": float(np.mean(a)),
        "control": control_mean,
        "difference": mean,
        "ci_low": mean - half,
        "ci_high": mean + half,
        "percent": 100.0 * mean / control_mean if control_mean != 0.0 else math.nan,
        "p_wilcoxon": p_value,
        "n": float(n),
    }
