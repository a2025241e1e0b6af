"""The 1 kHz tick inside ``mj_step``: MuJoCo's control callback, compiled, one context per cell.

MuJoCo calls ``mjcb_control`` in every ``mj_step`` between the velocity stage and the actuation,
which is where the cell's tick belongs (``drill_env.sim.tick``): so ``mj_step(model, data,
nstep=k)`` runs k ticks with no Python between them, and no GIL held, instead of a Python loop of
``mj_step1``, the compiled tick and ``mj_step2`` (whose per-call dispatch of some forty arrays
cost more than the tick's own arithmetic).

MuJoCo's callbacks are global to the process while a process may hold several cells (a
``DummyVecEnv``, an evaluation worker, a test with two cells), so the one callback finds the cell
by the ``mjData`` it is given: :class:`TickContext` registers, per cell, its ``mjData`` address
beside the addresses and shapes of the tick's arrays in a process-wide registry, which the
compiled callback reaches through a symbol (``REGISTRY_SYMBOL``) bound to the registry's memory.
A data the registry does not know (another model in the process) passes through untouched, and a
cell's context is armed only for the length of the cell's own ``mj_step``: an ``mj_forward`` for
rendering or a reset calls the callback too, and must not advance the controller.

A safety stop ends the cell at the tick that passes a limit, but ``mj_step`` cannot be left
mid-way: the callback stops running the controller at that tick and holds the commands it gave,
and the cell then rewinds the chunk (the physics state saved at its start) and replays its ticks
up to the stop with the commands each one gave, logged as they ran. MuJoCo is deterministic for a
state and inputs, so the replay ends on the data the stopping tick left, to the bit.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable

import llvmlite.binding as llvm
import mujoco
import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from drill_env.errors import BadTypeError, BadValueError
from drill_env.sim import tick
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.layout import Layout
from drill_env.sim.state import DRILL_BODY, HANDLE_BODY

REGISTRY_SYMBOL = "drill_env_cell_registry"
"""The name the compiled callback reaches the registry by (bound to its memory at import)."""
REGISTRY_SLOTS = 4096
"""Cells one process can hold at once (a slot is freed when its cell is collected)."""
_registry = np.zeros(1 + 2 * REGISTRY_SLOTS, dtype=np.int64)
"""[slots in use (high-water mark), then per slot: the mjData address (0: free), the context's]."""
llvm.add_symbol(REGISTRY_SYMBOL, _registry.ctypes.data)
_registry_lock = threading.Lock()

HEADER = Layout("callback context header", "mode", "ticks", "status")
"""The context's first entries: what the callback does (``IDLE``, ``RUN``, ``REPLAY``), the ticks
it ran since the cell armed it, the first status other than ``tick.OK``."""
MODE = HEADER.index("mode")
TICKS = HEADER.index("ticks")
STATUS = HEADER.index("status")
IDLE, RUN, REPLAY = 0, 1, 2
FIRST_ARRAY = HEADER.size
"""Where the arrays' entries start (a plain int: the kernels read it as a constant)."""
SLOT = 4
"""Entries per array in the context: address, then its shape padded to three dimensions."""
N_ARGUMENTS = 43
"""``control_tick``'s 42 arrays, then the log of each tick's commands to the physics."""
CONTEXT_SIZE = FIRST_ARRAY + SLOT * N_ARGUMENTS
LOG_WIDTH = 7 + 12
"""A logged tick: the joint references ``ctrl``, then the drill's and the handle's applied wrench."""


@intrinsic
def _registry_address(typingctx):  # type: ignore[no-untyped-def]
    """The registry's address, as the external symbol the process bound at import."""

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        registry = builder.module.globals.get(REGISTRY_SYMBOL)
        if registry is None:
            registry = ir.GlobalVariable(builder.module, ir.IntType(64), REGISTRY_SYMBOL)
            registry.linkage = "external"
        return builder.ptrtoint(registry, ir.IntType(64))

    return types.int64(), codegen


@intrinsic
def _address(typingctx, pointer):  # type: ignore[no-untyped-def]
    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.ptrtoint(args[0], ir.IntType(64))

    return types.int64(types.voidptr), codegen


def _view_at(dtype: types.Type) -> Callable[..., object]:
    """A compiled ``view(address, shape)``: the C-ordered array of ``dtype`` at ``address``,
    owned by no one (``numba.carray`` of a pointer, which the tick's kernels, compiled without
    numba's runtime, cannot call: ``drill_env.sim.compiled``)."""

    @intrinsic
    def view(typingctx, address, shape):  # type: ignore[no-untyped-def]
        if not (isinstance(shape, types.UniTuple) and isinstance(shape.dtype, types.Integer)):
            return None
        ndim = shape.count
        array_type = types.Array(dtype, ndim, "C")

        def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
            item = context.get_data_type(dtype)
            intp = context.get_value_type(types.intp)
            dims = cgutils.unpack_tuple(builder, args[1], ndim)
            itemsize = ir.Constant(intp, context.get_abi_sizeof(item))
            strides = [itemsize]
            for n in reversed(dims[1:]):
                strides.insert(0, builder.mul(strides[0], n))
            array = make_array(array_type)(context, builder)
            populate_array(
                array,
                data=builder.inttoptr(args[0], item.as_pointer()),
                shape=dims,
                strides=strides,
                itemsize=itemsize,
                meminfo=None,
            )
            return array._getvalue()

        return array_type(address, shape), codegen

    return view


_float_view = _view_at(types.float64)
_int_view = _view_at(types.int64)


@tick_kernel(inline=True)
def _vector(context: np.ndarray, k: int) -> np.ndarray:
    at = FIRST_ARRAY + SLOT * k
    return _float_view(context[at], (context[at + 1],))


@tick_kernel(inline=True)
def _matrix(context: np.ndarray, k: int) -> np.ndarray:
    at = FIRST_ARRAY + SLOT * k
    return _float_view(context[at], (context[at + 1], context[at + 2]))


@tick_kernel(inline=True)
def _block(context: np.ndarray, k: int) -> np.ndarray:
    at = FIRST_ARRAY + SLOT * k
    return _float_view(context[at], (context[at + 1], context[at + 2], context[at + 3]))


@tick_kernel(inline=True)
def _integers(context: np.ndarray, k: int) -> np.ndarray:
    at = FIRST_ARRAY + SLOT * k
    return _int_view(context[at], (context[at + 1],))


@tick_kernel
def _find_context(data_address: int) -> int:
    registry = _int_view(_registry_address(), (1 + 2 * REGISTRY_SLOTS,))
    for slot in range(registry[0]):
        if registry[1 + 2 * slot] == data_address:
            return registry[2 + 2 * slot]
    return 0


@tick_kernel
def _run_tick(context: np.ndarray) -> int:
    """One tick with the arrays the context names, in ``control_tick``'s order, which is compiled
    into this: as a call, its 42 array arguments cost the tick about 100 ns. (The last is passed
    by name: Python makes a call of more than 30 positional arguments a call of a tuple, which
    numba cannot inline; with a keyword, numba rewrites it into a plain call first.)"""
    return tick.control_tick(
        _vector(context, 0), _vector(context, 1), _vector(context, 2), _matrix(context, 3),
        _matrix(context, 4), _matrix(context, 5), _matrix(context, 6), _matrix(context, 7),
        _matrix(context, 8), _vector(context, 9),
        _integers(context, 10), _integers(context, 11), _integers(context, 12), _vector(context, 13),
        _vector(context, 14), _vector(context, 15), _vector(context, 16), _vector(context, 17),
        _vector(context, 18), _matrix(context, 19),
        _matrix(context, 20), _matrix(context, 21), _matrix(context, 22), _vector(context, 23),
        _matrix(context, 24),
        _matrix(context, 25), _vector(context, 26),
        _matrix(context, 27), _vector(context, 28), _vector(context, 29), _matrix(context, 30),
        _vector(context, 31),
        _matrix(context, 32), _block(context, 33), _vector(context, 34), _vector(context, 35),
        _vector(context, 36),
        _vector(context, 37), _vector(context, 38),
        _vector(context, 39), _matrix(context, 40),
        safety_limits=_vector(context, 41),
    )  # fmt: skip


@tick_kernel
def run_ticks_alone(context: np.ndarray, ticks: int) -> int:
    """``ticks`` ticks of the context's arrays with no physics between them (the state frozen):
    the tick's own cost, for ``drill_env.bench``. It moves the cell's controller, so the cell
    must be reset after. Returns the number of ticks that were not ``tick.OK``."""
    not_ok = 0
    for _ in range(ticks):
        if _run_tick(context) != tick.OK:
            not_ok += 1
    return not_ok


@numba.cfunc(types.void(types.voidptr, types.voidptr), cache=True, _nrt=False)
def control_callback(model, data):  # type: ignore[no-untyped-def]
    """``mjcb_control``: the tick of the cell that owns ``data``, if it armed its context."""
    context_address = _find_context(_address(data))
    if context_address == 0:
        return
    context = _int_view(context_address, (CONTEXT_SIZE,))
    mode = context[MODE]
    if mode == IDLE:
        return
    ctrl = _vector(context, 2)
    xfrc_applied = _matrix(context, 3)
    indices = _integers(context, 10)
    log = _matrix(context, N_ARGUMENTS - 1)
    row = context[TICKS]
    drill, handle = indices[DRILL_BODY], indices[HANDLE_BODY]
    if mode == REPLAY:
        for i in range(7):
            ctrl[i] = log[row, i]
        for i in range(6):
            xfrc_applied[drill, i] = log[row, 7 + i]
            xfrc_applied[handle, i] = log[row, 13 + i]
        context[TICKS] = row + 1
        return
    if context[STATUS] != tick.OK:
        return  # stopped (or failed) earlier in this mj_step: the cell rewinds to there
    status = _run_tick(context)
    if row < log.shape[0]:
        for i in range(7):
            log[row, i] = ctrl[i]
        for i in range(6):
            log[row, 7 + i] = xfrc_applied[drill, i]
            log[row, 13 + i] = xfrc_applied[handle, i]
    context[TICKS] = row + 1
    if status != tick.OK:
        context[STATUS] = status


_callback_function = control_callback.ctypes
"""The callback as MuJoCo takes it (a C function pointer: called without Python or the GIL)."""


def install_callback() -> None:
    """Make the cells' callback MuJoCo's ``mjcb_control`` (a no-op if it already is)."""
    if mujoco.get_mjcb_control() is not _callback_function:
        mujoco.set_mjcb_control(_callback_function)


class TickContext:
    """One cell's entry in the registry: the tick's arrays by address, and the chunk it runs.

    Args:
        model: the cell's model.
        data: the cell's data, whose ``mj_step`` the callback ticks.
        arguments: ``control_tick``'s arrays (``TickArrays.arguments``), which must keep their
            identity for the context's life: the callback holds their addresses.
        longest_chunk: the most ticks one :meth:`run` may be asked for (the operator period).
        can_stop: whether the tick has safety limits to stop at; without, no chunk is ever
            rewound, and the physics state is not saved at each chunk's start.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        arguments: list[np.ndarray],
        longest_chunk: int,
        can_stop: bool = True,
    ) -> None:
        if len(arguments) != N_ARGUMENTS - 1:
            raise BadValueError(f"the tick takes {N_ARGUMENTS - 1} arrays, got {len(arguments)}")
        if model.nu != 7:
            raise BadValueError(f"the callback logs 7 joint references, the model has {model.nu} actuators")
        self.model = model
        self.data = data
        self.log = np.zeros((longest_chunk, LOG_WIDTH))
        self._arrays = [*arguments, self.log]  # held: the context points into them
        self.context = np.zeros(CONTEXT_SIZE, dtype=np.int64)
        for k, array in enumerate(self._arrays):
            if not array.flags["C_CONTIGUOUS"] or array.dtype not in (np.float64, np.int64) or array.ndim > 3:
                raise BadValueError(f"tick array {k} must be C-contiguous float64 or int64 of at most 3 dims")
            at = FIRST_ARRAY + SLOT * k
            self.context[at] = array.ctypes.data
            self.context[at + 1 : at + 1 + array.ndim] = array.shape
        self.can_stop = can_stop
        self._snapshot_kind = mujoco.mjtState.mjSTATE_INTEGRATION
        self._snapshot = np.empty(mujoco.mj_stateSize(model, self._snapshot_kind))
        self._slot = _register(data._address, self.context.ctypes.data)
        weakref.finalize(self, _unregister, self._slot)

    def __deepcopy__(self, memo: dict) -> TickContext:
        raise BadTypeError(_NO_COPY)

    def __reduce__(self) -> tuple:
        raise BadTypeError(_NO_COPY)

    def run(self, ticks: int) -> tuple[int, int]:
        """Run ``ticks`` ticks in one ``mj_step``; return (the first status other than
        ``tick.OK``, or OK; the ticks done). On a safety stop the data is rewound to the end of
        the stopping tick; on an error it is left where ``mj_step`` left it."""
        if not 0 < ticks <= self.log.shape[0]:
            raise BadValueError(f"a chunk runs 1 to {self.log.shape[0]} ticks, got {ticks}")
        context, model, data = self.context, self.model, self.data
        if self.can_stop:
            mujoco.mj_getState(model, data, self._snapshot, self._snapshot_kind)
        context[TICKS] = 0
        context[STATUS] = tick.OK
        context[MODE] = RUN
        try:
            mujoco.mj_step(model, data, ticks)
        finally:
            context[MODE] = IDLE
        status = int(context[STATUS])
        if status == tick.OK:
            return status, ticks
        done = int(context[TICKS])
        if status in tick.STOPS and done < ticks:
            if not self.can_stop:
                raise RuntimeError(f"a cell without safety limits stopped on {tick.STOPS[status]!r}")
            mujoco.mj_setState(model, data, self._snapshot, self._snapshot_kind)
            context[TICKS] = 0
            context[MODE] = REPLAY
            try:
                mujoco.mj_step(model, data, done)
            finally:
                context[MODE] = IDLE
        return status, done


_NO_COPY = (
    "a DrillingCell (or an env or task holding one) cannot be copied or pickled: its compiled tick "
    "holds the addresses of its own arrays and MuJoCo data; make a new one with the same arguments "
    "and seed instead"
)


def _register(data_address: int, context_address: int) -> int:
    with _registry_lock:
        in_use = int(_registry[0])
        free = [slot for slot in range(in_use) if _registry[1 + 2 * slot] == 0]
        if free:
            slot = free[0]
        elif in_use < REGISTRY_SLOTS:
            slot = in_use
        else:
            raise BadValueError(f"more than {REGISTRY_SLOTS} cells alive in one process")
        _registry[2 + 2 * slot] = context_address
        _registry[1 + 2 * slot] = data_address
        _registry[0] = max(in_use, slot + 1)
    return slot


def _unregister(slot: int) -> None:
    with _registry_lock:
        _registry[1 + 2 * slot] = 0
        _registry[2 + 2 * slot] = 0
