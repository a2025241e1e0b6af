"""Safety every tick, one measure of instability, and a reward in which failing never pays.

The measure is checked on signals whose band power is known analytically (a sine through the
filters' own frequency response, from scipy), the stops against the quantity they watch tick by
tick, and the scores against runs of the paper's schedule that crash and runs that complete.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from functools import partial

import numpy as np
import pytest
from scipy import signal

from agents.policies.paper import PaperSchedule
from drill_env.env import CurvedSurfaceDrillingEnv
from drill_env.errors import BadValueError
from drill_env.human import HELD_OUT_SEED_START
from drill_env.rl.reward import RewardWeights
from drill_env.sim.cell import DrillingCell
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.oscillation import OscillationMeasure, oscillation_power
from drill_env.sim.safety import SafetyLimits
from tests.shared import SharedResults

DT = 0.001


def _band_gain(frequency: float) -> float:
    """|H(f)|^2 of the measure's 3-20 Hz band-pass, from scipy's frequency response."""
    sections = signal.butter(2, (3.0, 20.0), btype="bandpass", fs=1.0 / DT, output="sos")
    _, response = signal.sosfreqz(sections, worN=[frequency], fs=1.0 / DT)
    return float(abs(response[0]) ** 2)


@pytest.mark.parametrize(("amplitude", "frequency"), [(4.0, 8.0), (3.0, 5.0), (10.0, 15.0)])
def test_oscillation_power_of_a_sine_is_its_band_power(amplitude: float, frequency: float) -> None:
    """A sine of amplitude A has power A^2 / 2; the band-pass passes |H(f)|^2 of it."""
    t = np.arange(0.0, 4.0, DT)
    power, window_mean = oscillation_power(amplitude * np.sin(2.0 * np.pi * frequency * t), DT)
    expected = amplitude**2 / 2.0 * _band_gain(frequency)
    settled = power[2000:]
    assert np.mean(settled) == pytest.approx(expected, rel=0.02)
    # sin^2 = (1 - cos 2wt) / 2: the running average (first order, tau = 0.25 s) passes the 2f
    # ripple at 1 / hypot(1, 4 pi f tau) of the mean (6 % at 5 Hz).
    ripple = expected / np.hypot(1.0, 4.0 * np.pi * frequency * 0.25)
    assert np.all(np.abs(settled - expected) < 1.1 * ripple + 0.01 * expected)
    assert window_mean[-1] == pytest.approx(expected, rel=0.02)


def test_voluntary_force_tremor_and_steps_are_not_oscillation() -> None:
    t = np.arange(0.0, 6.0, DT)
    slow_push = 30.0 * np.sin(2.0 * np.pi * 1.0 * t)  # 1 Hz: voluntary band
    tremor = 0.4 * np.sin(2.0 * np.pi * 9.0 * t)  # 0.4 N at 9 Hz: under the 1.5 N RMS floor
    step = np.where(t > 3.0, 40.0, 0.0)  # a push or a breakthrough
    for force in (slow_push, tremor, step, slow_push + tremor):
        power, _ = oscillation_power(force, DT)
        assert np.max(power) == 0.0


def test_the_episode_mean_never_exceeds_the_largest_window_mean() -> None:
    """Why a run that is not stopped scores at most the oscillation limit: for runs longer than a
    window, mean(p) <= max over windows of the window's mean(p)."""
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 20.0, DT)
    for _ in range(5):
        bursts = (rng.random(t.size) < 0.002).cumsum() % 2  # random on/off stretches
        force = bursts * rng.uniform(2, 20) * np.sin(2 * np.pi * rng.uniform(4, 12) * t)
        force = force + rng.normal(0.0, 0.5, t.size)
        power, window_mean = oscillation_power(force, DT)
        assert np.max(power) > 0.0
        assert np.mean(power) <= np.max(window_mean) + 1e-9


def test_measure_refuses_bad_parameters_by_name() -> None:
    with pytest.raises(ValueError, match="ratio"):
        OscillationMeasure(ratio=1.5)
    with pytest.raises(ValueError, match="band"):
        OscillationMeasure(band=(20.0, 3.0))
    with pytest.raises(ValueError, match="finite"):
        oscillation_power(np.array([1.0, np.nan, 0.0]), DT)


def _step_until_stopped(cell: DrillingCell, ticks: int, quantity) -> list[float]:
    trace = []
    for _ in range(ticks):
        cell.step()
        trace.append(quantity(cell))
        if cell.stopped:
            break
    return trace


