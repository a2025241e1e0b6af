"""What the person reads of the drilling task: the targets, the guidance's display and phases.

``targets`` finds the tangent planes and drilling axes, and ``guidance`` runs the phases, the
display and Table I's damping schedule. Both sit below the simulated person (``drill_env.human``
reads them); the session that composes a cell, these and a person is ``drill_env.session``
(:class:`~drill_env.session.DrillingTask`), above the person, so this package imports neither.
"""
