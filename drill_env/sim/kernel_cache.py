"""Numba's on-disk cache of the cell's kernels, kept fresh across modules.

Numba keys a cached function on its own file only: a change in a compiled function (or a
constant) it takes from another module would not be seen. The kernels call across modules (the
tick into all of them, drilling into contact, the guard into its geometry, the IK into its linear
algebra, ...) and read layouts declared elsewhere, so every cached kernel of the package is
dropped when any module in ``KERNEL_SOURCES`` is newer than it. The tick calls
:func:`drop_stale_kernel_cache` on its import, before any kernel is first called: ``drill_env``
imports the cell, which imports the tick.
"""

from __future__ import annotations

from pathlib import Path

KERNEL_SOURCES = (
    "admittance.py",
    "compiled.py",
    "contact.py",
    "drilling.py",
    "guard/geometry.py",
    "guard/kernel.py",
    "guard/packed.py",
    "hand.py",
    "ik.py",
    "jacobian.py",
    "joint_bounds.py",
    "layout.py",
    "linalg.py",
    "oscillation.py",
    "recording.py",
    "robot.py",
    "safety.py",
    "scratch.py",
    "sensors.py",
    "state.py",
    "tick.py",
    "control_callback.py",
    "workpiece.py",
)
"""The package's modules (paths from ``drill_env/sim``) that hold a compiled kernel, or a constant
or kernel that one reads."""


def drop_stale_kernel_cache() -> None:
    """Delete every cached kernel of the package older than the newest of ``KERNEL_SOURCES``."""
    here = Path(__file__).parent
    try:
        newest = max((here / name).stat().st_mtime for name in KERNEL_SOURCES)
        for cached in here.glob("**/__pycache__/*.nb[ic]"):
            if cached.stat().st_mtime < newest:
                cached.unlink(missing_ok=True)
    except OSError:
        pass  # a read-only install: its files do not change under it
