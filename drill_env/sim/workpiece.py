"""Curved sheet-metal workpieces: their geometry, in closed form, in a known pose in the cell.

A workpiece is a height field ``z = height(x, y)`` in its own frame (origin at the surface point
right above the fixture centre, z up). Closed forms give exact surface points and normals for
tests and targets; a triangle mesh of the same surface is what the scene draws and what the
mesh-based normal estimation of the task reads; a MuJoCo height field of it is what the robot's
links collide with. The drill bit never collides with it: the contact and drilling forces at the
tip are applied explicitly from :func:`surface_kernel_parameters` (see ``drill_env.sim.contact``
and ``drill_env.sim.drilling``).

Shapes (PARAMETERS.md 4.4):

* ``"cylinder"`` -- a fuselage-like cylinder section, radius 0.4 m, 90 degree arc, axis along the
  workpiece y axis.
* ``"saddle"`` -- ``z = x^2 / (2 R_x) - y^2 / (2 R_y)``, principal radii of curvature 0.5 m with
  opposite signs (the normal turns in two directions).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_env.checks import check_array, check_instance, check_number, shown
from drill_env.errors import BadValueError
from drill_env.sim.layout import Layout

CYLINDER_KIND = 0
SADDLE_KIND = 1

SHAPE = Layout("sheet shape", "kind", "radius_x", "radius_y", "half_x", "half_y", "thickness")
"""A shape's kernel parameters: its kind, its two radii (a cylinder's second unused), the half
extents of its footprint and the sheet's thickness."""
SURFACE = Layout("sheet surface", ("shape", SHAPE.size), ("rotation", 9), ("origin", 3))
"""``Workpiece.kernel_parameters``: the shape's, then the workpiece frame's rotation (row-major)
and position."""
SURFACE_KIND = SURFACE.offset("shape") + SHAPE.index("kind")
SURFACE_RADIUS_X = SURFACE.offset("shape") + SHAPE.index("radius_x")
SURFACE_RADIUS_Y = SURFACE.offset("shape") + SHAPE.index("radius_y")
SURFACE_HALF_X = SURFACE.offset("shape") + SHAPE.index("half_x")
SURFACE_HALF_Y = SURFACE.offset("shape") + SHAPE.index("half_y")
SURFACE_ROTATION = SURFACE.part("rotation")
SURFACE_ORIGIN = SURFACE.part("origin")


def _shape_parameters(
    kind: int, radius_x: float, radius_y: float, half_x: float, half_y: float, thickness: float
) -> np.ndarray:
    """A shape's kernel parameters in the layout ``SHAPE``."""
    packed = np.empty(SHAPE.size)
    packed[SHAPE.index("kind")] = kind
    packed[SHAPE.index("radius_x")] = radius_x
    packed[SHAPE.index("radius_y")] = radius_y
    packed[SHAPE.index("half_x")] = half_x
    packed[SHAPE.index("half_y")] = half_y
    packed[SHAPE.index("thickness")] = thickness
    return packed


def _require_positive(name: str, value: float) -> None:
    check_number(name, value, positive=True)


