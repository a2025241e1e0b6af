"""Training learned damping policies (``python -m agents.train``): end to end with PPO and SAC,
the residual action, a resume after a kill, reproducibility, bad input, the hyperparameter search.

Runs are small: 20 s episodes (200 steps at policy_hz 10), a few thousand steps, one validation
episode per evaluation."""

from __future__ import annotations

import csv
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import optuna
import pytest
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback

import drill_env
from agents import load_policy
from agents.evaluation.episodes import Episode, run_episode
from agents.held_out import main as held_out_main
from agents.policies.paper import PaperSchedule
from agents.policies.residual import ResidualAction, ResidualSchedule, ResidualSpec, residual_base
from agents.policies.tuned import ScheduleParameters, TunedSchedule, save_schedule
from agents.train import main
from agents.training.build import validation_reference
from agents.training.config import load_hyperparams
from agents.training.envs import EnvFactory, training_env_kwargs, validation_env_kwargs
from drill_env.errors import BadValueError
from drill_env.human import HELD_OUT_SEED_START, VALIDATION_SEED_START
from drill_env.rl.actions import damping_from_action
from drill_env.rl.observation import OBSERVATION_NAMES
from tests.shared import SharedResults

ROOT = Path(__file__).resolve().parents[2]
SHORT_EPISODES = ["--env-kwargs", "time_limit=20"]
QUIET = ["--no-progress-bar", "--verbose", "0"]
SMALL = {
    "ppo": {"n_steps": 256, "batch_size": 64, "n_epochs": 2},
    "sac": {
        "learning_starts": 256,
        "train_freq": 4,  # a gradient step every 4 env steps: the pipeline, at a quarter of the updates
        "batch_size": 64,
        "buffer_size": 5000,
        "policy_kwargs": {"net_arch": [64, 64]},
    },
}


def small_hyperparams(folder: Path, algo: str) -> Path:
    path = folder / f"small_{algo}.yml"
    path.write_text(yaml.safe_dump(SMALL[algo]))
    return path


def small_run(folder: Path, algo: str, out: Path, timesteps: int, *extra: str) -> list[str]:
    return [
        "--algo", algo, "--timesteps", str(timesteps), "--n-envs", "1", "--seed", "0",
        "--hyperparams", str(small_hyperparams(folder, algo)), "--out", str(out),
        "--eval-freq", "1024", "--eval-episodes", "1", "--checkpoint-freq", "1024",
        *QUIET, *extra,
    ]  # fmt: skip


def _train_ppo(folder: Path) -> None:
    folder.mkdir()
    env_kwargs = ["--env-kwargs", "time_limit=20", "control_mass=true"]
    argv = small_run(folder, "ppo", folder / "run", 2048, "--residual", *env_kwargs)
    assert main(argv) == 0


@pytest.fixture(scope="session")
def ppo_run(shared: SharedResults) -> Path:
    """A 2k-step residual PPO run that also sets the virtual mass, trained once for the run
    whatever the workers its tests land on (the tests only read it)."""
    return shared.folder_for("ppo-run", _train_ppo) / "run"


@pytest.mark.slow
def test_a_ppo_run_writes_its_folder_and_its_model_drills_a_held_out_operator(ppo_run: Path) -> None:
    written = (
        "model.zip", "vecnormalize.pkl", "args.yml", "config.yml", "command.txt", "run.yml",
        "evaluations.npz", "learning_curve.png", "progress.csv", "validation_reference.yml",
        "best/best_model.zip", "best/vecnormalize.pkl", "checkpoints/rl_model_2048_steps.zip",
    )  # fmt: skip
    for name in written:
        assert (ppo_run / name).is_file(), name
    assert list((ppo_run / "tensorboard").glob("events.out.tfevents.*"))
    config = yaml.safe_load((ppo_run / "config.yml").read_text())
    assert config["residual"]["control_mass"] is True and config["hyperparams"]["n_steps"] == 256
    assert PPO.load(ppo_run / "model.zip").num_timesteps == 2048
    evaluations = np.load(ppo_run / "evaluations.npz")
    assert list(evaluations["timesteps"]) == [1024, 2048] and evaluations["E_tot"].shape == (2, 1)

    policy = load_policy(f"ppo:{ppo_run / 'model.zip'}")
    assert policy.env_kwargs == {"control_mass": True}
    # Barely trained, the residual policy plays close to the paper's schedule: it drills every hole.
    record = run_episode(policy, Episode(HELD_OUT_SEED_START + 1, 7), policy.env_kwargs)
    assert record["operator"] == HELD_OUT_SEED_START + 1
    assert record["termination"] == "done" and record["holes_drilled"] == 3
    assert 0.0 < record["E_tot"] < 200.0


