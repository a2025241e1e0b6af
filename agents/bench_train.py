"""How fast the learners train here: training steps per second for PPO and SAC with one and two
envs, in one process (``DummyVecEnv``), in worker processes (``SubprocVecEnv``), and one in this
process with one in a worker (``OverlappedVecEnv``, the default for two envs).

    python -m agents.bench_train [--algos ppo sac] [--ppo-steps 4096] [--sac-steps 2048] [--out FILE]

Each row is ``model.learn`` over its steps with the default hyperparameters
(``agents/hyperparams/<algo>.yml``; SAC's learning starts after 256 steps so that its gradient
steps are in the figure), in the reference run's env (residual action on the paper's schedule,
``control_mass=True``: whole episodes, as a learner near the schedule has them; random actions
would end most episodes in a stop and time resets instead), the envs made and reset before the
clock starts. The "env only" rows step the same vector envs with the zero residual (the paper's
schedule): the ceiling the learner's own work comes off. The time is wall time, so a busy machine
reads slow: run it alone.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from agents.policies.residual import ResidualSpec
from agents.training.config import algorithm_kwargs, algorithms, load_hyperparams, normalize_kwargs
from agents.training.envs import make_vec_env, training_env_kwargs

CONFIGS = (
    ("DummyVecEnv", 1),
    ("DummyVecEnv", 2),
    ("SubprocVecEnv", 1),
    ("SubprocVecEnv", 2),
    ("OverlappedVecEnv", 2),
)


def make_envs(vec_env: str, n_envs: int, normalize: dict | None) -> VecEnv:
    from stable_baselines3.common.vec_env import VecNormalize

    kwargs = training_env_kwargs({"control_mass": True})
    envs = make_vec_env(kwargs, ResidualSpec(control_mass=True), n_envs, vec_env, None, "bench")
    envs.seed(0)
    return VecNormalize(envs, **normalize) if normalize is not None else envs


def env_only(vec_env: str, n_envs: int, steps: int) -> float:
    """Steps per second of the vector env alone, the zero residual (the paper's schedule)."""
    envs = make_envs(vec_env, n_envs, None)
    envs.reset()
    zero = np.zeros((n_envs, *envs.action_space.shape), dtype=np.float32)
    started = time.perf_counter()
    for _ in range(steps // n_envs):
        envs.step(zero)
    elapsed = time.perf_counter() - started
    envs.close()
    return steps / elapsed


def learner(algo: str, vec_env: str, n_envs: int, steps: int) -> float:
    """Training steps per second of ``algo`` with the project's defaults."""

    hyperparams = load_hyperparams(algo, None)
    if algo == "sac":
        hyperparams["learning_starts"] = 256
    envs = make_envs(vec_env, n_envs, normalize_kwargs(hyperparams))
    model = algorithms()[algo](
        hyperparams.get("policy", "MlpPolicy"), envs, seed=0, device="cpu", verbose=0,
        **algorithm_kwargs(hyperparams),
    )  # fmt: skip
    envs.reset()
    started = time.perf_counter()
    model.learn(steps)
    elapsed = time.perf_counter() - started
    envs.close()
    return model.num_timesteps / elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m agents.bench_train", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--algos", nargs="+", default=["ppo", "sac"], choices=("ppo", "sac"))
    parser.add_argument(
        "--ppo-steps", type=int, default=4096, help="PPO steps per row (4 rollouts of one env)"
    )
    parser.add_argument("--sac-steps", type=int, default=2048, help="SAC steps per row")
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--out", type=Path, default=None, help="also write the table here (markdown)")
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(args.torch_threads)
    rows = ["| learner | vector env | envs | steps | steps/s |", "|---|---|---|---|---|"]
    print("\n".join(rows), flush=True)
    for name, steps in [
        ("env only", args.ppo_steps),
        *((a, getattr(args, f"{a}_steps")) for a in args.algos),
    ]:
        for vec_env, n_envs in CONFIGS:
            rate = (
                env_only(vec_env, n_envs, steps)
                if name == "env only"
                else learner(name, vec_env, n_envs, steps)
            )
            label = name if name == "env only" else name.upper()
            row = f"| {label} | {vec_env} | {n_envs} | {steps} | {rate:.0f} |"
            rows.append(row)
            print(row, flush=True)
    print(f"torch threads: {args.torch_threads}; cores: {os.cpu_count()}")
    if args.out is not None:
        args.out.write_text("\n".join(rows) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
