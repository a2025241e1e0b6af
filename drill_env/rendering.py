"""Pictures of the cell: MuJoCo's offscreen renderer plus the task's markers.

Drawn on top of the scene: the current target's frame (u_d red, v_d green, n_d blue), its drilling
axis (a long yellow line out of the surface), and the interaction force on the tool (an orange
arrow at the tip, 5 mm per newton). Offscreen without a display, set ``MUJOCO_GL=egl``.
:class:`TaskRenderer` is what the environment's ``render()`` draws with.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import mujoco
import numpy as np

from drill_env.errors import BadValueError
from drill_env.human import HELD_OUT_SEED_START, sample_operator
from drill_env.session import DrillingTask

FORCE_SCALE = 0.005
"""Arrow length per newton of interaction force [m/N]."""


def default_camera() -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    camera.lookat[:] = (0.52, 0.0, 0.28)
    camera.distance = 1.1
    camera.azimuth = 140.0
    camera.elevation = -22.0
    return camera


def _add_connector(
    scene: mujoco.MjvScene,
    start: np.ndarray,
    end: np.ndarray,
    width: float,
    rgba: tuple[float, float, float, float],
    kind: int = mujoco.mjtGeom.mjGEOM_ARROW,
) -> None:
    if scene.ngeom >= scene.maxgeom or np.linalg.norm(end - start) < 1e-6:
        return
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        geom, kind, np.zeros(3), np.zeros(3), np.eye(3).ravel(), np.array(rgba, dtype=np.float32)
    )
    mujoco.mjv_connector(geom, kind, width, np.asarray(start, dtype=float), np.asarray(end, dtype=float))
    scene.ngeom += 1


def render_frame(
    renderer: mujoco.Renderer, task: DrillingTask, camera: mujoco.MjvCamera | None = None
) -> np.ndarray:
    """An RGB frame (height x width x 3, uint8) of the task as it is now."""
    cell = task.cell
    renderer.update_scene(cell.data, camera=camera or default_camera())
    scene = renderer.scene
    target = task.current_target
    for vector, colour in (
        (target.tangent, (0.9, 0.1, 0.1, 1)),
        (target.bitangent, (0.1, 0.8, 0.1, 1)),
        (target.normal, (0.1, 0.2, 0.9, 1)),
    ):
        _add_connector(scene, target.point, target.point + 0.04 * vector, 0.003, colour)
    _add_connector(
        scene,
        target.point,
        target.point + 0.15 * target.axis,
        0.0015,
        (1.0, 0.85, 0.0, 0.8),
        mujoco.mjtGeom.mjGEOM_LINE,
    )
    tip = cell.tip_position
    force = cell.interaction_wrench[:3]
    _add_connector(scene, tip, tip + FORCE_SCALE * force, 0.004, (1.0, 0.5, 0.0, 1))
    return renderer.render().copy()


def check_display(render_mode: str | None) -> None:
    """Refuse ``"human"`` rendering without a display when it is asked for, not at the first frame."""
    if render_mode == "human" and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise RuntimeError(
            "render_mode='human' opens MuJoCo's viewer and needs a display (DISPLAY is "
            "not set); use render_mode='rgb_array' offscreen"
        )


def check_frame_size(render_mode: str | None, model: mujoco.MjModel, width: int, height: int) -> None:
    """Offscreen frames cannot be larger than the scene's offscreen buffer."""
    if render_mode != "rgb_array":
        return
    offscreen = model.vis.global_
    for name, value, most in (("width", width, offscreen.offwidth), ("height", height, offscreen.offheight)):
        if value > most:
            raise BadValueError(f"{name} must be at most {most} (the scene's offscreen buffer), got {value}")


