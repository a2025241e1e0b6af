"""The damping policies: the paper's schedule, the tuned family, the residual learned policy.

``paper`` (Table I) and ``tuned`` (a family holding it as one point) act through one ramp state
machine (``ramp``); ``residual`` scales the paper's schedule by a learned factor; ``loading``
gives any of them from a spec string (``load_policy("baseline")``, ``"tuned:PATH"``, ...).
"""

from agents.policies.loading import POLICY_KINDS, load_policy
from agents.policies.paper import PaperSchedule
from agents.policies.residual import ResidualPolicy
from agents.policies.tuned import ScheduleParameters, TunedSchedule

__all__ = [
    "POLICY_KINDS",
    "PaperSchedule",
    "ResidualPolicy",
    "ScheduleParameters",
    "TunedSchedule",
    "load_policy",
]
