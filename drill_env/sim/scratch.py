"""Scratch arrays on the stack for the compiled kernels: the tick's temporaries without malloc.

Inside ``numba``, ``np.empty(3)`` is a heap allocation through numba's runtime, with its
reference count: about 80-130 ns here, more than the dozen flops most of the tick's 3-vectors
carry. The tick made some fifty of them every millisecond, several microseconds of a tick whose
budget beside ``mj_step`` is two or three. :func:`on_stack` makes, for one fixed shape, a function
that returns a C-ordered float64 array in the calling kernel's stack frame (an LLVM ``alloca`` in
its entry block, so a loop reuses the same memory): free to make, gone when the kernel returns.

The rule that comes with it: such an array never leaves the kernel that made it (it is not
returned, nor stored in another array); kernels take their results as ``out`` arguments, which is
the project's convention anyway. Its contents start undefined, as ``np.empty``'s do; a kernel that
wants zeros writes them. The arithmetic is untouched: the same operations on the same numbers, so
results are the same to the bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array


def on_stack(*shape: int) -> Callable[[], object]:
    """A compiled function of no arguments returning an uninitialised float64 array of ``shape``
    on the caller's stack (define it at module level: the kernels' cache refers to it by name)."""
    if not shape or any(not isinstance(n, int) or n < 1 for n in shape):
        raise ValueError(f"a stack array needs a fixed shape of positive ints, got {shape}")
    array_type = types.Array(types.float64, len(shape), "C")
    size = math.prod(shape)
    strides = [8 * math.prod(shape[k + 1 :]) for k in range(len(shape))]

    @intrinsic
    def allocate(typingctx):  # type: ignore[no-untyped-def]
        def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
            data = cgutils.alloca_once(builder, ir.DoubleType(), size=size)
            array = make_array(array_type)(context, builder)
            intp = context.get_value_type(types.intp)
            populate_array(
                array,
                data=data,
                shape=[ir.Constant(intp, n) for n in shape],
                strides=[ir.Constant(intp, s) for s in strides],
                itemsize=ir.Constant(intp, 8),
                meminfo=None,
            )
            return array._getvalue()

        return array_type(), codegen

    return allocate


empty_3 = on_stack(3)
"""A 3-vector on the stack."""
empty_6 = on_stack(6)
"""A 6-vector (a twist or a wrench) on the stack."""
empty_12 = on_stack(12)
"""Two wrenches (the two sensors') on the stack."""
empty_jacobian = on_stack(6, 7)
"""A 6 x 7 tip Jacobian on the stack."""
