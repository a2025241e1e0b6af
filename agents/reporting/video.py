"""A short video of one hole per policy: what the operator's AR display shows, beside the damping.

The paper's AR interface (its Fig. 5, section II-G) shows the operator a white semi-transparent
arrow on the drilling axis with its tip at the target and, with haptic guidance (WH), a red 5 cm
hemisphere at the target that the drill tip must touch for the robot to take over; during the
robot's alignment the message "Please do not touch the robot". Without guidance (WOH) there is no
hemisphere (it would hide the target), but horizontal bars of the polar and azimuth errors and two
guiding arrows that show which way to turn the drill. The frames here draw exactly these, from the
task's own display (``drill_env.task.guidance.Display``), on MuJoCo's offscreen picture of the cell,
and beside it the damping the policy applied, up to the frame's moment, so that one sees what the
schedule does as the operator works.

Kept cheap on purpose (the main job has minutes, not hours): 320 x 240 frames without shadows or
reflections (a fifth of the cost of the env's own frames on a software renderer), a frame every
quarter of a simulated second played at twice the speed, from the episode's start to the first
hole's retraction or ``max_seconds``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.evaluation.episodes import make_env
from agents.evaluation.jobs import CONDITIONS, PolicySource, policy_of, read_document, write_document
from drill_env.rendering import write_video

FRAME_WIDTH, FRAME_HEIGHT = 320, 240
PLOT_WIDTH = 304
"""Width of the damping plot beside the frame [px]; frame and plot widths are multiples of 8, as
the H.264 encoder wants."""
FRAME_INTERVAL = 0.25
"""Simulated seconds between frames."""
PLAYBACK_SPEED = 2.0
"""Video seconds are this many simulated seconds."""
WHITE_ARROW = (1.0, 1.0, 1.0, 0.6)
HEMISPHERE = (0.9, 0.05, 0.05, 0.3)
BIT_AXIS = (0.3, 0.8, 1.0, 0.9)
PHI_COLOUR = (1.0, 0.2, 0.8, 1.0)
THETA_COLOUR = (0.1, 0.9, 0.9, 1.0)
ERROR_BAR_RANGE = 30.0
"""Angle error [deg] at the ends of the AR error bars."""


@dataclass(frozen=True)
class HoleVideo:
    """The video job of one policy in one guidance condition (``agents.evaluation.jobs.Job``)."""

    source: PolicySource
    guidance: str
    operator: int
    seed: int
    out: Path
    max_seconds: float = 40.0

    @property
    def name(self) -> str:
        return f"{self.source.label} {self.guidance} video"

    def path(self, folder: Path) -> Path:
        return folder / "videos" / f"{self.source.label}_{self.guidance}.json"

    def video_path(self, folder: Path) -> Path:
        return folder / "videos" / f"{self.source.label}_{self.guidance}.mp4"

    def done(self, folder: Path) -> bool:
        document = read_document(self.path(folder))
        return (
            document is not None
            and document.get("fingerprint") == self.source.fingerprint
            and document.get("error") is None
            and self.video_path(folder).is_file()
        )

    def run(self) -> dict:
        import traceback

        started, cpu = time.perf_counter(), time.process_time()
        document: dict = {
            "policy": self.source.label,
            "fingerprint": self.source.fingerprint,
            "guidance": self.guidance,
            "operator": self.operator,
            "seed": self.seed,
            "error": None,
        }
        try:
            env_kwargs = {**self.source.env_kwargs, "guidance": CONDITIONS[self.guidance]}
            path = self.video_path(self.out)
            document.update(
                record_hole(
                    policy_of(self.source), env_kwargs, self.operator, self.seed, path, self.max_seconds
                )
            )
        except Exception as error:  # a failed video must not stop the evaluation
            document["error"] = f"{type(error).__name__}: {error}"
            document["traceback"] = traceback.format_exc()
        document["wall_seconds"] = time.perf_counter() - started
        document["cpu_seconds"] = time.process_time() - cpu
        return document

    def store(self, folder: Path, document: dict) -> None:
        write_document(self.path(folder), document)


@dataclass
class _Moment:
    """What a frame shows besides the scene: the display's state at that time."""

    time: float
    phase: str
    target_index: int
    hands_off: bool
    angle_errors: tuple[float, float] | None


