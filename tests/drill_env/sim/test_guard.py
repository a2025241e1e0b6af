"""The stability guard (``drill_env.sim.guard``): off changes nothing, on it rescues schedules
below the stability boundary on held-out operators without touching the paper's, and
``agents.evaluate`` runs any policy guarded.

The guard's thresholds were calibrated on training operators 0-7 only (``StabilityGuard``'s
docstring); every judgement here is on held-out operators (``HELD_OUT_SEED_START`` on) or on a
random policy, independent facts the calibration never saw.

The laws were set and judged with the fixed-pace person of environment v0, and these judgements
keep that person (``PERSON``). With v1's adaptive person they do not all hold (measured when v1
came: the paper's schedule woke the guard for 0.9 s on operator 1000001, and the guarded schedules
below the boundary came out less stable than the paper's on two of three operators); the guard is
off by default, and its laws are to be judged again with v1's person (docs/guard.md).
"""

from __future__ import annotations

from functools import partial

import gymnasium as gym
import numpy as np
import pytest

import drill_env
from agents import GuardedPolicy, load_policy, split_guarded
from agents import evaluate as evaluate_command
from agents.evaluation.episodes import Episode, run_episode
from agents.policies.paper import PaperSchedule
from drill_env.errors import BadValueError
from drill_env.human import HELD_OUT_SEED_START, sample_operator
from drill_env.session import DrillingTask
from drill_env.sim.guard import StabilityGuard
from tests.shared import SharedResults

HELD_OUT = [HELD_OUT_SEED_START + i for i in range(3)]
"""Three held-out operators, each with its evaluation's episode seed (operator x 100)."""
INSTABILITY_TOLERANCE = 0.01
"""How much more instability than the paper's schedule a rescued run may score [N^2]: the paper's
scores 0 (the measure never counts a tick), and a cycle the guard stops at its onset may leave a
few counted ticks of the measure's slow average (at most 0.008 N^2 on the training operators;
the oscillation stop is at 100 N^2, the first guard left 1-5 N^2)."""


PERSON = "fixed"
"""Whom the guard's laws were set and judged with (the module doc)."""
ROBOT = {"joint_elasticity": False, "physical_hand_mass": False}
"""The robot they were set and judged on: v0's and v1's rigid joints."""


def _episode(shared: SharedResults, drill_damping: float | None, operator: int, guard: bool = False) -> dict:
    """The paper's schedule (``None``), or it with this drilling damping, on a held-out operator,
    guarded or not; played once in a run, however many tests ask for it (``shared``)."""
    policy = PaperSchedule() if drill_damping is None else PaperSchedule(drill_damping=drill_damping)
    env_kwargs = {"guidance": True, "operator_model": PERSON, **ROBOT}
    if guard:
        env_kwargs["stability_guard"] = True
    key = f"guard-{drill_damping}-{operator}-{'guarded' if guard else 'bare'}"
    return shared.get(key, partial(run_episode, policy, Episode(operator, operator * 100), env_kwargs))


# -- the keyword ---------------------------------------------------------------------------------


def test_a_bad_guard_value_names_the_keyword() -> None:
    with pytest.raises(BadValueError, match="stability_guard"):
        gym.make(drill_env.ENV_ID, stability_guard="yes")
    with pytest.raises(BadValueError, match="stability_guard contact_speed"):
        StabilityGuard(contact_speed=-1.0)
    with pytest.raises(BadValueError, match="stability_guard step"):
        StabilityGuard(step=0.5)
    with pytest.raises(BadValueError, match="stability_guard"):
        DrillingTask(stability_guard=3)


def test_the_guard_is_a_frozen_typed_config() -> None:
    guard = StabilityGuard(threshold=80.0)
    with pytest.raises(AttributeError):
        guard.threshold = 10.0  # type: ignore[misc]
    assert gym.make(drill_env.ENV_ID, stability_guard=guard).unwrapped.stability_guard is guard
    assert gym.make(drill_env.ENV_ID, stability_guard=True).unwrapped.stability_guard == StabilityGuard()
    assert gym.make(drill_env.ENV_ID).unwrapped.stability_guard is None


# -- off: nothing changes; on: the paper's schedule untouched ------------------------------------


def _session(guard) -> dict:
    operator = HELD_OUT_SEED_START
    options = {} if guard == "default" else {"stability_guard": guard}
    task = DrillingTask(
        operator=sample_operator(operator, PERSON), guidance=True, seed=None, **options, **ROBOT
    )
    task.reset(seed=operator * 100)
    return task.run()["metrics"]


