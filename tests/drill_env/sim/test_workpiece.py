"""Workpiece geometry: closed forms, the contact kernel, the collision height field."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from drill_env.sim.cell import DrillingCell
from drill_env.sim.contact import surface_distance
from drill_env.sim.workpiece import CylinderSection, Saddle, Workpiece, WorkpiecePose, make_shape


@pytest.mark.parametrize("shape", [CylinderSection(), Saddle()])
def test_kernel_distance_equals_offset_along_the_normal(shape) -> None:
    workpiece = Workpiece(shape, WorkpiecePose(position=(0.6, 0.1, 0.2), yaw=0.3))
    rng = np.random.default_rng(0)
    hx, hy = shape.half_extent
    parameters = workpiece.kernel_parameters()
    for _ in range(20):
        x, y = rng.uniform(-0.8 * hx, 0.8 * hx), rng.uniform(-0.8 * hy, 0.8 * hy)
        point, normal = workpiece.surface_point(x, y)
        assert np.linalg.norm(normal) == pytest.approx(1.0)
        for offset in (-0.004, 0.0, 0.003):
            kernel_normal = np.empty(3)
            distance = surface_distance(parameters, point + offset * normal, kernel_normal)
            assert distance == pytest.approx(offset, abs=2e-5)
            np.testing.assert_allclose(kernel_normal, normal, atol=1e-2)


def test_cylinder_normal_is_radial() -> None:
    shape = CylinderSection(radius=0.4)
    x = 0.2
    z = float(shape.height(x, 0.0))
    np.testing.assert_allclose(shape.normal(x, 0.0), np.array([x, 0.0, z + 0.4]) / 0.4)


def test_saddle_curves_in_opposite_directions() -> None:
    shape = Saddle()
    assert shape.height(0.1, 0.0) > 0.0 > shape.height(0.0, 0.1)


@pytest.mark.parametrize("name", ["cylinder", "saddle"])
def test_collision_height_field_is_the_surface(name: str) -> None:
    """Rays cast down onto the link-collision height field land on the closed-form surface."""
    cell = DrillingCell(None, workpiece=name)
    model, data = cell.model, cell.data
    geom = model.geom("workpiece_collision").id
    group = np.zeros(6, dtype=np.uint8)
    group[3] = 1
    hx, hy = cell.workpiece.shape.half_extent
    geom_id = np.zeros(1, dtype=np.int32)
    for x, y in [(0.0, 0.0), (0.5 * hx, 0.3 * hy), (-0.7 * hx, -0.6 * hy)]:
        top, _ = cell.workpiece.surface_point(x, y)
        start = top + np.array([0.0, 0.0, 0.3])
        distance = mujoco.mj_ray(model, data, start, np.array([0.0, 0.0, -1.0]), group, 1, -1, geom_id)
        assert geom_id[0] == geom
        assert start[2] - distance == pytest.approx(top[2], abs=2e-3)


def test_bad_geometry_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match="radius"):
        CylinderSection(radius=-0.4)
    with pytest.raises(ValueError, match="thickness"):
        Saddle(thickness=0.0)
    with pytest.raises(ValueError, match="workpiece"):
        make_shape("torus")
    with pytest.raises(ValueError, match="off the workpiece"):
        Workpiece(CylinderSection()).surface_point(1.0, 0.0)


def test_sheet_mesh_is_closed_and_consistently_oriented() -> None:
    """Every edge is shared by exactly two triangles, traversed once in each direction."""
    vertices, faces = Workpiece(Saddle()).sheet_mesh(11, 9)
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    assert np.unique(directed, axis=0).shape[0] == directed.shape[0]
    _, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert np.all(counts == 2)
    assert vertices.shape == (2 * 11 * 9, 3)
    # Outward: the top faces' normals point up.
    a, b, c = (vertices[faces[0, k]] for k in range(3))
    assert np.cross(b - a, c - a)[2] > 0.0
