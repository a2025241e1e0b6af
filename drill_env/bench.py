"""Benchmark of the 1 kHz loop: full cell tick versus raw ``mj_step`` on the same compiled scene.

    python -m drill_env.bench [--ticks 20000] [--rounds 5]

Prints, measured in one run (rounds alternate so that machine noise hits all alike), in control
ticks per second:

* the core loop: a scripted wrench, sensors, admittance, inner loop and physics;
* the guarded core loop: the same with the stability guard on (``drill_env.sim.guard``), and its
  rate against the unguarded loop's;
* the task loop: the simulated operator, the guidance and drilling physics on top (a guided trial),
  with the fixed-pace person and with the adaptive one (``drill_env.human``);
* the core loop with rigid joints (environment v1's robot) against its own raw ``mj_step``: the
  ratio the elastic joints of v2 are to keep 0.8x of;
* raw ``mj_step`` on the same model: one call of ``--ticks`` steps with no control callback,
  physics alone (the cell's ticks run inside ``mj_step`` too, as its callback);
* the compiled tick alone, run ``--ticks`` times on a frozen state with no physics between: its
  own cost a tick, and the core loop's ceiling ``raw / (raw + tick)`` that it sets, whatever
  the loop around it does;

their ratios to raw, and the real-time factors (the process pinned to one core); then the
Gymnasium environment's steps per second at its default 10 Hz, in one process and in two
(SubprocVecEnv), and the two processes' rate against one's, in rounds that alternate with raw
``mj_step`` and with two envs stepping freely in processes of their own: the env's figures are
read against raw physics measured beside them, and SubprocVecEnv's lockstep against what two free
processes give on this machine; last, where an env step's time goes (``drill_env.step_split``) and
the env's ratio to raw if the person, the guidance and the env's own Python cost nothing.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor

import gymnasium as gym
import mujoco
import numpy as np

from drill_env import ENV_ID
from drill_env.human import HumanOperator
from drill_env.rl.actions import action_from_damping
from drill_env.session import DrillingTask
from drill_env.sim.cell import DrillingCell
from drill_env.sim.control_callback import run_ticks_alone
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.step_split import describe, split_env_step

try:  # stable-baselines3 is the optional ``learn`` extra; only the environment's figures need it
    from drill_env.rl.vec_env import OverlappedVecEnv
except ModuleNotFoundError:
    OverlappedVecEnv = None


def measure(ticks: int, rounds: int) -> dict[str, float]:
    cell = DrillingCell(ScriptedWrench([5.0, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=0)
    cell.step(200)  # compile and warm up
    guarded = DrillingCell(ScriptedWrench([5.0, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=0, stability_guard=True)
    guarded.step(200)
    rigid = DrillingCell(ScriptedWrench([5.0, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=0, joint_elasticity=False)
    rigid.step(200)  # environment v1's robot: the ratio the elastic joints must keep 0.8x of
    rigid_raw_data = mujoco.MjData(rigid.model)
    rigid_raw_data.qpos[:] = rigid.data.qpos
    rigid_raw_data.ctrl[:] = rigid.data.ctrl
    task = DrillingTask(operator=HumanOperator(model="fixed"), seed=0)  # as the earlier figures
    adaptive = DrillingTask(operator=HumanOperator(model="adaptive"), seed=0)
    periods = max(ticks // task.cell.operator_period, 1)
    raw_data = mujoco.MjData(cell.model)
    raw_data.qpos[:] = cell.data.qpos
    raw_data.ctrl[:] = cell.data.ctrl
    mujoco.mj_step(cell.model, raw_data)
    run_ticks_alone(cell._context.context, 10)  # compile (each round resets the cell first)
    loop_rates, guarded_rates, task_rates, adaptive_rates, raw_rates = [], [], [], [], []
    tick_costs = []
    rigid_rates, rigid_raw_rates = [], []
    for _ in range(rounds):
        cell.reset()
        start = time.perf_counter()
        cell.step(ticks)
        loop_rates.append(ticks / (time.perf_counter() - start))
        guarded.reset()
        start = time.perf_counter()
        guarded.step(ticks)
        guarded_rates.append(ticks / (time.perf_counter() - start))
        task.reset(seed=0)
        start = time.perf_counter()
        task.step(periods)
        task_rates.append(task.cell.ticks / (time.perf_counter() - start))
        adaptive.reset(seed=0)
        start = time.perf_counter()
        adaptive.step(periods)
        adaptive_rates.append(adaptive.cell.ticks / (time.perf_counter() - start))
        raw_rates.append(raw_physics_rate(cell.model, raw_data, ticks))
        # The tick alone, on the state the cell's timed round left; the next round resets it.
        start = time.perf_counter()
        run_ticks_alone(cell._context.context, ticks)
        tick_costs.append((time.perf_counter() - start) / ticks)
        rigid.reset()
        start = time.perf_counter()
        rigid.step(ticks)
        rigid_rates.append(ticks / (time.perf_counter() - start))
        rigid_raw_rates.append(raw_physics_rate(rigid.model, rigid_raw_data, ticks))
    loop, guarded_loop, task_rate, adaptive_rate, raw, rigid_loop, rigid_raw = (
        float(np.median(r))
        for r in (
            loop_rates,
            guarded_rates,
            task_rates,
            adaptive_rates,
            raw_rates,
            rigid_rates,
            rigid_raw_rates,
        )
    )
    return {
        "loop_ticks_per_s": loop,
        "guarded_ticks_per_s": guarded_loop,
        "guarded_ratio": guarded_loop / loop,
        "guarded_raw_ratio": guarded_loop / raw,
        "task_ticks_per_s": task_rate,
        "raw_steps_per_s": raw,
        "ratio": loop / raw,
        "task_ratio": task_rate / raw,
        "adaptive_task_ticks_per_s": adaptive_rate,
        "adaptive_task_ratio": adaptive_rate / raw,
        "rigid_ticks_per_s": rigid_loop,
        "rigid_ratio": rigid_loop / rigid_raw,
        "tick_alone_us": float(np.median(tick_costs)) * 1e6,
        "ceiling_ratio": 1.0 / (1.0 + raw * float(np.median(tick_costs))),
        "real_time_factor": loop * cell.dt,
        "task_real_time_factor": task_rate * cell.dt,
    }


def raw_physics_rate(model: mujoco.MjModel, data: mujoco.MjData, ticks: int) -> float:
    """Steps per second of ``mj_step`` alone: one call of ``ticks`` steps, no control callback
    (the cells' callback is set aside for the call, then put back)."""
    callback = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(None)
    try:
        start = time.perf_counter()
        mujoco.mj_step(model, data, ticks)
        return ticks / (time.perf_counter() - start)
    finally:
        mujoco.set_mjcb_control(callback)


def measure_env(steps: int, processes: int = 2, rounds: int = 3) -> dict[str, float]:
    """Environment steps per second at the default ``policy_hz``, in this process and in
    ``processes`` worker processes (stable-baselines3's SubprocVecEnv), with a fixed action
    (the paper's free-motion damping): physics, operator and guidance dominate the cost.

    The rounds alternate the one-process env, the SubprocVecEnv workers, raw ``mj_step`` in this
    process, and ``processes`` envs each stepping freely in a process of its own, started together
    (no lockstep: what the machine and the env give two processes); medians are reported.
    SubprocVecEnv steps its workers in lockstep, so that each step waits for the slowest worker's.
    """
    # stable-baselines3 is the optional ``learn`` extra (and pulls in torch): imported only here.
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    env, action = _bench_env()
    ticks_per_step = env.unwrapped.ticks_per_step
    model = env.unwrapped.task.cell.model
    raw_data = mujoco.MjData(model)
    raw_data.qpos[:] = env.unwrapped.task.cell.data.qpos
    raw_ticks = steps * ticks_per_step // 4
    vector = make_vec_env(f"drill_env:{ENV_ID}", n_envs=processes, seed=0, vec_env_cls=SubprocVecEnv)
    overlapped = make_vec_env(f"drill_env:{ENV_ID}", n_envs=processes, seed=0, vec_env_cls=OverlappedVecEnv)
    actions = np.tile(action, (processes, 1))
    for venv in (vector, overlapped):
        venv.reset()
        venv.step(actions)  # the workers' first step compiles nothing new but warms their caches
    singles, parallels, overlaps, raws, free = [], [], [], [], []
    context = multiprocessing.get_context("spawn")
    start_together = context.Barrier(processes)
    with ProcessPoolExecutor(
        processes, mp_context=context, initializer=_free_worker_start, initargs=(start_together,)
    ) as pool:
        list(pool.map(_free_env_rate, [10] * processes))  # start the workers, build their envs
        for _ in range(rounds):
            singles.append(_env_rate(env, action, steps))
            start = time.perf_counter()
            for _ in range(steps):
                vector.step(actions)
            parallels.append(processes * steps / (time.perf_counter() - start))
            start = time.perf_counter()
            for _ in range(steps):
                overlapped.step(actions)
            overlaps.append(processes * steps / (time.perf_counter() - start))
            raws.append(raw_physics_rate(model, raw_data, raw_ticks))
            free.append(sum(pool.map(_free_env_rate, [steps] * processes)))
    vector.close()
    overlapped.close()
    env.close()
    single, parallel, overlap, raw, free_rate = (
        float(np.median(r)) for r in (singles, parallels, overlaps, raws, free)
    )
    return {
        "env_steps_per_s": single,
        "env_ticks_per_s": single * ticks_per_step,
        "vec_env_steps_per_s": parallel,
        "vec_env_ticks_per_s": parallel * ticks_per_step,
        "overlapped_env_steps_per_s": overlap,
        "overlapped_env_ticks_per_s": overlap * ticks_per_step,
        "free_env_steps_per_s": free_rate,
        "ticks_per_step": ticks_per_step,
        "raw_steps_per_s": raw,
    }


def _bench_env() -> tuple[gym.Env, np.ndarray]:
    """The env the benchmark steps, reset, and its fixed action."""
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    return env, action_from_damping(100.0, 5.0)


def _env_rate(env: gym.Env, action: np.ndarray, steps: int) -> float:
    """Steps per second of ``steps`` env steps (a reset where an episode ends)."""
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def _free_worker_start(barrier: threading.Barrier) -> None:
    global _FREE_WORKER
    _FREE_WORKER = (barrier, *_bench_env())


def _free_env_rate(steps: int) -> float:
    """One free-running worker's steps per second; the workers wait for each other to start, so
    that each takes one task and they run at the same time."""
    barrier, env, action = _FREE_WORKER
    barrier.wait()
    return _env_rate(env, action, steps)


_FREE_WORKER: tuple[threading.Barrier, gym.Env, np.ndarray]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ticks", type=int, default=20000, help="ticks per timed round")
    parser.add_argument("--rounds", type=int, default=5, help="alternating rounds; medians reported")
    parser.add_argument(
        "--env-steps",
        type=int,
        default=300,
        help="environment steps timed (0 to skip the environment figures)",
    )
    args = parser.parse_args(argv)
    if args.ticks < 1 or args.rounds < 1:
        parser.error("--ticks and --rounds must be positive")
    cores = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else set()
    if cores:
        os.sched_setaffinity(0, {sorted(cores)[0]})
    figures = measure(args.ticks, args.rounds)
    if cores:
        os.sched_setaffinity(0, cores)  # the two-process figure may use them all
    print(f"core 1 kHz loop  : {figures['loop_ticks_per_s']:10.0f} ticks/s  (scripted wrench)")
    print(f"guarded core loop: {figures['guarded_ticks_per_s']:10.0f} ticks/s  (the same, guard on)")
    print(f"task 1 kHz loop  : {figures['task_ticks_per_s']:10.0f} ticks/s  (operator, guidance, drilling)")
    print(f"raw mj_step      : {figures['raw_steps_per_s']:10.0f} steps/s (same scene, physics alone)")
    print(f"ratio core/raw   : {figures['ratio']:10.2f}   (target >= 0.85)")
    print(
        f"tick alone       : {figures['tick_alone_us']:10.2f} us a tick (compiled, no physics): "
        f"the core loop's ceiling raw/(raw+tick) is {figures['ceiling_ratio']:.2f}"
    )
    print(
        f"rigid joints (v1): {figures['rigid_ticks_per_s']:10.0f} ticks/s, ratio to its raw mj_step "
        f"{figures['rigid_ratio']:.2f}; elastic keeps {figures['ratio'] / figures['rigid_ratio']:.2f}x of it "
        "(target >= 0.8)"
    )
    print(f"ratio guarded/raw: {figures['guarded_raw_ratio']:10.2f}   (target >= 0.45)")
    print(f"ratio guarded/unguarded core: {figures['guarded_ratio']:.3f}")
    print(f"ratio task/raw   : {figures['task_ratio']:10.2f}   (target >= 0.25)")
    print(
        f"task loop, adaptive person: {figures['adaptive_task_ticks_per_s']:.0f} ticks/s, "
        f"ratio to raw {figures['adaptive_task_ratio']:.2f}, "
        f"{figures['adaptive_task_ratio'] / figures['task_ratio']:.2f}x the fixed-pace person's"
    )
    print(
        f"real-time factor : {figures['real_time_factor']:10.1f}x core, "
        f"{figures['task_real_time_factor']:.1f}x task (target >= 20x, one core)"
    )
    if args.env_steps > 0:
        env = measure_env(args.env_steps)
        raw = env["raw_steps_per_s"]
        for label, steps, ticks in (
            ("env, 1 process  ", env["env_steps_per_s"], env["env_ticks_per_s"]),
            ("env, 2 processes", env["vec_env_steps_per_s"], env["vec_env_ticks_per_s"]),
            ("env, overlapped ", env["overlapped_env_steps_per_s"], env["overlapped_env_ticks_per_s"]),
        ):
            print(
                f"{label} : {steps:10.1f} steps/s at 10 Hz = {ticks / 1000:.1f}x real time, "
                f"physics {ticks / raw:.2f}x raw mj_step of one core"
            )
        print(f"raw mj_step      : {raw:10.0f} steps/s (alternating with the env rounds)")
        print(f"ratio env/raw    : {env['env_ticks_per_s'] / raw:10.2f}   (target >= 0.6, one process)")
        scaling = env["vec_env_steps_per_s"] / env["env_steps_per_s"]
        print(f"ratio 2 processes/1: {scaling:8.2f}   (SubprocVecEnv: both envs in workers, lockstep)")
        overlap = env["overlapped_env_steps_per_s"] / env["env_steps_per_s"]
        print(
            f"ratio overlapped/1: {overlap:9.2f}   (target >= 1.8; OverlappedVecEnv, one env here and one "
            "in a worker, the learners' default)"
        )
        free = env["free_env_steps_per_s"] / env["env_steps_per_s"]
        print(f"2 free processes/1: {free:9.2f}   (each env in a process of its own, no lockstep)")
        split_env, action = _bench_env()
        _env_rate(split_env, action, 20)  # past the first steps' caches
        for line in describe(split_env_step(split_env, action, args.env_steps), raw):
            print(line)
        split_env.close()


if __name__ == "__main__":
    main()