def test_a_checkpoint_loads_with_its_own_normalisation(ppo_run: Path) -> None:
    early = load_policy(f"ppo:{ppo_run / 'checkpoints' / 'rl_model_1024_steps.zip'}")
    final = load_policy(f"ppo:{ppo_run / 'model.zip'}")
    assert early.policy.normalizer.obs_rms.count < final.policy.normalizer.obs_rms.count
    assert early.policy.normalizer.obs_rms.count == pytest.approx(1024, abs=5)


def test_the_held_out_table_pairs_the_learned_policy_with_the_papers(ppo_run: Path, tmp_path: Path) -> None:
    from agents.held_out import main as held_out_main

    argv = ["--policy", f"ppo:{ppo_run / 'model.zip'}", "--operators", "1", "--jobs", "1"]
    assert held_out_main([*argv, "--env-kwargs", "time_limit=20", "--out", str(tmp_path)]) == 0
    with open(tmp_path / "held_out.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [(r["policy"], int(r["operator"])) for r in rows] == [
        (policy, HELD_OUT_SEED_START) for policy in ("paper", "paper", "learned", "learned")
    ]
    assert [r["seed"] for r in rows[:2]] == [r["seed"] for r in rows[2:]]  # the same episodes
    table = (tmp_path / "held_out.md").read_text()
    assert "| paper |" in table and "| learned |" in table and "E_tot vs paper" in table


@pytest.mark.slow
def test_a_sac_run_end_to_end(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(small_run(tmp_path, "sac", out, 1024, *SHORT_EPISODES)) == 0
    model = SAC.load(out / "model.zip")
    assert model.num_timesteps == 1024 and model.learning_starts == 256
    assert (out / "checkpoints" / "rl_model_replay_buffer_1024_steps.pkl").is_file()
    policy = load_policy(f"sac:{out / 'best' / 'best_model.zip'}")
    action, _ = policy.predict(np.zeros(37, dtype=np.float32))
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)
    record = run_episode(policy, Episode(HELD_OUT_SEED_START + 2, 3), {"time_limit": 20.0})
    assert record["operator"] == HELD_OUT_SEED_START + 2
    ends = ("done", "time_limit", "force", "speed", "oscillation", "collision", "diverged")
    assert record["termination"] in ends
    assert np.isfinite(record["E_tot"]) and record["E_tot"] > 0.0


V1_ROBOT = {"joint_elasticity": False, "physical_hand_mass": False}


@pytest.mark.parametrize("control_mass", [False, True], ids=["damping", "damping+mass"])
def test_a_zero_residual_plays_exactly_the_papers_schedule(control_mass: bool) -> None:
    # v1's rigid robot: this person meets every phase of the table within the 15 s there.
    kwargs = {"operator": 123, "time_limit": 15.0, "control_mass": control_mass, **V1_ROBOT}
    paper_env = EnvFactory(kwargs)()
    residual_env = EnvFactory(kwargs, ResidualSpec(control_mass=control_mass))()
    paper, state = PaperSchedule(control_mass=control_mass), None
    observation, _ = paper_env.reset(seed=4)
    residual_env.reset(seed=4)
    damping = []
    while True:
        action, state = paper.predict(observation, state)
        observation, reward, terminated, truncated, info = paper_env.step(action)
        twin = residual_env.step(np.zeros(residual_env.action_space.shape))
        np.testing.assert_allclose(twin[0], observation, rtol=1e-6, atol=1e-6)
        assert twin[1] == pytest.approx(reward, rel=1e-6, abs=1e-9)
        damping.append(info["damping"])
        if terminated or truncated:
            break
    assert {100, 600, 1000} <= set(np.round(np.array(damping)[:, 0]).astype(int))  # the table's values met


