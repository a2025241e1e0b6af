"""Benchmark of the 1 kHz loop: full cell tick versus raw ``mj_step`` on the same compiled scene.

    python -m drill_env.bench [--ticks 20000] [--rounds 5]

Prints, measured in one run (rounds alternate so that machine noise hits all alike), in control
ticks per second:

* the core loop: a scripted wrench, sensors, admittance, inner loop and physics;
* the task loop: the simulated operator, the guidance and drilling physics on top (a guided trial);
* raw ``mj_step`` on the same model, one per tick (the loop makes one ``mj_step1``/``mj_step2``
  pair per tick);

their ratios to raw, and the real-time factors. The process is pinned to one core.
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np

from drill_env.cell import DrillingCell
from drill_env.human import ScriptedWrench
from drill_env.task import DrillingTask


def measure(ticks: int, rounds: int) -> dict[str, float]:
    cell = DrillingCell(ScriptedWrench([5.0, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=0)
    cell.step(200)  # compile and warm up
    task = DrillingTask(seed=0)
    periods = max(ticks // task.cell.operator_period, 1)
    raw_data = mujoco.MjData(cell.model)
    raw_data.qpos[:] = cell.data.qpos
    raw_data.ctrl[:] = cell.data.ctrl
    mujoco.mj_step(cell.model, raw_data)
    loop_rates, task_rates, raw_rates = [], [], []
    for _ in range(rounds):
        cell.reset()
        start = time.perf_counter()
        cell.step(ticks)
        loop_rates.append(ticks / (time.perf_counter() - start))
        task.reset(seed=0)
        start = time.perf_counter()
        task.step(periods)
        task_rates.append(task.cell.ticks / (time.perf_counter() - start))
        model, data = cell.model, raw_data
        start = time.perf_counter()
        for _ in range(ticks):
            mujoco.mj_step(model, data)
        raw_rates.append(ticks / (time.perf_counter() - start))
    loop, task_rate, raw = (float(np.median(r)) for r in (loop_rates, task_rates, raw_rates))
    return {
        "loop_ticks_per_s": loop,
        "task_ticks_per_s": task_rate,
        "raw_steps_per_s": raw,
        "ratio": loop / raw,
        "task_ratio": task_rate / raw,
        "real_time_factor": loop * cell.dt,
        "task_real_time_factor": task_rate * cell.dt,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=20000, help="ticks per timed round")
    parser.add_argument("--rounds", type=int, default=5, help="alternating rounds; medians reported")
    args = parser.parse_args(argv)
    if args.ticks < 1 or args.rounds < 1:
        parser.error("--ticks and --rounds must be positive")
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    figures = measure(args.ticks, args.rounds)
    print(f"core 1 kHz loop  : {figures['loop_ticks_per_s']:10.0f} ticks/s  (scripted wrench)")
    print(f"task 1 kHz loop  : {figures['task_ticks_per_s']:10.0f} ticks/s  (operator, guidance, drilling)")
    print(f"raw mj_step      : {figures['raw_steps_per_s']:10.0f} steps/s (same compiled scene, 1 per tick)")
    print(f"ratio core/raw   : {figures['ratio']:10.2f}   (target >= 0.25)")
    print(f"ratio task/raw   : {figures['task_ratio']:10.2f}   (target >= 0.25)")
    print(
        f"real-time factor : {figures['real_time_factor']:10.1f}x core, "
        f"{figures['task_real_time_factor']:.1f}x task (target >= 20x, one core)"
    )


if __name__ == "__main__":
    main()
