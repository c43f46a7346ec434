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

from .scene import DroneVisual, SceneIndex, drone_visual

#: MuJoCo renders geom groups 0-2: obstacles/floor (0), drone bodies (1), markers/goals (2).
DEFAULT_CAMERA = "overview"


def add_drone_geoms(scene: mujoco.MjvScene, data: mujoco.MjData, index: SceneIndex,
                    visual: DroneVisual) -> None:
    """Append every drone's visual geoms, posed from ``data``, to ``scene``."""
    pos = data.xpos[index.drone_bodies]                               # [N, 3]
    rot = data.xmat[index.drone_bodies].reshape(-1, 3, 3)             # [N, 3, 3]
    world_pos = pos[:, None, :] + np.einsum("nij,gj->ngi", rot, visual.pos)
    world_mat = np.einsum("nij,gjk->ngik", rot, visual.mat).reshape(len(pos), -1, 9)
    free = scene.maxgeom - scene.ngeom
    if free < world_pos.shape[0] * world_pos.shape[1]:
        raise RuntimeError(f"the render scene holds {scene.maxgeom} geoms; too few for "
                           f"{len(pos)} drones")
    for n in range(len(pos)):       # rendering only, never on the step path
        for g in range(len(visual.type)):
            mujoco.mjv_initGeom(scene.geoms[scene.ngeom], int(visual.type[g]),
                                visual.size[g], world_pos[n, g], world_mat[n, g],
                                visual.rgba[g].astype(np.float32))
            scene.ngeom += 1


class OffscreenRenderer:
    """RGB frames [H, W, 3] (uint8) of a world from a scene camera (by name) or a free
    ``mujoco.MjvCamera``; close it when done.

    With ``index``, the drones' visual geometry (kept out of the physics model) is drawn.
    """

    def __init__(self, model: mujoco.MjModel, width: int = 640, height: int = 480,
                 camera: str | mujoco.MjvCamera = DEFAULT_CAMERA,
                 index: SceneIndex | None = None) -> None:
        if isinstance(camera, str) and mujoco.mj_name2id(
                model, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            raise ValueError(f"camera {camera!r} is not in the scene; allowed: 'overview', "
                             f"'top'")
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width,
                                             max_geom=10_000)
        except Exception as exc:    # noqa: BLE001 - GL back-ends raise many kinds
            raise RuntimeError(
                f"offscreen rendering failed ({exc}); on a machine without a display set "
                f"MUJOCO_GL=egl or MUJOCO_GL=osmesa before importing mujoco, and install "
                f"the 'render' extra (PyOpenGL)") from exc
        self.camera = camera
        self._index = index
        self._visual = drone_visual() if index is not None else None

    def render(self, data: mujoco.MjData) -> np.ndarray:
        self._renderer.update_scene(data, camera=self.camera)
        if self._index is not None:
            add_drone_geoms(self._renderer.scene, data, self._index, self._visual)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()


class HumanViewer:
    """MuJoCo's passive viewer window, synced on every ``render`` call."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 index: SceneIndex | None = None) -> None:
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
        self._data, self._index = data, index
        self._visual = drone_visual() if index is not None else None

    def render(self) -> None:
        if self._index is not None:
            with self._viewer.lock():
                self._viewer.user_scn.ngeom = 0
                add_drone_geoms(self._viewer.user_scn, self._data, self._index, self._visual)
        self._viewer.sync()

    def close(self) -> None:
        self._viewer.close()