@pytest.mark.parametrize("guidance", [True, False], ids=["WH", "WOH"])
def test_a_zero_residual_on_a_tuned_base_plays_exactly_that_schedule(tmp_path, guidance: bool) -> None:
    # Each condition's own point, with the speed law that lowers the free damping as the tip speeds up.
    with_guidance = ScheduleParameters(free_damping=(60.0, 4.0), free_speed_gain=300.0, near_radius=0.15)
    without = ScheduleParameters(near_damping_without_guidance=(1200.0, 15.0))  # above all else
    path = save_schedule(tmp_path / "schedule.json", with_guidance, without)
    kwargs = {"operator": 123, "time_limit": 15.0, "guidance": guidance, **V1_ROBOT}
    spec = ResidualSpec(base=residual_base(path))
    assert ResidualSpec.from_dict(yaml.safe_load(yaml.safe_dump(spec.to_dict()))) == spec
    tuned_env, residual_env = EnvFactory(kwargs)(), EnvFactory(kwargs, spec)()
    tuned, state = TunedSchedule(with_guidance, without_guidance=without), None
    observation, _ = tuned_env.reset(seed=4)
    residual_env.reset(seed=4)
    damping = []
    while True:
        action, state = tuned.predict(observation, state)
        observation, reward, terminated, truncated, info = tuned_env.step(action)
        twin = residual_env.step(np.zeros(residual_env.action_space.shape))
        np.testing.assert_allclose(twin[0], observation, rtol=1e-6, atol=1e-6)
        assert twin[1] == pytest.approx(reward, rel=1e-6, abs=1e-9)
        damping.append(info["damping"][0])
        if terminated or truncated:
            break
    assert (max(damping) > 1100.0) != guidance  # the condition's own point was played
    assert min(damping) < 60.0 if guidance else 100 in set(np.round(damping).astype(int))  # speed law


def test_the_validation_reference_of_a_residual_on_a_tuned_base_holds_the_bases_figures(tmp_path) -> None:
    # A base at the paper's point of the family: its figures are the paper's, to the bit.
    path = save_schedule(tmp_path / "paper_point.json", ScheduleParameters())
    run = {"env_kwargs": {"time_limit": 4.0}, "residual": ResidualSpec(base=residual_base(path))}
    reference = validation_reference(run, tmp_path, n_episodes=2)
    base = reference.pop("base")
    assert base.pop("source") == str(path)
    assert base == reference and reference["E_tot"] > 0.0
    assert yaml.safe_load((tmp_path / "validation_reference.yml").read_text())["base"]["source"] == str(path)


def test_a_zero_residual_on_a_mass_base_plays_its_masses_and_a_factor_scales_them(tmp_path) -> None:
    masses = {"free": (20.0, 3.0), "near": (30.0, 4.0), "align": (15.0, 2.0), "drill": (60.0, 6.0)}
    parameters = ScheduleParameters(virtual_mass={**masses, "retract": (40.0, 5.0)})
    path = save_schedule(tmp_path / "mass.json", parameters)
    kwargs = {"operator": 123, "time_limit": 12.0, "control_mass": True, **V1_ROBOT}
    tuned_env = EnvFactory(kwargs)()
    zero_env = EnvFactory(kwargs, ResidualSpec(control_mass=True, base=residual_base(path)))()
    heavier_spec = ResidualSpec(control_mass=True, mass_factor=1.5, base=residual_base(path))
    heavier_env = EnvFactory(kwargs, heavier_spec)()
    tuned, state = TunedSchedule(parameters), None
    observation, _ = tuned_env.reset(seed=4)
    zero_env.reset(seed=4)
    heavier_env.reset(seed=4)
    heavier_action = np.array([0.0, 0.0, 1.0, -1.0])
    seen: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    while True:
        action, state = tuned.predict(observation, state)
        observation, reward, terminated, truncated, info = tuned_env.step(action)
        twin = zero_env.step(np.zeros(4))
        np.testing.assert_allclose(twin[0], observation, rtol=1e-6, atol=1e-6)
        assert twin[1] == pytest.approx(reward, rel=1e-6, abs=1e-9)
        heavier = heavier_env.step(heavier_action)
        masses = (tuned_env.unwrapped.task.virtual_mass, heavier_env.unwrapped.task.virtual_mass)
        seen[info["phase"]] = tuple(np.array(mass) for mass in masses)
        if terminated or truncated or heavier[2] or heavier[3]:
            break
    # Held long enough in free motion for the passive rise to reach the asked mass: the schedule's
    # 20 kg and 3 kg m^2, and 1.5 times and 1/1.5 times them with the factors at +1 and -1.
    played, scaled = seen["free"]
    assert played[[0, 3]] == pytest.approx([20.0, 3.0], rel=1e-4)
    assert scaled[[0, 3]] == pytest.approx([30.0, 2.0], rel=1e-4)


