"""The paper's schedule as a policy, and loading policies by spec."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import drill_env
from agents import POLICY_KINDS, load_policy
from agents.policies.paper import PaperSchedule
from agents.policies.tuned import PAPER_PARAMETERS, TunedSchedule
from drill_env.human import HELD_OUT_SEED_START
from drill_env.rl.actions import damping_from_action
from drill_env.rl.observation import OBSERVATION_NAMES


def run_episode(policy, seed: int = 0, **env_options) -> dict:
    env = gym.make(drill_env.ENV_ID, **env_options)
    observation, info = env.reset(seed=seed)
    state, trace, steps, drill_instability = None, [], [], 0.0
    while True:
        action, state = policy.predict(observation, state)
        observation, _reward, terminated, truncated, info = env.step(action)
        trace.append((info["time"], *info["damping"], info["phase"]))
        steps.append((info["human_wrench"], info["tool_twist"]))
        if info["phase"] == "drill":
            drill_instability -= info["reward_parts"]["instability"]
        if terminated or truncated:
            break
    env.close()
    return {
        "info": info,
        "trace": trace,
        "steps": steps,
        "dt": env.unwrapped.dt,
        "drill_instability": drill_instability,
    }


@pytest.mark.parametrize("guidance", [True, False], ids=["WH", "WOH"])
@pytest.mark.parametrize("operator", [HELD_OUT_SEED_START + i for i in (1, 3, 4)])
def test_paper_schedule_drills_all_holes_for_several_operators(guidance: bool, operator: int) -> None:
    """Three held-out operators, one a test. Not every simulated person manages: without guidance
    some hit the oscillation safety stop."""
    result = run_episode(PaperSchedule(), seed=operator, guidance=guidance, operator=operator)
    assert result["info"]["metrics"]["holes_drilled"] == 3, (guidance, operator)
    assert result["info"]["termination"] == "done"


def test_damping_trace_shows_the_table_and_one_second_ramps() -> None:
    # The fixed-pace person stays in each phase long enough for its ramp to reach Table I's value
    # (the adaptive one may pass the near zone within the 1 s ramp): the schedule is tested here.
    result = run_episode(
        PaperSchedule(),
        seed=1,
        operator=HELD_OUT_SEED_START + 1,
        operator_model="fixed",
        joint_elasticity=False,  # v0's robot with v0's person, on whom the trace was set
        physical_hand_mass=False,
    )
    trace = np.array([row[:3] for row in result["trace"]], dtype=float)
    values = set(np.round(trace[:, 1]).astype(int))
    assert {100, 600, 1000} <= values
    assert {5, 20} <= set(np.round(trace[:, 2]).astype(int))
    # The damping moves by linear ramps: runs of constant slope. A ramp that reaches its value
    # lasts 1 s (to a step); one cut short by the next phase's ramp lasts less.
    slopes = np.round(np.diff(trace[:, 1]) / result["dt"])  # to 1 N s/m per s: float noise aside
    edges = np.flatnonzero(np.diff(slopes) != 0) + 1
    runs = np.split(slopes, edges)
    completed = 0
    for run, after in zip(runs, [*runs[1:], np.zeros(1)], strict=True):
        if run[0] == 0.0:
            continue
        duration = run.size * result["dt"]
        assert duration <= 1.0 + result["dt"] + 1e-9
        if after[0] == 0.0:
            assert duration == pytest.approx(1.0, abs=result["dt"] + 1e-9)
            completed += 1
    assert completed >= 3


def test_effort_from_step_info_matches_the_metric_at_1000_hz() -> None:
    result = run_episode(
        PaperSchedule(policy_hz=1000.0),
        seed=2,
        operator=HELD_OUT_SEED_START + 2,
        policy_hz=1000.0,
        time_limit=20.0,
    )
    summed = sum(np.sum(np.abs(w * v)) for w, v in result["steps"]) * result["dt"]
    assert summed == pytest.approx(result["info"]["metrics"]["E_tot"], rel=0.02)


def test_low_drilling_damping_is_far_less_stable_than_the_papers() -> None:
    """100 N s/m against the sheet lies far under the stability boundary (~780 N s/m,
    docs/stability.md): a safety limit stops the run, which scores far less stable."""
    default = run_episode(PaperSchedule(), seed=3, operator=HELD_OUT_SEED_START + 1)
    low = run_episode(PaperSchedule(drill_damping=100.0), seed=3, operator=HELD_OUT_SEED_START + 1)
    assert default["info"]["termination"] == "done"
    assert low["info"]["termination"] in ("force", "oscillation")
    unstable, stable = low["info"]["metrics"]["instability"], default["info"]["metrics"]["instability"]
    assert unstable > 10.0 * max(stable, 0.1)


def test_baseline_predicts_batches_with_evaluate_policy() -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    vector = make_vec_env(
        drill_env.ENV_ID,
        n_envs=2,
        seed=0,
        env_kwargs={"operator": HELD_OUT_SEED_START + 1, "time_limit": 5.0},
    )
    rewards, lengths = evaluate_policy(
        PaperSchedule(), vector, n_eval_episodes=2, return_episode_rewards=True
    )
    assert len(rewards) == 2 and all(length == 50 for length in lengths)
    vector.close()


def test_load_policy_kinds_and_errors(tmp_path) -> None:
    assert isinstance(load_policy("baseline"), PaperSchedule)
    with pytest.raises(ValueError, match="ppo:PATH"):
        load_policy("dqn:model.zip")
    with pytest.raises(ValueError, match="does not exist"):
        load_policy(f"ppo:{tmp_path / 'missing.zip'}")
    corrupt = tmp_path / "corrupt.zip"
    corrupt.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="cannot read"):
        load_policy(f"sac:{corrupt}")
    assert "baseline" in POLICY_KINDS


def test_load_a_saved_ppo_model_with_its_normalisation(tmp_path) -> None:
    import pickle

    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    vector = VecNormalize(make_vec_env(drill_env.ENV_ID, n_envs=1, seed=0, env_kwargs={"time_limit": 2.0}))
    model = PPO("MlpPolicy", vector, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(16)
    model.save(tmp_path / "model.zip")
    with open(tmp_path / "vecnormalize.pkl", "wb") as handle:
        pickle.dump(vector, handle)
    policy = load_policy(f"ppo:{tmp_path / 'model.zip'}")
    action, _ = policy.predict(np.zeros(37, dtype=np.float32))
    assert action.shape == (2,) and policy.normalizer is not None
    vector.close()


def _observation(phase: str, applied: tuple[float, float], distance: float = 1.0) -> np.ndarray:
    observation = np.zeros(len(OBSERVATION_NAMES))
    observation[OBSERVATION_NAMES.index(f"phase_{phase}")] = 1.0
    observation[OBSERVATION_NAMES.index("haptic_guidance")] = 1.0
    observation[OBSERVATION_NAMES.index("distance")] = distance
    observation[OBSERVATION_NAMES.index("log_damping")] = np.log10(applied[0])
    observation[OBSERVATION_NAMES.index("log_rotational_damping")] = np.log10(applied[1])
    return observation


@pytest.mark.parametrize("policy", [PaperSchedule(), TunedSchedule(PAPER_PARAMETERS)], ids=["paper", "tuned"])
def test_both_schedules_ramp_linearly_over_the_papers_second(policy) -> None:
    """Table I's free (100, 5) to near (600, 20) at 10 Hz: the paper's 1 s linear ramp, so the
    k-th step asks for 100 + 500 k / 10 N s/m and 5 + 15 k / 10 N m s/rad, then holds 600 and 20,
    however the applied damping the observation reports lags."""
    _, state = policy.predict(_observation("free", (100.0, 5.0)), None)
    asked = []
    for _ in range(12):
        action, state = policy.predict(_observation("near", (100.0, 5.0), distance=0.08), state)
        asked.append(damping_from_action(action))
    expected = [(100 + 500 * min(k, 10) / 10, 5 + 15 * min(k, 10) / 10) for k in range(1, 13)]
    np.testing.assert_allclose(asked, expected, rtol=1e-5)
