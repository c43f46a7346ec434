"""mjswarm_env: the MuJoCo Crazyflie swarm benchmark (Huang et al., ICRA 2024).

Faces: ``parallel_env(**kwargs)`` / ``env(**kwargs)`` (PettingZoo) and ``SwarmCore``
(batched arrays). Configuration: ``SwarmConfig``. Observation slices: ``ObservationLayout``.
"""
import os as _os
import sys as _sys

# Offscreen rendering on a headless Linux machine needs EGL (or OSMesa) chosen before
# mujoco is imported; respect any explicit choice.
if (_sys.platform.startswith("linux") and "MUJOCO_GL" not in _os.environ
        and not _os.environ.get("DISPLAY") and not _os.environ.get("WAYLAND_DISPLAY")):
    _os.environ["MUJOCO_GL"] = "egl"

from .config import SwarmConfig  # noqa: E402
from .controller import Controller, WorldState  # noqa: E402
from .core import SwarmCore, WorldSnapshot  # noqa: E402
from .layout import ObservationLayout  # noqa: E402
from .pettingzoo_env import SwarmParallelEnv, env, parallel_env  # noqa: E402

__all__ = ["Controller", "WorldState", "SwarmConfig", "SwarmCore", "WorldSnapshot", "ObservationLayout",
           "SwarmParallelEnv", "parallel_env", "env"]
__version__ = "0.1.0"
