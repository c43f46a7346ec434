"""What a controller is to the benchmark, and the true world state classical ones may read.

A controller maps a batch of observations ``obs[B, N, D]`` (float32, layout in
``layout.py``) and the true ``WorldState`` of the same B worlds to rotor commands
``[B, N, 4]`` in [0, 1]. Learned policies read only ``obs``; classical baselines (position
control, SBC) may read ``state``. ``reset`` is called before each batch of episodes.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class WorldState:
    """True state of B worlds of N drones and M cylinders (world frame, SI units)."""
    position: np.ndarray          # [B, N, 3] m
    velocity: np.ndarray          # [B, N, 3] m/s
    rotation: np.ndarray          # [B, N, 3, 3] body -> world
    angular_velocity: np.ndarray  # [B, N, 3] rad/s, body frame
    goal: np.ndarray              # [B, N, 3] m
    obstacle_xy: np.ndarray       # [B, M, 2] m, cylinder axes
    obstacle_radius: np.ndarray   # [B, M] m
    control_dt: float             # s between control steps


@runtime_checkable
class Controller(Protocol):
    def reset(self, num_worlds: int, num_drones: int) -> None:
        """Forget any per-episode memory; B worlds of N drones follow."""

    def __call__(self, obs: np.ndarray, state: WorldState) -> np.ndarray:
        """Rotor commands [B, N, 4] in [0, 1] for observations [B, N, D]."""
