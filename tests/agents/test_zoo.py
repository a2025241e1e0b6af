"""rl-baselines3-zoo trains the residual PPO policy from the project's hyperparameter file with its
own command line (``python -m rl_zoo3.train``), and what it writes is what the project reads.

One short run (128 steps, one env, 3 s episodes, two validations of one episode) in a subprocess:
the zoo's real command line, its argument parsing, its import of the names in the YAML file."""

from __future__ import annotations

import ast
import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import drill_env
from agents import load_policy
from agents.policies.paper import PaperSchedule
from agents.policies.residual import ResidualPolicy, ResidualSpec
from agents.training.config import HYPERPARAMS_DIR, algorithm_kwargs
from agents.training.envs import ENV_KEYWORDS
from drill_env.human import HELD_OUT_SEED_START, VALIDATION_SEED_START
from drill_env.rl.observation import OBSERVATION_NAMES
from tests.shared import SharedResults

pytest.importorskip("rl_zoo3")

ROOT = Path(__file__).resolve().parents[2]
ZOO_FILE = HYPERPARAMS_DIR / "ppo_zoo.yml"
RUN_NAME = drill_env.ENV_ID.replace("/", "-")
EVERY = 64
SMALL = {"n_envs": 1, "n_steps": EVERY, "batch_size": EVERY, "n_epochs": 1}
LOG_DAMPING = OBSERVATION_NAMES.index("log_damping")


def zoo_entry() -> dict:
    return yaml.safe_load(ZOO_FILE.read_text())[drill_env.ENV_ID]


def small_callbacks() -> list:
    """The file's callbacks, by the names it gives, at the short run's frequencies."""
    callbacks = []
    for entry in zoo_entry()["callback"]:
        if isinstance(entry, dict):
            (name, kwargs), *_ = entry.items()
            kwargs = {**kwargs, "every": EVERY}
            if "n_eval_episodes" in kwargs:
                kwargs["n_eval_episodes"] = 1
            entry = {name: kwargs}
        callbacks.append(entry)
    return callbacks


@pytest.fixture(scope="session")
def zoo_run(shared: SharedResults) -> Path:
    """One short run of the zoo's command line, once for the run (the tests only read it)."""
    return shared.folder_for("zoo", _train_with_the_zoo) / "logs" / "ppo" / f"{RUN_NAME}_1"


def _train_with_the_zoo(folder: Path) -> None:
    folder.mkdir()
    overrides = [f"{key}:{value!r}" for key, value in SMALL.items()] + [f"callback:{small_callbacks()!r}"]
    command = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", drill_env.ENV_ID,
        "--gym-packages", "drill_env", "--conf-file", str(ZOO_FILE), "-n", str(2 * EVERY),
        "--eval-freq", "-1", "--num-threads", "1", "--seed", "0", "--verbose", "0",
        "-f", str(folder / "logs"), "--env-kwargs", "control_mass:True", "policy_hz:10", "time_limit:3.0",
        "--hyperparams", *overrides,
    ]  # fmt: skip
    environment = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(command, cwd=folder, env=environment, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-3000:]


def test_the_zoo_file_holds_the_projects_ppo_hyperparameters() -> None:
    import torch.nn as nn

    project = yaml.safe_load((HYPERPARAMS_DIR / "ppo.yml").read_text())
    zoo = zoo_entry()
    for key, value in project.items():
        if key == "policy_kwargs":
            # The zoo evaluates the string with torch.nn in scope as nn.
            assert eval(zoo[key], {"nn": nn}) == algorithm_kwargs(project)[key]
        else:
            assert zoo[key] == value, key
    extras = set(zoo) - set(project)
    assert extras == {"env_wrapper", "callback"}


def test_the_zoo_run_folder_holds_the_model_its_statistics_checkpoints_and_validations(zoo_run: Path) -> None:
    written = (
        f"{RUN_NAME}.zip", f"{RUN_NAME}/vecnormalize.pkl", f"{RUN_NAME}/config.yml", "vecnormalize.pkl",
        "best/best_model.zip", "best/vecnormalize.pkl", f"rl_model_{EVERY}_steps.zip",
        f"rl_model_vecnormalize_{EVERY}_steps.pkl", "evaluations.npz", "validation_reference.yml",
        "learning_curve.png", "timing.yml", "monitor/train_0.monitor.csv",
    )  # fmt: skip
    for name in written:
        assert (zoo_run / name).is_file(), name
    config = yaml.load((zoo_run / RUN_NAME / "config.yml").read_text(), Loader=yaml.UnsafeLoader)  # the zoo's
    assert config["env_wrapper"] == zoo_entry()["env_wrapper"]
    evaluations = np.load(zoo_run / "evaluations.npz")
    assert list(evaluations["timesteps"]) == [EVERY, 2 * EVERY] and evaluations["E_tot"].shape == (2, 1)
    reference = yaml.safe_load((zoo_run / "validation_reference.yml").read_text())
    assert all(VALIDATION_SEED_START <= seed < HELD_OUT_SEED_START for seed in reference["operators"])
    with open(zoo_run / "monitor" / "train_0.monitor.csv") as handle:
        episodes = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    assert episodes and all(int(row["operator_seed"]) < VALIDATION_SEED_START for row in episodes)
    assert all(float(row["E_tot"]) > 0.0 for row in episodes)
    assert yaml.safe_load((zoo_run / "timing.yml").read_text())[0]["steps"] == 2 * EVERY


