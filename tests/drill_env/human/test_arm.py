"""The arm's impedance against its definition (PARAMETERS.md 3.1): a stiffness ellipse whose axes
are the principal directions given (major axis at ``anisotropy_angle`` from world x, horizontal),
whose principal values have the ratio ``anisotropy`` and the geometric mean ``stiffness``, raised
by co-contraction; damping at the same damping ratio along every principal direction."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.human import OperatorParameters
from drill_env.human.arm import (
    HandTarget,
    cocontraction_level,
    damping_matrix,
    hand_command,
    stiffness_matrix,
)

PEOPLE = [
    OperatorParameters(),
    OperatorParameters(stiffness=800.0, anisotropy=2.5, anisotropy_angle=np.deg2rad(20.0)),
    OperatorParameters(stiffness=150.0, anisotropy=4.0, anisotropy_angle=-np.deg2rad(30.0), hand_mass=3.0),
]


def principal(params: OperatorParameters) -> tuple[np.ndarray, np.ndarray]:
    """Minor, vertical and major stiffness with their directions, as the parameters define them."""
    angle = params.anisotropy_angle
    major = np.array([np.cos(angle), np.sin(angle), 0.0])
    minor = np.array([-np.sin(angle), np.cos(angle), 0.0])
    root = np.sqrt(params.anisotropy)
    values = params.stiffness * np.array([1.0 / root, 1.0, root])
    return values, np.stack([minor, [0.0, 0.0, 1.0], major], axis=1)


@pytest.mark.parametrize("params", PEOPLE)
@pytest.mark.parametrize("extra", [0.0, 900.0])
def test_stiffness_eigenvalues_and_eigenvectors_are_the_principal_stiffnesses_and_axes(
    params: OperatorParameters, extra: float
) -> None:
    values, directions = principal(params)
    eigenvalues, eigenvectors = np.linalg.eigh(stiffness_matrix(params, extra))
    np.testing.assert_allclose(eigenvalues, values + extra, rtol=1e-12)
    if extra == 0.0:  # with co-contraction two values may meet; the axes are those without
        for k in range(3):
            assert abs(eigenvectors[:, k] @ directions[:, k]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("params", PEOPLE)
def test_the_ellipse_has_the_anisotropy_as_its_axis_ratio_and_the_stiffness_as_its_mean(
    params: OperatorParameters,
) -> None:
    horizontal = stiffness_matrix(params)[:2, :2]
    low, high = np.linalg.eigvalsh(horizontal)
    assert high / low == pytest.approx(params.anisotropy, rel=1e-12)
    assert np.sqrt(high * low) == pytest.approx(params.stiffness, rel=1e-12)


@pytest.mark.parametrize("params", PEOPLE)
@pytest.mark.parametrize("extra", [0.0, 1500.0])
def test_the_damping_ratio_is_the_persons_along_every_principal_direction(
    params: OperatorParameters, extra: float
) -> None:
    stiffness, damping = stiffness_matrix(params, extra), damping_matrix(params, extra)
    np.testing.assert_allclose(stiffness @ damping, damping @ stiffness, atol=1e-6)  # the same axes
    for direction in principal(params)[1].T:
        k, b = direction @ stiffness @ direction, direction @ damping @ direction
        assert b / (2.0 * np.sqrt(k * params.hand_mass)) == pytest.approx(params.damping_ratio, rel=1e-12)


def test_cocontraction_stiffens_the_arm_evenly_and_the_wrist_threefold_at_full() -> None:
    params = OperatorParameters()
    target = HandTarget(np.zeros(3), np.eye(3))
    relaxed = hand_command(params, target, 0.0, 0.0, np.zeros((20, 3)))
    braced = hand_command(params, target, 1.0, 0.0, np.zeros((20, 3)))
    np.testing.assert_allclose(
        braced.stiffness - relaxed.stiffness, params.cocontraction_stiffness * np.eye(3), atol=1e-9
    )
    assert braced.rotational_stiffness == pytest.approx(3.0 * params.rotational_stiffness)
    assert braced.rotational_damping == pytest.approx(3.0 * params.rotational_damping)
    assert braced.cocontraction == 1.0


def test_the_command_carries_the_intent_the_push_and_the_caps() -> None:
    params = OperatorParameters(force_cap=25.0, drilling_push=45.0)
    tremor = np.full((20, 3), 0.1)
    target = HandTarget(
        np.array([0.1, 0.2, 0.3]),
        np.eye(3),
        velocity=np.array([0.0, 0.0, -0.01]),
        push=np.array([0.0, 0.0, -30.0]),
        push_torque=np.array([1.0, 0.0, 0.0]),
    )
    command = hand_command(params, target, 0.2, 4.0, tremor)
    assert command.grasp and command.start_time == 4.0
    np.testing.assert_array_equal(command.position, [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(command.feedforward, [0.0, 0.0, -30.0, 1.0, 0.0, 0.0])
    np.testing.assert_array_equal(command.angular_velocity, np.zeros(3))
    assert command.force_cap == 45.0  # raised to the drilling push, which it must be able to give
    assert command.torque_cap == params.torque_cap and command.mass == params.hand_mass
    assert command.tremor is tremor


def test_aiming_by_hand_stiffens_the_arm_at_least_to_the_precision_level() -> None:
    params = OperatorParameters(precision_cocontraction=0.3)
    assert cocontraction_level(params, 0.0, aiming=True) == 0.3
    assert cocontraction_level(params, 0.7, aiming=True) == 0.7
    assert cocontraction_level(params, 0.1, aiming=False) == 0.1
