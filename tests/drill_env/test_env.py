"""The Gymnasium environment: API checks, determinism, reward parts, bad input, rendering."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gymnasium_check_env

import drill_env
from drill_env.env import CurvedSurfaceDrillingEnv
from drill_env.rl.actions import action_from_damping, damping_from_action
from drill_env.rl.observation import OBSERVATION
from drill_env.rl.reward import REWARD_PARTS


@pytest.fixture(scope="module")
def env() -> CurvedSurfaceDrillingEnv:
    return gym.make(drill_env.ENV_ID).unwrapped


def test_registered_on_import_and_by_module_prefix() -> None:
    assert drill_env.ENV_ID in gym.registry
    made = gym.make("drill_env:drill_env/CurvedSurfaceDrilling-v2", policy_hz=20)
    assert made.unwrapped.dt == pytest.approx(0.05)
    assert made.unwrapped.operator_model == "adaptive"
    made.close()


def test_v0_is_the_same_environment_with_the_fixed_pace_person() -> None:
    """The results made before v1 name v0: it must still give the person they were made with."""
    assert drill_env.ENV_ID_V0 in gym.registry
    made = gym.make(drill_env.ENV_ID_V0, policy_hz=20)
    assert made.unwrapped.operator_model == "fixed"
    made.reset(seed=3)
    assert made.unwrapped.cell.operator.model == "fixed"
    made.close()


def test_gymnasium_and_stable_baselines3_checkers_pass(env: CurvedSurfaceDrillingEnv) -> None:
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    gymnasium_check_env(env, skip_render_check=True)
    sb3_check_env(env, warn=True)


def test_vectorised_envs_run() -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vector = gym.make_vec(drill_env.ENV_ID, num_envs=2, vectorization_mode="sync")
    observations, _ = vector.reset(seed=0)
    assert observations.shape == (2, len(OBSERVATION))
    observations, rewards, *_ = vector.step(np.zeros((2, 2), dtype=np.float32))
    assert rewards.shape == (2,)
    vector.close()
    # Workers start fresh processes: the "module:" prefix makes gymnasium import drill_env there.
    subprocess = make_vec_env(f"drill_env:{drill_env.ENV_ID}", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    observations = subprocess.reset()
    observations, rewards, _dones, infos = subprocess.step(np.zeros((2, 2), dtype=np.float32))
    assert observations.shape == (2, len(OBSERVATION)) and len(infos) == 2
    subprocess.close()


def _run(env: CurvedSurfaceDrillingEnv, seed: int, actions: np.ndarray) -> tuple[list, list]:
    observations, parts = [env.reset(seed=seed)[0]], []
    for action in actions:
        observation, reward, terminated, truncated, info = env.step(action)
        observations.append(observation)
        parts.append((reward, info["reward_parts"]))
        if terminated or truncated:
            break
    return observations, parts


def test_same_seed_and_actions_same_episode(env: CurvedSurfaceDrillingEnv) -> None:
    actions = np.random.default_rng(0).uniform(-0.6, 0.6, (60, 2)).astype(np.float32)
    first, first_parts = _run(env, 3, actions)
    again, again_parts = _run(env, 3, actions)
    np.testing.assert_array_equal(np.array(first), np.array(again))
    assert first_parts == again_parts
    other, _ = _run(env, 4, actions)
    assert not np.array_equal(np.array(first[: len(other)]), np.array(other[: len(first)]))


def test_reward_is_the_sum_of_its_parts(env: CurvedSurfaceDrillingEnv) -> None:
    actions = np.random.default_rng(1).uniform(-1, 1, (80, 2)).astype(np.float32)
    _, parts = _run(env, 5, actions)
    for reward, reward_parts in parts:
        assert tuple(reward_parts) == REWARD_PARTS == ("effort", "instability", "time", "holes", "safety")
        assert reward == sum(reward_parts.values())
        assert isinstance(reward, float)


def test_observations_are_fresh_arrays(env: CurvedSurfaceDrillingEnv) -> None:
    first, _ = env.reset(seed=0)
    second, *_ = env.step(np.zeros(2, dtype=np.float32))
    third, *_ = env.step(np.zeros(2, dtype=np.float32))
    assert not np.shares_memory(second, third) and not np.shares_memory(first, second)
    kept = third.copy()
    third[:] = 1e6
    fourth, *_ = env.step(np.zeros(2, dtype=np.float32))
    assert np.all(np.abs(fourth) < 1e5) and not np.array_equal(kept, third)
    assert first.dtype == np.float32 and env.observation_space.contains(first)
    # No entry is constant over an episode's first steps but the one-hots and flags.
    samples = np.array([env.step(np.zeros(2, dtype=np.float32))[0] for _ in range(30)])
    moving = {name for (name, *_), column in zip(OBSERVATION, samples.T, strict=True) if np.ptp(column) > 0}
    assert {"tip_x", "tip_vx", "interaction_fz", "human_fx", "distance"} <= moving


def test_bad_actions_and_arguments_are_refused_by_name(env: CurvedSurfaceDrillingEnv) -> None:
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0], dtype=np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, np.inf], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    env.step(np.array([5.0, -7.0], dtype=np.float32))  # clipped, not refused
    assert env.cell.admittance.damping_target[0] == pytest.approx(3000.0)
    assert env.cell.admittance.damping_target[3] == pytest.approx(1.0)
    for kwargs, name in (
        ({"policy_hz": 7.0}, "policy_hz"),
        ({"render_mode": "video"}, "render_mode"),
        ({"population": "everyone"}, "population"),
        ({"operator": "bob"}, "operator"),
        ({"workpiece": "sphere"}, "workpiece"),
        ({"reward_weights": {"effort": -1}}, "effort"),
    ):
        with pytest.raises(ValueError, match=name):
            CurvedSurfaceDrillingEnv(**kwargs)


def test_action_map_is_log_uniform_and_contains_the_papers_values() -> None:
    assert damping_from_action(np.array([-1.0, -1.0])) == pytest.approx((30.0, 1.0))
    assert damping_from_action(np.array([1.0, 1.0])) == pytest.approx((3000.0, 100.0))
    assert damping_from_action(np.array([0.0, 0.0])) == pytest.approx((300.0, 10.0))
    for b, b_rot in ((100.0, 5.0), (600.0, 20.0), (1000.0, 20.0)):
        assert damping_from_action(action_from_damping(b, b_rot)) == pytest.approx((b, b_rot), rel=1e-5)


def test_virtual_mass_rises_no_faster_than_passivity_allows() -> None:
    env = CurvedSurfaceDrillingEnv(control_mass=True)
    env.reset(seed=0)
    low_damping = np.array([-1.0, -1.0, 1.0, 1.0], dtype=np.float32)  # b = 30, ask for 100 kg
    env.step(low_damping)
    mass = env.cell.admittance.mass
    assert mass[0] <= 50.0 + 2.0 * 100.0 * env.dt + 1e-9  # 2 b dt, b at most the start's 100
    assert mass[0] < 100.0
    env.step(np.array([-1.0, -1.0, -1.0, -1.0], dtype=np.float32))
    assert env.cell.admittance.mass[0] == pytest.approx(10.0)  # lowering is always passive


def test_docstring_tables_match_the_spaces(env: CurvedSurfaceDrillingEnv) -> None:
    doc = CurvedSurfaceDrillingEnv.__doc__
    for section in (
        "## Description",
        "## Action Space",
        "## Observation Space",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
        "## Version History",
    ):
        assert section in doc
    section = doc.split("## Observation Space")[1].split("## Rewards")[0]
    rows = [
        line.split("|")[2].strip().strip("`")
        for line in section.splitlines()
        if line.strip().startswith("|") and line.split("|")[1].strip().isdigit()
    ]
    assert rows == [name for name, *_ in OBSERVATION]
    assert len(rows) == env.observation_space.shape[0] == len(OBSERVATION)
    bounds = [
        (float(line.split("|")[4]), float(line.split("|")[5]))
        for line in section.splitlines()
        if line.strip().startswith("|") and line.split("|")[1].strip().isdigit()
    ]
    low, high = np.array(bounds).T
    assert np.allclose(low, env.observation_space.low, rtol=1e-3)
    assert np.allclose(high, env.observation_space.high, rtol=1e-3)
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))
    assert f"({len(OBSERVATION)},)" in doc


def test_rgb_frame_and_video(tmp_path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    from agents.policies.paper import PaperSchedule
    from drill_env.rendering import record_episode

    env = gym.make(drill_env.ENV_ID, render_mode="rgb_array", width=320, height=240)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # not a blank image: the cell is in it
    path = record_episode(env, PaperSchedule(), tmp_path / "clip.mp4", seed=0, fps=5, max_seconds=3.0)
    assert path.stat().st_size > 1000
    env.close()


def test_randomized_targets_change_between_resets_and_stay_drillable() -> None:
    env = CurvedSurfaceDrillingEnv(randomize_targets=True, operator=1_000_001)
    env.reset(seed=0)
    first = [t.point.copy() for t in env.task.targets]
    env.reset(seed=1)
    second = [t.point.copy() for t in env.task.targets]
    assert not np.allclose(first, second)
    assert [round(np.degrees(t.phi)) for t in env.task.targets] == [5, 30, 45]
    from agents.policies.paper import PaperSchedule

    policy, (observation, _), state = PaperSchedule(), env.reset(seed=2), None
    while True:
        action, state = policy.predict(observation, state)
        observation, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert info["metrics"]["holes_drilled"] == 3


def test_safety_limits_end_the_episode() -> None:
    from drill_env.sim.posture import solve_posture
    from drill_env.sim.safety import SafetyLimits

    strict = CurvedSurfaceDrillingEnv(operator=1_000_001, safety_limits=SafetyLimits(max_force=5.0))
    strict.reset(seed=0)
    for _ in range(100):
        _, _, terminated, _, info = strict.step(np.zeros(2, dtype=np.float32))
        if terminated:
            break
    # The stop's 300, and the three unfinished holes at 10 + 40 J + 0.1 x 60 s each.
    assert terminated and info["termination"] == "force" and info["reward_parts"]["safety"] == -468.0
    assert "metrics" in info

    # The drill housing pushed into the sheet: a collision of something other than the bit.
    limits = SafetyLimits(max_force=np.inf, max_speed=np.inf)
    env = CurvedSurfaceDrillingEnv(operator=1_000_001, safety_limits=limits)
    env.reset(seed=0)
    env.cell.reset(posture=solve_posture(env.cell.model, [0.6, 0.0, 0.2 - 0.12]))
    _, _, terminated, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert terminated and info["termination"] == "collision"
    # The bit alone inside the sheet is no collision (it is drilled, not collided with).
    env.reset(seed=0)
    env.cell.reset(posture=solve_posture(env.cell.model, [0.6, 0.0, 0.2 - 0.03]))
    _, _, terminated, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert info.get("termination") != "collision"


def test_human_rendering_without_a_display_is_refused_plainly(monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="display"):
        CurvedSurfaceDrillingEnv(render_mode="human")


def test_the_operator_model_picks_the_person_each_reset_draws() -> None:
    """``operator_model`` chooses who a seed gives (the adaptive person by default, v1); the same
    seed is the same person either way but for the alignment by eye calibrated for the adaptive one,
    and the same reset seed the same episode; an unknown model is refused by name."""
    adaptive = CurvedSurfaceDrillingEnv()
    fixed = CurvedSurfaceDrillingEnv(operator_model="fixed")
    for env in (adaptive, fixed):
        env.reset(seed=3)
    assert adaptive.cell.operator.model == "adaptive" and fixed.cell.operator.model == "fixed"
    assert adaptive.operator_seed == fixed.operator_seed
    calibrated = ("perception_noise", "alignment_tolerance", "display_reading_time")
    unchanged = {k: v for k, v in vars(fixed.cell.operator.params).items() if k not in calibrated}
    assert unchanged == {k: v for k, v in vars(adaptive.cell.operator.params).items() if k not in calibrated}
    action = action_from_damping(100.0, 5.0)
    first = [adaptive.step(action)[0] for _ in range(30)]
    adaptive.reset(seed=3)
    np.testing.assert_array_equal(first, [adaptive.step(action)[0] for _ in range(30)])
    with pytest.raises(ValueError, match="operator_model must be one of 'fixed', 'adaptive'"):
        CurvedSurfaceDrillingEnv(operator_model="lazy")


def test_guidance_both_draws_each_condition_by_the_reset_seed() -> None:
    """For a learner of both conditions: each reset draws one, the same for the same seed; the
    display the person reads, the guidance and the observation agree on it."""
    env = CurvedSurfaceDrillingEnv(guidance="both", operator=900_001)
    index = [name for name, *_ in OBSERVATION].index("haptic_guidance")
    drawn = []
    for seed in range(16):
        observation, _ = env.reset(seed=seed)
        guided = env.task.config.haptic_guidance
        assert env.task.guidance.config.haptic_guidance == guided
        assert env.task.display.haptic_guidance == guided
        assert observation[index] == float(guided)
        drawn.append(guided)
    assert 4 <= sum(drawn) <= 12  # even odds: both conditions, neither nearly always
    again = [env.reset(seed=seed) and env.task.config.haptic_guidance for seed in range(16)]
    assert again == drawn