def test_a_residual_base_that_sets_masses_or_is_malformed_is_refused(tmp_path) -> None:
    masses = dict.fromkeys(("free", "near", "align", "drill", "retract"), (30.0, 8.0))
    path = save_schedule(tmp_path / "mass.json", ScheduleParameters(virtual_mass=masses))
    with pytest.raises(BadValueError, match="needs the env's control_mass=True"):
        ResidualSpec(base=residual_base(path))
    with pytest.raises(BadValueError, match="residual base must be a dict"):
        ResidualSpec(base={"parameters": {}})
    (tmp_path / "broken.json").write_text("{")
    with pytest.raises(BadValueError, match="not valid JSON"):
        residual_base(tmp_path / "broken.json")


def test_the_residual_moves_the_damping_by_its_bounded_factor() -> None:
    # The fixed-pace person: still in free motion after 1.5 s (the wrapper, not the person, is tested).
    free_for_long = {"operator": 5, "time_limit": 5.0, "operator_model": "fixed"}
    env = ResidualAction(EnvFactory(free_for_long)(), ResidualSpec(damping_factor=2.0))
    env.reset(seed=0)
    for _ in range(15):  # 1.5 s: the damping ramps reach the asked value within a step
        *_, info = env.step(np.array([1.0, -1.0]))
    assert info["phase"] == "free"
    np.testing.assert_allclose(info["damping"], [200.0, 2.5], rtol=1e-6)  # free motion: 100, 5 scaled
    for _ in range(3):
        *_, info = env.step(np.array([5.0, -5.0]))  # clipped to the bound
    np.testing.assert_allclose(info["damping"], [200.0, 2.5], rtol=1e-6)


def test_in_a_floor_phase_the_residual_raises_the_schedule_but_never_lowers_it() -> None:
    free_for_long = {"operator": 5, "time_limit": 5.0, "operator_model": "fixed"}
    spec = ResidualSpec(damping_factor=2.0, floor_phases=("free",))
    assert ResidualSpec.from_dict(yaml.safe_load(yaml.safe_dump(spec.to_dict()))) == spec  # as saved
    env = ResidualAction(EnvFactory(free_for_long)(), spec)
    env.reset(seed=0)
    for _ in range(10):
        *_, info = env.step(np.array([1.0, 0.5]))
    assert info["phase"] == "free"
    np.testing.assert_allclose(info["damping"], [200.0, 5.0 * 2**0.5], rtol=1e-6)  # the paper's 100, 5
    for _ in range(3):
        *_, info = env.step(np.array([-1.0, -1.0]))
    assert info["phase"] == "free"
    np.testing.assert_allclose(info["damping"], [100.0, 5.0], rtol=1e-6)  # not 50, 2.5
    with pytest.raises(BadValueError, match="floor_phases must be a list"):
        ResidualSpec(floor_phases="drill")


def test_in_a_hold_phase_the_schedule_is_the_bases_whatever_the_residual_asks() -> None:
    free_for_long = {"operator": 5, "time_limit": 5.0, "operator_model": "fixed"}
    spec = ResidualSpec(damping_factor=2.0, hold_phases=("free",))
    assert ResidualSpec.from_dict(yaml.safe_load(yaml.safe_dump(spec.to_dict()))) == spec  # as saved
    env = ResidualAction(EnvFactory(free_for_long)(), spec)
    env.reset(seed=0)
    for action in ([1.0, 1.0], [-1.0, -1.0], [1.0, -0.5]):
        *_, info = env.step(np.array(action))
        assert info["phase"] == "free"
        np.testing.assert_allclose(info["damping"], [100.0, 5.0], rtol=1e-6)  # the paper's Table I
    # Outside a hold phase the same spec scales the base.
    moving = ResidualAction(
        EnvFactory(free_for_long)(), ResidualSpec(damping_factor=2.0, hold_phases=("drill",))
    )
    moving.reset(seed=0)
    *_, info = moving.step(np.array([1.0, 1.0]))
    np.testing.assert_allclose(info["damping"], [200.0, 10.0], rtol=1e-6)
    with pytest.raises(BadValueError, match="hold_phases must be a list"):
        ResidualSpec(hold_phases="align")
    with pytest.raises(BadValueError, match=r"unknown hold phase\(s\) \['lock'\]"):
        ResidualSpec(hold_phases=("lock",))


