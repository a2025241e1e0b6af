"""AdmittanceController against the analytic response of 1/(m s + b)."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.sim.admittance import AdmittanceController


@pytest.mark.parametrize(("mass", "damping"), [(50.0, 100.0), (50.0, 1000.0), (10.0, 5.0), (2.0, 5000.0)])
def test_step_response_is_the_analytic_one_on_each_axis(mass: float, damping: float) -> None:
    dt = 0.001
    t = np.arange(1, 3001) * dt
    for axis in range(6):
        controller = AdmittanceController(mass, damping, dt)
        wrench = np.zeros(6)
        wrench[axis] = 20.0
        response = np.array([controller.step(wrench) for _ in t])
        expected = 20.0 / damping * (1.0 - np.exp(-damping * t / mass))
        np.testing.assert_allclose(response[:, axis], expected, rtol=5e-3)
        others = np.delete(response, axis, axis=1)
        assert np.all(others == 0.0)


def test_axes_are_independent_with_their_own_parameters() -> None:
    mass = np.array([50, 40, 30, 10, 8, 6], dtype=float)
    damping = np.array([100, 600, 1000, 5, 20, 50], dtype=float)
    controller = AdmittanceController(mass, damping, 0.001)
    wrench = np.array([10, -20, 30, 1, -2, 3], dtype=float)
    for _ in range(2000):
        twist = controller.step(wrench)
    expected = wrench / damping * (1 - np.exp(-damping * 2.0 / mass))
    np.testing.assert_allclose(twist, expected, rtol=5e-3)


def test_zero_damping_integrates_force_over_mass() -> None:
    controller = AdmittanceController(50.0, 0.0, 0.001)
    for _ in range(1000):
        twist = controller.step(np.full(6, 10.0))
    np.testing.assert_allclose(twist, 10.0 * 1.0 / 50.0, rtol=1e-12)


def test_damping_change_during_a_run_continues_from_the_current_twist() -> None:
    controller = AdmittanceController(50.0, 100.0, 0.001)
    for _ in range(1000):
        v1 = controller.step(np.array([20.0, 0, 0, 0, 0, 0]))[0]
    controller.damping = 1000.0
    for _ in range(500):
        v2 = controller.step(np.array([20.0, 0, 0, 0, 0, 0]))[0]
    expected = 0.02 + (v1 - 0.02) * np.exp(-1000.0 * 0.5 / 50.0)
    assert v2 == pytest.approx(expected, rel=1e-9)


def test_axis_mode_keeps_only_motion_along_the_axis() -> None:
    controller = AdmittanceController(50.0, 100.0, 0.001)
    axis = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    controller.constrain_to_axis(axis * 3.0)
    np.testing.assert_allclose(controller.axis, axis)
    wrench = np.array([10.0, -4.0, 7.0, 1.0, 2.0, 3.0])
    for _ in range(3000):
        twist = controller.step(wrench)
    along = wrench[:3] @ axis
    np.testing.assert_allclose(twist[:3], along / 100.0 * (1 - np.exp(-100 * 3.0 / 50)) * axis, rtol=1e-6)
    np.testing.assert_array_equal(twist[3:], 0.0)
    controller.release_axis()
    assert controller.axis is None
    controller.reset()
    np.testing.assert_array_equal(controller.twist, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"mass": -1.0, "damping": 100.0, "dt": 0.001}, "mass"),
        ({"mass": 0.0, "damping": 100.0, "dt": 0.001}, "mass"),
        ({"mass": 50.0, "damping": -5.0, "dt": 0.001}, "damping"),
        ({"mass": 50.0, "damping": [1, 2, 3], "dt": 0.001}, "damping"),
        ({"mass": [50.0] * 5, "damping": 100.0, "dt": 0.001}, "mass"),
        ({"mass": 50.0, "damping": np.nan, "dt": 0.001}, "damping"),
        ({"mass": 50.0, "damping": 100.0, "dt": 0.0}, "dt"),
    ],
)
def test_bad_parameters_are_refused_by_name(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        AdmittanceController(**kwargs)


def test_bad_wrench_and_axis_are_refused_by_name() -> None:
    controller = AdmittanceController(50.0, 100.0, 0.001)
    with pytest.raises(ValueError, match="wrench"):
        controller.step(np.array([0, 0, np.nan, 0, 0, 0]))
    with pytest.raises(ValueError, match="wrench"):
        controller.step(np.zeros(3))
    with pytest.raises(ValueError, match="axis"):
        controller.constrain_to_axis(np.zeros(3))
    with pytest.raises(ValueError, match="damping"):
        controller.damping = -1.0