def record_hole(
    policy, env_kwargs: dict, operator: int, seed: int, path: Path, max_seconds: float = 40.0
) -> dict:
    """Run ``policy`` for one hole (to its retraction, the episode's end or ``max_seconds``) and
    write the video to ``path``; what was recorded (frames, simulated seconds)."""
    import mujoco

    env = make_env({**env_kwargs, "operator": operator})
    observation, info = env.reset(seed=seed)
    renderer = mujoco.Renderer(env.cell.model, FRAME_HEIGHT, FRAME_WIDTH)
    frames, moments, damping = [], [], [(info["time"], *info["damping"])]
    state, start, next_frame = None, np.ones((1,), dtype=bool), info["time"]
    try:
        while True:
            if info["time"] >= next_frame - 1e-9:
                frames.append(_scene_frame(renderer, env.task))
                moments.append(_moment(env.task, info["time"]))
                next_frame += FRAME_INTERVAL
            action, state = policy.predict(observation, state, episode_start=start, deterministic=True)
            start = np.zeros((1,), dtype=bool)
            observation, _, terminated, truncated, info = env.step(action)
            damping.append((info["time"], *info["damping"]))
            if terminated or truncated or info["target_index"] >= 1 or info["time"] >= max_seconds:
                frames.append(_scene_frame(renderer, env.task))
                moments.append(_moment(env.task, info["time"]))
                break
    finally:
        renderer.close()
    history = np.array(damping, dtype=float)
    guided = bool(env_kwargs.get("guidance", True))
    panel = DampingPanel(history, FRAME_HEIGHT, PLOT_WIDTH)
    composed = [
        np.concatenate([_draw_display(frame, moment, guided), panel.at(moment.time)], axis=1)
        for frame, moment in zip(frames, moments, strict=True)
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.stem + ".tmp.mp4")
    write_video(composed, temporary, fps=PLAYBACK_SPEED / FRAME_INTERVAL)
    temporary.replace(path)
    return {"frames": len(composed), "simulated_seconds": float(history[-1, 0] - history[0, 0])}


def _moment(task, now: float) -> _Moment:
    display = task.display
    return _Moment(
        time=now,
        phase=task.phase.name.lower(),
        target_index=task.target_index,
        hands_off=bool(display is not None and display.hands_off),
        angle_errors=None if display is None or display.angle_errors is None else tuple(display.angle_errors),
    )


def _camera(task):
    """Looking at the current target from the operator's side, near enough to see the bit."""
    import mujoco

    camera = mujoco.MjvCamera()
    camera.lookat[:] = task.current_target.point + np.array([0.0, 0.0, 0.09])
    camera.distance = 0.85
    camera.azimuth = 150.0
    camera.elevation = -28.0
    return camera


def _add(
    scene, kind: int, rgba: tuple, start=None, end=None, width: float = 0.0, centre=None, size=None
) -> None:
    """Add a marker geom to the scene: a connector (arrow, line) from ``start`` to ``end``, or a
    geom of ``size`` at ``centre``."""
    import mujoco

    if scene.ngeom >= scene.maxgeom:
        return
    geom = scene.geoms[scene.ngeom]
    position = np.zeros(3) if centre is None else np.asarray(centre, dtype=float)
    extent = np.zeros(3) if size is None else np.asarray(size, dtype=float)
    mujoco.mjv_initGeom(geom, kind, extent, position, np.eye(3).ravel(), np.array(rgba, dtype=np.float32))
    if start is not None:
        if np.linalg.norm(np.asarray(end) - np.asarray(start)) < 1e-6:
            return
        mujoco.mjv_connector(geom, kind, width, np.asarray(start, dtype=float), np.asarray(end, dtype=float))
    scene.ngeom += 1


def _scene_frame(renderer, task) -> np.ndarray:
    """The cell with the AR display's 3-D elements (the module docstring lists them)."""
    import mujoco

    renderer.update_scene(task.cell.data, camera=_camera(task))
    scene = renderer.scene
    for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
        scene.flags[flag] = 0
    arrow, line, sphere = (
        mujoco.mjtGeom.mjGEOM_ARROW,
        mujoco.mjtGeom.mjGEOM_LINE,
        mujoco.mjtGeom.mjGEOM_SPHERE,
    )
    target = task.current_target
    cell = task.cell
    display = task.display
    tip, bit = cell.tip_position, cell.tip_axis
    if display is not None and display.target is not None:
        _add(
            scene,
            arrow,
            WHITE_ARROW,
            target.point + 0.14 * target.axis,
            target.point + 0.004 * target.axis,
            0.006,
        )
        if display.haptic_guidance and task.phase.name in ("FREE", "NEAR"):
            lock = task.config.lock_radius
            _add(scene, sphere, HEMISPHERE, centre=target.point, size=(lock, lock, lock))
        _add(scene, line, BIT_AXIS, tip, tip + 0.06 * bit, 0.002)
        if display.angle_errors is not None and task.phase.name in ("FREE", "NEAR"):
            for direction, colour in zip(
                _guiding_directions(target, bit, display.angle_errors),
                (PHI_COLOUR, THETA_COLOUR),
                strict=True,
            ):
                base = tip - 0.03 * bit
                _add(scene, arrow, colour, base, base + direction, 0.005)
    return renderer.render().copy()


