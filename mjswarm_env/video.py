"""Videos of recorded episodes: a ``Trajectory`` replayed through the offscreen renderer.

Replaying needs only kinematics: each frame writes the recorded drone poses and goals into a
fresh ``MjData`` of the same scene, runs ``mj_kinematics`` and ``mj_camlight`` and renders. The picture is that of
the evaluated episode without re-running its controller. Cameras: ``swarm`` (default) is a
fixed free camera aimed at the box that every drone position and goal of the episode spans,
far enough back to frame all of it; the scene's ``overview`` frames the whole room and
``top`` looks straight down. The cylinders of the render-only model are cut away at a low
height (``VideoOptions.cutaway``) so that a camera above the room sees the drones between
them; the physics never sees that model. Needs the ``render`` extra (PyOpenGL, imageio, pillow); GIF is written by
pillow, MP4 by imageio's FFmpeg plugin (``pip install imageio-ffmpeg``).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import mujoco
import numpy as np

from .arena import ROOM_HEIGHT
from .config import SwarmConfig
from .evaluation import Trajectory
from .render import OffscreenRenderer
from .scene import build_model, place_obstacles

FORMATS = (".gif", ".mp4")
CAMERAS = ("swarm", "overview", "top")
SWARM_ELEVATION = -55.0      # deg, view angle of the "swarm" camera below the horizon


@dataclass(frozen=True, kw_only=True)
class VideoOptions:
    """How a trajectory becomes a video: frame size (pixels), camera and frame rate."""
    width: int = 480
    height: int = 360
    camera: str = "swarm"      # "swarm" frames the flown volume; or a scene camera
    fps: float = 20.0          # frames per second of the video, played in real time
    max_frames: int = 600      # a longer episode is subsampled further to stay below this
    cutaway: float | None = 4.0  # m, draw cylinders only this tall (raised to clear the
    #                              highest drone by 0.5 m) so the camera sees over them;
    #                              None draws them floor to ceiling

    def __post_init__(self) -> None:
        for name, lo, hi in (("width", 16, 1280), ("height", 16, 960), ("max_frames", 1, 10**5)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
                raise ValueError(f"video.{name} = {value!r} is invalid; allowed: an integer "
                                 f"in [{lo}, {hi}]")
        if self.camera not in CAMERAS:
            raise ValueError(f"video.camera = {self.camera!r} is invalid; allowed: "
                             f"{', '.join(map(repr, CAMERAS))}")
        if isinstance(self.fps, bool) or not isinstance(self.fps, (int, float)) \
                or not 1 <= self.fps <= 100:
            raise ValueError(f"video.fps = {self.fps!r} is invalid; allowed: a number in "
                             f"[1, 100]")
        if self.cutaway is not None and (isinstance(self.cutaway, bool) or not isinstance(
                self.cutaway, (int, float)) or not 0.5 <= self.cutaway <= ROOM_HEIGHT):
            raise ValueError(f"video.cutaway = {self.cutaway!r} is invalid; allowed: None or "
                             f"a height in [0.5, {ROOM_HEIGHT}] m")


def frame_rows(trajectory: Trajectory, options: VideoOptions) -> np.ndarray:
    """Indices of the trajectory rows shown: real time at ``fps``, at most ``max_frames``."""
    rows = len(trajectory.qpos)
    every = max(1, round(1.0 / (options.fps * trajectory.control_dt)))
    every = max(every, -(-rows // options.max_frames))
    return np.arange(0, rows, every)


def swarm_camera(trajectory: Trajectory, fovy: float, aspect: float) -> mujoco.MjvCamera:
    """A free camera that sees every drone position and goal of ``trajectory``.

    Aimed at the centre of their bounding box from ``SWARM_ELEVATION``; the distance fits the
    box's bounding sphere (at least 1.5 m across) into the vertical and horizontal view.
    """
    points = np.concatenate([trajectory.position.reshape(-1, 3),
                             trajectory.goal.reshape(-1, 3)])
    lo, hi = points.min(axis=0), points.max(axis=0)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.75) + 0.3
    half = np.radians(fovy) / 2
    half = min(half, np.arctan(np.tan(half) * aspect))
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = (lo + hi) / 2
    cam.distance = radius / np.sin(half)
    cam.azimuth, cam.elevation = 90.0, SWARM_ELEVATION
    return cam


def _cut_cylinders(model: mujoco.MjModel, data: mujoco.MjData, index, trajectory: Trajectory,
                   cutaway: float) -> None:
    """Shorten the cylinders of this render-only model copy to the cut-away height."""
    height = min(max(cutaway, float(trajectory.position[..., 2].max()) + 0.5), ROOM_HEIGHT)
    geoms = index.obstacle_geoms
    model.geom_size[geoms, 1] = height / 2
    model.geom_rbound[geoms] = np.hypot(model.geom_size[geoms, 0], height / 2)
    data.mocap_pos[index.obstacle_mocap, 2] = height / 2


def render_frames(trajectory: Trajectory, config: SwarmConfig,
                  options: VideoOptions | None = None) -> list[np.ndarray]:
    """RGB frames [H, W, 3] (uint8) of ``trajectory``, recorded under ``config``."""
    options = options or VideoOptions()
    model, index = build_model(config)
    n = index.num_drones
    if trajectory.qpos.shape[1:] != (n, 7):
        raise ValueError(f"trajectory has {trajectory.qpos.shape[1]} drones; config has {n}")
    data = mujoco.MjData(model)
    place_obstacles(data, index, trajectory.obstacle_xy)
    if options.cutaway is not None:
        _cut_cylinders(model, data, index, trajectory, options.cutaway)
    camera = (swarm_camera(trajectory, model.vis.global_.fovy, options.width / options.height)
              if options.camera == "swarm" else options.camera)
    renderer = OffscreenRenderer(model, options.width, options.height, camera,
                                 index=index)     # index: draw the drones' bodies too
    frames = []
    try:
        for t in frame_rows(trajectory, options):
            data.qpos[index.drone_qpos] = trajectory.qpos[t].reshape(-1)
            data.mocap_pos[index.goal_mocap] = trajectory.goal[t]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)     # cameras and lights follow the bodies
            frames.append(renderer.render(data).copy())
    finally:
        renderer.close()
    return frames


def write_video(frames: Iterable[np.ndarray], path: str | Path, fps: float = 25.0) -> Path:
    """Encode RGB frames to ``path`` (.gif or .mp4) with imageio; returns the path."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise ValueError(f"video path {str(path)!r} is invalid; allowed suffixes: "
                         f"{', '.join(FORMATS)}")
    frames = np.stack(list(frames))
    import imageio.v3 as iio
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".gif":
        iio.imwrite(path, frames, plugin="pillow", duration=1000.0 / fps, loop=0)
        return path
    try:
        import imageio.v2 as iio2
        iio2.mimwrite(path, list(frames), format="FFMPEG", fps=fps, macro_block_size=8)
    except (ImportError, ValueError, RuntimeError) as exc:
        raise RuntimeError(f"writing {path.name} needs imageio's FFmpeg plugin ({exc}); "
                           f"pip install imageio-ffmpeg, or write a .gif") from exc
    return path


def save_video(trajectory: Trajectory, config: SwarmConfig, path: str | Path,
               options: VideoOptions | None = None) -> Path:
    """Render ``trajectory`` and write it to ``path`` (.gif or .mp4)."""
    options = options or VideoOptions()
    return write_video(render_frames(trajectory, config, options), path, options.fps)
