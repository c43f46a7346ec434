"""Observation math as pure NumPy functions, vectorised over worlds B and drones N.

Frames: positions and linear velocities in the world frame (z up); angular velocity in the
body frame; quaternions in MuJoCo's (w, x, y, z) order. See ``layout.py`` for the order of
the flat vector these pieces are written into.
"""
from __future__ import annotations

import numpy as np

#: [9, 2] offsets of the 3 x 3 SDF grid in units of the spacing; flat index 3 * ix + iy.
SDF_OFFSETS = np.stack(np.meshgrid([-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], indexing="ij"),
                       axis=-1).reshape(9, 2)


def quat_to_rotmat(quat: np.ndarray) -> np.ndarray:
    """Rotation matrices body->world [..., 3, 3] of unit quaternions (w, x, y, z) [..., 4]."""
    w, x, y, z = np.moveaxis(quat, -1, 0)
    return np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    ], axis=-1).reshape(quat.shape[:-1] + (3, 3))


def own_state(rel_goal: np.ndarray, velocity: np.ndarray, rotation: np.ndarray,
              angular_velocity: np.ndarray, altitude: np.ndarray) -> np.ndarray:
    """Own-state block [..., 19]: rel_goal (3), velocity (3), R row-major (9), omega (3), z (1).

    ``rel_goal`` = position - goal (m, world), ``velocity`` (m/s, world), ``rotation``
    [..., 3, 3] body->world, ``angular_velocity`` (rad/s, body), ``altitude`` [...] (m).
    """
    flat_r = rotation.reshape(rotation.shape[:-2] + (9,))
    return np.concatenate([rel_goal, velocity, flat_r, angular_velocity,
                           altitude[..., None]], axis=-1)


def nearest_neighbors(position: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
    """The ``k`` nearest other drones of every drone, nearest first (ties by lower index).

    position: [B, N, 3] world positions (m).
    Returns ``index`` [B, N, k] (int), ``distance`` [B, N, k] (m) and ``valid`` [B, N, k]
    (bool); slots beyond the N - 1 other drones have valid False, index 0, distance inf.
    """
    b, n, _ = position.shape
    delta = position[:, None, :, :] - position[:, :, None, :]           # [B, i, j, 3]: j - i
    dist = np.sqrt(np.einsum("bijk,bijk->bij", delta, delta))
    dist[:, np.arange(n), np.arange(n)] = np.inf
    kk = min(k, n - 1)
    order = np.argsort(dist, axis=-1, kind="stable")[..., :kk]
    index = np.zeros((b, n, k), dtype=np.int64)
    distance = np.full((b, n, k), np.inf)
    index[..., :kk] = order
    distance[..., :kk] = np.take_along_axis(dist, order, axis=-1)
    valid = np.zeros((b, n, k), dtype=bool)
    valid[..., :kk] = True
    return index, distance, valid


def neighbor_block(position: np.ndarray, velocity: np.ndarray, index: np.ndarray,
                   valid: np.ndarray, pos_clip: float, vel_clip: float) -> np.ndarray:
    """Neighbour block [B, N, 6k]: per slot, neighbour - self position (3) then velocity (3).

    Each component is clipped to +-pos_clip (m) and +-vel_clip (m/s). Padding convention:
    slots without a neighbour (fewer than k other drones) are all zeros.
    """
    b, n, k = index.shape
    world = np.arange(b)[:, None, None]
    rel_p = np.clip(position[world, index] - position[:, :, None, :], -pos_clip, pos_clip)
    rel_v = np.clip(velocity[world, index] - velocity[:, :, None, :], -vel_clip, vel_clip)
    block = np.concatenate([rel_p, rel_v], axis=-1) * valid[..., None]
    return block.reshape(b, n, 6 * k)


def obstacle_sdf(position_xy: np.ndarray, centers: np.ndarray, radius: np.ndarray,
                 spacing: float, clip: float) -> np.ndarray:
    """Signed distance [B, N, 9] from the 3 x 3 grid around each drone to the nearest cylinder.

    position_xy: [B, N, 2] (m); centers: [B, M, 2] cylinder axes (m); radius: [B, M] (m).
    Value = distance to the axis - radius (negative inside), min over cylinders, then
    clipped above at ``clip``; with no cylinders every value is ``clip``.
    """
    b, n, _ = position_xy.shape
    if centers.shape[1] == 0:
        return np.full((b, n, 9), clip)
    points = position_xy[:, :, None, :] + spacing * SDF_OFFSETS            # [B, N, 9, 2]
    delta = points[:, :, :, None, :] - centers[:, None, None, :, :]        # [B, N, 9, M, 2]
    dist = np.sqrt(np.einsum("bnpmk,bnpmk->bnpm", delta, delta)) - radius[:, None, None, :]
    return np.minimum(dist.min(axis=-1), clip)
