"""Drill targets on the curved surface: tangent planes, target frames, drilling axes (paper II-D, II-E).

The paper needs, at each marked point, the tangent plane of the surface. It gets it either from a
3-D mesh of the workpiece, or by touching a few points around the target with the drill tip and
fitting a plane. Both are here:

* :func:`tangent_plane_from_mesh`: a local quadric fitted to the mesh vertices around the point,
  whose normal at the point is exact for quadric surfaces and third-order close for others;
* :func:`tangent_plane_from_points`: the least-squares plane of tip-sampled points (the paper's
  alternative), with :func:`sample_tip_points` to simulate touching them with a noisy tip.

A :class:`Target` is the frame at the drill target: origin ``d``, normal ``n_d`` (out of the
surface), tangent ``u_d`` (the projection of a reference direction, by default the workpiece's +y,
across the robot's reach, so that the tilted axes of the default targets stay within the arm's
joint limits), ``v_d = n_d x u_d``. The drilling axis points out of the surface at polar angle
``phi`` from ``n_d`` and azimuth ``theta`` from ``u_d`` (paper Fig. 4); the bit drills along its
negative. The paper's Table II angles are the defaults, at three points of the workpiece.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from drill_env.checks import check_angles, check_choice, check_instance, check_locations
from drill_env.errors import BadValueError
from drill_env.rotations import cross, unit
from drill_env.sim.workpiece import Workpiece
from drill_env.task.pose_kernels import axis_angles, bit_angle_errors, bit_axis_error

PAPER_ANGLES = ((5.0, 0.0), (30.0, 10.0), (45.0, 10.0))
"""(phi, theta) of the paper's Table II, degrees."""
DEFAULT_LOCATIONS = ((-0.06, -0.12), (0.0, 0.0), (-0.06, 0.12))
"""Where on the workpiece (its local x, y) the three default targets sit [m]."""


