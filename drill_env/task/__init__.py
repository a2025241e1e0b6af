"""The paper's drilling task on top of the cell: targets, the guidance's phase machine, the session.

``targets`` finds the tangent planes and drilling axes, ``guidance`` runs the phases and Table I's
damping schedule, and ``session`` runs them with an operator as the paper's trials
(:class:`DrillingTask`, re-exported here).
"""

from drill_env.task.session import DrillingTask, HoleRecord

__all__ = ["DrillingTask", "HoleRecord"]
