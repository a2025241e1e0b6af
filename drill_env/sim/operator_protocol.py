"""Operators: whoever holds the handle. One small protocol; the cell asks it for a hand command.

An operator feels the tool as a person's hand would (:class:`ToolState`: where the handle and the
drill tip are and how they move), sees the guidance display, and decides a
:class:`~drill_env.sim.hand.HandCommand` (intent, arm impedance, feed-forward push) every
``operator_period`` ticks; the compiled tick turns it into the wrench at the handle every tick. What
the sensors read and how the robot answers follow from the physics.

:class:`ScriptedWrench` is a constant wrench for tests and demos; the simulated person is
``drill_env.human.HumanOperator``.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from drill_env.checks import check_array
from drill_env.sim.hand import HandCommand
from drill_env.sim.state import HANDLE_POSITION, HANDLE_TWIST, HUMAN_WRENCH, TIP_AXIS, TIP_POSITION, TIP_TWIST


class ToolState:
    """Read-only views of the tool's state as of the last tick (world axes).

    The arrays are views into the cell's state and change as it runs: copy what you keep.
    """

    def __init__(
        self,
        state: np.ndarray,
        time: np.ndarray,
        tip_rotation: np.ndarray | None = None,
        handle_rotation: np.ndarray | None = None,
    ) -> None:
        def view(part: slice) -> np.ndarray:
            array = state[part]
            array.flags.writeable = False
            return array

        self.tip_position = view(TIP_POSITION)
        self.tip_twist = view(TIP_TWIST)
        self.handle_position = view(HANDLE_POSITION)
        self.handle_twist = view(HANDLE_TWIST)
        self.tip_axis = view(TIP_AXIS)
        self.human_wrench = view(HUMAN_WRENCH)
        """The human sensor's filtered wrench: what the hand feels it applies."""
        self.tip_rotation = np.eye(3) if tip_rotation is None else tip_rotation
        """Orientation of the tip frame (z along the bit), world."""
        self.handle_rotation = np.eye(3) if handle_rotation is None else handle_rotation
        self.decision_ticks = 1
        """Ticks until the operator is asked again: how long a command is held."""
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

    def act(self, tool: ToolState, display: object | None) -> HandCommand:
        """Decide the hand's command for the next ``operator_period`` ticks, from the tool as
        the hand feels it and what the guidance ``display`` shows (``None`` without a task)."""
        ...


class ScriptedWrench:
    """A constant wrench at the handle, in world axes: ``[Fx, Fy, Fz, Tx, Ty, Tz]`` [N, N m].

    A pure force source: no arm impedance, no mass, no reaction, the same in every episode.
    """

    def __init__(self, wrench: np.ndarray | list[float] | tuple[float, ...]) -> None:
        array = check_array("wrench [Fx, Fy, Fz, Tx, Ty, Tz]", wrench, (6,))
        self._command = HandCommand(grasp=True, feedforward=array)
        self.wrench = array
        self.wrench.flags.writeable = False

    def reset(self, rng: np.random.Generator) -> None:
        """Nothing to draw: the wrench is the same in every episode."""

    def act(self, tool: ToolState, display: object | None) -> HandCommand:
        return self._command

    def __repr__(self) -> str:
        return f"ScriptedWrench({self.wrench.tolist()})"
