"""Benchmark of the 1 kHz loop: full cell tick versus raw ``mj_step`` on the same compiled scene.

    python -m drill_env.bench [--ticks 20000] [--rounds 5]

Prints, measured in one run (rounds alternate between the two so that machine noise hits both):
control ticks per second of the full loop (operator + sensors + admittance + inner loop + physics),
raw ``mj_step`` calls per second on the same model (one per tick, as the loop makes one
``mj_step1``/``mj_step2`` pair per tick), their ratio, and the real-time factor. The process is
pinned to one core.
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np

from drill_env.cell import DrillingCell
from drill_env.human import ScriptedWrench


def measure(ticks: int, rounds: int) -> dict[str, float]:
    cell = DrillingCell(ScriptedWrench([5.0, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=0)
    cell.step(200)  # compile and warm up
    raw_data = mujoco.MjData(cell.model)
    raw_data.qpos[:] = cell.data.qpos
    raw_data.ctrl[:] = cell.data.ctrl
    mujoco.mj_step(cell.model, raw_data)
    loop_rates, raw_rates = [], []
    for _ in range(rounds):
        cell.reset()
        start = time.perf_counter()
        cell.step(ticks)
        loop_rates.append(ticks / (time.perf_counter() - start))
        model, data = cell.model, raw_data
        start = time.perf_counter()
        for _ in range(ticks):
            mujoco.mj_step(model, data)
        raw_rates.append(ticks / (time.perf_counter() - start))
    loop, raw = float(np.median(loop_rates)), float(np.median(raw_rates))
    return {
        "loop_ticks_per_s": loop,
        "raw_steps_per_s": raw,
        "ratio": loop / raw,
        "real_time_factor": loop * cell.dt,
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
    print(f"full 1 kHz loop : {figures['loop_ticks_per_s']:10.0f} ticks/s")
    print(f"raw mj_step     : {figures['raw_steps_per_s']:10.0f} steps/s (same compiled scene, 1 per tick)")
    print(f"ratio loop/raw  : {figures['ratio']:10.2f}   (target >= 0.25)")
    print(f"real-time factor: {figures['real_time_factor']:10.1f}x  (target >= 20x, one core)")


if __name__ == "__main__":
    main()