def test_above_the_speed_shield_the_residual_may_raise_the_schedule_but_not_lower_it() -> None:
    spec = ResidualSpec(damping_factor=2.0, speed_shield=0.25)
    assert ResidualSpec.from_dict(yaml.safe_load(yaml.safe_dump(spec.to_dict()))) == spec  # as saved
    names = list(OBSERVATION_NAMES)
    observation = np.zeros(len(names), dtype=np.float32)
    observation[names.index("phase_free")] = 1.0
    observation[names.index("log_damping")] = 2.0
    observation[names.index("log_rotational_damping")] = np.log10(5.0)

    def damping(residual: list[float]) -> np.ndarray:
        action = ResidualSchedule(spec).env_action(observation, np.array(residual))
        return np.array(damping_from_action(action))

    # 0.2 m/s and 0.3 m/s, split over x and z so that only their norm crosses 0.25 m/s.
    for speed, lowest in ((0.2, 0.5), (0.3, 1.0)):
        observation[names.index("tip_vx")] = observation[names.index("tip_vz")] = speed / np.sqrt(2.0)
        base = damping([0.0, 0.0])
        np.testing.assert_allclose(damping([-1.0, -1.0]), lowest * base, rtol=1e-6, err_msg=f"{speed} m/s")
        np.testing.assert_allclose(damping([1.0, 1.0]), 2.0 * base, rtol=1e-6, err_msg=f"{speed} m/s")
    with pytest.raises(BadValueError, match="speed_shield"):
        ResidualSpec(speed_shield=-0.1)


def test_training_meets_new_training_people_and_validation_its_own() -> None:
    training = EnvFactory(training_env_kwargs({"time_limit": 1.0}))()
    seeds = {training.reset(seed=0 if i == 0 else None)[1]["operator_seed"] for i in range(5)}
    assert len(seeds) == 5 and all(0 <= s < VALIDATION_SEED_START for s in seeds)
    validation = EnvFactory(validation_env_kwargs({"operator": 17, "time_limit": 1.0}))()
    seeds = {validation.reset(seed=0 if i == 0 else None)[1]["operator_seed"] for i in range(5)}
    assert len(seeds) == 5 and all(VALIDATION_SEED_START <= s < HELD_OUT_SEED_START for s in seeds)


def test_a_diverged_simulation_ends_the_episode_as_a_costly_stop(monkeypatch) -> None:
    from drill_env.errors import SimulationDivergedError
    from drill_env.rl.reward import RewardWeights

    env = EnvFactory({"operator": 3, "time_limit": 5.0})()
    env.reset(seed=0)

    def diverge(action):
        raise SimulationDivergedError("the reference twist became non-finite")

    monkeypatch.setattr(env.unwrapped, "step", diverge)
    _, reward, terminated, truncated, info = env.step(np.zeros(2))
    weights = RewardWeights()
    assert terminated and not truncated and info["termination"] == "diverged" and info["safety_stop"] == 1.0
    assert reward == pytest.approx(-(weights.safety + weights.unfinished_cost(3)))
    assert "episode" in info  # Monitor counted it as an episode's end