def tangent_plane_from_points(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares plane through ``points`` (n x 3, n >= 3): (centroid, unit normal, +z side)."""
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 3:
        raise BadValueError(f"points must be an (n >= 3) x 3 array, got shape {points.shape}")
    centroid = points.mean(axis=0)
    _, _, vh = np.linalg.svd(points - centroid)
    normal = vh[2]
    return centroid, normal if normal[2] >= 0.0 else -normal


def tangent_plane_from_mesh(
    vertices: np.ndarray, point: np.ndarray, radius: float = 0.03
) -> tuple[np.ndarray, np.ndarray]:
    """Surface point and unit normal at ``point`` from mesh ``vertices`` (world) near it.

    A plane through the vertices within ``radius`` gives a local frame; a quadric height function
    fitted in that frame gives the surface point under ``point`` and its normal.
    """
    vertices = np.asarray(vertices, dtype=float)
    point = np.asarray(point, dtype=float)
    if radius <= 0.0:
        raise BadValueError(f"radius must be positive, got {radius!r}")
    near = vertices[np.linalg.norm(vertices - point, axis=1) < radius]
    if near.shape[0] < 6:
        raise BadValueError(
            f"point {point.tolist()} is off the mesh: only {near.shape[0]} vertices "
            f"within {radius} m (need 6)"
        )
    _, normal = tangent_plane_from_points(near)
    e1 = unit(cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0]))
    e2 = cross(normal, e1)
    local = (near - point) @ np.stack([e1, e2, normal]).T
    x, y, h = local.T
    design = np.stack([np.ones_like(x), x, y, x * x, x * y, y * y], axis=1)
    coefficients, *_ = np.linalg.lstsq(design, h, rcond=None)
    surface_point = point + coefficients[0] * normal
    slope = np.array([-coefficients[1], -coefficients[2], 1.0])
    world_normal = unit(slope[0] * e1 + slope[1] * e2 + slope[2] * normal)
    return surface_point, world_normal


def sample_tip_points(
    workpiece: Workpiece,
    x: float,
    y: float,
    rng: np.random.Generator,
    spread: float = 0.10,
    noise: float = 0.0005,
) -> np.ndarray:
    """Five points touched with the drill tip: the target and four around it, ``spread`` away
    along the surface in two perpendicular tangent directions, each measured with isotropic
    Gaussian ``noise`` (world, 5 x 3)."""
    target, normal = workpiece.surface_point(x, y)
    u = workpiece.pose.rotation()[:, 0]
    u = unit(u - (u @ normal) * normal)
    v = cross(normal, u)
    points = [target]
    for direction in (u, -u, v, -v):
        # Step along the tangent, then back onto the surface along its normal (a person slides
        # the tip over the part), so that the pattern is symmetric about the target.
        point = target + spread * direction
        for _ in range(5):
            local = workpiece.to_local(point)
            on_surface, n = workpiece.surface_point(local[0], local[1])
            point = point - ((point - on_surface) @ n) * n
        points.append(point)
    return np.array(points) + rng.normal(0.0, noise, (5, 3))


def drilling_axis(normal: np.ndarray, tangent: np.ndarray, phi: float, theta: float) -> np.ndarray:
    """Unit axis out of the surface at polar ``phi`` and azimuth ``theta`` [rad] in the frame
    (``tangent``, ``normal x tangent``, ``normal``)."""
    normal = unit(np.asarray(normal, dtype=float))
    tangent = unit(np.asarray(tangent, dtype=float))
    bitangent = cross(normal, tangent)
    return np.sin(phi) * (np.cos(theta) * tangent + np.sin(theta) * bitangent) + np.cos(phi) * normal


@dataclass(frozen=True)
class Target:
    """A drill target: the frame at the point and the drilling axis in it."""

    point: np.ndarray
    """d: the target on the surface [m, world]."""
    normal: np.ndarray
    """n_d: unit normal out of the surface."""
    tangent: np.ndarray
    """u_d: unit tangent, the azimuth's zero."""
    phi: float
    """Polar angle of the axis from n_d [rad]."""
    theta: float
    """Azimuth of the axis from u_d about n_d [rad]."""

    @cached_property
    def bitangent(self) -> np.ndarray:
        return cross(self.normal, self.tangent)

    @cached_property
    def axis(self) -> np.ndarray:
        """Unit drilling axis out of the surface; the bit moves along ``-axis`` to drill."""
        return drilling_axis(self.normal, self.tangent, self.phi, self.theta)

    def __post_init__(self) -> None:
        # The compiled pose kernels read them as 3-vectors: refuse anything else.
        for name in ("point", "normal", "tangent"):
            if np.shape(getattr(self, name)) != (3,):
                raise BadValueError(f"a target's {name} must be a 3-vector, got {getattr(self, name)!r}")

    @cached_property
    def _frame(self) -> np.ndarray:
        return np.stack([self.tangent, self.bitangent, self.normal], axis=1)

    def frame(self) -> np.ndarray:
        """Rotation whose columns are u_d, v_d, n_d."""
        return self._frame.copy()

    def angles_of(self, outward_axis: np.ndarray) -> tuple[float, float]:
        """(phi, theta) [rad] of an axis pointing out of the surface, in this target's frame."""
        return axis_angles(self._frame, _direction("outward_axis", outward_axis))

    def angle_errors(self, bit_axis: np.ndarray) -> tuple[float, float]:
        """(eps_phi, eps_theta) [rad] of the bit (pointing into the sheet) against the target's
        axis, the errors the AR display shows; eps_theta is wrapped to (-pi, pi] (the angle of
        exp(i (theta - theta_d)))."""
        return bit_angle_errors(self._frame, _direction("bit_axis", bit_axis), self.phi, self.theta)

    def axis_error(self, bit_axis: np.ndarray) -> float:
        """Angle between the bit and the drilling axis [rad]."""
        return bit_axis_error(_direction("bit_axis", bit_axis), self.axis)

    def point_on_axis(self, distance: float) -> np.ndarray:
        """The point ``distance`` out from the target along the axis (the pre-drill point)."""
        return self.point + distance * self.axis


def _direction(name: str, value: np.ndarray) -> np.ndarray:
    """``value`` as a float 3-vector, as the compiled kernels read it (anything else refused)."""
    array = np.asarray(value, dtype=float)
    if array.shape != (3,):
        raise BadValueError(f"{name} must be a 3-vector, got shape {array.shape}")
    return array


def make_target(
    point: np.ndarray,
    normal: np.ndarray,
    phi_deg: float,
    theta_deg: float,
    reference: np.ndarray = (0.0, 1.0, 0.0),
) -> Target:
    """A target at ``point`` with ``normal``; ``u_d`` is ``reference`` projected on the plane."""
    if not np.isfinite(phi_deg) or not 0.0 <= phi_deg < 90.0:
        raise BadValueError(f"phi must lie in [0, 90) degrees, got {phi_deg!r}")
    if not np.isfinite(theta_deg):
        raise BadValueError(f"theta must be finite, got {theta_deg!r}")
    normal = unit(np.asarray(normal, dtype=float))
    reference = np.asarray(reference, dtype=float)
    tangent = reference - (reference @ normal) * normal
    if np.linalg.norm(tangent) < 1e-6:
        raise BadValueError("reference direction is parallel to the normal; pick another")
    return Target(
        np.asarray(point, dtype=float), normal, unit(tangent), np.deg2rad(phi_deg), np.deg2rad(theta_deg)
    )


def make_targets(
    workpiece: Workpiece,
    angles: tuple[tuple[float, float], ...] = PAPER_ANGLES,
    locations: tuple[tuple[float, float], ...] | None = None,
    method: str = "mesh",
    rng: np.random.Generator | None = None,
) -> list[Target]:
    """Targets at ``locations`` (workpiece x, y) with ``angles`` (phi, theta, degrees).

    ``method`` is how the tangent plane is found: ``"exact"`` (closed form), ``"mesh"`` (from the
    workpiece's mesh, the default, as the paper did), or ``"tip"`` (five tip-sampled points, with
    ``rng`` for their noise).
    """
    check_instance("workpiece", workpiece, Workpiece)
    angles = check_angles("angles", angles)
    if locations is None:
        if len(angles) > len(DEFAULT_LOCATIONS):
            raise BadValueError(
                f"locations must be given for more than {len(DEFAULT_LOCATIONS)} angles, got {len(angles)}"
            )
        locations = DEFAULT_LOCATIONS[: len(angles)]
    locations = check_locations("locations", locations, len(angles), workpiece.shape.half_extent)
    check_choice("method", method, ("exact", "mesh", "tip"))
    check_instance("rng", rng, np.random.Generator, optional=True)
    vertices = None
    if method == "mesh":
        mesh_vertices, _ = workpiece.sheet_mesh()
        top = mesh_vertices[: mesh_vertices.shape[0] // 2]
        vertices = workpiece.to_world(top)
    rng = rng if rng is not None else np.random.default_rng(0)
    targets = []
    for (x, y), (phi, theta) in zip(locations, angles, strict=True):
        point, normal = workpiece.surface_point(x, y)
        if method == "mesh":
            point, normal = tangent_plane_from_mesh(vertices, point)
        elif method == "tip":
            samples = sample_tip_points(workpiece, x, y, rng)
            _, normal = tangent_plane_from_points(samples)
            point = samples[0]
        reference = workpiece.pose.rotation() @ np.array([0.0, 1.0, 0.0])
        targets.append(make_target(point, normal, phi, theta, reference))
    return targets
