"""The tick inside ``mj_step`` (``drill_env.sim.control_callback``) against the loop it replaced,
and the guarantees a process-wide callback must keep: each cell ticks with its own state, only
inside its own ``mj_step``, and a safety stop ends the cell at the tick that passes the limit."""

from __future__ import annotations

import copy
import pickle

import mujoco
import numpy as np
import pytest

from drill_env.errors import BadTypeError
from drill_env.sim import tick
from drill_env.sim.admittance import AdmittanceConfig
from drill_env.sim.cell import DrillingCell
from drill_env.sim.control_callback import install_callback
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.safety import SafetyLimits


def _cell(push: float = 5.0, seed: int = 0, **kwargs: object) -> DrillingCell:
    return DrillingCell(ScriptedWrench([push, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=seed, **kwargs)


def _snapshot(cell: DrillingCell) -> dict[str, np.ndarray]:
    """Everything a tick changes: the physics, the controller's state and the metric sums."""
    arrays = cell._arrays
    return {
        "qpos": cell.data.qpos.copy(),
        "qvel": cell.data.qvel.copy(),
        "ctrl": cell.data.ctrl.copy(),
        "time": np.array([cell.data.time]),
        "state": arrays.state.copy(),
        "counters": arrays.counters.copy(),
        "admittance": arrays.admittance.copy(),
        "filter_ring": arrays.filter_ring.copy(),
        "latency_ring": arrays.latency_ring.copy(),
        "joint_reference": arrays.joint_reference.copy(),
        "sums": arrays.sums.copy(),
        "oscillation": arrays.oscillation.averages.copy(),
    }


def _assert_same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_the_callback_ticks_as_the_loop_of_mj_step1_tick_mj_step2_did() -> None:
    """The old loop, by hand (no callback installed), against the cell's chunks in mj_step."""
    ticks = 300
    in_step = _cell(20.0)
    in_step.step(ticks)
    by_hand = _cell(20.0)
    by_hand.step(1)  # the operator's command for the first period, and tick 0
    arguments = by_hand._arrays.arguments()
    callback = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(None)
    try:
        for _ in range(ticks - 1):  # the scripted command never changes: no operator to ask
            mujoco.mj_step1(by_hand.model, by_hand.data)
            assert tick.control_tick(*arguments) == tick.OK
            mujoco.mj_step2(by_hand.model, by_hand.data)
    finally:
        mujoco.set_mjcb_control(callback)
    assert by_hand._arrays.counters[tick.TICK] == ticks
    _assert_same(_snapshot(in_step), _snapshot(by_hand))
    assert np.linalg.norm(in_step.tip_twist[:3]) > 0.05  # it moved: the comparison means something


def test_two_cells_stepped_alternately_each_give_their_result_alone() -> None:
    settings = [
        {"push": 8.0, "seed": 1},
        {"push": -15.0, "seed": 2, "admittance": AdmittanceConfig(mass=30.0, damping=300.0)},
    ]
    alone = []
    for setting in settings:
        cell = _cell(**setting)
        cell.step(1000)
        alone.append(_snapshot(cell))
    first, second = (_cell(**setting) for setting in settings)
    for chunk in (7, 13, 1, 29, 50) * 10:  # chunks that cross the operator's 20-tick period
        first.step(chunk)
        second.step(chunk)
    assert first.ticks == second.ticks == 1000
    _assert_same(_snapshot(first), alone[0])
    _assert_same(_snapshot(second), alone[1])
    assert not np.allclose(alone[0]["qpos"], alone[1]["qpos"], atol=1e-3)


def test_mj_forward_on_a_cells_data_does_not_move_its_controller() -> None:
    """An mj_forward (rendering, a reset) calls the callback too: the cell's controller stays put,
    and the cell goes on exactly as a twin whose mj_forward ran with no callback at all."""
    cell, twin = _cell(10.0), _cell(10.0)
    cell.step(250)
    twin.step(250)
    before = _snapshot(cell)
    install_callback()
    for _ in range(3):
        mujoco.mj_forward(cell.model, cell.data)
    after = _snapshot(cell)
    for name in ("state", "counters", "admittance", "filter_ring", "latency_ring", "joint_reference", "sums"):
        np.testing.assert_array_equal(after[name], before[name], err_msg=name)
    callback = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(None)
    try:
        for _ in range(3):
            mujoco.mj_forward(twin.model, twin.data)
    finally:
        mujoco.set_mjcb_control(callback)
    cell.step(250)
    twin.step(250)
    _assert_same(_snapshot(cell), _snapshot(twin))


def test_a_data_the_registry_does_not_know_passes_through_the_callback_untouched() -> None:
    cell = _cell(10.0)
    stranger = mujoco.MjData(cell.model)
    stranger.qpos[:] = cell.data.qpos
    reference = mujoco.MjData(cell.model)
    reference.qpos[:] = cell.data.qpos
    install_callback()
    mujoco.mj_step(cell.model, stranger, 50)
    mujoco.set_mjcb_control(None)
    try:
        mujoco.mj_step(cell.model, reference, 50)
    finally:
        install_callback()
    np.testing.assert_array_equal(stranger.qpos, reference.qpos)
    assert cell.ticks == 0 and cell._arrays.counters[tick.TICK] == 0


@pytest.mark.parametrize("chunk", [1, 20, 5000])
def test_a_safety_stop_ends_the_cell_at_the_tick_that_passes_the_limit(chunk: int) -> None:
    """Tick by tick, a period at a time, or in one call (the stop then falls inside a chunk and
    the cell rewinds and replays it): the same stopping tick and the same data, to the bit."""
    limits = SafetyLimits(max_speed=0.08)
    reference = _cell(40.0, safety=limits)
    while not reference.stopped:
        reference.step(1)
    assert reference.stop_reason == "speed"
    stop_tick = reference.ticks
    assert stop_tick % 20 not in (0, 19)  # the stop lies inside a period: a replay is needed
    cell = _cell(40.0, safety=limits)
    while not cell.stopped:
        cell.step(chunk)
    assert cell.ticks == stop_tick
    assert cell.stop_reason == "speed"
    _assert_same(_snapshot(cell), _snapshot(reference))
    np.testing.assert_array_equal(cell.data.site_xpos, reference.data.site_xpos)
    np.testing.assert_array_equal(cell.data.sensordata, reference.data.sensordata)
    speed = np.linalg.norm(cell.tip_twist[:3])
    assert speed > 0.08  # the stopping tick is the first past the limit
    cell.step(100)
    assert cell.ticks == stop_tick  # a stopped cell does not move until reset


def test_a_cell_refuses_to_be_copied_with_a_clear_error() -> None:
    """A copy would keep the original's array addresses in its compiled tick."""
    cell = _cell()
    with pytest.raises(BadTypeError, match="cannot be copied or pickled"):
        copy.deepcopy(cell)
    with pytest.raises(BadTypeError, match="cannot be copied or pickled"):
        pickle.dumps(cell)
