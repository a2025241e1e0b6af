"""drill_env: simulated cobot-assisted drilling on curved surfaces (Madani et al., IROS 2022).

The KUKA LBR iiwa 7 R800 carrying a drill, guided by a person's hand through a 6-DoF admittance
controller, in MuJoCo. ``drill_env.sim.cell.DrillingCell`` is the simulation,
:class:`~drill_env.session.DrillingTask` the paper's drilling session with a simulated person, and
``gymnasium.make("drill_env/CurvedSurfaceDrilling-v1")`` the environment in which an agent sets the
admittance damping (registered on import, with ``-v0``: the same environment with the earlier,
fixed-pace person, for the results made with it).
"""

import os

# Offscreen rendering on a machine without a display needs EGL, chosen before MuJoCo is imported.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import gymnasium

from drill_env.errors import BadTypeError, BadValueError, DrillEnvError, SimulationDivergedError
from drill_env.runinfo import ENV_ID, ENV_ID_V0
from drill_env.session import DrillingTask
from drill_env.sim.admittance import AdmittanceController
from drill_env.sim.cell import DrillingCell
from drill_env.sim.guard import StabilityGuard
from drill_env.sim.operator_protocol import Operator, ScriptedWrench

# The time limit is the env's own (``time_limit`` seconds, whatever ``policy_hz``), so no
# step-count TimeLimit wrapper is registered.
if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="drill_env.env:CurvedSurfaceDrillingEnv")
if ENV_ID_V0 not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID_V0,
        entry_point="drill_env.env:CurvedSurfaceDrillingEnv",
        kwargs={"operator_model": "fixed"},
    )

__all__ = [
    "ENV_ID",
    "ENV_ID_V0",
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