@dataclass(frozen=True)
class WorkpiecePose:
    """Where the workpiece frame sits in the world: a position and a rotation about world z."""

    position: tuple[float, float, float] = (0.60, 0.0, 0.20)
    yaw: float = 0.0
    """Rotation about the world z axis [rad]."""

    def __post_init__(self) -> None:
        check_array("position", self.position, (3,))
        check_number("yaw", self.yaw)

    def rotation(self) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class CylinderSection:
    """A section of a cylinder whose axis runs along the workpiece y axis, below the origin."""

    radius: float = 0.4
    arc: float = np.deg2rad(90.0)
    """Opening angle of the section [rad]."""
    length: float = 0.5
    """Extent along the cylinder axis [m]."""
    thickness: float = 0.002
    """Sheet thickness [m] (Al 6061, 2 mm: PARAMETERS.md 7.3)."""

    def __post_init__(self) -> None:
        _require_positive("radius", self.radius)
        _require_positive("length", self.length)
        _require_positive("thickness", self.thickness)
        check_number("arc (rad)", self.arc, above=0.0, below=np.pi)

    kind = CYLINDER_KIND

    @property
    def half_extent(self) -> tuple[float, float]:
        return self.radius * np.sin(self.arc / 2.0), self.length / 2.0

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.sqrt(np.maximum(self.radius**2 - x**2, 0.0)) - self.radius + 0.0 * np.asarray(y)

    def normal(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Outward unit normal of the top surface at (x, y, height(x, y))."""
        z = self.height(x, y) + self.radius
        x = np.broadcast_to(np.asarray(x, dtype=float), np.shape(z))
        return np.stack([x, np.zeros_like(z), z], axis=-1) / self.radius

    def kernel_parameters(self) -> np.ndarray:
        hx, hy = self.half_extent
        return _shape_parameters(self.kind, self.radius, 0.0, hx, hy, self.thickness)


@dataclass(frozen=True)
class Saddle:
    """A doubly curved patch ``z = x^2 / (2 R_x) - y^2 / (2 R_y)`` of mixed curvature."""

    radius_x: float = 0.5
    radius_y: float = 0.5
    half_size: float = 0.25
    """Half the side of the square footprint [m]."""
    thickness: float = 0.002

    def __post_init__(self) -> None:
        _require_positive("radius_x", self.radius_x)
        _require_positive("radius_y", self.radius_y)
        _require_positive("half_size", self.half_size)
        _require_positive("thickness", self.thickness)

    kind = SADDLE_KIND

    @property
    def half_extent(self) -> tuple[float, float]:
        return self.half_size, self.half_size

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return x**2 / (2.0 * self.radius_x) - y**2 / (2.0 * self.radius_y)

    def normal(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        n = np.stack([-x / self.radius_x, y / self.radius_y, np.ones_like(x)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def kernel_parameters(self) -> np.ndarray:
        return _shape_parameters(
            self.kind, self.radius_x, self.radius_y, self.half_size, self.half_size, self.thickness
        )


Shape = CylinderSection | Saddle

WORKPIECE_SHAPES: dict[str, type[CylinderSection] | type[Saddle]] = {
    "cylinder": CylinderSection,
    "saddle": Saddle,
}


def make_shape(workpiece: str | Shape) -> Shape:
    """A shape from its name (``"cylinder"``, ``"saddle"``) or an already made shape."""
    if isinstance(workpiece, CylinderSection | Saddle):
        return workpiece
    if not isinstance(workpiece, str) or workpiece not in WORKPIECE_SHAPES:
        names = ", ".join(repr(name) for name in WORKPIECE_SHAPES)
        raise BadValueError(
            f"workpiece must be one of {names} or a CylinderSection or Saddle, got {shown(workpiece)}"
        )
    return WORKPIECE_SHAPES[workpiece]()


@dataclass(frozen=True)
class Workpiece:
    """A shape placed in the world."""

    shape: Shape
    pose: WorkpiecePose = WorkpiecePose()

    def __post_init__(self) -> None:
        check_instance("shape", self.shape, (CylinderSection, Saddle))
        check_instance("pose", self.pose, WorkpiecePose)

    def to_world(self, points_local: np.ndarray) -> np.ndarray:
        return np.asarray(points_local) @ self.pose.rotation().T + np.asarray(self.pose.position)

    def to_local(self, points_world: np.ndarray) -> np.ndarray:
        return (np.asarray(points_world) - np.asarray(self.pose.position)) @ self.pose.rotation()

    def surface_point(self, x: float, y: float) -> tuple[np.ndarray, np.ndarray]:
        """World position and outward unit normal of the top surface above local (x, y)."""
        hx, hy = self.shape.half_extent
        if abs(x) > hx or abs(y) > hy:
            raise BadValueError(
                f"point (x={x}, y={y}) lies off the workpiece, whose footprint is "
                f"|x| <= {hx:.3f} m, |y| <= {hy:.3f} m"
            )
        local = np.array([x, y, float(self.shape.height(x, y))])
        normal = self.shape.normal(x, y) @ self.pose.rotation().T
        return self.to_world(local), normal

    def kernel_parameters(self) -> np.ndarray:
        """Shape parameters, rotation (row-major) and position, packed for the tick kernel."""
        packed = np.empty(SURFACE.size)
        packed[SURFACE.part("shape")] = self.shape.kernel_parameters()
        packed[SURFACE_ROTATION] = self.pose.rotation().ravel()
        packed[SURFACE_ORIGIN] = self.pose.position
        return packed

    def grid(self, n_x: int = 61, n_y: int = 41) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        hx, hy = self.shape.half_extent
        x, y = np.meshgrid(np.linspace(-hx, hx, n_x), np.linspace(-hy, hy, n_y), indexing="ij")
        return x, y, self.shape.height(x, y)

    def sheet_mesh(self, n_x: int = 61, n_y: int = 41) -> tuple[np.ndarray, np.ndarray]:
        """Vertices (local frame) and triangles of the sheet: top, bottom and the four edges."""
        x, y, z = self.grid(n_x, n_y)
        top = np.stack([x, y, z], axis=-1)
        bottom = top - self.shape.thickness * self.shape.normal(x, y)
        vertices = np.concatenate([top.reshape(-1, 3), bottom.reshape(-1, 3)])
        offset = n_x * n_y

        def index(i: np.ndarray, j: np.ndarray) -> np.ndarray:
            return i * n_y + j

        i, j = np.meshgrid(np.arange(n_x - 1), np.arange(n_y - 1), indexing="ij")
        a, b, c, d = index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)
        top_faces = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]).reshape(-1, 3)
        bottom_faces = top_faces[:, ::-1] + offset
        # The boundary loop, counter-clockwise seen from above, each corner once.
        rim = np.concatenate(
            [
                index(np.arange(n_x - 1), 0),
                index(n_x - 1, np.arange(n_y - 1)),
                index(np.arange(n_x - 1, 0, -1), n_y - 1),
                index(0, np.arange(n_y - 1, 0, -1)),
            ]
        )
        rim_next = np.roll(rim, -1)
        edge_faces = np.concatenate(
            [
                np.stack([rim, rim_next + offset, rim_next], -1),
                np.stack([rim, rim + offset, rim_next + offset], -1),
            ]
        )
        faces = np.concatenate([top_faces, bottom_faces, edge_faces])
        return vertices, faces.astype(np.int32)
