"""Shared test helpers: a noise-free core and views of its drones' MuJoCo state."""
from __future__ import annotations

import numpy as np

from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env.config import NoiseConfig, ObstacleConfig

QUIET = NoiseConfig(thrust=0.0, sensor=0.0)


def make_core(num_drones: int = 1, num_worlds: int = 1, *, density: float = 0.0,
              noise: NoiseConfig = QUIET, seed: int = 0, **changes) -> SwarmCore:
    """A reset core with the given drones, worlds, density and noise (off by default)."""
    config = SwarmConfig(num_drones=num_drones, noise=noise,
                         obstacles=ObstacleConfig(density=density), **changes)
    core = SwarmCore(config, num_worlds=num_worlds)
    core.reset(seed=seed)
    return core


def qpos(core: SwarmCore, world: int = 0) -> np.ndarray:
    """[N, 7] view: position (3), quaternion wxyz (4)."""
    return core.datas[world].qpos[core.index.drone_qpos].reshape(core.num_drones, 7)


def qvel(core: SwarmCore, world: int = 0) -> np.ndarray:
    """[N, 6] view: linear velocity in the world frame (3), angular velocity in the body
    frame (3)."""
    return core.datas[world].qvel[core.index.drone_qvel].reshape(core.num_drones, 6)
