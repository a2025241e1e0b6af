"""What the environment's ``info`` holds (its docstring's "Info"): every step the task's phase,
target, damping and the handle's wrench and twist, the time, the operator's seed and the guard's
damping; at an episode's end how it ended, its metrics and its holes. Read from the task, as the
observation is (``observation``), so that the two never describe different states."""

from __future__ import annotations

import numpy as np

from drill_env.session import DrillingTask
from drill_env.task.guidance import PHASE_NAMES


def step_info(task: DrillingTask, operator_seed: int | None) -> dict:
    """The ``info`` of every step. The wrench and the twist are the effort metric's (at the handle,
    world axes), so that ``sum(abs(human_wrench * tool_twist)) * dt`` over the ticks is ``E_tot``."""
    cell = task.cell
    damping = task.damping
    return {
        "phase": PHASE_NAMES[task.phase],
        "target_index": task.target_index,
        "damping": np.array([damping[0], damping[3]]),
        "human_wrench": cell.human_wrench,
        "tool_twist": cell.handle_twist,
        "time": cell.time,
        "operator_seed": operator_seed,
        "guard_damping": cell.guard_damping,
    }


def end_info(task: DrillingTask) -> dict:
    """What ``info`` adds at an episode's end: how it ended, its metrics and one record per hole."""
    return {
        "termination": task.termination,
        "metrics": task.metrics(),
        "holes": task.result()["holes"],
    }