def _guiding_directions(target, bit_axis: np.ndarray, errors: tuple[float, float]) -> list[np.ndarray]:
    """The two guiding arrows without guidance, drawn on the bit: which way to move the drill's
    back (its handle) to turn the bit toward the target's polar angle, and toward its azimuth;
    their length grows with the error (1.5 to 5 cm), none under 1 degree."""
    outward = -np.asarray(bit_axis, dtype=float)
    phi, theta = target.angles_of(outward)
    u, v, n = target.tangent, target.bitangent, target.normal
    radial = np.cos(theta) * u + np.sin(theta) * v
    along_phi = np.cos(phi) * radial - np.sin(phi) * n
    along_theta = -np.sin(theta) * u + np.cos(theta) * v
    arrows = []
    for error, direction in zip(errors, (along_phi, along_theta), strict=True):
        degrees = abs(np.rad2deg(error))
        length = 0.0 if degrees < 1.0 else 0.015 + 0.035 * min(degrees / ERROR_BAR_RANGE, 1.0)
        arrows.append(-np.sign(error) * length * direction)
    return arrows


def _draw_display(frame: np.ndarray, moment: _Moment, guided: bool) -> np.ndarray:
    """The display's 2-D part on the frame: condition, phase and target, the hands-off message,
    and without guidance the polar and azimuth error bars."""
    from PIL import Image, ImageDraw, ImageFont

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default(size=12)
    condition = "WH" if guided else "WOH"
    target = min(moment.target_index + 1, 3)
    draw.text(
        (6, 4),
        f"{condition}  target {target}  {moment.phase}  t={moment.time:4.1f} s",
        fill="white",
        font=font,
    )
    if moment.hands_off:
        draw.rectangle((40, 100, 280, 124), fill=(0, 0, 0))
        draw.text((52, 105), "Please do not touch the robot", fill=(255, 220, 0), font=font)
    if moment.angle_errors is not None and moment.phase in ("free", "near"):
        for row, (name, error, colour) in enumerate(
            zip(("phi", "theta"), moment.angle_errors, (PHI_COLOUR, THETA_COLOUR), strict=True)
        ):
            degrees = float(np.rad2deg(error))
            top = FRAME_HEIGHT - 44 + 20 * row
            left, right, middle = 70, FRAME_WIDTH - 60, (70 + FRAME_WIDTH - 60) // 2
            draw.rectangle((left, top, right, top + 12), outline="white")
            reach = int(np.clip(degrees / ERROR_BAR_RANGE, -1.0, 1.0) * (right - left) / 2)
            fill = tuple(int(255 * c) for c in colour[:3])
            draw.rectangle(
                (min(middle, middle + reach), top + 1, max(middle, middle + reach), top + 11), fill=fill
            )
            draw.line((middle, top - 2, middle, top + 14), fill="white")
            draw.text((6, top - 1), f"eps_{name}", fill="white", font=font)
            draw.text((right + 6, top - 1), f"{degrees:+5.1f}", fill="white", font=font)
    return np.asarray(image)


class DampingPanel:
    """The damping of the recorded hole, drawn once; ``at(t)`` greys out what is still to come
    and marks the moment, so that a frame costs an array copy and not a plot."""

    def __init__(self, history: np.ndarray, height: int, width: int) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        figure = plt.figure(figsize=(width / 100, height / 100), dpi=100)
        axis = figure.add_axes((0.2, 0.17, 0.6, 0.72))
        time_axis, translational, rotational = history[:, 0], history[:, 1], history[:, 2]
        axis.plot(time_axis, translational, color="tab:blue", lw=1.2)
        axis.set_ylabel("b trans. [N s/m]", fontsize=7, color="tab:blue")
        axis.set_xlabel("time [s]", fontsize=7)
        axis.set_ylim(0.0, max(1100.0, 1.05 * float(translational.max())))
        twin = axis.twinx()
        twin.plot(time_axis, rotational, color="tab:orange", lw=1.0)
        twin.set_ylabel("b rot. [N m s/rad]", fontsize=7, color="tab:orange")
        twin.set_ylim(0.0, max(22.0, 1.05 * float(rotational.max())))
        for ax in (axis, twin):
            ax.tick_params(labelsize=6)
            ax.set_xlim(time_axis[0], max(time_axis[-1], time_axis[0] + 1.0))
        axis.set_title("admittance damping", fontsize=8)
        figure.canvas.draw()
        self.image = np.asarray(figure.canvas.buffer_rgba())[:, :, :3].copy()
        box = axis.get_window_extent()
        self.left, self.right = int(box.x0), int(box.x1)
        self.top, self.bottom = height - int(box.y1), height - int(box.y0)
        self.start, self.end = axis.get_xlim()
        plt.close(figure)

    def at(self, moment: float) -> np.ndarray:
        image = self.image.copy()
        fraction = (moment - self.start) / (self.end - self.start)
        column = round(float(self.left + np.clip(fraction, 0.0, 1.0) * (self.right - self.left)))
        future = image[self.top : self.bottom, column + 1 : self.right]
        future[:] = (0.25 * future + 0.75 * 255).astype(np.uint8)
        image[self.top : self.bottom, max(column - 1, 0) : column + 1] = (200, 0, 0)
        return image
