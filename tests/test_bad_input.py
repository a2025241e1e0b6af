"""Bad input is refused by the name the user typed, good edge values are accepted: one table.

Each row is (callable, keyword arguments, expected exception or None, pattern). A bad row must
raise that exception with a message the pattern matches: the keyword (or field) itself, as a
whole word. A good row (exception None) must run. Rows that build an env, a task or a cell fail
in their argument checks, before any MuJoCo scene is compiled; the cell methods share one cell.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest

from agents import load_policy
from agents.policies.paper import PaperSchedule
from drill_env import ENV_ID, DrillEnvError
from drill_env.env import CurvedSurfaceDrillingEnv
from drill_env.human import HELD_OUT_SEED_START, sample_operator
from drill_env.rl.reward import RewardWeights
from drill_env.session import DrillingTask
from drill_env.sim.admittance import AdmittanceConfig, AdmittanceController
from drill_env.sim.cell import DrillingCell
from drill_env.sim.contact import ContactConfig
from drill_env.sim.drilling import DrillConfig
from drill_env.sim.hand import COMMAND_SIZE, HandCommand
from drill_env.sim.operator_protocol import ScriptedWrench
from drill_env.sim.oscillation import OscillationMeasure
from drill_env.sim.robot import InnerLoopConfig
from drill_env.sim.safety import SafetyLimits
from drill_env.sim.sensors import SensorConfig
from drill_env.sim.workpiece import CylinderSection, Saddle, Workpiece, WorkpiecePose
from drill_env.task.guidance import DampingSchedule, GuidanceConfig
from drill_env.task.targets import make_targets

NAN, INF = np.nan, np.inf


@functools.cache
def _cell() -> DrillingCell:
    return DrillingCell()


def set_damping(**kwargs) -> None:
    _cell().set_damping(**{"translational": 100.0, "rotational": 5.0, **kwargs})


def set_commanded_twist(**kwargs) -> None:
    _cell().set_commanded_twist(**kwargs)


def cell_reset(**kwargs) -> None:
    _cell().reset(**kwargs)


def hand_command(**kwargs) -> None:
    """A hand command made and packed as the cell takes it (its arrays' finiteness is checked
    there)."""
    HandCommand(**kwargs).pack(np.zeros(COMMAND_SIZE))


def targets(**kwargs) -> None:
    make_targets(**{"workpiece": Workpiece(CylinderSection()), **kwargs})


def gym_make(**kwargs) -> None:
    gym.make(ENV_ID, **kwargs).close()


def admittance(**kwargs) -> None:
    AdmittanceController(**{"mass": 50.0, "damping": 100.0, "dt": 0.001, **kwargs})


Env, Cell, Task = CurvedSurfaceDrillingEnv, DrillingCell, DrillingTask
T, V = TypeError, ValueError

ROWS = [
    # -- the environment ---------------------------------------------------------------------
    (gym_make, {"guidance": "maybe"}, T, "guidance"),
    (Env, {"guidance": "maybe"}, T, "guidance"),
    (Env, {"guidance": 1}, T, "guidance"),
    (Env, {"operator": "bob"}, V, "operator"),
    (Env, {"operator": -1}, V, "operator"),
    (Env, {"operator": True}, V, "operator"),
    (Env, {"operator": 2.5}, V, "operator"),
    (Env, {"population": "everyone"}, V, "population"),
    (Env, {"population": None}, V, "population"),
    (Env, {"targets": ((95.0, 0.0),)}, V, r"targets\[0\] phi"),
    (Env, {"targets": ((5.0, NAN),)}, V, "targets"),
    (Env, {"targets": "abc"}, T, "targets"),
    (Env, {"targets": ()}, V, "targets"),
    (Env, {"targets": ((5.0, 0.0),) * 4}, V, "locations"),  # more than the default places
    (Env, {"randomize_targets": "yes"}, T, "randomize_targets"),
    (Env, {"workpiece": "sphere"}, V, "workpiece"),
    (Env, {"workpiece": 3}, V, "workpiece"),
    (Env, {"policy_hz": 7.0}, V, "policy_hz"),
    (Env, {"policy_hz": 0.0}, V, "policy_hz"),
    (Env, {"policy_hz": INF}, V, "policy_hz"),
    (Env, {"policy_hz": "10"}, T, "policy_hz"),
    (Env, {"policy_hz": True}, T, "policy_hz"),
    (Env, {"time_limit": -5.0}, V, "time_limit"),
    (Env, {"time_limit": NAN}, V, "time_limit"),
    (Env, {"time_limit": "240"}, T, "time_limit"),
    (Env, {"control_mass": 1}, T, "control_mass"),
    (Env, {"reward_weights": {"effort": -1}}, V, "effort"),
    (Env, {"reward_weights": {"time": NAN}}, V, "time"),
    (Env, {"reward_weights": {"speed": 1.0}}, V, "reward_weights.*'speed'"),
    (Env, {"reward_weights": [1.0, 2.0]}, T, "reward_weights"),
    (Env, {"safety_limits": [150.0, 0.5]}, T, "safety_limits"),
    (Env, {"safety_limits": {"max_sped": 0.4}}, V, "safety_limits.*'max_sped'"),
    (Env, {"safety_limits": {"max_force": -1.0}}, V, "max_force"),
    (Env, {"render_mode": "video"}, V, "render_mode"),
    (Env, {"width": 0}, V, "width"),
    (Env, {"width": 64.5}, T, "width"),
    (Env, {"height": "480"}, T, "height"),
    (Env, {"height": -1}, V, "height"),
    (Env, {"render_mode": "rgb_array", "width": 5000}, V, "width"),  # checked on the compiled scene
    # -- the cell ------------------------------------------------------------------------------
    (Cell, {"operator": object()}, V, "operator"),
    (Cell, {"workpiece": "sphere"}, V, "workpiece"),
    (Cell, {"seed": -1}, V, "seed"),
    (Cell, {"seed": "x"}, T, "seed"),
    (Cell, {"seed": True}, T, "seed"),
    (Cell, {"seed": 1.5}, T, "seed"),
    (Cell, {"workpiece_pose": (0.6, 0.0, 0.2)}, T, "workpiece_pose"),
    (Cell, {"admittance": {"mass": 50.0}}, T, "admittance"),
    (Cell, {"inner_loop": 1}, T, "inner_loop"),
    (Cell, {"sensors": "ati"}, T, "sensors"),
    (Cell, {"contact": 1e5}, T, "contact"),
    (Cell, {"drill": 0.003}, T, "drill"),
    (Cell, {"initial_posture": np.full(7, 3.0)}, V, "initial_posture"),
    (Cell, {"initial_posture": np.zeros(6)}, V, "initial_posture"),
    (Cell, {"initial_posture": ["a"] * 7}, T, "initial_posture"),
    (Cell, {"operator_period": 0}, V, "operator_period"),
    (Cell, {"operator_period": 20.0}, T, "operator_period"),
    (Cell, {"force_log_seconds": -1.0}, V, "force_log_seconds"),
    (Cell, {"force_log_seconds": INF}, V, "force_log_seconds"),
    (Cell, {"force_log_seconds": "300"}, T, "force_log_seconds"),
    (Cell, {"safety": 150.0}, T, "safety"),
    (Cell, {"oscillation": 0.5}, T, "oscillation"),
    (set_damping, {"translational": -1.0}, V, "translational"),
    (set_damping, {"translational": "100"}, T, "translational"),
    (set_damping, {"rotational": NAN}, V, "rotational"),
    (set_damping, {"ramp_time": -1.0}, V, "ramp_time"),
    (set_damping, {"ramp_time": INF}, V, "ramp_time"),
    (set_commanded_twist, {"twist": np.zeros(5)}, V, "twist"),
    (set_commanded_twist, {"twist": [0.0, 0.0, INF, 0.0, 0.0, 0.0]}, V, "twist"),
    (set_commanded_twist, {"twist": "abcdef"}, T, "twist"),
    (cell_reset, {"seed": -3}, V, "seed"),
    (cell_reset, {"seed": "0"}, T, "seed"),
    (cell_reset, {"seed": False}, T, "seed"),
    (cell_reset, {"posture": np.zeros(6)}, V, "posture"),
    (cell_reset, {"posture": np.full(7, NAN)}, V, "posture"),
    (cell_reset, {"posture": np.full(7, 3.0)}, V, "posture"),
    # -- the task ------------------------------------------------------------------------------
    (Task, {"operator": object()}, V, "operator"),
    (Task, {"workpiece": "torus"}, V, "workpiece"),
    (Task, {"guidance": "maybe"}, T, "guidance"),
    (Task, {"angles": ((95.0, 0.0), (30.0, 10.0), (45.0, 10.0))}, V, r"angles\[0\] phi"),
    (Task, {"angles": (("a", "b"),)}, T, "angles"),
    (Task, {"locations": ((0.0, 0.0), (0.5, 0.0), (0.0, 0.1))}, V, r"locations\[1\].*off the workpiece"),
    (Task, {"locations": ((0.0, 0.0),)}, V, "locations"),
    (Task, {"locations": "xy"}, T, "locations"),
    (Task, {"plane_method": "laser"}, V, "plane_method"),
    (Task, {"seed": -1}, V, "seed"),
    (Task, {"seed": "x"}, T, "seed"),
    (Task, {"time_limit": -5.0}, V, "time_limit"),
    (Task, {"time_limit": True}, T, "time_limit"),
    (Task, {"safety": "on"}, T, "safety"),
    # -- targets, operators, policies -------------------------------------------------------------
    (targets, {"workpiece": "cylinder"}, T, "workpiece"),
    (targets, {"angles": ((95.0, 0.0),)}, V, r"angles\[0\] phi"),
    (targets, {"angles": ()}, V, "angles"),
    (targets, {"locations": ((0.0, 0.0),)}, V, "locations"),
    (targets, {"locations": ((0.0, 0.0), (0.5, 0.0), (0.0, 0.1))}, V, r"locations\[1\]"),
    (targets, {"method": "laser"}, V, "method"),
    (targets, {"rng": 0}, T, "rng"),
    (sample_operator, {"seed": "x"}, T, "seed"),
    (sample_operator, {"seed": -1}, V, "seed"),
    (sample_operator, {"seed": True}, T, "seed"),
    (sample_operator, {"seed": 1.5}, T, "seed"),
    (PaperSchedule, {"free_damping": (100.0,)}, V, "free_damping"),
    (PaperSchedule, {"free_damping": (100.0, -5.0)}, V, "free_damping"),
    (PaperSchedule, {"near_damping": "fast"}, T, "near_damping"),
    (PaperSchedule, {"near_damping": (600.0, NAN)}, V, "near_damping"),
    (PaperSchedule, {"drill_damping": -1.0}, V, "drill_damping"),
    (PaperSchedule, {"drill_damping": "1000"}, T, "drill_damping"),
    (PaperSchedule, {"ramp_time": -1.0}, V, "ramp_time"),
    (PaperSchedule, {"ramp_time": INF}, V, "ramp_time"),
    (PaperSchedule, {"near_radius": -0.1}, V, "near_radius"),
    (PaperSchedule, {"near_radius": None}, T, "near_radius"),
    (PaperSchedule, {"policy_hz": 0.0}, V, "policy_hz"),
    (PaperSchedule, {"policy_hz": NAN}, V, "policy_hz"),
    (PaperSchedule, {"control_mass": "yes"}, T, "control_mass"),
    (load_policy, {"spec": 5}, T, "spec"),
    (load_policy, {"spec": "dqn:model.zip"}, V, "spec"),
    (load_policy, {"spec": "baseline", "drill_damping": -1.0}, V, "drill_damping"),
    (load_policy, {"spec": "baseline", "damping": 1.0}, V, "'damping'"),
    (load_policy, {"spec": "ppo:model.zip", "policy_hz": 5.0}, V, "policy_hz"),
    # -- configuration dataclasses -------------------------------------------------------------
    (AdmittanceConfig, {"mass": 0.0}, V, "mass"),
    (AdmittanceConfig, {"inertia": "10"}, T, "inertia"),
    (AdmittanceConfig, {"damping": -1.0}, V, "damping"),
    (AdmittanceConfig, {"rotational_damping": NAN}, V, "rotational_damping"),
    (InnerLoopConfig, {"command_latency": -0.005}, V, "command_latency"),
    (InnerLoopConfig, {"servo_frequency": 0.0}, V, "servo_frequency"),
    (InnerLoopConfig, {"servo_damping_ratio": True}, T, "servo_damping_ratio"),
    (InnerLoopConfig, {"ik_damping": NAN}, V, "ik_damping"),
    (InnerLoopConfig, {"manipulability_threshold": "x"}, T, "manipulability_threshold"),
    (InnerLoopConfig, {"nullspace_gain": -1.0}, V, "nullspace_gain"),
    (InnerLoopConfig, {"joint_limit_margin": INF}, V, "joint_limit_margin"),
    (SensorConfig, {"force_noise": -1.0}, V, "force_noise"),
    (SensorConfig, {"torque_noise": "x"}, T, "torque_noise"),
    (SensorConfig, {"force_resolution": NAN}, V, "force_resolution"),
    (SensorConfig, {"torque_resolution": -1.0}, V, "torque_resolution"),
    (SensorConfig, {"bias_range": INF}, V, "bias_range"),
    (SensorConfig, {"tare_samples": 0}, V, "tare_samples"),
    (SensorConfig, {"tare_samples": 2500.0}, T, "tare_samples"),
    (SensorConfig, {"filter_length": 0}, V, "filter_length"),
    (SensorConfig, {"filter_length": "5"}, T, "filter_length"),
    (ContactConfig, {"stiffness": -1.0}, V, "stiffness"),
    (ContactConfig, {"damping": NAN}, V, "damping"),
    (ContactConfig, {"max_depth": "x"}, T, "max_depth"),
    (ContactConfig, {"friction": -0.3}, V, "friction"),
    (ContactConfig, {"friction_speed": INF}, V, "friction_speed"),
    (DrillConfig, {"diameter": -0.003}, V, "diameter"),
    (DrillConfig, {"spindle_speed": 0.0}, V, "spindle_speed"),
    (DrillConfig, {"material_factor": "x"}, T, "material_factor"),
    (DrillConfig, {"wear_factor": NAN}, V, "wear_factor"),
    (DrillConfig, {"point_angle": 4.0}, V, "point_angle"),
    (DrillConfig, {"point_angle": "118"}, T, "point_angle"),
    (DrillConfig, {"thickness": 0.0}, V, "thickness"),
    (DrillConfig, {"lateral_stiffness": -1.0}, V, "lateral_stiffness"),
    (DrillConfig, {"lateral_damping": NAN}, V, "lateral_damping"),
    (DrillConfig, {"tilt_stiffness": True}, T, "tilt_stiffness"),
    (DrillConfig, {"breakthrough_margin": -1.0}, V, "breakthrough_margin"),
    (GuidanceConfig, {"haptic_guidance": "maybe"}, T, "haptic_guidance"),
    (GuidanceConfig, {"near_radius": -0.1}, V, "near_radius"),
    (GuidanceConfig, {"lock_radius": 0.2}, V, "lock_radius"),
    (GuidanceConfig, {"standoff": NAN}, V, "standoff"),
    (GuidanceConfig, {"alignment_time": -4.0}, V, "alignment_time"),
    (GuidanceConfig, {"retract_distance": "x"}, T, "retract_distance"),
    (GuidanceConfig, {"hysteresis": INF}, V, "hysteresis"),
    (GuidanceConfig, {"alignment_position_gain": -1.0}, V, "alignment_position_gain"),
    (GuidanceConfig, {"alignment_orientation_gain": True}, T, "alignment_orientation_gain"),
    (GuidanceConfig, {"settle_time": -1.0}, V, "settle_time"),
    (GuidanceConfig, {"schedule": "paper"}, T, "schedule"),
    (DampingSchedule, {"free": (100.0,)}, V, "free"),
    (DampingSchedule, {"near": (600.0, -20.0)}, V, "near"),
    (DampingSchedule, {"drill": "x"}, T, "drill"),
    (DampingSchedule, {"near_without_guidance": (NAN, 1.0)}, V, "near_without_guidance"),
    (DampingSchedule, {"ramp_time": -1.0}, V, "ramp_time"),
    (RewardWeights, {"effort": -1.0}, V, "effort"),
    (RewardWeights, {"instability": NAN}, V, "instability"),
    (RewardWeights, {"time": "x"}, T, "time"),
    (RewardWeights, {"hole": INF}, V, "hole"),
    (RewardWeights, {"safety": -50.0}, V, "safety"),
    (RewardWeights, {"unfinished_hole_effort": True}, T, "unfinished_hole_effort"),
    (RewardWeights, {"unfinished_hole_time": -1.0}, V, "unfinished_hole_time"),
    (SafetyLimits, {"max_force": 0.0}, V, "max_force"),
    (SafetyLimits, {"max_force": NAN}, V, "max_force"),
    (SafetyLimits, {"max_speed": "0.5"}, T, "max_speed"),
    (SafetyLimits, {"oscillation_power": -1.0}, V, "oscillation_power"),
    (SafetyLimits, {"collisions": 1}, T, "collisions"),
    (OscillationMeasure, {"band": (20.0, 3.0)}, V, "band"),
    (OscillationMeasure, {"band": (3.0,)}, V, "band"),
    (OscillationMeasure, {"slow_band": (0.0, 3.0)}, V, "slow_band"),
    (OscillationMeasure, {"ratio": 1.5}, V, "ratio"),
    (OscillationMeasure, {"ratio": 0.0}, V, "ratio"),
    (OscillationMeasure, {"rms": 0.0}, V, "rms"),
    (OscillationMeasure, {"averaging_time": NAN}, V, "averaging_time"),
    (OscillationMeasure, {"sustain": -1.0}, V, "sustain"),
    (OscillationMeasure, {"window": "x"}, T, "window"),
    (WorkpiecePose, {"position": (0.0, 0.0)}, V, "position"),
    (WorkpiecePose, {"position": (0.0, 0.0, NAN)}, V, "position"),
    (WorkpiecePose, {"position": "abc"}, T, "position"),
    (WorkpiecePose, {"yaw": INF}, V, "yaw"),
    (WorkpiecePose, {"yaw": "0"}, T, "yaw"),
    (CylinderSection, {"radius": -0.4}, V, "radius"),
    (CylinderSection, {"arc": 4.0}, V, "arc"),
    (CylinderSection, {"arc": 0.0}, V, "arc"),
    (CylinderSection, {"length": NAN}, V, "length"),
    (CylinderSection, {"thickness": "x"}, T, "thickness"),
    (Saddle, {"radius_x": 0.0}, V, "radius_x"),
    (Saddle, {"radius_y": INF}, V, "radius_y"),
    (Saddle, {"half_size": -1.0}, V, "half_size"),
    (Saddle, {"thickness": 0.0}, V, "thickness"),
    (Workpiece, {"shape": "cylinder"}, T, "shape"),
    (Workpiece, {"shape": CylinderSection(), "pose": (0.0, 0.0, 0.0)}, T, "pose"),
    (hand_command, {"grasp": "yes"}, T, "grasp"),
    (hand_command, {"position": (1.0, 2.0)}, V, "position"),
    (hand_command, {"velocity": np.array([0.0, NAN, 0.0])}, V, "velocity"),
    (hand_command, {"orientation": np.eye(2)}, V, "orientation"),
    (hand_command, {"angular_velocity": "x"}, T, "angular_velocity"),
    (hand_command, {"stiffness": np.ones(4)}, V, "stiffness"),
    (hand_command, {"stiffness": -1.0}, V, "stiffness"),
    (hand_command, {"damping": NAN}, V, "damping"),
    (hand_command, {"rotational_stiffness": -1.0}, V, "rotational_stiffness"),
    (hand_command, {"rotational_damping": "x"}, T, "rotational_damping"),
    (hand_command, {"mass": -1.0}, V, "mass"),
    (hand_command, {"force_slope": NAN}, V, "force_slope"),
    (hand_command, {"force_cap": -1.0}, V, "force_cap"),
    (hand_command, {"torque_cap": NAN}, V, "torque_cap"),
    (hand_command, {"feedforward": [0.0] * 5}, V, "feedforward"),
    (hand_command, {"start_time": INF}, V, "start_time"),
    (hand_command, {"tremor": np.zeros((20, 2))}, V, "tremor"),
    (hand_command, {"cocontraction": 1.5}, V, "cocontraction"),
    (ScriptedWrench, {"wrench": [0.0, 0.0, NAN, 0.0, 0.0, 0.0]}, V, "wrench"),
    (ScriptedWrench, {"wrench": [1.0, 2.0]}, V, "wrench"),
    (ScriptedWrench, {"wrench": "abcdef"}, T, "wrench"),
    (admittance, {"mass": -1.0}, V, "mass"),
    (admittance, {"damping": "x"}, T, "damping"),
    (admittance, {"dt": 0.0}, V, "dt"),
    (admittance, {"dt": True}, T, "dt"),
    # -- good edge values are accepted -----------------------------------------------------------
    (
        Env,
        {"guidance": np.bool_(False), "operator": np.int64(5), "policy_hz": 1000, "width": 1, "height": 1},
        None,
        "",
    ),
    (Cell, {"seed": np.uint32(3), "operator_period": np.int64(1), "force_log_seconds": 0}, None, ""),
    (set_damping, {"translational": 0, "rotational": np.float32(0.0), "ramp_time": 0.0}, None, ""),
    (cell_reset, {"seed": np.int64(2**40)}, None, ""),
    (cell_reset, {"seed": None, "posture": [0.0, 0.1390, 0.0, -1.2672, 0.0, 1.7354, 0.0]}, None, ""),
    (sample_operator, {"seed": np.int64(HELD_OUT_SEED_START + 1)}, None, ""),
    (
        PaperSchedule,
        {"free_damping": np.zeros(2), "drill_damping": 0, "ramp_time": 0.0, "near_radius": 0.0},
        None,
        "",
    ),
    (PaperSchedule, {"control_mass": np.bool_(True), "policy_hz": np.float32(1000.0)}, None, ""),
    (load_policy, {"spec": "baseline", "ramp_time": 0.5}, None, ""),
    (targets, {"angles": ((0.0, -720.0),), "locations": ((0.0, 0.0),), "method": "exact"}, None, ""),
    (SafetyLimits, {"max_force": INF, "max_speed": INF, "oscillation_power": INF}, None, ""),
    (SafetyLimits, {"collisions": np.bool_(False)}, None, ""),
    (GuidanceConfig, {"haptic_guidance": False, "lock_radius": 0.2, "schedule": None}, None, ""),
    (OscillationMeasure, {"ratio": 0.999, "sustain": 0.0, "band": [3, 20]}, None, ""),
    (RewardWeights, {"effort": 0, "safety": np.float32(0.0)}, None, ""),
    (SensorConfig, {"force_noise": 0.0, "tare_samples": np.int32(1), "filter_length": 1}, None, ""),
    (WorkpiecePose, {"position": np.array([0.6, 0.0, 0.2]), "yaw": -3.0}, None, ""),
    (hand_command, {"force_cap": INF, "torque_cap": INF, "stiffness": np.float64(300.0)}, None, ""),
    (hand_command, {"cocontraction": 1.0, "tremor": np.zeros((20, 3)), "grasp": np.bool_(True)}, None, ""),
    (admittance, {"damping": 0.0, "mass": np.full(6, 1e-3)}, None, ""),
]


def _row_id(row: tuple) -> str:
    function, kwargs, error, _ = row
    name = getattr(function, "__name__", str(function))
    keys = "+".join(kwargs) or "defaults"
    return f"{name}-{keys}-{'ok' if error is None else error.__name__}"


@pytest.mark.parametrize(("function", "kwargs", "error", "pattern"), ROWS, ids=[_row_id(r) for r in ROWS])
def test_bad_input_is_refused_by_name(
    function, kwargs: dict, error: type[Exception] | None, pattern: str
) -> None:
    if error is None:
        result = function(**kwargs)
        if hasattr(result, "close"):
            result.close()
        return
    with pytest.raises(error, match=rf"(?<!\w){pattern}(?!\w)") as caught:
        function(**kwargs)
    # The project's own error, which is also the built-in: a wrong type is a TypeError only, a
    # wrong value a ValueError only.
    assert isinstance(caught.value, DrillEnvError), f"{type(caught.value).__name__}: {caught.value}"
    other = TypeError if error is ValueError else ValueError
    assert not isinstance(caught.value, other), f"{type(caught.value).__name__}: {caught.value}"
