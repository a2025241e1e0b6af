"""The behaviour fingerprint: every metric, reward and observation of 5 sessions and 4 env episodes.

A refactor must leave the simulation's behaviour as it was. This module plays a fixed set of runs
(validation operators, fixed seeds) and collects, per run, every number it produced: the task's
metrics and hole records for a session; every observation, reward and reward part, and the final
metrics, for an env episode. ``tests/data/fingerprint.npz`` holds what the code produced when it
was written; ``test_fingerprint`` compares against it. The runs first recorded are the fixed-pace
person's (environment v0), and still are: the runs with the adaptive person (v1) were added beside
them, so that neither person changes unnoticed. All of them run with rigid joints (environments
v0 and v1: ``joint_elasticity=False, physical_hand_mass=False``) but one session on v2's elastic
joints, added with them. The adaptive person's two rigid runs were recorded again when that person
came to judge motion over 0.1 s (docs/human.md); the fixed-pace person's are as first recorded.

    python -m tests.fingerprint --write     # record the current code's fingerprint
    python -m tests.fingerprint             # compare, bit for bit, and print any difference

(from the repository's root, as a module: run as a script, ``tests/`` would stand first on the
path and its ``tests/agents`` package would hide the project's ``agents``).

The test allows a relative 1e-9 (floating-point results can differ in their last bits between
processors, which compiled code may use differently); the command above says whether the
fingerprint is identical to the bit on this machine.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import drill_env
from agents import load_policy
from drill_env.human import sample_operator
from drill_env.session import DrillingTask

STORED = Path(__file__).parent / "data" / "fingerprint.npz"
ROOT = Path(__file__).resolve().parents[1]

RIGID = {"joint_elasticity": False, "physical_hand_mass": False}
"""The robot of environments v0 and v1."""
SESSIONS = {
    # name: (operator seed, guidance, stability guard, task seed, operator model, robot)
    "session_WH_900001": (900_001, True, False, 1, "fixed", RIGID),
    "session_WOH_900002": (900_002, False, False, 2, "fixed", RIGID),
    "session_WH_900003_guarded": (900_003, True, True, 3, "fixed", RIGID),
    "session_WOH_900004_guarded": (900_004, False, True, 4, "fixed", RIGID),
    "session_WOH_900005_adaptive": (900_005, False, False, 5, "adaptive", RIGID),
    "session_WH_900006_elastic": (900_006, True, False, 6, "adaptive", {}),
}
EPISODES = {
    # name: (policy spec, env keywords, operator seed, reset seed)
    "episode_baseline_WH": ("baseline", {"guidance": True, "operator_model": "fixed"}, 900_011, 11),
    "episode_tuned_WOH_guarded": (
        f"tuned:{ROOT / 'results/tuned/best_schedule.json'}",
        {"guidance": False, "stability_guard": True, "operator_model": "fixed"},
        900_012,
        12,
    ),
    "episode_ppo_WH": (
        f"ppo:{ROOT / 'results/learned/best/best_model.zip'}",
        {"guidance": True, "operator_model": "fixed"},
        900_013,
        13,
    ),
    "episode_baseline_WOH_adaptive": (
        "baseline",
        {"guidance": False, "operator_model": "adaptive"},
        900_014,
        14,
    ),
}


def _numbers(prefix: str, value, out: dict[str, np.ndarray]) -> None:
    """Flatten nested dicts and lists of numbers (and strings, as bytes) into ``out``."""
    if isinstance(value, dict):
        for key in sorted(value):
            _numbers(f"{prefix}/{key}", value[key], out)
    elif isinstance(value, list | tuple) and value and isinstance(value[0], dict):
        for index, item in enumerate(value):
            _numbers(f"{prefix}/{index}", item, out)
    elif isinstance(value, str):
        out[prefix] = np.frombuffer(value.encode(), dtype=np.uint8)
    elif value is None:
        out[prefix] = np.array([np.nan])
    else:
        out[prefix] = np.asarray(value, dtype=float).ravel()


def session_fingerprint(
    operator_seed: int, guidance: bool, guard: bool, seed: int, model: str, robot: dict
) -> dict:
    task = DrillingTask(
        operator=sample_operator(operator_seed, model),
        guidance=guidance,
        seed=seed,
        stability_guard=guard,
        **robot,
    )
    result = task.run()
    out: dict[str, np.ndarray] = {}
    _numbers("metrics", result["metrics"], out)
    _numbers("holes", result["holes"], out)
    return out


def episode_fingerprint(spec: str, env_kwargs: dict, operator_seed: int, reset_seed: int) -> dict:
    policy = load_policy(spec)
    kwargs = {**(getattr(policy, "env_kwargs", None) or {}), **env_kwargs}
    env = gym.make(drill_env.ENV_ID_V1, operator=operator_seed, **kwargs)
    observation, _ = env.reset(seed=reset_seed)
    observations, rewards, parts = [observation], [], []
    state = None
    while True:
        action, state = policy.predict(observation, state, deterministic=True)
        observation, reward, terminated, truncated, info = env.step(action)
        observations.append(observation)
        rewards.append(reward)
        parts.append([info["reward_parts"][key] for key in sorted(info["reward_parts"])])
        if terminated or truncated:
            break
    env.close()
    out = {
        "observations": np.asarray(observations, dtype=float).ravel(),
        "rewards": np.asarray(rewards, dtype=float),
        "reward_parts": np.asarray(parts, dtype=float).ravel(),
    }
    _numbers("metrics", info["metrics"], out)
    _numbers("termination", info["termination"], out)
    return out


RUNS = (*SESSIONS, *EPISODES)
"""Every run's name, the first part of each of its keys."""


