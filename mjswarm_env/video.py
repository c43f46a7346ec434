"""Videos of recorded episodes: a ``Trajectory`` replayed through the offscreen renderer.

Replaying needs only kinematics: each frame writes the recorded drone poses and goals into a
fresh ``MjData`` of the same scene, runs ``mj_kinematics`` and ``mj_camlight`` and renders. The picture is that of
the evaluated episode without re-running its controller. The scene's ``overview`` camera
frames the whole room, hence the whole swarm (every drone is inside the room); ``top`` looks
straight down. Needs the ``render`` extra (PyOpenGL, imageio, pillow); GIF is written by
pillow, MP4 by imageio's FFmpeg plugin (``pip install imageio-ffmpeg``).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import mujoco
import numpy as np

from .config import SwarmConfig
from .evaluation import Trajectory
from .render import OffscreenRenderer
from .scene import build_model, place_obstacles

FORMATS = (".gif", ".mp4")
CAMERAS = ("overview", "top")


@dataclass(frozen=True, kw_only=True)
class VideoOptions:
    """How a trajectory becomes a video: frame size (pixels), camera and frame rate."""
    width: int = 640
    height: int = 480
    camera: str = "overview"
    fps: float = 25.0          # frames per second of the video, played in real time
    max_frames: int = 600      # a longer episode is subsampled further to stay below this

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


def frame_rows(trajectory: Trajectory, options: VideoOptions) -> np.ndarray:
    """Indices of the trajectory rows shown: real time at ``fps``, at most ``max_frames``."""
    rows = len(trajectory.qpos)
    every = max(1, round(1.0 / (options.fps * trajectory.control_dt)))
    every = max(every, -(-rows // options.max_frames))
    return np.arange(0, rows, every)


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
    renderer = OffscreenRenderer(model, options.width, options.height, options.camera)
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
