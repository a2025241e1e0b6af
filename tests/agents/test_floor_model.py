"""``python -m agents.floor_model``: a trained residual model with floor phases plays the model's
own actions, except that in a floor phase it never goes below the base schedule."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from agents import load_policy
from agents.floor_model import main
from agents.training.envs import EnvFactory
from drill_env.rl.actions import damping_from_action
from tests.agents.test_train import _train_ppo
from tests.shared import SharedResults


@pytest.fixture(scope="module")
def residual_model(shared: SharedResults) -> Path:
    """The residual PPO run of ``test_train`` (paper's base, with the mass), trained once per run."""
    return shared.folder_for("ppo-run", _train_ppo) / "run" / "model.zip"


def test_a_floored_model_is_its_model_outside_the_floor_and_never_below_the_base_in_it(
    residual_model: Path, tmp_path: Path
) -> None:
    assert main(["--model", str(residual_model), "--phases", "free", "--out", str(tmp_path / "f")]) == 0
    original = load_policy(f"ppo:{residual_model}")
    floored = load_policy(f"ppo:{tmp_path / 'f' / 'model.zip'}")
    assert floored.spec.floor_phases == ("free",) and original.spec.floor_phases == ()
    assert floored.env_kwargs == original.env_kwargs
    env = EnvFactory({"operator": 3, "time_limit": 20.0, "control_mass": True})()
    observation, info = env.reset(seed=300)
    states = [None, None]
    raised = 0
    phase = "free"
    for _ in range(200):
        a, states[0] = original.predict(observation, states[0])
        b, states[1] = floored.predict(observation, states[1])
        if phase == "free":
            # The floor: each factor at least 1, so the damping is the model's or the base's, the larger.
            low, floored_damping = np.asarray(damping_from_action(a)), np.asarray(damping_from_action(b))
            assert np.all(floored_damping >= low * (1 - 1e-12))
            raised += int(not np.array_equal(a, b))
        else:
            np.testing.assert_array_equal(a, b)
        observation, _, terminated, truncated, info = env.step(a)  # the original's path for both
        phase = info["phase"]
        if terminated or truncated:
            break
    assert raised > 0  # the floor acted at some step, so the check above is not idle


def test_a_floored_checkpoint_keeps_the_checkpoints_own_normalisation(
    residual_model: Path, tmp_path: Path
) -> None:
    checkpoint = residual_model.parent / "checkpoints" / "rl_model_1024_steps.zip"
    statistics = checkpoint.with_name("rl_model_vecnormalize_1024_steps.pkl")
    assert main(["--model", str(checkpoint), "--phases", "drill", "--out", str(tmp_path / "c")]) == 0
    assert (tmp_path / "c" / "vecnormalize.pkl").read_bytes() == statistics.read_bytes()
    assert (tmp_path / "c" / "vecnormalize.pkl").read_bytes() != (
        residual_model.parent / "vecnormalize.pkl"
    ).read_bytes()


def test_a_wrong_phase_and_a_missing_model_are_refused(residual_model: Path, tmp_path: Path, capsys) -> None:
    with pytest.raises(SystemExit) as exited:
        main(["--model", str(residual_model), "--phases", "cutting", "--out", str(tmp_path / "g")])
    assert exited.value.code == 2
    assert "unknown floor phase(s) ['cutting']" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--model", str(tmp_path / "none.zip"), "--phases", "free", "--out", str(tmp_path / "h")])
    assert "is not a file" in capsys.readouterr().err