def run_fingerprint(name: str) -> dict[str, np.ndarray]:
    """One run's numbers, keyed ``run/quantity`` (the test checks the runs in parallel)."""
    if name in SESSIONS:
        numbers = session_fingerprint(*SESSIONS[name])
    else:
        numbers = episode_fingerprint(*EPISODES[name])
    return {f"{name}/{key}": value for key, value in numbers.items()}


def fingerprint() -> dict[str, np.ndarray]:
    """Every run's numbers, keyed ``run/quantity``."""
    return {key: value for name in RUNS for key, value in run_fingerprint(name).items()}


def differences(stored: dict[str, np.ndarray], now: dict[str, np.ndarray], rtol: float) -> list[str]:
    """What differs between two fingerprints beyond ``rtol`` (0: to the bit), one line each."""
    lines = [f"{key}: missing now" for key in sorted(set(stored) - set(now))]
    lines += [f"{key}: new" for key in sorted(set(now) - set(stored))]
    for key in sorted(set(stored) & set(now)):
        before, after = stored[key], now[key]
        if before.shape != after.shape:
            lines.append(f"{key}: shape {before.shape} -> {after.shape}")
            continue
        if before.dtype == np.uint8 or after.dtype == np.uint8:
            if not np.array_equal(before, after):
                lines.append(f"{key}: {before.tobytes()!r} -> {after.tobytes()!r}")
            continue
        same = np.isclose(after, before, rtol=rtol, atol=0.0, equal_nan=True)
        if rtol == 0.0:
            same = (after == before) | (np.isnan(after) & np.isnan(before))
        if not same.all():
            index = int(np.flatnonzero(~same)[0])
            lines.append(
                f"{key}: {int((~same).sum())} of {before.size} differ, first at {index}: "
                f"{before[index]!r} -> {after[index]!r}"
            )
    return lines


def main() -> int:
    now = fingerprint()
    if "--write" in sys.argv[1:]:
        STORED.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(STORED, **now)
        print(f"wrote {STORED}: {len(now)} arrays, {sum(v.size for v in now.values())} numbers")
        return 0
    with np.load(STORED) as stored_file:
        stored = dict(stored_file)
    lines = differences(stored, now, rtol=0.0)
    print("\n".join(lines) if lines else f"identical to the bit: {len(now)} arrays")
    return 1 if lines else 0


if __name__ == "__main__":
    raise SystemExit(main())
