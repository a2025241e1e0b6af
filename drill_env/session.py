"""The drilling session: a cell, its targets, the guidance and a person, run as the paper's trials.

One trial is the paper's session (III-C): the operator drills the targets one after the other,
with or without haptic guidance; the metrics of III-D are accumulated every tick from the first
target shown to the last hole retracted. :class:`DrillingTask` runs it one operator period at a
time (the Gymnasium environment drives it so) or whole (:meth:`DrillingTask.run`).

It composes a person (``drill_env.human``) and so sits above the person, who reads only what the
task shows (``drill_env.task``: targets, display, phases); the holes' records and the trial's
result are ``drill_env.records``.
"""

from __future__ import annotations

import numpy as np

from drill_env import metrics
from drill_env.checks import (
    check_angles,
    check_choice,
    check_instance,
    check_locations,
    check_number,
    check_seed,
    shown,
)
from drill_env.errors import BadTypeError, BadValueError
from drill_env.human import HumanOperator
from drill_env.records import HoleRecord, session_metrics, session_result
from drill_env.sim.cell import DrillingCell
from drill_env.sim.operator_protocol import Operator
from drill_env.sim.safety import SafetyLimits
from drill_env.sim.workpiece import Shape, make_shape
from drill_env.task.guidance import Display, Guidance, GuidanceConfig, Phase
from drill_env.task.targets import DEFAULT_LOCATIONS, PAPER_ANGLES, Target, make_targets

__all__ = ["DEFAULT_SAFETY", "DrillingTask", "HoleRecord"]

DEFAULT_SAFETY = SafetyLimits()


def checked_arguments(
    operator: Operator | None,
    workpiece: str | Shape,
    guidance: bool | GuidanceConfig,
    angles: tuple[tuple[float, float], ...],
    locations: tuple[tuple[float, float], ...] | None,
    plane_method: str,
    seed: int | None,
    time_limit: float,
    safety: SafetyLimits | None,
) -> tuple[GuidanceConfig, tuple[tuple[float, float], ...], tuple[tuple[float, float], ...] | None, float]:
    """:class:`DrillingTask`'s arguments checked, before its cell compiles a scene (a wrong one is
    refused at once, by name): the guidance's config, the angles, the locations and the time
    limit as the session uses them."""
    if operator is not None and not isinstance(operator, Operator):
        raise BadValueError(
            "operator must be None or an Operator, with reset(rng) and act(tool, display) "
            f"methods, got {type(operator).__name__}"
        )
    shape = make_shape(workpiece)
    if not isinstance(guidance, bool | np.bool_ | GuidanceConfig):
        raise BadTypeError(f"guidance must be a bool or a GuidanceConfig, got {shown(guidance)}")
    angles = check_angles("angles", angles)
    if locations is None and len(angles) > len(DEFAULT_LOCATIONS):
        raise BadValueError(
            f"locations must be given for more than {len(DEFAULT_LOCATIONS)} angles, got {len(angles)}"
        )
    if locations is not None:
        locations = check_locations("locations", locations, len(angles), shape.half_extent)
    check_choice("plane_method", plane_method, ("mesh", "tip", "exact"))
    check_seed("seed", seed)
    time_limit = check_number("time_limit (s)", time_limit, positive=True)
    check_instance("safety", safety, SafetyLimits, optional=True)
    if not isinstance(guidance, GuidanceConfig):
        guidance = GuidanceConfig(haptic_guidance=bool(guidance))
    return guidance, angles, locations, float(time_limit)


