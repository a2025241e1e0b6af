"""drill_env: simulated cobot-assisted drilling on curved surfaces (Madani et al., IROS 2022).

The KUKA LBR iiwa 7 R800 carrying a drill, guided by a person's hand through a 6-DoF admittance
controller, in MuJoCo. ``drill_env.sim.cell.DrillingCell`` is the simulation,
:class:`~drill_env.session.DrillingTask` the paper's drilling session with a simulated person, and
``gymnasium.make("drill_env/CurvedSurfaceDrilling-v0")`` the environment in which an agent sets the
admittance damping (registered on import).
"""

import os

# Offscreen rendering on a machine without a display needs EGL, chosen before MuJoCo is imported.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import gymnasium

from drill_env.errors import BadTypeError, BadValueError, DrillEnvError, SimulationDivergedError
from drill_env.session import DrillingTask
from drill_env.sim.admittance import AdmittanceController
from drill_env.sim.cell import DrillingCell
from drill_env.sim.guard import StabilityGuard
from drill_env.sim.operator_protocol import Operator, ScriptedWrench

ENV_ID = "drill_env/CurvedSurfaceDrilling-v0"

if ENV_ID not in gymnasium.registry:
    # The time limit is the env's own (``time_limit`` seconds, whatever ``policy_hz``), so no
    # step-count TimeLimit wrapper is registered.
    gymnasium.register(id=ENV_ID, entry_point="drill_env.env:CurvedSurfaceDrillingEnv")

__all__ = [
    "ENV_ID",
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