def test_speed_stop_fires_at_the_tick_that_passes_the_limit() -> None:
    """60 N at b = 30 N s/m heads for 2 m/s: the stop comes at the first tick above 0.3 m/s
    (below the ~0.47 m/s at which joint 4 reaches its velocity limit along this push)."""
    limits = SafetyLimits(max_speed=0.3)
    cell = DrillingCell(ScriptedWrench([60.0, 0.0, 0.0, 0.0, 0.0, 0.0]), seed=0, safety=limits)
    cell.set_damping(30.0, 1e4)
    speeds = _step_until_stopped(cell, 5000, lambda c: float(np.linalg.norm(c.tip_twist[:3])))
    assert cell.stop_reason == "speed"
    assert speeds[-1] > limits.max_speed
    assert max(speeds[:-1]) <= limits.max_speed
    before = cell.ticks
    cell.step(100)  # a stopped cell stays stopped
    assert cell.ticks == before


def test_oscillation_stop_fires_in_stiff_contact_at_low_damping() -> None:
    """The tip pressed into the sheet (k_e = 1e5 N/m) at b = 100 N s/m oscillates (docs/stability.md:
    the boundary is ~780 N s/m); the force limit off, the oscillation stop must catch it, at the
    tick whose window mean passes the limit."""
    from drill_env.sim.posture import solve_posture

    limits = SafetyLimits(max_force=np.inf)
    cell = DrillingCell(ScriptedWrench([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]), seed=0, safety=limits)
    cell.reset(seed=0, posture=solve_posture(cell.model, [0.6, 0.0, 0.2 + 0.002]))
    cell.set_damping(100.0, 1e4)
    trace = _step_until_stopped(cell, 20_000, lambda c: c.oscillation_window_power)
    assert cell.stop_reason == "oscillation"
    assert trace[-1] > limits.oscillation_power >= max(trace[:-1])


def _play(guidance: bool, operator: int, drill_damping: float | None, policy_hz: float) -> dict:
    env = CurvedSurfaceDrillingEnv(guidance=guidance, operator=operator, policy_hz=policy_hz)
    observation, _ = env.reset(seed=operator)
    policy = None
    if drill_damping is not None:
        policy = PaperSchedule(drill_damping=drill_damping, policy_hz=policy_hz)
    state, total = None, 0.0
    while True:
        if policy is None:
            action = -np.ones(env.action_space.shape, dtype=np.float32)
        else:
            action, state = policy.predict(observation, state)
        observation, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            break
    force = np.linalg.norm(env.cell.force_log(), axis=1)
    env.close()
    return {"return": total, "metrics": info["metrics"], "termination": info["termination"], "force": force}


def _wanted(
    guidance: bool, operator: int, drill_damping: float | None, policy_hz: float = 10.0
) -> tuple[str, Callable[[], dict]]:
    """One episode on a held-out operator: the paper's schedule with this drilling damping, or
    (``None``) the constant minimum-damping action; as a key and how to play it, for ``shared``
    (the tests below share their episodes, each played once in a run)."""
    key = f"safety-{'WH' if guidance else 'WOH'}-{operator}-{drill_damping}-{policy_hz}"
    return key, partial(_play, guidance, operator, drill_damping, policy_hz)


def _episode(shared: SharedResults, *arguments) -> dict:
    return shared.get(*_wanted(*arguments))


OPERATORS = tuple(HELD_OUT_SEED_START + i for i in range(5))
DAMPINGS = (100.0, 300.0, 600.0, 1000.0, 2000.0)
GUIDANCE = pytest.mark.parametrize("guidance", [True, False], ids=["WH", "WOH"])


def _assert_ends_well(run: dict) -> None:
    """A run ends done, on its time limit or on a named stop, and never pushes past the force limit."""
    if run["termination"] not in ("done", "time_limit"):
        assert run["termination"] in ("force", "speed", "oscillation", "collision")
        assert run["metrics"]["termination"] == run["termination"]
    limit = SafetyLimits().max_force
    force = run["force"]
    growth = np.max(np.diff(force)) if force.size > 1 else 0.0
    # The stop comes at the tick that passes the limit: at most one tick's growth beyond it.
    assert force.max() <= limit + max(growth, 0.0) + 1e-9
    if run["termination"] == "force":
        assert force[-1] > limit >= np.max(force[:-1])


@pytest.mark.slow
@GUIDANCE
@pytest.mark.parametrize("damping", DAMPINGS)
@pytest.mark.parametrize("operator", OPERATORS)
def test_a_safety_stop_comes_at_the_tick_that_passes_its_limit(
    shared: SharedResults, guidance: bool, operator: int, damping: float
) -> None:
    """The sweep of the test below one episode a test, so that its episodes are played in
    parallel; each run's own checks here, the whole sweep's there."""
    _assert_ends_well(_episode(shared, guidance, operator, damping))


