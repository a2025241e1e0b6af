"""Contact of the drill tip with the workpiece sheet, applied as an explicit force.

MuJoCo's soft contacts are mass-normalised and would make the sheet's stiffness depend on the
solver; the local stiffness of a 2 mm aluminium sheet on its fixture is a physical parameter of the
stability problem (PARAMETERS.md 4.3: k_e ~ 1e5 N/m), so the tip force is computed here from the
tip's penetration below the surface, as a unilateral spring-damper along the surface normal with
Coulomb friction against sliding, and applied at the tip. The sheet's own mode is not simulated:
``damping`` stands for its losses (a damping ratio of ~0.07 against a few kilograms of tool
inertia, inside the 0.02-0.1 of PARAMETERS.md 4.3).

Drilling, the sheet giving way under a spinning bit, is ``drill_env.sim.drilling``, which falls back
on this contact wherever no hole holds the bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_env.checks import require
from drill_env.sim.compiled import tick_kernel
from drill_env.sim.layout import Layout
from drill_env.sim.scratch import empty_3
from drill_env.sim.workpiece import (
    CYLINDER_KIND,
    SURFACE_HALF_X,
    SURFACE_HALF_Y,
    SURFACE_KIND,
    SURFACE_ORIGIN,
    SURFACE_RADIUS_X,
    SURFACE_RADIUS_Y,
    SURFACE_ROTATION,
)

PARAMETERS = Layout("contact parameters", "stiffness", "damping", "max_depth", "friction", "friction_speed")
"""``ContactConfig.kernel_parameters``, what the contact and drilling kernels read."""
STIFFNESS = PARAMETERS.index("stiffness")
DAMPING = PARAMETERS.index("damping")
MAX_DEPTH = PARAMETERS.index("max_depth")
FRICTION = PARAMETERS.index("friction")
FRICTION_SPEED = PARAMETERS.index("friction_speed")


@dataclass(frozen=True)
class ContactConfig:
    stiffness: float = 1.0e5
    """Local stiffness k_e of the sheet on its fixture [N/m] (PARAMETERS.md 4.3, 7.3)."""
    damping: float = 100.0
    """Contact damping b_e [N s/m] ([U], see the module docstring)."""
    max_depth: float = 0.02
    """Penetration beyond which the tip is taken to be past the sheet, not pressing it [m]."""
    friction: float = 0.3
    """Coulomb friction of the tip on the sheet ([U]: dry steel on aluminium 0.3-0.6)."""
    friction_speed: float = 0.01
    """Sliding speed below which friction is viscous (its regularisation) [m/s]. Much below
    1 cm/s the friction acts as a stiff damper in the admittance loop (at 1 mm/s it is ~6000 N s/m
    under a 20 N push) and lowers the stiff-contact stability margin by itself."""

    def __post_init__(self) -> None:
        require(self, ("stiffness", "damping", "max_depth", "friction", "friction_speed"), what="contact")

    def kernel_parameters(self) -> np.ndarray:
        packed = np.empty(PARAMETERS.size)
        packed[STIFFNESS] = self.stiffness
        packed[DAMPING] = self.damping
        packed[MAX_DEPTH] = self.max_depth
        packed[FRICTION] = self.friction
        packed[FRICTION_SPEED] = max(self.friction_speed, 1e-6)
        return packed


@tick_kernel
def surface_distance(surface: np.ndarray, point: np.ndarray, normal_out: np.ndarray) -> float:
    """Signed distance of ``point`` (world) above the top surface; world normal in ``normal_out``.

    ``surface`` is ``Workpiece.kernel_parameters()``: kind, two radii, half extents, thickness,
    then the rotation (row-major) and position of the workpiece frame. Returns ``inf`` off the
    footprint. For the saddle the distance is the first-order one, ``(z - h) / |grad|``, exact on
    the surface and good to well below a millimetre within the few millimetres that matter here.
    """
    rotation = surface[SURFACE_ROTATION]
    origin = surface[SURFACE_ORIGIN]
    d0 = point[0] - origin[0]
    d1 = point[1] - origin[1]
    d2 = point[2] - origin[2]
    x = rotation[0] * d0 + rotation[3] * d1 + rotation[6] * d2
    y = rotation[1] * d0 + rotation[4] * d1 + rotation[7] * d2
    z = rotation[2] * d0 + rotation[5] * d1 + rotation[8] * d2
    if abs(x) > surface[SURFACE_HALF_X] or abs(y) > surface[SURFACE_HALF_Y]:
        return np.inf
    if surface[SURFACE_KIND] == CYLINDER_KIND:
        radius = surface[SURFACE_RADIUS_X]
        zc = z + radius
        rho = np.sqrt(x * x + zc * zc)
        nx, ny, nz = x / rho, 0.0, zc / rho
        distance = rho - radius
    else:
        gx = -x / surface[SURFACE_RADIUS_X]
        gy = y / surface[SURFACE_RADIUS_Y]
        norm = np.sqrt(1.0 + gx * gx + gy * gy)
        nx, ny, nz = gx / norm, gy / norm, 1.0 / norm
        height = x * x / (2.0 * surface[SURFACE_RADIUS_X]) - y * y / (2.0 * surface[SURFACE_RADIUS_Y])
        distance = (z - height) / norm
    normal_out[0] = rotation[0] * nx + rotation[1] * ny + rotation[2] * nz
    normal_out[1] = rotation[3] * nx + rotation[4] * ny + rotation[5] * nz
    normal_out[2] = rotation[6] * nx + rotation[7] * ny + rotation[8] * nz
    return distance


@tick_kernel
def tip_contact_force(
    surface: np.ndarray,
    contact: np.ndarray,
    tip_position: np.ndarray,
    tip_velocity: np.ndarray,
    force_out: np.ndarray,
) -> float:
    """Force of the sheet on the tip (world, into ``force_out``); returns the penetration [m]."""
    normal = empty_3()
    distance = surface_distance(surface, tip_position, normal)
    force_out[:] = 0.0
    if not (distance < 0.0 and distance > -contact[MAX_DEPTH]):
        return 0.0
    depth = -distance
    depth_rate = -(normal[0] * tip_velocity[0] + normal[1] * tip_velocity[1] + normal[2] * tip_velocity[2])
    magnitude = contact[STIFFNESS] * depth + contact[DAMPING] * depth_rate
    if magnitude > 0.0:
        # Normal force, and friction against sliding (Coulomb, viscous below friction_speed).
        normal_speed = -depth_rate
        slide = empty_3()
        for i in range(3):
            slide[i] = tip_velocity[i] - normal_speed * normal[i]
        speed = np.sqrt(slide[0] ** 2 + slide[1] ** 2 + slide[2] ** 2)
        friction = contact[FRICTION] * magnitude / max(speed, contact[FRICTION_SPEED])
        for i in range(3):
            force_out[i] = magnitude * normal[i] - friction * slide[i]
    return depth
