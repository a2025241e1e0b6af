"""Small 3-vector and rotation helpers for the Python side of the loop (called every operator
period, where numpy's general-purpose ``cross`` costs tens of microseconds a call)."""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def unit(vector: np.ndarray) -> np.ndarray:
    return vector / np.sqrt(vector @ vector)