def test_guard_off_is_the_cell_without_it() -> None:
    """Explicitly off, the session's every metric is the one of a cell made without the keyword,
    bit for bit (the tick takes the unguarded path)."""
    default, off = _session("default"), _session(False)
    assert default == off
    assert default["guard_time"] == 0.0 and default["guard_effort"] == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("operator", HELD_OUT)
def test_the_paper_schedule_never_triggers_the_guard(shared: SharedResults, operator: int) -> None:
    """On held-out operators the paper's schedule drills stably: guarded, the guard never acts,
    and the effort is the same.

    Met by laws v6 and v7 (one held-out run each, 2026-12-14). Laws v4 and v5 acted on operator
    1000000 for 5.5 s; v6 and v7 were set on training operators alone (``StabilityGuard``'s
    docstring)."""
    bare = _episode(shared, None, operator)
    guarded = _episode(shared, None, operator, guard=True)
    assert bare["termination"] == "done"
    assert guarded["termination"] == "done"
    assert guarded["guard_time"] == 0.0
    assert guarded["E_tot"] == pytest.approx(bare["E_tot"], rel=0.01)


# -- on: the schedules below the boundary ---------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("drill_damping", [600.0, 300.0])
@pytest.mark.parametrize("operator", HELD_OUT)
def test_the_guard_rescues_a_schedule_below_the_boundary(
    shared: SharedResults, drill_damping: float, operator: int
) -> None:
    """Unguarded, the paper's schedule with its drilling damping below the sheet's boundary
    (784 N s/m) ends on a safety stop; guarded, it drills every hole without one, no less stable
    than the paper's schedule on the same operators and seeds."""
    bare = _episode(shared, drill_damping, operator)
    assert bare["termination"] in ("force", "speed", "oscillation", "collision")
    guarded = _episode(shared, drill_damping, operator, guard=True)
    assert guarded["termination"] == "done", f"operator {operator}"
    assert guarded["holes_drilled"] == guarded["holes_total"]
    assert guarded["guard_time"] > 0.0
    paper = _episode(shared, None, operator)
    assert guarded["instability"] <= paper["instability"] + INSTABILITY_TOLERANCE


@pytest.mark.slow
def test_a_random_policy_guarded_never_ends_on_oscillation_or_force() -> None:
    """Twenty episodes of seeded random damping (30-3000 N s/m, a new value every 0.1 s), guarded:
    none ends on the oscillation or the force stop (short episodes keep the wall time down).

    Passed by laws v3 and v4 on these held-out episodes by chance (on 60 training episodes the
    same policy stopped on oscillation 4-6 times under v5 and v6), failed by v6 (one oscillation
    stop); with law v7's floor for a still spindle 1 of 180 training episodes (the actions
    reseeded at each) ends on it, against 23 under v6 (``StabilityGuard``'s docstring).
    Collisions are not this test's: the guard does not steer. Printed: the endings, so that a run
    shows its collisions too."""
    env = gym.make(drill_env.ENV_ID, stability_guard=True, time_limit=30.0, population="held_out", **ROBOT)
    env.action_space.seed(0)
    endings = []
    guarded_time = 0.0
    for episode in range(20):
        env.reset(seed=episode)
        while True:
            _, _, terminated, truncated, info = env.step(env.action_space.sample())
            if terminated or truncated:
                break
        endings.append(info["termination"])
        guarded_time += info["metrics"]["guard_time"]
    print("random policy guarded, held-out endings:", {name: endings.count(name) for name in set(endings)})
    assert not {"oscillation", "force"} & set(endings), endings
    assert guarded_time > 0.0  # random damping does go below the boundary, and the guard acts
    env.close()


def test_step_info_reports_the_added_damping() -> None:
    env = gym.make(drill_env.ENV_ID, stability_guard=True)
    _, info = env.reset(seed=0)
    assert info["guard_damping"] == 0.0
    _, _, _, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert np.isfinite(info["guard_damping"]) and info["guard_damping"] >= 0.0
    env.close()


# -- agents.evaluate: the guarded: prefix --------------------------------------------------------


def test_a_guarded_spec_loads_its_policy_and_asks_for_the_guard() -> None:
    policy = load_policy("guarded:baseline")
    assert isinstance(policy, GuardedPolicy) and isinstance(policy.policy, PaperSchedule)
    assert policy.env_kwargs == {"stability_guard": True}
    assert split_guarded("baseline") == (False, "baseline")
    for bad in ("guarded:", "guarded:guarded:baseline", "guarded:nonsense"):
        with pytest.raises(BadValueError):
            load_policy(bad)