def _wait_for(path: Path, process: subprocess.Popen, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not path.is_file():
        assert process.poll() is None, "the run ended before its first checkpoint"
        assert time.monotonic() < deadline, f"no {path.name} within {timeout} s"
        time.sleep(0.1)


@pytest.mark.slow
def test_a_killed_run_resumes_its_step_count_and_normalisation(tmp_path: Path) -> None:
    out = tmp_path / "run"
    argv = small_run(tmp_path, "ppo", out, 2048, *SHORT_EPISODES)
    argv[argv.index("--checkpoint-freq") + 1] = "512"
    process = subprocess.Popen(
        [sys.executable, "-m", "agents.train", *argv],
        cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        _wait_for(out / "checkpoints" / "rl_model_512_steps.zip", process, timeout=180.0)
        time.sleep(0.5)  # let the model file be written whole
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    assert not (out / "model.zip").exists()
    saved = (out / "checkpoints").glob("rl_model_*_steps.zip")
    checkpoints = sorted(int(p.name.split("_")[2]) for p in saved)
    assert main(["--out", str(out), "--resume", *QUIET]) == 0
    model = PPO.load(out / "model.zip")
    assert model.num_timesteps == 2048
    with open(out / "vecnormalize.pkl", "rb") as handle:
        statistics = pickle.load(handle)
    # Continued from the checkpoint's statistics: counted over all 2048 steps, not the resumed part.
    assert statistics.obs_rms.count >= 2048
    resumed = list(out.glob("progress_resumed_*.csv"))
    assert len(resumed) == 1
    resumed_from = int(resumed[0].stem.rsplit("_", 1)[1])
    assert resumed_from in checkpoints and resumed_from >= 512
    with open(resumed[0]) as handle:
        steps = [
            int(row["time/total_timesteps"]) for row in csv.DictReader(handle) if row["time/total_timesteps"]
        ]
    assert steps[0] > resumed_from and steps[-1] == 2048  # the step count went on from the checkpoint
    evaluations = np.load(out / "evaluations.npz")["timesteps"]
    assert list(evaluations) == sorted(set(evaluations)) and evaluations[-1] == 2048


class RecordActions(BaseCallback):
    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = steps
        self.actions: list[np.ndarray] = []

    def _on_step(self) -> bool:
        if self.num_timesteps <= self.steps:
            self.actions.append(np.array(self.locals["actions"]))
        return True


def _losses(out: Path) -> list[dict]:
    with open(out / "progress.csv") as handle:
        return [
            {k: v for k, v in row.items() if k.startswith("train/") and v}
            for row in csv.DictReader(handle)
            if row.get("train/loss")
        ]


@pytest.mark.slow
def test_the_same_seed_gives_the_same_first_512_steps(tmp_path: Path) -> None:
    runs = []
    for name, seed in (("a", "0"), ("b", "0"), ("c", "1")):
        recorder = RecordActions(512)
        argv = small_run(tmp_path, "ppo", tmp_path / name, 512, *SHORT_EPISODES, "--eval-freq", "0")
        argv[argv.index("--seed") + 1] = seed
        assert main(argv, extra_callbacks=(recorder,)) == 0
        runs.append((np.concatenate(recorder.actions), _losses(tmp_path / name)))
    (actions_a, losses_a), (actions_b, losses_b), (actions_c, losses_c) = runs
    assert actions_a.shape == (512, 2) and len(losses_a) == 2  # two updates of 256 steps
    np.testing.assert_array_equal(actions_a, actions_b)
    assert losses_a == losses_b
    assert not np.array_equal(actions_a, actions_c) and losses_a != losses_c  # another seed, another run


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--algo", "dqn"], "invalid choice: 'dqn'"),
        (["--hyperparams", "BAD_YAML"], "is not valid YAML"),
        (["--hyperparams", "UNKNOWN_KEY"], "unknown PPO hyperparameter 'n_stepz'"),
        (["--env-kwargs", "guidance=false", "tiem_limit=20"], "unknown env keyword 'tiem_limit'"),
        (["--env-kwargs", "time_limit=-3"], "time_limit"),
        (["--env-kwargs", "population=held_out"], "trains on the training population only"),
        (["--env-kwargs", f"operator={HELD_OUT_SEED_START + 4}"], "never trained on"),
        (["--vec-env", "overlapped", "--n-envs", "1"], "overlapped needs 2 envs or more"),
        (["--residual", "--residual-floor-phases", "drilling"], "unknown floor phase(s) ['drilling']"),
        (["--residual-floor-phases", "drill"], "--residual-floor-phases needs --residual"),
        (["--residual-speed-shield", "0.3"], "--residual-speed-shield needs --residual"),
        (["--residual", "--residual-speed-shield", "-1"], "speed_shield"),
        (["--residual", "--residual-hold-phases", "lock"], "unknown hold phase(s) ['lock']"),
        (["--residual-hold-phases", "align"], "--residual-hold-phases needs --residual"),
    ],
    ids=[
        "algorithm",
        "malformed-yaml",
        "hyperparameter",
        "env-keyword",
        "env-value",
        "population",
        "held-out",
        "overlapped-one-env",
        "floor-phase",
        "floor-without-residual",
        "shield-without-residual",
        "negative-shield",
        "hold-phase",
        "hold-without-residual",
    ],
)
def test_bad_input_names_itself_and_exits_with_code_2(
    tmp_path: Path, capsys, flags: list[str], message: str
) -> None:
    """In this process, as the command runs ``main`` (the test below runs the command itself)."""
    files = {"BAD_YAML": "n_steps: [256\nbatch_size: 64\n", "UNKNOWN_KEY": "n_stepz: 256\n"}
    for i, flag in enumerate(flags):
        if flag in files:
            path = tmp_path / f"{flag.lower()}.yml"
            path.write_text(files[flag])
            flags[i] = str(path)
    try:
        code = main(["--out", str(tmp_path / "run"), *flags, *QUIET])
    except SystemExit as exited:  # argparse's refusals
        code = exited.code
    assert code == 2  # not an exception: the command would have printed its traceback
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run" / "model.zip").exists()


