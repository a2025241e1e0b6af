"""A stable-baselines3 vector env that steps its first env in the calling process while the others
step in worker processes: the learner's process works instead of waiting.

``SubprocVecEnv`` puts every env in a worker and its caller blocks on their pipes. On two cores
with two envs that leaves one process per core, but each step pays two process wake-ups (the
worker's on its action, the caller's on the result), and on these virtual machines a process that
slept on a pipe wakes slowly, its core idled meanwhile: against an env step of about 3 ms the
lockstep gave 1.0-1.5x one process, where two free processes give 1.8-1.9x
(``python -m drill_env.bench``). Here the caller sends the workers their actions, steps env 0
itself, and then polls the workers' pipes without sleeping while they finish; each worker, run by
stable-baselines3's own worker loop, polls its pipe the same way for its next command. Each waits
``spin_seconds`` at most (then sleeps on the pipe, as in a learner's update between rollouts), and
only while there are no more processes than cores: with more, a spinning process would take a
core from one with work, and every wait sleeps as in ``SubprocVecEnv``.

The envs, their seeds (``seed + index``), auto-reset and ``info`` are those of ``DummyVecEnv`` and
``SubprocVecEnv``; the rewards are float32 as ``DummyVecEnv``'s (``SubprocVecEnv``'s are float64),
so that the same envs and seed give ``DummyVecEnv``'s numbers to the bit
(``tests/drill_env/test_vec_env.py``). stable-baselines3 is the ``learn`` extra: only the
benchmark and the learners import this module.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv
from stable_baselines3.common.vec_env.base_vec_env import (
    CloudpickleWrapper,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)
from stable_baselines3.common.vec_env.subproc_vec_env import _worker


def usable_cores() -> int:
    """Cores this process may run on (its affinity where the platform tells it)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


class OverlappedVecEnv(VecEnv):
    """Env 0 in this process, envs 1.. in ``SubprocVecEnv`` workers, stepped at the same time.

    ``spin_seconds`` bounds the non-blocking wait for the workers after env 0's step (``None``:
    0.05 s when the envs fit the usable cores, else 0, a blocking wait); a worker still busy after
    it (a long reset) is waited for blocking.
    """

    def __init__(
        self,
        env_fns: Sequence[Callable[[], gym.Env]],
        start_method: str | None = None,
        spin_seconds: float | None = None,
    ) -> None:
        if len(env_fns) < 2:
            raise ValueError(
                f"OverlappedVecEnv needs at least 2 envs (got {len(env_fns)}); use DummyVecEnv for one"
            )
        if spin_seconds is not None and not (spin_seconds >= 0.0 and np.isfinite(spin_seconds)):
            raise ValueError(f"spin_seconds must be a finite number >= 0, got {spin_seconds!r}")
        if spin_seconds is None:
            spin_seconds = 0.05 if len(env_fns) <= usable_cores() else 0.0
        self.spin_seconds = spin_seconds
        self.local = DummyVecEnv([env_fns[0]])
        self.workers = _PollingSubprocVecEnv(list(env_fns[1:]), start_method, spin_seconds)
        super().__init__(len(env_fns), self.local.observation_space, self.local.action_space)
        if self.workers.observation_space != self.observation_space:
            self.close()
            raise ValueError(
                "the envs' observation spaces differ: "
                f"{self.observation_space} in this process, {self.workers.observation_space} in the workers"
            )
        self._local_action: np.ndarray | None = None

    # -- stepping ----------------------------------------------------------------------------
    def step_async(self, actions: np.ndarray) -> None:
        self.workers.step_async(actions[1:])
        self._local_action = actions[:1]

    def step_wait(self) -> VecEnvStepReturn:
        if self._local_action is None:
            raise RuntimeError("OverlappedVecEnv.step_wait without step_async: call step(actions)")
        self.local.step_async(self._local_action)
        self._local_action = None
        local_obs, local_rewards, local_dones, local_infos = self.local.step_wait()
        self._wait_for_workers()
        worker_obs, worker_rewards, worker_dones, worker_infos = self.workers.step_wait()
        self.reset_infos = [*self.local.reset_infos, *self.workers.reset_infos]
        return (
            _concatenate(local_obs, worker_obs),
            # DummyVecEnv keeps rewards in float32, SubprocVecEnv in float64: DummyVecEnv's here.
            np.concatenate([local_rewards, worker_rewards.astype(local_rewards.dtype)]),
            np.concatenate([local_dones, worker_dones]),
            [*local_infos, *worker_infos],
        )

    def _wait_for_workers(self) -> None:
        """Poll the workers' pipes until each has its answer, or ``spin_seconds`` have passed."""
        if self.spin_seconds <= 0.0:
            return
        deadline = time.perf_counter() + self.spin_seconds
        pending = list(self.workers.remotes)
        while pending and time.perf_counter() < deadline:
            pending = [remote for remote in pending if not remote.poll()]

    def reset(self) -> VecEnvObs:
        # The seeds and options set on this vector env (``seed``, ``set_options``) go to the half
        # that holds each env; the halves forget them after their reset, as this one does.
        self.local._seeds, self.workers._seeds = self._seeds[:1], self._seeds[1:]
        self.local._options, self.workers._options = self._options[:1], self._options[1:]
        local_obs = self.local.reset()
        worker_obs = self.workers.reset()
        self.reset_infos = [*self.local.reset_infos, *self.workers.reset_infos]
        self._reset_seeds()
        self._reset_options()
        return _concatenate(local_obs, worker_obs)

    def close(self) -> None:
        self.local.close()
        self.workers.close()

    # -- the envs' attributes and methods, by index ------------------------------------------
    def _split(self, indices: VecEnvIndices) -> tuple[list[int], list[int]]:
        chosen = list(self._get_indices(indices))
        return [i for i in chosen if i == 0], [i - 1 for i in chosen if i > 0]

    def _gather(self, indices: VecEnvIndices, ask: Callable[[VecEnv, list[int]], list[Any]]) -> list[Any]:
        """Answers in the order of ``indices``, each from the env that holds it."""
        chosen = list(self._get_indices(indices))
        local, workers = self._split(chosen)
        answers = {0: ask(self.local, local)[0]} if local else {}
        if workers:
            answers.update(zip([i + 1 for i in workers], ask(self.workers, workers), strict=True))
        return [answers[i] for i in chosen]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return self._gather(indices, lambda venv, ids: venv.get_attr(attr_name, ids))

    def has_attr(self, attr_name: str) -> bool:
        # Each half's own: a worker asked by get_attr for an attribute it lacks would die of it.
        return self.local.has_attr(attr_name) and self.workers.has_attr(attr_name)

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        local, workers = self._split(indices)
        if local:
            self.local.set_attr(attr_name, value, local)
        if workers:
            self.workers.set_attr(attr_name, value, workers)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        return self._gather(
            indices,
            lambda venv, ids: venv.env_method(method_name, *method_args, indices=ids, **method_kwargs),
        )

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return self._gather(indices, lambda venv, ids: venv.env_is_wrapped(wrapper_class, ids))

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [*self.local.get_images(), *self.workers.get_images()]


