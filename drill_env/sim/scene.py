"""Assemble the drilling cell in MuJoCo: the iiwa, the drill tool on its flange, the workpiece.

The robot (``assets/iiwa7.xml``) and the tool (``assets/drill_tool.xml``) are MJCF files of their
own; this module attaches the tool at the ``flange`` site with ``MjSpec``, adds what the code must
compute (the workpiece sheet as a mesh and a height field, the payload accelerometers the sensor
compensation reads, the servo gains), and compiles.

Collision: robot and tool geoms (contype 1) collide with the workpiece, its fixture and the floor
(conaffinity 1), not with each other; the drill bit collides with nothing, because the sheet's force
on it is applied explicitly (``drill_env.sim.contact``, ``drill_env.sim.drilling``). The sheet is drawn
from its mesh; links collide with a height field of the same surface (MuJoCo collides meshes by
their convex hull, which a saddle is not).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from drill_env.sim import sensors
from drill_env.sim.elasticity import (
    JointElasticity,
    add_rotors,
    check_integrable,
    rigid_joint_inertia,
    rotor_dofs,
    rotor_positions,
    set_spring_damping,
)
from drill_env.sim.robot import ACTUATOR_NAMES, HOME_POSTURE, JOINT_NAMES, InnerLoopConfig
from drill_env.sim.workpiece import Workpiece

ASSETS = Path(__file__).parent / "assets"
TIMESTEP = 0.001
"""Physics step = control tick: 1 ms, the iiwa's FRI rate."""

_TOOL_PREFIX = "tool_"


@dataclass(frozen=True)
class Payload:
    """Mass properties of the rigid payload below one sensor, in the sensor's frame."""

    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    """3x3, about the centre of mass."""

    def packed(self) -> np.ndarray:
        return np.concatenate([[self.mass], self.center_of_mass, self.inertia.ravel()])


def _payload(
    model: mujoco.MjModel, data: mujoco.MjData, sensor_body: str, bodies: tuple[str, ...]
) -> Payload:
    """Composite mass properties of ``bodies`` in the frame of ``sensor_body`` (any posture)."""
    frame_pos = data.body(sensor_body).xpos
    frame_rot = data.body(sensor_body).xmat.reshape(3, 3)
    masses, centres, inertias = [], [], []
    for name in bodies:
        body = data.body(name)
        rot = body.ximat.reshape(3, 3)
        mass = model.body(name).mass[0]
        masses.append(mass)
        centres.append(frame_rot.T @ (body.xipos - frame_pos))
        inertias.append(frame_rot.T @ rot @ np.diag(model.body(name).inertia) @ rot.T @ frame_rot)
    total = float(np.sum(masses))
    com = np.sum([m * c for m, c in zip(masses, centres, strict=True)], axis=0) / total
    inertia = np.zeros((3, 3))
    for m, c, i_c in zip(masses, centres, inertias, strict=True):
        r = c - com
        inertia += i_c + m * (r @ r * np.eye(3) - np.outer(r, r))
    return Payload(total, com, inertia)


