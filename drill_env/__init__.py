"""drill_env: simulated cobot-assisted drilling on curved surfaces (Madani et al., IROS 2022).

The KUKA LBR iiwa 7 R800 carrying a drill, guided by a person's hand through a 6-DoF admittance
controller, in MuJoCo. ``drill_env.cell.DrillingCell`` is the simulation; the Gymnasium
environment that wraps it comes with the task.
"""

from drill_env.admittance import AdmittanceController
from drill_env.cell import DrillingCell
from drill_env.human import Operator, ScriptedWrench

__all__ = ["AdmittanceController", "DrillingCell", "Operator", "ScriptedWrench"]