def test_the_command_line_refuses_bad_input_with_code_2_and_no_traceback(tmp_path: Path) -> None:
    flags = ["--env-kwargs", "guidance=false", "tiem_limit=20"]
    result = subprocess.run(
        [sys.executable, "-m", "agents.train", "--out", str(tmp_path / "run"), *flags, *QUIET],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert "unknown env keyword 'tiem_limit'" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "run" / "model.zip").exists()


def test_a_folder_holding_a_run_is_not_overwritten(ppo_run: Path, capsys) -> None:
    assert main(["--out", str(ppo_run), "--timesteps", "256", *QUIET]) == 2
    assert "holds a run already" in capsys.readouterr().err
    assert main(["--out", str(ppo_run), "--resume", "--seed", "3", *QUIET]) == 2
    assert "--seed cannot change them" in capsys.readouterr().err


def test_a_run_of_the_earlier_environment_is_not_resumed_in_this_one(
    ppo_run: Path, tmp_path: Path, capsys
) -> None:
    """A run started with v0's person (its run.yml says so, or says nothing: written before v1)
    is not continued with v1's: the model would be half trained on each."""
    import shutil

    old = tmp_path / "old"
    shutil.copytree(ppo_run, old)
    info = yaml.safe_load((old / "run.yml").read_text())
    assert info["env_id"] == drill_env.ENV_ID
    before_v1 = {key: value for key, value in info.items() if key != "env_id"}
    for recorded in ({**info, "env_id": drill_env.ENV_ID_V0}, before_v1):
        (old / "run.yml").write_text(yaml.safe_dump(recorded))
        assert main(["--out", str(old), "--resume", *QUIET]) == 2
        assert f"trained in {drill_env.ENV_ID_V0}" in capsys.readouterr().err


def test_optimize_runs_a_two_trial_search(tmp_path: Path) -> None:
    out = tmp_path / "search"
    argv = [
        "--algo", "ppo", "--optimize", "--n-trials", "2", "--timesteps", "256", "--n-envs", "1",
        "--eval-freq", "256", "--eval-episodes", "1", "--out", str(out), "--env-kwargs", "time_limit=10",
        *QUIET,
    ]  # fmt: skip
    assert main(argv) == 0
    journal = optuna.storages.journal.JournalFileBackend(str(out / "study.journal"))
    storage = optuna.storages.JournalStorage(journal)
    study = optuna.load_study(study_name="drill-learn-ppo", storage=storage)
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 2
    assert study.trials[0].params != study.trials[1].params
    assert all(np.isfinite(t.value) and "E_tot" in t.user_attrs for t in study.trials)
    with open(out / "trials.csv") as handle:
        assert len(list(csv.DictReader(handle))) == 2
    best = load_hyperparams("ppo", out / "best_hyperparams.yml")  # usable as --hyperparams
    assert best["n_steps"] == study.best_trial.params["n_steps"]
    assert (out / "trials" / f"{study.best_trial.number:04d}" / "evaluations.npz").is_file()


@pytest.mark.slow
def test_the_held_out_table_in_two_workers_matches_one_process(ppo_run: Path, tmp_path: Path) -> None:
    # The parent holds the learned policy's torch before the workers start: forked workers once
    # inherited its thread pool locked and never finished. The two workers' run is a subprocess,
    # so that a hang fails the test; the one-process run is this one (a process start less).
    tables = {}
    for jobs in ("1", "2"):
        out = tmp_path / f"jobs{jobs}"
        out.mkdir()
        argv = ["--policy", f"ppo:{ppo_run / 'model.zip'}", "--operators", "1", "--jobs", jobs]
        argv += ["--env-kwargs", "time_limit=6", "--out", str(out)]
        if jobs == "1":
            assert held_out_main(argv) == 0
        else:
            command = [sys.executable, "-m", "agents.held_out", *argv]
            subprocess.run(command, check=True, timeout=240, capture_output=True)
        tables[jobs] = (out / "held_out.csv").read_text()
    assert tables["1"] == tables["2"]