class TaskRenderer:
    """Draws a task for an environment's ``render()``: ``"rgb_array"`` frames by MuJoCo's offscreen
    renderer, ``"human"`` in MuJoCo's passive viewer window. Either is made at the first frame, so
    that an environment that is never rendered needs no OpenGL context, and kept until closed."""

    def __init__(self, task: DrillingTask, mode: str, width: int, height: int) -> None:
        self.task = task
        self.mode = mode
        self.width, self.height = width, height
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None

    def render(self) -> np.ndarray | None:
        if self.mode == "human":
            self._show()
            return None
        if self._renderer is None:
            try:
                self._renderer = mujoco.Renderer(self.task.cell.model, self.height, self.width)
            except mujoco.FatalError as error:
                raise RuntimeError(
                    "no OpenGL context for offscreen rendering: set MUJOCO_GL=egl before MuJoCo is "
                    f"imported (drill_env does so itself when imported first): {error}"
                ) from error
        return render_frame(self._renderer, self.task)

    def _show(self) -> None:
        if self._viewer is None:
            # The viewer window (GLFW) only for render_mode="human": offscreen never loads it.
            import mujoco.viewer

            cell = self.task.cell
            try:
                self._viewer = mujoco.viewer.launch_passive(cell.model, cell.data)
            except Exception as error:
                raise RuntimeError(
                    "render_mode='human' needs a display; use render_mode='rgb_array' "
                    f"(with MUJOCO_GL=egl offscreen): {error}"
                ) from error
        self._viewer.sync()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


def write_video(frames: list[np.ndarray], path: str | Path, fps: float = 30.0) -> Path:
    """Write frames to an mp4 (H.264, through imageio's bundled ffmpeg)."""
    import imageio.v2 as imageio  # the video writer, loaded only when a video is written

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not frames:
        raise BadValueError("no frames to write")
    with imageio.get_writer(path, fps=fps, codec="libx264", macro_block_size=8) as writer:
        for frame in frames:
            writer.append_data(frame)
    return path


def record_episode(
    env, policy, path: str | Path, seed: int = 0, fps: float = 30.0, max_seconds: float | None = None
) -> Path:
    """Run ``policy`` (anything with SB3's ``predict``) in ``env`` (render_mode="rgb_array") for
    one episode, or ``max_seconds`` of it, and write it to an mp4 at ``fps`` frames per
    simulated second."""
    base = env.unwrapped
    if base.render_mode != "rgb_array":
        raise BadValueError("record_episode needs an env made with render_mode='rgb_array'")
    observation, _ = env.reset(seed=seed)
    frames, next_frame, done = [env.render()], 1.0 / fps, False
    while not done:
        action, _ = policy.predict(observation, deterministic=True)
        observation, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated or (max_seconds is not None and info["time"] >= max_seconds)
        if info["time"] >= next_frame:
            frames.append(env.render())
            next_frame += 1.0 / fps
    return write_video(frames, path, fps)


def record_task(
    task: DrillingTask,
    path: str | Path,
    seconds: float,
    fps: float = 15.0,
    width: int = 480,
    height: int = 360,
) -> Path:
    """Run a ``DrillingTask`` (its own guidance and the paper's schedule, no agent) for
    ``seconds`` or to its end, and write it to an mp4."""
    renderer = mujoco.Renderer(task.cell.model, height, width)
    frames = [render_frame(renderer, task)]
    ticks_per_frame = max(round(1.0 / (fps * task.cell.dt)), 1)
    while task.cell.time < seconds and not task.done:
        task.advance(ticks_per_frame)
        frames.append(render_frame(renderer, task))
    renderer.close()
    return write_video(frames, path, fps)


def main(argv: list[str] | None = None) -> None:
    """``python -m drill_env.rendering``: a video of a simulated operator drilling."""
    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("--out", type=Path, default=Path("results/videos/first_hole_WH.mp4"))
    parser.add_argument("--seconds", type=float, default=22.0, help="simulated time to record")
    parser.add_argument("--operator", type=int, default=HELD_OUT_SEED_START + 1, help="population seed")
    parser.add_argument("--without-guidance", action="store_true", help="WOH instead of WH")
    parser.add_argument("--fps", type=float, default=15.0)
    args = parser.parse_args(argv)
    task = DrillingTask(operator=sample_operator(args.operator), guidance=not args.without_guidance, seed=0)
    path = record_task(task, args.out, args.seconds, args.fps)
    (path.parent / (path.stem + ".command.txt")).write_text(
        "python -m drill_env.rendering " + " ".join(sys.argv[1:] if argv is None else argv) + "\n"
    )
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
