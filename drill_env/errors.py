"""The project's exceptions: one base, and argument errors that are also ``ValueError`` /
``TypeError`` so that callers catching the built-ins keep working (after mink's
``exceptions.py``).

    try:
        env = gym.make("drill_env/CurvedSurfaceDrilling-v2", guidance="maybe")
    except drill_env.DrillEnvError as error:   # or TypeError
        print(error)                           # guidance must be a bool, got 'maybe'
"""

from __future__ import annotations


class DrillEnvError(Exception):
    """Base of every error the project raises on purpose."""


class BadValueError(DrillEnvError, ValueError):
    """An argument of the right type with a wrong value: out of range, non-finite, unknown."""


class BadTypeError(DrillEnvError, TypeError):
    """An argument of the wrong type."""


class SimulationDivergedError(DrillEnvError, FloatingPointError):
    """The simulation's state became non-finite."""


class SealedPopulationError(DrillEnvError, PermissionError):
    """A person of the sealed test population was asked for outside the final evaluation."""
