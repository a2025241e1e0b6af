"""How the tick's kernels are compiled: numba's ``njit``, cached, without its reference counting.

Numba counts references to the arrays a compiled function is given or makes, so that the ones it
allocates are freed: every array argument is increfed on entry and decrefed on every way out, and
so is every view a kernel slices or passes on (``wrench[0:3]``, ``state[TIP_TWIST]``). Each count
is a call into numba's runtime; the tick made well over a hundred of them a millisecond, on
arrays that own nothing (MuJoCo's, the cell's, the stack's: ``drill_env.sim.scratch``): 15-20 %
of its time, measured on frozen states. The tick allocates nothing on the heap, so the kernels it
runs are compiled without the runtime (numba's ``_nrt=False``): no counts at all. That is also a
guarantee: a kernel that did allocate (``np.empty``) no longer compiles. The arithmetic is the
same operations on the same numbers, so results are the same to the bit.

A kernel so compiled may take arrays from Python as any other does, and may call or be called by
kernels compiled with the runtime; it cannot return an array it did not take (the scratch arrays'
rule anyway).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba


def tick_kernel(function: Callable[..., Any] | None = None, *, inline: bool = False) -> Any:
    """``numba.njit`` for a kernel the tick runs: cached, no reference counting (the module
    docstring); ``inline=True`` compiles it into its callers (``drill_env.sim.tick`` says why)."""
    options = {"cache": True, "_nrt": False, "inline": "always" if inline else "never"}
    if function is None:
        return numba.njit(**options)
    return numba.njit(**options)(function)