def test_evaluate_rejects_a_malformed_guarded_spec(tmp_path, capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        evaluate_command.main(["--policies", "guarded:", "--out", str(tmp_path)])
    assert stop.value.code == 2
    assert "guarded:" in capsys.readouterr().err


def test_evaluate_runs_a_policy_with_and_without_the_guard(tmp_path) -> None:
    code = evaluate_command.main(
        [
            "--policies", "baseline", "guarded:baseline",
            "--operators", "1", "--trials", "1", "--jobs", "1", "--no-video", "--out", str(tmp_path),
        ]
    )  # fmt: skip
    assert code == 0
    rows = (tmp_path / "episodes.csv").read_text().splitlines()
    header = rows[0].split(",")
    by_policy = {row.split(",")[header.index("policy")]: row.split(",") for row in rows[1:]}
    assert set(by_policy) == {"baseline", "guarded-baseline"}
    stored = (tmp_path / "episodes" / "guarded-baseline" / "WH").glob("*.json")
    import json

    document = json.loads(next(stored).read_text())
    assert document["env_kwargs"]["stability_guard"] is True
    for name in ("E_tot", "guard_time"):
        assert name in header


# -- the impact limit's prediction ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("speed", "force", "damping"),
    [(0.10, 10.0, 1000.0), (0.20, 5.0, 600.0), (0.08, 30.0, 800.0), (0.30, 0.0, 400.0)],
)
def test_the_impact_prediction_matches_the_admittance_integrated(
    speed: float, force: float, damping: float
) -> None:
    """``impact_too_fast`` says the tip would meet the sheet above the contact speed exactly when
    the admittance m dv/dt + b v = F, integrated numerically (scipy), has not slowed to it within
    the distance: checked a tenth of a millimetre either side of the integrated distance. (The
    guard gives it the force's magnitude: a pull away from the sheet counts as a push, to be safe.)"""
    from scipy.integrate import solve_ivp

    from drill_env.sim.guard import impact_too_fast

    mass, contact_speed = 50.0, 0.05

    def slowed(_, y):
        return y[1] - contact_speed

    slowed.terminal = True
    solution = solve_ivp(
        lambda _, y: [y[1], (force - damping * y[1]) / mass],
        (0.0, 10.0),
        [0.0, speed],
        events=slowed,
        rtol=1e-10,
        atol=1e-12,
    )
    distance = float(solution.y_events[0][0][0])  # travelled until the speed is the contact speed
    assert impact_too_fast(speed, force, damping, mass, distance + 1e-4, contact_speed) is False
    assert impact_too_fast(speed, force, damping, mass, distance - 1e-4, contact_speed) is True
    # Pushed on steadily faster than the contact speed, it is too fast from any distance.
    assert impact_too_fast(0.01, 1.2 * contact_speed * damping, damping, mass, 1.0, contact_speed) is True


# -- the guidance's lock -------------------------------------------------------------------------


def _marched_lock_first(tip, direction, center, radius) -> bool:
    """Walk the straight path in 0.01 mm steps over a sheet z = 0: is the sphere entered before
    the sheet? (Brute force, independent of the closed form under test.)"""
    unit = direction / np.linalg.norm(direction)
    # The steps 1 to 39 999 in blocks of points at once, in order, up to the first that meets one.
    for first in range(1, 40_000, 2_000):
        points = tip + (1e-5 * np.arange(first, min(first + 2_000, 40_000)))[:, None] * unit
        inside = np.linalg.norm(points - center, axis=1) < radius
        met = np.flatnonzero(inside | (points[:, 2] <= 0.0))
        if met.size:
            return bool(inside[met[0]])  # the first step that meets either (the sphere checked first)
    return bool(unit[2] >= 0.0)  # never met the sheet within 0.4 m: heading away from it