def _add_workpiece(spec: mujoco.MjSpec, workpiece: Workpiece) -> None:
    shape = workpiece.shape
    half_x, half_y = shape.half_extent
    pose = workpiece.pose
    quat = np.array([np.cos(pose.yaw / 2), 0.0, 0.0, np.sin(pose.yaw / 2)])
    body = spec.worldbody.add_body(name="workpiece", pos=list(pose.position), quat=list(quat))
    body.add_site(name="workpiece_frame", size=[0.01, 0, 0], group=4)

    vertices, faces = workpiece.sheet_mesh()
    mesh = spec.add_mesh(name="workpiece_sheet")
    mesh.uservert = vertices.ravel().tolist()
    mesh.userface = faces.ravel().tolist()
    mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
    body.add_geom(
        name="workpiece_sheet",
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname="workpiece_sheet",
        contype=0,
        conaffinity=0,
        group=1,
        rgba=[0.78, 0.8, 0.84, 1.0],
        mass=0.0,
    )

    _x, _y, z = workpiece.grid(81, 61)
    z_min, z_max = float(z.min()) - shape.thickness, float(z.max())
    elevation = max(z_max - z_min, 1e-3)
    base = 0.01
    field = spec.add_hfield(
        name="workpiece_surface", nrow=z.shape[1], ncol=z.shape[0], size=[half_x, half_y, elevation, base]
    )
    # MuJoCo height fields are row-major with rows along y and columns along x.
    field.userdata = ((z.T - z_min) / elevation).ravel().tolist()
    body.add_geom(
        name="workpiece_collision",
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname="workpiece_surface",
        pos=[0.0, 0.0, z_min],
        contype=0,
        conaffinity=1,
        group=3,
        rgba=[0.5, 0.5, 0.5, 0.3],
    )
    # The fixture: two rails under the sheet's edges and a base plate down to the floor.
    plate_top = pose.position[2] + z_min - base
    spec.worldbody.add_geom(
        name="fixture_base",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        contype=0,
        conaffinity=1,
        pos=[pose.position[0], pose.position[1], plate_top / 2],
        size=[half_x * 0.9, half_y * 0.9, plate_top / 2],
        rgba=[0.35, 0.37, 0.4, 1.0],
        group=1,
    )


def build_spec(workpiece: Workpiece, elasticity: JointElasticity | None = None) -> mujoco.MjSpec:
    """The whole cell as an (uncompiled) ``MjSpec``; with elastic joints if ``elasticity``."""
    spec = mujoco.MjSpec.from_file(str(ASSETS / "iiwa7.xml"))
    spec.modelname = "drilling_cell"
    tool = mujoco.MjSpec.from_file(str(ASSETS / "drill_tool.xml"))
    # Attached under a prefix (MuJoCo asks for one), then renamed: the tool's names (drill_tip,
    # handle, interaction_force, ...) are the cell's names.
    spec.attach(tool, site=spec.site("flange"), prefix=_TOOL_PREFIX)
    for element in (*spec.bodies, *spec.sites, *spec.geoms, *spec.sensors):
        element.name = element.name.removeprefix(_TOOL_PREFIX)
    for sensor in spec.sensors:
        sensor.objname = sensor.objname.removeprefix(_TOOL_PREFIX)
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    for body in spec.bodies:
        if body.name != "world":
            body.gravcomp = 1.0
    for name in JOINT_NAMES:
        spec.joint(name).actgravcomp = True

    spec.worldbody.add_light(pos=[0.5, -0.5, 2.5], dir=[0, 0.3, -1], diffuse=[0.7, 0.7, 0.7])
    spec.worldbody.add_light(pos=[-1.0, 1.0, 2.0], dir=[0.5, -0.5, -1], diffuse=[0.3, 0.3, 0.3])
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[2, 2, 0.05],
        contype=0,
        conaffinity=1,
        rgba=[0.55, 0.57, 0.6, 1.0],
        group=0,
    )
    _add_workpiece(spec, workpiece)

    # Payload accelerometers for the sensors' inertia compensation (sites placed after compile).
    drill = spec.body("drill")
    drill.add_site(name="interaction_payload_com", size=[0.004, 0, 0], group=4)
    spec.body("handle_body").add_site(name="human_payload_com", size=[0.004, 0, 0], group=4)
    for name, sensor_type, site in (
        ("interaction_payload_linacc", mujoco.mjtSensor.mjSENS_FRAMELINACC, "interaction_payload_com"),
        ("human_payload_linacc", mujoco.mjtSensor.mjSENS_FRAMELINACC, "human_payload_com"),
        ("tool_angvel", mujoco.mjtSensor.mjSENS_FRAMEANGVEL, "interaction_ft"),
        ("tool_angacc", mujoco.mjtSensor.mjSENS_FRAMEANGACC, "interaction_ft"),
    ):
        spec.add_sensor(name=name, type=sensor_type, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site)
    # Every contact is a collision of robot or tool with the environment (see the collision
    # rule above), so one sensor counting all contacts is the safety stop's collision test.
    contacts = spec.add_sensor(name="robot_contacts", type=mujoco.mjtSensor.mjSENS_CONTACT)
    contacts.intprm[:3] = [1, 0, 1]  # data "found"; no reduction; one slot
    if elasticity is not None:
        add_rotors(spec, elasticity)
    key = spec.add_key(name="home")
    key.qpos = (HOME_POSTURE.tolist() * 2) if elasticity is not None else HOME_POSTURE.tolist()
    key.ctrl = HOME_POSTURE.tolist()
    return spec