class DrillingTask:
    """The paper's drilling session in simulation.

    Args:
        operator: the person (default: a :class:`~drill_env.human.HumanOperator` with the
            population's central parameters).
        workpiece: ``"cylinder"``, ``"saddle"`` or a shape.
        guidance: ``True`` (WH), ``False`` (WOH), or a full :class:`GuidanceConfig`.
        angles: (phi, theta) of the targets [deg] (the paper's Table II by default).
        locations: where the targets are on the workpiece (its x, y) [m].
        plane_method: how target tangent planes are found: ``"mesh"``, ``"tip"`` or ``"exact"``.
        seed: seeds the cell (sensors) and the operator.
        time_limit: the trial stops here if not done [s].
        safety: the limits that stop the trial at the tick that passes one (default
            :class:`~drill_env.sim.safety.SafetyLimits`); ``None`` for none.
        cell_options: keyword arguments for :class:`~drill_env.sim.cell.DrillingCell` (e.g.
            ``stability_guard=True``, ``drill_env.sim.guard``).
    """

    def __init__(
        self,
        operator: Operator | None = None,
        workpiece: str | Shape = "cylinder",
        guidance: bool | GuidanceConfig = True,
        angles: tuple[tuple[float, float], ...] = PAPER_ANGLES,
        locations: tuple[tuple[float, float], ...] | None = None,
        plane_method: str = "mesh",
        seed: int | None = 0,
        time_limit: float = 240.0,
        safety: SafetyLimits | None = DEFAULT_SAFETY,
        **cell_options,
    ) -> None:
        self.config, angles, locations, self.time_limit = checked_arguments(
            operator, workpiece, guidance, angles, locations, plane_method, seed, time_limit, safety
        )
        if operator is None:
            operator = HumanOperator()
        self.cell = DrillingCell(
            operator,
            workpiece,
            seed=seed,
            safety=safety,
            **cell_options,
        )
        self.targets: list[Target] = make_targets(self.cell.workpiece, angles, locations, plane_method)
        self.guidance = Guidance(self.config, self.targets)
        self.holes: list[HoleRecord] = []
        self._sums_at_target_start = metrics.new_accumulators()
        self.display: Display | None = None
        self.reset(seed)

    def set_targets(self, targets: list[Target]) -> None:
        """New targets, used from the next reset on."""
        if not targets:
            raise BadValueError("targets must hold at least one target")
        self.targets = list(targets)
        self.guidance.targets = self.targets

    @property
    def dt(self) -> float:
        """Time per :meth:`step`: one operator period [s]."""
        return self.cell.operator_period * self.cell.dt

    @property
    def phase(self) -> Phase:
        return self.guidance.phase

    @property
    def target_index(self) -> int:
        """Index of the target worked on; ``len(targets)`` once all are drilled."""
        return self.guidance.target_index

    @property
    def current_target(self) -> Target:
        """The target worked on, the last one once all are drilled: what the agent observes and
        the pictures mark, which need a target at every step."""
        return self.targets[min(self.guidance.target_index, len(self.targets) - 1)]

    @property
    def holes_drilled(self) -> int:
        """Holes completed so far this trial."""
        return sum(hole.complete for hole in self.holes)

    @property
    def metric_sums(self) -> np.ndarray:
        """The cell's metric accumulators (``drill_env.metrics``), a copy: differences of two
        readings are what happened in between."""
        return self.cell.metric_sums

    @property
    def damping(self) -> np.ndarray:
        """Admittance damping applied now, ``[b_x, b_y, b_z, b_rx, b_ry, b_rz]`` [N s/m, N m s/rad]."""
        return self.cell.admittance.damping

    @property
    def damping_target(self) -> np.ndarray:
        """Where the damping's ramp is going (the applied damping when no ramp runs)."""
        return self.cell.admittance.damping_target

    @property
    def virtual_mass(self) -> np.ndarray:
        """Admittance virtual mass, ``[m_x, m_y, m_z, I_x, I_y, I_z]`` [kg, kg m^2]."""
        return self.cell.admittance.mass

    def set_virtual_mass(self, mass: np.ndarray) -> None:
        """Set the virtual mass at once; keeping it passive as it changes is the caller's to
        respect (``drill_env.rl.actions.passive_mass``)."""
        self.cell.admittance.mass = mass

    @property
    def done(self) -> bool:
        return self.guidance.phase == Phase.DONE

    @property
    def timed_out(self) -> bool:
        return self.cell.time >= self.time_limit

    @property
    def stopped(self) -> bool:
        """A safety limit stopped the trial (``termination`` says which)."""
        return self.cell.stopped

    @property
    def finished(self) -> bool:
        return self.done or self.stopped or self.timed_out

    @property
    def termination(self) -> str:
        """ "done", the safety limit that stopped the trial, "time_limit", or "running"."""
        if self.cell.stop_reason is not None:
            return self.cell.stop_reason
        if self.done:
            return "done"
        return "time_limit" if self.timed_out else "running"

    def reset(self, seed: int | None = None) -> None:
        cell = self.cell
        cell.reset(seed)
        self.guidance.reset(cell)
        cell.set_metrics(True, int(Phase.FREE))
        self.holes = [
            HoleRecord(i, np.rad2deg(t.phi), np.rad2deg(t.theta)) for i, t in enumerate(self.targets)
        ]
        self.holes[0].started_at = cell.time
        self._sums_at_target_start = cell.metric_sums
        self._was_started = False
        self.display = self.guidance.update(cell)
        cell.display = self.display

    def step(self, n_periods: int = 1) -> None:
        """Advance ``n_periods`` operator periods: guidance, then the cell's ticks."""
        self.advance(n_periods * self.cell.operator_period)

    def advance(self, n_ticks: int) -> None:
        """Advance ``n_ticks`` ticks; the guidance updates at each operator period's start."""
        cell = self.cell
        period = cell.operator_period
        while n_ticks > 0 and not self.done and not cell.stopped:
            if cell.ticks % period == 0:
                index = self.guidance.target_index
                self.display = self.guidance.update(cell)
                cell.display = self.display
                self._record(index)
                if self.done:
                    cell.set_metrics(False)
                    return
                cell.set_metrics(True, int(self.guidance.phase))
            chunk = min(n_ticks, period - cell.ticks % period)
            cell.step(chunk)
            n_ticks -= chunk

    def _record(self, index: int) -> None:
        """Note what happened to the hole of target ``index`` since the last period."""
        cell, hole, target = self.cell, self.holes[index], self.targets[index]
        if cell.hole_started and not self._was_started:
            self._was_started = True
            hole.note_drill_start(target, cell.hole)
        if self._was_started and not hole.complete and cell.hole_complete:
            hole.note_completion(target, cell.hole, cell.time)
        if hole.complete:
            hole.note_plunge((cell.hole["tip_depth"] - cell.drill_config.hole_depth) * 1e3)
        if self.guidance.target_index != index:
            # Retracted: close this hole's books, open the next one's.
            sums = cell.metric_sums
            hole.close(sums - self._sums_at_target_start, cell.dt, cell.time)
            self._sums_at_target_start = sums
            self._was_started = False
            if self.guidance.target_index < len(self.holes):
                self.holes[self.guidance.target_index].started_at = cell.time

    def run(self) -> dict:
        """Run the trial to its end (all holes or the time limit); return :meth:`result`."""
        while not self.finished:
            self.step(10)
        return self.result()

    def metrics(self) -> dict:
        """The episode's metrics so far (``drill_env.metrics``), plus the holes' alignment."""
        return session_metrics(self.cell, self.holes, self.termination, self.done)

    def result(self) -> dict:
        """The trial's metrics, hole records and phase changes (``drill_env.records``)."""
        return session_result(self.metrics(), self.holes, self.guidance.events)
