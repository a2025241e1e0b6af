"""A tool as the hand feels it, set by the test: what the simulated person's tests give it in place
of a cell's :class:`~drill_env.sim.operator_protocol.ToolState` (the same attributes, no cell)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class HeldTool:
    time: float = 0.0
    tip_position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tip_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    tip_twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    handle_position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    handle_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    handle_twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    human_wrench: np.ndarray = field(default_factory=lambda: np.zeros(6))
    """What the hand feels it applies (the adaptive person learns its load from it)."""
    decision_ticks: int = 20
