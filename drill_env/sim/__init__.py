"""The cell at 1 kHz: the scene (robot, tool, workpiece), the robot's inner loop and its IK, the
sensors, the admittance, the sheet's contact and drilling, the hand's law, the compiled tick that
composes their kernels, the safety limits and the oscillation measure it checks, the metric sums
it records, and :class:`~drill_env.sim.cell.DrillingCell`, which runs them. Nothing here knows of
targets, guidance or people: an operator is whatever meets
:class:`~drill_env.sim.operator_protocol.Operator`."""
