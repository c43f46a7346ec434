"""Pictures of one world: offscreen RGB frames and MuJoCo's interactive viewer.

Headless machines need an offscreen GL backend chosen before ``mujoco`` is first imported:
``MUJOCO_GL=egl`` or ``MUJOCO_GL=osmesa``. ``import mjswarm_env`` picks ``egl`` when no
display is set and the variable is unset. Rendering needs the ``render`` extra (PyOpenGL);
the viewer needs the ``viewer`` extra (glfw) and a display.
"""
from __future__ import annotations

import os

import mujoco
import numpy as np

#: MuJoCo renders geom groups 0-2: obstacles/floor (0), drone bodies (1), markers/goals (2).
DEFAULT_CAMERA = "overview"


class OffscreenRenderer:
    """RGB frames [H, W, 3] (uint8) of a world from a named camera; close it when done."""

    def __init__(self, model: mujoco.MjModel, width: int = 640, height: int = 480,
                 camera: str = DEFAULT_CAMERA) -> None:
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            raise ValueError(f"camera {camera!r} is not in the scene; allowed: 'overview', "
                             f"'top'")
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:    # noqa: BLE001 - GL back-ends raise many kinds
            raise RuntimeError(
                f"offscreen rendering failed ({exc}); on a machine without a display set "
                f"MUJOCO_GL=egl or MUJOCO_GL=osmesa before importing mujoco, and install "
                f"the 'render' extra (PyOpenGL)") from exc
        self.camera = camera

    def render(self, data: mujoco.MjData) -> np.ndarray:
        self._renderer.update_scene(data, camera=self.camera)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()


class HumanViewer:
    """MuJoCo's passive viewer window, synced on every ``render`` call."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
                or os.name == "nt" or os.uname().sysname == "Darwin"):
            raise RuntimeError("render_mode='human' needs a display (DISPLAY is not set); "
                               "use render_mode='rgb_array' on a headless machine")
        try:
            import mujoco.viewer
            self._viewer = mujoco.viewer.launch_passive(model, data)
        except Exception as exc:    # noqa: BLE001
            raise RuntimeError(f"could not open MuJoCo's viewer ({exc}); install the "
                               f"'viewer' extra (glfw)") from exc

    def render(self) -> None:
        self._viewer.sync()

    def close(self) -> None:
        self._viewer.close()
