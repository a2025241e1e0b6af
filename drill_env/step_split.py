"""Where an environment step's time goes: physics with the tick inside it, the person, the
guidance, and the env's own Python (observation, reward, action, the cell's loop around
``mj_step``).

``python -m drill_env.bench`` prints it after the env's rates, with what each part bounds: the
env's ratio to raw ``mj_step`` if the person and the guidance cost nothing, and if nothing but
``mj_step`` did. Those ceilings say which work a target such as "the env at 0.6x raw physics"
needs (compiling the person, or a cheaper tick), which the rates alone do not.

The parts are timed by wrapping three methods for the measurement only (a ``perf_counter`` pair a
call, well under a microsecond against calls of 20-300 us), restored afterwards.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from drill_env.human import HumanOperator
from drill_env.sim.control_callback import TickContext
from drill_env.task.guidance import Guidance

TIMED = {"physics": (TickContext, "run"), "person": (HumanOperator, "act"), "guidance": (Guidance, "update")}
"""The parts timed, each a method: ``TickContext.run`` is ``mj_step`` with the compiled tick as its
callback (and a stop's rewind), ``HumanOperator.act`` the person's decision, ``Guidance.update`` the
haptic guidance and the display."""


@dataclass(frozen=True)
class StepSplit:
    """Seconds of ``steps`` env steps of ``ticks_per_step`` ticks, by part."""

    steps: int
    ticks_per_step: int
    total: float
    parts: dict[str, float]

    @property
    def env_python(self) -> float:
        """What the timed parts leave: the env's and the cell's own Python."""
        return self.total - sum(self.parts.values())

    def per_step_us(self, seconds: float) -> float:
        return 1e6 * seconds / self.steps

    def ratio_to_raw(self, raw_steps_per_s: float, without: tuple[str, ...] = ()) -> float:
        """The env's physics rate against raw ``mj_step`` if the parts ``without`` cost nothing
        ("env_python" names the rest)."""
        seconds = self.total - sum(self.env_python if p == "env_python" else self.parts[p] for p in without)
        return self.steps * self.ticks_per_step / seconds / raw_steps_per_s


@contextmanager
def _timed(totals: dict[str, float]) -> Iterator[None]:
    originals: dict[str, Callable] = {}
    for part, (owner, name) in TIMED.items():
        original = getattr(owner, name)
        originals[part] = original

        def wrapper(
            *args: object, _original: Callable = original, _part: str = part, **kwargs: object
        ) -> object:
            start = time.perf_counter()
            try:
                return _original(*args, **kwargs)
            finally:
                totals[_part] += time.perf_counter() - start

        setattr(owner, name, wrapper)
    try:
        yield
    finally:
        for part, (owner, name) in TIMED.items():
            setattr(owner, name, originals[part])


def split_env_step(env: gym.Env, action: np.ndarray, steps: int) -> StepSplit:
    """Step ``env`` ``steps`` times with ``action`` (a reset where an episode ends, inside the
    total) and split the time by part."""
    if steps < 1:
        raise ValueError(f"steps must be positive, got {steps}")
    totals = dict.fromkeys(TIMED, 0.0)
    with _timed(totals):
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        total = time.perf_counter() - start
    return StepSplit(steps, int(env.unwrapped.ticks_per_step), total, totals)


def describe(split: StepSplit, raw_steps_per_s: float) -> list[str]:
    """The split as lines for the bench's output."""
    lines = [f"where an env step goes ({split.steps} steps, {split.per_step_us(split.total):.0f} us a step):"]
    for part, seconds in (*split.parts.items(), ("env_python", split.env_python)):
        share = seconds / split.total
        lines.append(f"  {part:<10} {split.per_step_us(seconds):8.0f} us  {share:6.1%}")
    person_free = split.ratio_to_raw(raw_steps_per_s, ("person", "guidance"))
    physics_only = split.ratio_to_raw(raw_steps_per_s, ("person", "guidance", "env_python"))
    lines.append(
        f"  env/raw {split.ratio_to_raw(raw_steps_per_s):.2f} as timed; {person_free:.2f} if the person "
        f"and the guidance cost nothing; {physics_only:.2f} if only mj_step with its tick did (the "
        "env's own states, contact and drilling included)"
    )
    return lines
