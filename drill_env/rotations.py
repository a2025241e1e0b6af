"""3-vector and rotation helpers for the Python side of the loop, in one place.

They run every operator period (the guidance's alignment, the simulated person's movements), where
numpy's general-purpose ``cross`` costs tens of microseconds a call; the compiled tick has its own
(``drill_env.sim.tick``). Rotations are 3 x 3 matrices acting on world vectors; a rotation vector
is the axis times the angle [rad].
"""

from __future__ import annotations

import numpy as np

from drill_env.errors import BadValueError


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def unit(vector: np.ndarray) -> np.ndarray:
    return vector / np.linalg.norm(vector)


def skew(vector: np.ndarray) -> np.ndarray:
    """The matrix ``[v]x`` with ``[v]x @ w == cross(v, w)``."""
    return np.array(
        [[0.0, -vector[2], vector[1]], [vector[2], 0.0, -vector[0]], [-vector[1], vector[0], 0.0]]
    )


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis-angle vector of a rotation matrix."""
    cosine = np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cosine)
    skew_part = np.array(
        [rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0], rotation[1, 0] - rotation[0, 1]]
    )
    if angle < 1e-9:
        return 0.5 * skew_part
    if np.pi - angle < 1e-6:
        axis = np.sqrt(np.maximum((np.diag(rotation) + 1.0) / 2.0, 0.0))
        axis = axis * np.sign(np.where(skew_part == 0.0, 1.0, skew_part))
        return angle * axis / np.linalg.norm(axis)
    return angle / (2.0 * np.sin(angle)) * skew_part


def rotation_from_vector(vector: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(vector)
    if angle < 1e-12:
        return np.eye(3)
    k = skew(vector / angle)
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * k @ k


def align_rotation(rotation: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """``rotation`` turned by the smallest rotation that takes its z column onto ``axis``."""
    z = rotation[:, 2]
    axis = axis / np.linalg.norm(axis)
    v = cross(z, axis)
    c = float(z @ axis)
    if c < -1.0 + 1e-9:
        raise BadValueError("cannot align a frame to the opposite of its axis by a smallest rotation")
    vx = skew(v)
    return (np.eye(3) + vx + vx @ vx / (1.0 + c)) @ rotation
