"""The effort metric against its closed form: a constant wrench moving the tool at steady speed.

``E = integral of sum_i |F_h,i v_i| dt`` (``drill_env.metrics``; human-sensor wrench about the
handle times the handle's twist). Under a constant force F at the handle the admittance
m dv/dt + b v = F settles at v = F / b within ~5 m / b, so over a window t after that
E_F = F (F / b) t; under a constant torque, E_tau = tau (tau / b_rot) t. Measured after the
transient, the errors are the sensors' noise and quantisation through the 5-sample filter.
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_env import metrics
from drill_env.sim.admittance import AdmittanceConfig
from drill_env.sim.cell import DrillingCell
from drill_env.sim.operator_protocol import ScriptedWrench

MASS = AdmittanceConfig().mass
INERTIA = AdmittanceConfig().inertia
STIFF_ROTATION = 1e6
"""Rotational damping that keeps the tool from turning under a force at the side handle [N m s/rad]:
a force F at lever r from the tip turns it at F r / b_rot and the handle then moves F r^2 / b_rot
faster than the tip (+0.5 % at b = 1000 N s/m with b_rot = 1e4); with 1e6 that is 5e-5."""


def metered_effort(
    wrench: np.ndarray, damping: float, rotational_damping: float, settle: float, window: float
):
    cell = DrillingCell(ScriptedWrench(wrench), seed=0)
    cell.set_damping(damping, rotational_damping)
    cell.step(round(settle / cell.dt))
    lever = cell.handle_position - cell.tip_position
    cell.set_metrics(True)
    cell.step(round(window / cell.dt))
    summary = metrics.summarize(cell.metric_sums, cell.force_log(), cell.dt, ["phase"] * metrics.N_PHASES)
    return summary, lever


@pytest.mark.parametrize(
    ("axis", "force", "damping"),
    [(0, -20.0, 1000.0), (1, 10.0, 200.0), (2, -15.0, 500.0)],
    ids=["x 20 N b 1000", "y 10 N b 200", "z 15 N b 500"],
)
def test_force_effort_is_force_times_speed_times_time(axis: int, force: float, damping: float) -> None:
    """Measured: +0.017 %, -0.001 %, +0.001 % of F (F/b) t; the mean speed +0.009 %, +0.077 %,
    -0.005 % off F/b (the mean of |v|: the noise across the motion only adds to it)."""
    window = 2.0 if damping > 300.0 else 1.0
    settle = 8.0 * MASS / damping
    wrench = np.zeros(6)
    wrench[axis] = force
    summary, _ = metered_effort(wrench, damping, STIFF_ROTATION, settle, window)
    speed = abs(force) / damping
    assert summary["t_tot"] == pytest.approx(window)
    assert summary["s_lin_avg"] == pytest.approx(speed, rel=1.5e-3)
    assert summary["E_F"] == pytest.approx(abs(force) * speed * window, rel=1e-3)
    assert summary["E_tau"] < 1e-4 * summary["E_F"]


@pytest.mark.parametrize(
    ("axis", "torque", "rotational_damping"),
    [(5, 3.0, 50.0), (3, 2.0, 20.0)],
    ids=["z 3 N m b 50", "x 2 N m b 20"],
)
def test_torque_effort_is_torque_times_angular_speed_times_time(
    axis: int, torque: float, rotational_damping: float
) -> None:
    """Measured: -0.003 % (about the bit, z) and -0.018 % (about x) of tau (tau/b_rot) t; the mean
    angular speed -0.007 % and -0.015 % off tau/b_rot.

    (About y the home posture's wrist, A6 at 0.84 of its range, reaches its limit within 3.5 s
    at 0.1 rad/s, and the steady state ends: not a case for the closed form.)"""
    settle = 8.0 * INERTIA / rotational_damping
    window = 3.0
    wrench = np.zeros(6)
    wrench[axis] = torque
    summary, _ = metered_effort(wrench, 1e4, rotational_damping, settle, window)
    omega = torque / rotational_damping
    assert summary["s_ang_avg"] == pytest.approx(omega, rel=1e-3)
    assert summary["E_tau"] == pytest.approx(torque * omega * window, rel=1e-3)
    # A pure couple: the hand's force is only sensor noise, the handle's motion ~omega r.
    assert summary["E_F"] < 0.02 * summary["E_tau"]


def test_force_at_the_side_handle_also_turns_the_tool() -> None:
    """With finite rotational damping the force's moment about the tip (the admittance's control
    point) turns the tool: omega = (r x F) / b_rot, and the handle moves at
    F / b + ((r x F) x r) / b_rot, so E_F = F^2 t (1 / b + |r_perp|^2 / b_rot), r the tip-to-handle
    lever and r_perp its part across F. Measured: -0.14 % of that (the lever turns by ~1 degree over
    the window), +8.8 % over F^2 t / b."""
    force, damping, rotational_damping, window = 20.0, 1000.0, 400.0, 2.0
    summary, lever = metered_effort(
        np.array([force, 0.0, 0.0, 0.0, 0.0, 0.0]), damping, rotational_damping, 8.0 * MASS / damping, window
    )
    across = lever[1] ** 2 + lever[2] ** 2
    assert 0.01 < across < 0.1  # the side handle sits 0.1-0.3 m from the tip
    expected = force**2 * window * (1.0 / damping + across / rotational_damping)
    assert summary["E_F"] == pytest.approx(expected, rel=3e-3)
    assert summary["E_F"] > 1.05 * force**2 * window / damping


@pytest.mark.parametrize(("force", "damping"), [(10.0, 200.0), (30.0, 300.0), (20.0, 1000.0)])
def test_peak_tip_speed_is_the_admittance_steady_speed(force: float, damping: float) -> None:
    """A constant push F on a first-order admittance m dv/dt + b v = F never overshoots F / b,
    so the episode's peak tip speed is the steady speed (within the sensors' noise)."""
    # Rigid joints: elastic ones ring at the push's onset, a vibration faster than F / b.
    cell = DrillingCell(
        ScriptedWrench(np.array([force, 0.0, 0.0, 0.0, 0.0, 0.0])), seed=2, joint_elasticity=False
    )
    cell.set_damping(damping, STIFF_ROTATION)
    cell.set_metrics(True)
    cell.step(int(1000 * 6.0 * MASS / damping) + 500)
    assert cell.metric_sums[metrics.PEAK_TIP_SPEED] == pytest.approx(force / damping, rel=0.02)
