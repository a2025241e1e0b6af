"""drill_env: simulated cobot-assisted drilling on curved surfaces (Madani et al., IROS 2022).

The KUKA LBR iiwa 7 R800 carrying a drill, guided by a person's hand through a 6-DoF admittance
controller, in MuJoCo. ``drill_env.sim.cell.DrillingCell`` is the simulation,
:class:`~drill_env.session.DrillingTask` the paper's drilling session with a simulated person, and
``gymnasium.make("drill_env/CurvedSurfaceDrilling-v2")`` the environment in which an agent sets the
admittance damping (registered on import, with ``-v1``: rigid joints, and ``-v0``: rigid joints and
the earlier, fixed-pace person, for the results made with them).
"""

import os

# Offscreen rendering on a machine without a display needs EGL, chosen before MuJoCo is imported.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import gymnasium

from drill_env.errors import BadTypeError, BadValueError, DrillEnvError, SimulationDivergedError
from drill_env.runinfo import ENV_ID, ENV_ID_V0, ENV_ID_V1
from drill_env.session import DrillingTask
from drill_env.sim.admittance import AdmittanceController
from drill_env.sim.cell import DrillingCell
from drill_env.sim.guard import StabilityGuard
from drill_env.sim.operator_protocol import Operator, ScriptedWrench

# The time limit is the env's own (``time_limit`` seconds, whatever ``policy_hz``), so no
# step-count TimeLimit wrapper is registered.
if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="drill_env.env:CurvedSurfaceDrillingEnv")
if ENV_ID_V1 not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID_V1,
        entry_point="drill_env.env:CurvedSurfaceDrillingEnv",
        kwargs={"joint_elasticity": False, "physical_hand_mass": False},
    )
if ENV_ID_V0 not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID_V0,
        entry_point="drill_env.env:CurvedSurfaceDrillingEnv",
        kwargs={"operator_model": "fixed", "joint_elasticity": False, "physical_hand_mass": False},
    )

__all__ = [
    "ENV_ID",
    "ENV_ID_V0",
    "ENV_ID_V1",
    "AdmittanceController",
    "BadTypeError",
    "BadValueError",
    "DrillEnvError",
    "DrillingCell",
    "DrillingTask",
    "Operator",
    "ScriptedWrench",
    "SimulationDivergedError",
    "StabilityGuard",
]