class _PollingSubprocVecEnv(SubprocVecEnv):
    """``SubprocVecEnv`` whose workers poll their pipe up to ``spin_seconds`` before they sleep on it."""

    def __init__(
        self, env_fns: list[Callable[[], gym.Env]], start_method: str | None, spin_seconds: float
    ) -> None:
        # SubprocVecEnv.__init__ with the worker's target changed (it takes no target of its own).
        self.waiting = False
        self.closed = False
        if start_method is None:
            start_method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        context = mp.get_context(start_method)
        self.remotes, self.work_remotes = zip(*[context.Pipe() for _ in env_fns], strict=True)
        self.processes = []
        for work_remote, remote, env_fn in zip(self.work_remotes, self.remotes, env_fns, strict=True):
            args = (work_remote, remote, CloudpickleWrapper(env_fn), spin_seconds)
            process = context.Process(target=_polling_worker, args=args, daemon=True)  # type: ignore[attr-defined]
            process.start()
            self.processes.append(process)
            work_remote.close()
        self.remotes[0].send(("get_spaces", None))
        observation_space, action_space = self.remotes[0].recv()
        VecEnv.__init__(self, len(env_fns), observation_space, action_space)


class _PollingConnection:
    """A worker's end of its pipe whose ``recv`` polls before it sleeps."""

    def __init__(self, connection: Connection, spin_seconds: float) -> None:
        self.connection = connection
        self.spin_seconds = spin_seconds

    def recv(self) -> Any:
        if self.spin_seconds > 0.0:
            deadline = time.perf_counter() + self.spin_seconds
            while not self.connection.poll() and time.perf_counter() < deadline:
                pass
        return self.connection.recv()

    def send(self, obj: Any) -> None:
        self.connection.send(obj)

    def close(self) -> None:
        self.connection.close()


def _polling_worker(
    remote: Connection, parent_remote: Connection, env_fn_wrapper: CloudpickleWrapper, spin_seconds: float
) -> None:
    """stable-baselines3's worker loop, on a pipe end that polls."""
    _worker(_PollingConnection(remote, spin_seconds), parent_remote, env_fn_wrapper)  # type: ignore[arg-type]


def _concatenate(first: VecEnvObs, rest: VecEnvObs) -> VecEnvObs:
    """The two halves' observations as one batch (arrays, or dicts or tuples of arrays)."""
    if isinstance(first, dict):
        return {key: np.concatenate([first[key], rest[key]]) for key in first}  # type: ignore[index]
    if isinstance(first, tuple):
        return tuple(np.concatenate([a, b]) for a, b in zip(first, rest, strict=True))  # type: ignore[arg-type]
    return np.concatenate([first, rest])  # type: ignore[list-item]
