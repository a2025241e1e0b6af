"""Argument checks shared by the configuration dataclasses: refuse a bad value where it is given,
naming it."""

from __future__ import annotations

import numpy as np


def require(config: object, names: tuple[str, ...], *, positive: bool = False, what: str = "") -> None:
    """Each named attribute of ``config`` must be a finite number, > 0 if ``positive`` else >= 0."""
    for name in names:
        value = getattr(config, name)
        ok = isinstance(value, int | float | np.floating | np.integer) and np.isfinite(value)
        ok = ok and (value > 0.0 if positive else value >= 0.0)
        if not ok:
            bound = "positive" if positive else "non-negative"
            label = f"{what} {name}".strip()
            raise ValueError(f"{label} must be a {bound} finite number, got {value!r}")