@pytest.mark.slow
@pytest.mark.parametrize(
    "guidance",
    [
        pytest.param(True, id="WH"),
        pytest.param(False, id="WOH"),
    ],
)
def test_a_safety_stop_scores_less_stable_and_lower_than_any_completed_run(
    shared: SharedResults, guidance: bool
) -> None:
    """The whole sweep, its 25 episodes played by the test above (or here, if it has not run)."""
    sweep = [(operator, damping) for operator in OPERATORS for damping in DAMPINGS]
    runs = shared.get_all(_wanted(guidance, operator, damping) for operator, damping in sweep)
    stopped = [run for run in runs if run["termination"] not in ("done", "time_limit")]
    completed = [run for run in runs if run["termination"] == "done"]
    assert stopped and completed  # the sweep crosses the stability boundary both ways
    least_stable_completed = max(r["metrics"]["instability"] for r in completed)
    assert min(r["metrics"]["instability"] for r in stopped) > least_stable_completed
    worst = min(completed, key=lambda r: r["return"])
    assert max(r["return"] for r in stopped) < worst["return"], (
        f"finished at {worst['return']:.1f} after {worst['metrics']['t_tot']:.0f} s at "
        f"{worst['metrics']['instability']:.2f} N^2 of instability on average: "
        + ", ".join(f"{o} at {d:g}" for (o, d), r in zip(sweep, runs, strict=True) if r is worst)
    )
    for run in runs:
        _assert_ends_well(run)


@pytest.mark.slow
@GUIDANCE
@pytest.mark.parametrize("operator", [HELD_OUT_SEED_START + i for i in range(10)])
def test_constant_minimum_damping_never_beats_the_papers_schedule(
    shared: SharedResults, guidance: bool, operator: int
) -> None:
    crash = _episode(shared, guidance, operator, None)
    paper = _episode(shared, guidance, operator, 1000.0)
    assert crash["return"] < paper["return"], (operator, crash["termination"], paper["termination"])


def test_the_same_stop_at_any_policy_rate(shared: SharedResults) -> None:
    """A constant action gives the same damping at every rate: the run, and its stop, are the
    same to the tick; the paper's schedule acts on phases seen later at 10 Hz, yet stops on the
    same limit."""
    operator = HELD_OUT_SEED_START + 1
    slow, fast = _episode(shared, True, operator, None, 10.0), _episode(shared, True, operator, None, 100.0)
    assert slow["termination"] == fast["termination"] != "done"
    assert slow["metrics"]["t_tot"] == fast["metrics"]["t_tot"]
    slow, fast = _episode(shared, True, operator, 100.0, 10.0), _episode(shared, True, operator, 100.0, 100.0)
    assert slow["termination"] == fast["termination"] != "done"


def test_a_truncation_is_charged_for_the_unfinished_work() -> None:
    """One second is too short to drill: truncated, with the three holes' end cost,
    3 x (10 + 40 J x 1 + 60 s x 0.1) = 168, and no stop's extra 300."""
    env = CurvedSurfaceDrillingEnv(operator=HELD_OUT_SEED_START, time_limit=1.0)
    observation, _ = env.reset(seed=0)
    action = PaperSchedule().predict(observation)[0]
    while True:
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert truncated and not terminated and info["termination"] == "time_limit"
    assert info["reward_parts"]["safety"] == pytest.approx(-168.0)
    assert RewardWeights().unfinished_cost(3) == pytest.approx(168.0)


def test_random_actions_raise_no_mujoco_warning_and_write_no_log(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    env = CurvedSurfaceDrillingEnv(time_limit=30.0)
    env.action_space.seed(0)
    for episode in range(20):
        env.reset(seed=episode)
        while True:
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                break
        assert all(warning.number == 0 for warning in env.unwrapped.data.warning), episode
    assert not os.path.exists(tmp_path / "MUJOCO_LOG.TXT")


def test_safety_limits_may_be_a_dict_of_some_of_their_names() -> None:
    """A command line sets limits as a dict (``--env-kwargs 'safety_limits={max_speed: 0.4}'``,
    how a learner trains with a margin below the real limits); an unknown name is refused."""
    env = CurvedSurfaceDrillingEnv(operator=3, safety_limits={"max_speed": 0.05})
    assert env.safety_limits == SafetyLimits(max_speed=0.05)
    policy, (observation, _), info = PaperSchedule(), env.reset(seed=0), {}
    for _ in range(600):
        observation, _, terminated, truncated, info = env.step(policy.predict(observation)[0])
        if terminated or truncated:
            break
    # The paper's schedule guides free motion at 100 N s/m: a person's reach passes 0.05 m/s.
    assert terminated and info["termination"] == "speed"
    with pytest.raises(BadValueError, match="max_sped"):
        CurvedSurfaceDrillingEnv(safety_limits={"max_sped": 0.4})