def test_load_policy_reads_the_zoo_models_as_residual_policies_with_their_statistics(zoo_run: Path) -> None:
    counts = {}
    for name in (f"{RUN_NAME}.zip", "best/best_model.zip", f"rl_model_{EVERY}_steps.zip"):
        policy = load_policy(f"ppo:{zoo_run / name}")
        assert isinstance(policy, ResidualPolicy), name
        assert policy.spec == ResidualSpec(policy_hz=10.0, control_mass=True)
        assert policy.env_kwargs == {"policy_hz": 10, "control_mass": True}
        counts[name] = policy.policy.normalizer.obs_rms.count
        action, _ = policy.predict(np.zeros(len(OBSERVATION_NAMES), dtype=np.float32))
        assert action.shape == (4,)
    # A checkpoint acts with the statistics it was saved with, not the final ones.
    assert counts[f"rl_model_{EVERY}_steps.zip"] == pytest.approx(EVERY, abs=2)
    assert counts[f"{RUN_NAME}.zip"] == pytest.approx(2 * EVERY, abs=2)


def _zoo_test_env(zoo_run: Path, **env_kwargs):
    """The env the zoo's ``enjoy`` plays a run on, from the run's saved configuration (without the
    normalisation: raw observations, to compare)."""
    from rl_zoo3.utils import create_test_env, get_saved_hyperparams

    hyperparams, _ = get_saved_hyperparams(str(zoo_run / RUN_NAME), test_mode=True)
    args = yaml.load((zoo_run / RUN_NAME / "args.yml").read_text(), Loader=yaml.UnsafeLoader)
    kwargs = {**args["env_kwargs"], **env_kwargs}
    return create_test_env(drill_env.ENV_ID, stats_path=None, seed=4, should_render=False,
                           hyperparams=hyperparams, env_kwargs=kwargs)  # fmt: skip


def test_the_zoo_env_plays_the_papers_schedule_for_a_zero_residual(zoo_run: Path) -> None:
    import gymnasium as gym

    # v1's rigid robot: this person meets every phase of the table within the 15 s there.
    kwargs = {"operator": 123, "time_limit": 15.0, "joint_elasticity": False, "physical_hand_mass": False}
    zoo_env = _zoo_test_env(zoo_run, **kwargs)
    paper_env = gym.make(drill_env.ENV_ID, control_mass=True, policy_hz=10, **kwargs)
    paper, state = PaperSchedule(policy_hz=10.0, control_mass=True), None
    observation, _ = paper_env.reset(seed=4)
    np.testing.assert_array_equal(zoo_env.reset()[0], observation)
    damping = []
    while True:
        action, state = paper.predict(observation, state)
        observation, reward, terminated, truncated, info = paper_env.step(action)
        twin, twin_reward, done, _ = zoo_env.step(np.zeros((1, 4), dtype=np.float32))
        damping.append(info["damping"][0])
        assert done[0] == (terminated or truncated)
        if done[0]:
            break
        # Not bit for bit: the residual's schedule ramps from the damping it asked for, the paper's
        # from the observed one (float32).
        np.testing.assert_allclose(twin[0], observation, rtol=1e-6, atol=1e-6)
        assert twin_reward[0] == pytest.approx(reward, rel=1e-6, abs=1e-6)
    assert {100, 600, 1000} <= set(np.round(damping).astype(int))  # the table's values met
    zoo_env.close()

    # A residual of +1 on the damping doubles it (the factor 2 of the file's wrapper).
    zoo_env = _zoo_test_env(zoo_run, **kwargs)
    start = zoo_env.reset()[0][LOG_DAMPING]
    after, *_ = zoo_env.step(np.array([[1.0, 1.0, 0.0, 0.0]], dtype=np.float32))
    assert after[0][LOG_DAMPING] == pytest.approx(start + np.log10(2.0), abs=1e-5)
    zoo_env.close()


def test_the_zoo_command_line_is_the_one_the_docs_give() -> None:
    """``docs/learning.md`` and the file's header show the command; its env keywords must parse as
    the zoo parses them (``key:python-literal``) and name keywords the env takes."""

    text = (ROOT / "docs" / "learning.md").read_text()
    assert "python -m rl_zoo3.train --algo ppo --env drill_env/CurvedSurfaceDrilling-v2" in text
    assert "--conf-file agents/hyperparams/ppo_zoo.yml" in text
    for pair in ("control_mass:True", "policy_hz:10", "reward_weights:{'time': 0.5}"):
        key, _, value = pair.partition(":")
        assert key in ENV_KEYWORDS and pair in text
        ast.literal_eval(value)