def test_the_lock_comes_first_exactly_when_the_path_enters_the_sphere_before_the_sheet() -> None:
    """``lock_comes_first`` against the path walked step by step, for a sheet z = 0 and the lock
    sphere of the paper's 50 mm radius around a target on it, from many tips and directions."""
    from drill_env.sim.guard import LOCK_CENTER, LOCK_RADIUS, lock_comes_first, new_guard_state

    rng = np.random.default_rng(0)
    normal = np.array([0.0, 0.0, 1.0])
    center, radius = np.zeros(3), 0.05
    state = new_guard_state()
    tip = np.array([0.06, 0.0, 0.02])
    assert not lock_comes_first(state, tip, np.array([-1.0, 0.0, -0.2]), -normal, normal, 0.02)  # no lock set
    state[LOCK_CENTER], state[LOCK_RADIUS] = center, radius
    checked = {True: 0, False: 0}
    for _ in range(300):
        tip = np.array([*rng.uniform(-0.12, 0.12, 2), rng.uniform(0.001, 0.03)])
        if np.linalg.norm(tip - center) < radius:
            assert lock_comes_first(state, tip, -normal, -normal, normal, tip[2])  # inside: locks at once
            continue
        velocity = rng.normal(size=3)
        expected = _marched_lock_first(tip, velocity, center, radius)
        # The force along the velocity: the answer is the path's.
        assert lock_comes_first(state, tip, velocity, velocity, normal, tip[2]) is expected
        # Pushed straight at the sheet instead, the lock comes first only if both paths meet it first.
        assert lock_comes_first(state, tip, velocity, -normal, normal, tip[2]) is (
            expected and _marched_lock_first(tip, -normal, center, radius)
        )
        checked[expected] += 1
    assert min(checked.values()) > 30  # both answers were drawn often


def test_the_guidance_tells_the_guard_of_its_lock_until_the_alignment() -> None:
    """With guidance the guard knows the lock sphere (the target's point, ``lock_radius``) in free
    motion and near the target, and no longer once the alignment has started; without guidance
    there is no lock."""
    from drill_env.sim.guard import LOCK_CENTER, LOCK_RADIUS

    operator = sample_operator(0)
    task = DrillingTask(operator=operator, guidance=True, stability_guard=True)
    task.reset(seed=0)
    state = task.cell._arrays.guard_state
    assert state[LOCK_RADIUS] == task.guidance.config.lock_radius
    np.testing.assert_array_equal(state[LOCK_CENTER], task.current_target.point)
    while task.phase.name in ("FREE", "NEAR") and not task.finished:
        task.step()
        if task.phase.name in ("FREE", "NEAR"):
            assert state[LOCK_RADIUS] == task.guidance.config.lock_radius
    assert task.phase.name == "ALIGN"
    assert state[LOCK_RADIUS] == 0.0
    unguided = DrillingTask(operator=operator, guidance=False, stability_guard=True)
    unguided.reset(seed=0)
    assert unguided.cell._arrays.guard_state[LOCK_RADIUS] == 0.0


# -- the contact floor with the spindle still -----------------------------------------------------


@pytest.mark.parametrize("spindle", [False, True])
def test_the_floor_on_the_sheet_is_higher_while_the_spindle_is_still(spindle: bool) -> None:
    """A 20 N push onto the sheet's apex from 1 mm above at the paper's free-motion damping: the
    admittance runs on the sheet at the still spindle's floor (2000 N s/m) with the bit still, at
    the contact floor (the paper's 1000) with it running; the tick reads the spindle's state."""
    from drill_env.sim.cell import DrillingCell
    from drill_env.sim.operator_protocol import ScriptedWrench
    from drill_env.sim.posture import solve_posture
    from drill_env.stability_map import APEX_ABOVE

    guard = StabilityGuard()
    cell = DrillingCell(
        ScriptedWrench([0.0, 0.0, -20.0, 0.0, 0.0, 0.0]), seed=0, stability_guard=guard, **ROBOT
    )
    cell.reset(seed=0, posture=solve_posture(cell.model, APEX_ABOVE))
    cell.set_damping(100.0, 5.0)
    cell.set_spindle(spindle)
    cell.step(200)  # it touches at 0.11-0.14 s; an onset at the face could not come before 0.25 s
    assert cell.sheet_distance < 0.0  # on the sheet
    floor = guard.contact_floor if spindle else guard.still_spindle_floor
    assert cell.admittance.damping[0] + cell.guard_damping == pytest.approx(floor, rel=1e-6)


# -- the calibration command refuses what would judge on held-out people -------------------------


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["paper", "--operators", "5", "1000001"], "--operators 5 1000001"),
        (["paper", "--operators", "8", "8"], "--operators 8 8"),
        (["random", "--operators", "0", "5"], "--operators"),
        (["600", "--guard", "[1]"], "--guard"),
        (["600", "--guard", '{"onset": -1}'], "stability_guard onset"),
        (["paper", "--seed-each-episode"], "--seed-each-episode"),
        (["random", "--safety-limits", '{"speed": 1}'], "--safety-limits"),
        (["paper", "--safety-limits", "{}"], "--safety-limits"),
    ],
)
def test_the_calibration_command_names_a_bad_argument(argv, named, capsys) -> None:
    from agents import guard_calibration

    with pytest.raises(SystemExit) as stop:
        guard_calibration.main(argv)
    assert stop.value.code == 2
    assert named in capsys.readouterr().err
