"""Reward terms and collision events as pure NumPy functions of arrays [B, N, ...].

Each term returns its *unweighted* value with its sign (penalties negative);
``term_factors`` gives the multipliers from ``RewardConfig``. Collisions are geometric, on the same shapes the
physics uses: two drones collide when their centres are within two collision radii, a
drone and a cylinder when the drone's centre is within radius + collision radius of the
axis (xy), and a drone is on the floor when its centre is below one collision radius.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from . import crazyflie as cf
from .config import COLLISION_TERMS, DEFAULT_REWARD_WEIGHTS, SHAPED_TERMS

DRONE_COLLISION_DISTANCE = 2 * cf.COLLISION_RADIUS    # m, centre to centre
FLOOR_HEIGHT = cf.COLLISION_RADIUS                    # m, centre height counted as on floor
TERMS = tuple(DEFAULT_REWARD_WEIGHTS)


def _norm(x: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis (np.linalg.norm costs more per call)."""
    return np.sqrt(np.einsum("...i,...i", x, x))


def distance(rel_goal: np.ndarray) -> np.ndarray:
    """-||p - g|| (m); rel_goal [..., 3]."""
    return -_norm(rel_goal)


def effort(action: np.ndarray) -> np.ndarray:
    """-||a||; action [..., 4] normalised rotor commands in [0, 1]."""
    return -_norm(action)


def floor(on_floor: np.ndarray) -> np.ndarray:
    """-1 while on the floor."""
    return -on_floor.astype(np.float64)


def orientation(rotation: np.ndarray) -> np.ndarray:
    """+R33: 1 upright, -1 upside down; rotation [..., 3, 3] body->world."""
    return rotation[..., 2, 2].copy()


def spin(angular_velocity: np.ndarray) -> np.ndarray:
    """-||omega|| (rad/s)."""
    return -_norm(angular_velocity)


def proximity(neighbor_distance: np.ndarray, valid: np.ndarray, reach: float) -> np.ndarray:
    """-sum_j max(1 - d_j / reach, 0) over the sensed neighbours; [B, N, K] -> [B, N]."""
    closeness = np.maximum(1.0 - np.where(valid, neighbor_distance, np.inf) / reach, 0.0)
    return -closeness.sum(axis=-1)


def drone_contacts(distance: np.ndarray) -> np.ndarray:
    """Pairs in collision [B, N, N] from centre distances (``pairwise_distance``, inf on the
    diagonal, so a drone never collides with itself)."""
    return distance <= DRONE_COLLISION_DISTANCE


def obstacle_contacts(centre_distance: np.ndarray) -> np.ndarray:
    """Drone-cylinder pairs in collision [B, N, M] from the signed distance of each drone's
    centre to each cylinder surface (grid point 4 of ``grid_obstacle_distance``)."""
    return centre_distance <= cf.COLLISION_RADIUS


def new_contacts(contact: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """Number of pairs per drone [B, N] in contact now but not at the previous step."""
    return (contact & ~previous).sum(axis=-1)


def term_factors(weights: Mapping[str, float], shaping_scale: float,
                 collision_scale: float) -> np.ndarray:
    """[len(TERMS)] multiplier of each raw term, in ``TERMS`` order: its weight, times
    ``shaping_scale`` for the shaped terms and ``collision_scale`` for the collision terms.
    The reward is ``sum_t factor[t] * raw[t]``."""
    scale = {**{t: shaping_scale for t in SHAPED_TERMS},
             **{t: collision_scale for t in COLLISION_TERMS}}
    return np.array([weights[t] * scale[t] for t in TERMS])
