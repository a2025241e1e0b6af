"""Pictures of the cell: MuJoCo's offscreen renderer plus the task's markers.

Drawn on top of the scene: the current target's frame (u_d red, v_d green, n_d blue), its drilling
axis (a long yellow line out of the surface), and the interaction force on the tool (an orange
arrow at the tip, 5 mm per newton). Offscreen without a display, set ``MUJOCO_GL=egl``.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

FORCE_SCALE = 0.005
"""Arrow length per newton of interaction force [m/N]."""


def default_camera() -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    camera.lookat[:] = (0.5, 0.0, 0.3)
    camera.distance = 1.5
    camera.azimuth = 135.0
    camera.elevation = -25.0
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


def render_frame(renderer: mujoco.Renderer, task, camera: mujoco.MjvCamera | None = None) -> np.ndarray:
    """An RGB frame (height x width x 3, uint8) of the task as it is now."""
    cell = task.cell
    renderer.update_scene(cell.data, camera=camera or default_camera())
    scene = renderer.scene
    index = min(task.guidance.target_index, len(task.targets) - 1)
    target = task.targets[index]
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


def write_video(frames: list[np.ndarray], path: str | Path, fps: float = 30.0) -> Path:
    """Write frames to an mp4 (H.264, through imageio's bundled ffmpeg)."""
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not frames:
        raise ValueError("no frames to write")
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
        raise ValueError("record_episode needs an env made with render_mode='rgb_array'")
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