@dataclass
class Scene:
    """A compiled cell and what the controller needs to know about it."""

    model: mujoco.MjModel
    payloads: dict[str, Payload]
    joint_inertia: np.ndarray
    """Diagonal of the joint-space inertia at the home posture (incl. rotor inertia) [kg m^2]."""
    rotor_positions: np.ndarray
    """The rotors' ``qpos`` addresses, A1 to A7; empty for rigid joints."""


def _check_sensor_layout(model: mujoco.MjModel) -> None:
    """The compiled tick reads the sensors at fixed offsets (``drill_env.sim.sensors``)."""
    expected = {
        "interaction_force": sensors.SENSOR_INTERACTION,
        "interaction_torque": sensors.SENSOR_INTERACTION + 3,
        "human_force": sensors.SENSOR_HUMAN,
        "human_torque": sensors.SENSOR_HUMAN + 3,
        "interaction_payload_linacc": sensors.SENSOR_INTERACTION_ACC,
        "human_payload_linacc": sensors.SENSOR_HUMAN_ACC,
        "tool_angvel": sensors.SENSOR_TOOL_ANGVEL,
        "tool_angacc": sensors.SENSOR_TOOL_ANGACC,
        "robot_contacts": sensors.SENSOR_CONTACTS,
    }
    for name, address in expected.items():
        if model.sensor(name).adr[0] != address:
            raise RuntimeError(f"sensor {name} is at {model.sensor(name).adr[0]}, the tick expects {address}")


def build_scene(
    workpiece: Workpiece, inner_loop: InnerLoopConfig, elasticity: JointElasticity | None = None
) -> Scene:
    """Compile the cell, place the payload accelerometers, set the joint servo gains (and the
    damping of the joints' springs if ``elasticity``). The servo gains are the rigid arm's, for
    the links' and rotors' inertia together, so that a very stiff joint is today's rigid one."""
    spec = build_spec(workpiece, elasticity)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    payloads = {
        "interaction": _payload(model, data, "drill", ("drill", "human_ft_body", "handle_body")),
        "human": _payload(model, data, "handle_body", ("handle_body",)),
    }
    spec.site("interaction_payload_com").pos = payloads["interaction"].center_of_mass.tolist()
    spec.site("human_payload_com").pos = payloads["human"].center_of_mass.tolist()
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)

    rigid_inertia = rigid_joint_inertia(model, data)
    joint_inertia = np.diag(rigid_inertia).copy()
    if elasticity is not None:
        check_integrable(model, data, elasticity)
        set_spring_damping(model, joint_inertia - model.dof_armature[rotor_dofs(model)], elasticity)
    stiffness, damping = inner_loop.servo_gains(joint_inertia)
    for j, name in enumerate(ACTUATOR_NAMES):
        actuator = model.actuator(name)
        actuator.gainprm[0] = stiffness[j]
        actuator.biasprm[1] = -stiffness[j]
        actuator.biasprm[2] = -damping[j]
    _check_sensor_layout(model)
    return Scene(
        model=model, payloads=payloads, joint_inertia=joint_inertia, rotor_positions=rotor_positions(model)
    )
