"""Targets: tangent planes from the mesh and from tip-sampled points, frames, drilling axes."""

from __future__ import annotations

import numpy as np
import pytest

from drill_env.errors import BadValueError
from drill_env.sim.workpiece import CylinderSection, Saddle, Workpiece
from drill_env.task.targets import (
    PAPER_ANGLES,
    drilling_axis,
    make_target,
    make_targets,
    sample_tip_points,
    tangent_plane_from_mesh,
    tangent_plane_from_points,
)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b)))


LOCATIONS = [(-0.06, -0.12), (0.0, 0.0), (-0.06, 0.12), (0.1, 0.05), (-0.12, -0.08)]


@pytest.mark.parametrize("shape", [CylinderSection(), Saddle()], ids=["cylinder", "saddle"])
def test_mesh_normal_within_half_a_degree(shape) -> None:
    workpiece = Workpiece(shape)
    vertices, _ = workpiece.sheet_mesh()
    top = workpiece.to_world(vertices[: vertices.shape[0] // 2])
    for x, y in LOCATIONS:
        point, normal = workpiece.surface_point(x, y)
        estimated_point, estimated_normal = tangent_plane_from_mesh(top, point + np.array([0.001, 0, 0]))
        assert _angle(estimated_normal, normal) < 0.5
        assert abs((estimated_point - point) @ normal) < 5e-4


@pytest.mark.parametrize("shape", [CylinderSection(), Saddle()], ids=["cylinder", "saddle"])
def test_tip_sampled_normal_within_half_a_degree(shape) -> None:
    """Five touched points with 0.5 mm noise: the least-squares plane's normal.

    The error is random: we ask for a mean below 0.5 degrees over many draws and most draws within
    it (on these shapes ~0.25-0.35 degrees mean, 95th percentile ~0.5-0.65), and for the noise-free
    fit to be close (the pattern's own bias on the curved surface)."""
    workpiece = Workpiece(shape)
    rng = np.random.default_rng(7)
    errors = []
    for _ in range(100):
        for x, y in LOCATIONS[:3]:
            _, normal = workpiece.surface_point(x, y)
            _, estimate = tangent_plane_from_points(sample_tip_points(workpiece, x, y, rng))
            errors.append(_angle(estimate, normal))
    assert np.mean(errors) < 0.5
    assert np.mean(np.array(errors) < 0.5) > 0.75
    for x, y in LOCATIONS[:3]:
        _, normal = workpiece.surface_point(x, y)
        _, exact = tangent_plane_from_points(sample_tip_points(workpiece, x, y, rng, noise=0.0))
        assert _angle(exact, normal) < 0.25


@pytest.mark.parametrize(("phi", "theta"), [(5, 0), (30, 10), (45, 10), (0, 0), (60, -135), (89, 180)])
def test_axis_has_the_asked_angles(phi: float, theta: float) -> None:
    normal = np.array([0.2, -0.1, 1.0])
    target = make_target(np.zeros(3), normal, phi, theta)
    got_phi, got_theta = target.angles_of(target.axis)
    assert np.degrees(got_phi) == pytest.approx(phi, abs=1e-9)
    if phi > 0:
        assert np.degrees(np.angle(np.exp(1j * (got_theta - np.radians(theta))))) == pytest.approx(
            0, abs=1e-9
        )
    # Independently: the polar angle is the angle to the normal; the azimuth is measured from u_d.
    assert _angle(target.axis, normal) == pytest.approx(phi, abs=1e-9)
    projected = target.axis - (target.axis @ target.normal) * target.normal
    if phi > 0:
        assert _angle(projected, target.tangent) == pytest.approx(abs(((theta + 180) % 360) - 180), abs=1e-6)
    eps_phi, eps_theta = target.angle_errors(-target.axis)
    assert eps_phi == pytest.approx(0.0, abs=1e-9)
    if phi > 0:  # the azimuth of an axis along the normal is undefined
        assert eps_theta == pytest.approx(0.0, abs=1e-9)


def test_drilling_axis_is_a_unit_vector_in_the_frame() -> None:
    axis = drilling_axis(np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), np.radians(30), np.radians(90))
    np.testing.assert_allclose(axis, [0.0, 0.5, np.cos(np.radians(30))], atol=1e-12)


@pytest.mark.parametrize("method", ["exact", "mesh", "tip"])
def test_default_targets_are_the_papers(method: str) -> None:
    targets = make_targets(Workpiece(CylinderSection()), method=method)
    assert [(round(np.degrees(t.phi)), round(np.degrees(t.theta))) for t in targets] == list(PAPER_ANGLES)


def test_bad_targets_are_refused_by_name() -> None:
    with pytest.raises(ValueError, match="phi"):
        make_target(np.zeros(3), np.array([0, 0, 1.0]), 90.0, 0.0)
    with pytest.raises(ValueError, match="phi"):
        make_target(np.zeros(3), np.array([0, 0, 1.0]), -5.0, 0.0)
    with pytest.raises(ValueError, match="off the workpiece"):
        make_targets(Workpiece(CylinderSection()), locations=((0.0, 0.0), (0.5, 0.0), (0.0, 0.1)))
    with pytest.raises(ValueError, match="method"):
        make_targets(Workpiece(CylinderSection()), method="laser")


def test_a_target_and_the_axes_it_measures_are_3_vectors() -> None:
    """The compiled kernels behind a target's angles read 3-vectors: anything else is refused."""
    target = make_target(np.zeros(3), [0.0, 0.0, 1.0], 30.0, 10.0)
    with pytest.raises(BadValueError, match="3-vector"):
        target.angle_errors(np.zeros(2))
    with pytest.raises(BadValueError, match="3-vector"):
        target.axis_error([0.0, 0.0, -1.0, 0.0])
    with pytest.raises(BadValueError, match="point"):
        make_target(np.zeros(2), [0.0, 0.0, 1.0], 30.0, 10.0)
