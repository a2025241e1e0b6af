"""Operators: whoever holds the handle. One small protocol; the cell asks it for a wrench per tick.

An operator sees the tool as a person's hand would (:class:`ToolState`: where the handle and the
drill tip are and how they move) and returns the wrench it applies at the handle, in world axes,
``[Fx, Fy, Fz, Tx, Ty, Tz]`` [N, N m], torque about the handle site. The cell applies it to the
handle body and everything else (what the sensors read, how the robot answers) follows from the
physics.

The simulated person (intent, arm impedance, reaction delay, tremor) comes with the task;
:class:`ScriptedWrench` is a constant wrench for tests and demos.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


class ToolState:
    """Read-only views of the tool's state as of the last tick (world axes).

    The arrays are views into the cell's state and change as it runs: copy what you keep.
    """

    def __init__(self, state: np.ndarray, time: np.ndarray) -> None:
        from drill_env import tick

        def view(part: slice) -> np.ndarray:
            array = state[part]
            array.flags.writeable = False
            return array

        self.tip_position = view(tick.TIP_POSITION)
        self.tip_twist = view(tick.TIP_TWIST)
        self.handle_position = view(tick.HANDLE_POSITION)
        self.handle_twist = view(tick.HANDLE_TWIST)
        self._time = time

    @property
    def time(self) -> float:
        return float(self._time[0])


@runtime_checkable
class Operator(Protocol):
    """What the cell needs of an operator."""

    def reset(self, rng: np.random.Generator) -> None:
        """Start a new episode; draw any randomness from ``rng`` (seeded by the cell)."""
        ...

    def wrench(self, tool: ToolState) -> np.ndarray:
        """The wrench applied at the handle this tick: a finite 6-vector, world axes."""
        ...


class ScriptedWrench:
    """A constant wrench at the handle, in world axes: ``[Fx, Fy, Fz, Tx, Ty, Tz]`` [N, N m]."""

    def __init__(self, wrench: np.ndarray | list[float] | tuple[float, ...]) -> None:
        array = np.array(wrench, dtype=float)
        if array.shape != (6,):
            raise ValueError(f"wrench must be a 6-vector [Fx, Fy, Fz, Tx, Ty, Tz], got shape {array.shape}")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"wrench must be finite, got {array}")
        array.flags.writeable = False
        self._wrench = array

    def reset(self, rng: np.random.Generator) -> None:
        """Nothing to draw: the wrench is the same in every episode."""

    def wrench(self, tool: ToolState) -> np.ndarray:
        return self._wrench

    def __repr__(self) -> str:
        return f"ScriptedWrench({self._wrench.tolist()})"
