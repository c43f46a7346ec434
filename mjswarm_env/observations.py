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


def pairwise_distance(position: np.ndarray) -> np.ndarray:
    """Centre distances [B, N, N] (m) between the drones of each world, inf on the diagonal.

    position: [B, N, 3] world positions (m).
    """
    # Components first ([B, 3, N]): three [N, N] planes beat an einsum over [N, N, 3].
    comp = np.ascontiguousarray(np.swapaxes(position, 1, 2))
    delta = comp[:, :, None, :] - comp[:, :, :, None]                     # [B, 3, i, j]: j - i
    dist = np.sqrt((delta * delta).sum(axis=1))
    n = position.shape[1]
    dist.reshape(dist.shape[0], n * n)[:, ::n + 1] = np.inf
    return dist


def nearest_neighbors(distance: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
    """The ``k`` nearest other drones of every drone, nearest first (ties by lower index).

    distance: [B, N, N] from ``pairwise_distance``.
    Returns ``index`` [B, N, k] (int), ``distance`` [B, N, k] (m) and ``valid`` [B, N, k]
    (bool); slots beyond the N - 1 other drones have valid False, index 0, distance inf.
    """
    b, n, _ = distance.shape
    kk = min(k, n - 1)
    if kk == 0:
        return (np.zeros((b, n, k), dtype=np.int64), np.full((b, n, k), np.inf),
                np.zeros((b, n, k), dtype=bool))
    if kk < k:
        index = np.zeros((b, n, k), dtype=np.int64)
        near = np.full((b, n, k), np.inf)
        valid = np.zeros((b, n, k), dtype=bool)
        index[..., :kk], near[..., :kk], valid[..., :kk] = nearest_neighbors(distance, kk)
        return index, near, valid
    if kk < n // 4:
        # Partial selection, then a stable sort of the k chosen by (distance, index).
        part = np.argpartition(distance, kk - 1, axis=-1)[..., :kk]
        part.sort(axis=-1)
        d_part = np.take_along_axis(distance, part, axis=-1)
        order = np.take_along_axis(part, np.argsort(d_part, axis=-1, kind="stable"), axis=-1)
        # argpartition may split a tie at the k-th distance arbitrarily: redo those rows.
        kth = np.take_along_axis(distance, order[..., -1:], axis=-1)
        ties = (distance == kth).sum(axis=-1) > 1
        if ties.any():
            full = np.argsort(distance[ties], axis=-1, kind="stable")[..., :kk]
            order[ties] = full
    else:
        order = np.argsort(distance, axis=-1, kind="stable")[..., :kk]
    return order, np.take_along_axis(distance, order, axis=-1), np.ones(order.shape, bool)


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


SDF_CENTER = 4                   # the grid point at the drone itself


def surface_distance(points_xy: np.ndarray, centers: np.ndarray,
                     radius: np.ndarray) -> np.ndarray:
    """Signed distance [B, N, P, M] from points [B, N, P, 2] to each cylinder surface.

    centers: [B, M, 2] cylinder axes (m); radius: [B, M] (m). Value = distance to the
    axis - radius (negative inside).
    """
    dx = points_xy[..., None, 0] - centers[:, None, None, :, 0]
    dy = points_xy[..., None, 1] - centers[:, None, None, :, 1]
    return np.sqrt(dx * dx + dy * dy) - radius[:, None, None, :]


def grid_obstacle_distance(position_xy: np.ndarray, centers: np.ndarray, radius: np.ndarray,
                           spacing: float) -> np.ndarray:
    """``surface_distance`` [B, N, 9, M] of the 3 x 3 grid around each drone [B, N, 2].

    Grid point ``SDF_CENTER`` is the drone itself, which the collision check reuses.
    """
    return surface_distance(position_xy[:, :, None, :] + spacing * SDF_OFFSETS, centers,
                            radius)


def obstacle_sdf(grid_distance: np.ndarray, clip: float) -> np.ndarray:
    """The SDF observation [B, N, 9]: min over cylinders of ``grid_distance`` [B, N, 9, M],
    clipped above at ``clip`` (every value is ``clip`` when there is no cylinder)."""
    if grid_distance.shape[-1] == 0:
        return np.full(grid_distance.shape[:-1], clip)
    return np.minimum(grid_distance.min(axis=-1), clip)


def nearest_obstacles(position_xy: np.ndarray, centers: np.ndarray, radius: np.ndarray,
                      centre_distance: np.ndarray, count: int,
                      present: np.ndarray | None = None) -> np.ndarray:
    """Ablation block [B, N, 3 * count]: the ``count`` nearest cylinders by surface
    distance, nearest first (ties by lower index), each (axis x - own x, axis y - own y,
    radius) in metres; slots beyond the cylinders present are zeros.

    centre_distance: [B, N, M] surface distance of each drone's centre (``surface_distance``);
    present: [B, M] which cylinders stand in the room (parked ones are far and sort last).
    """
    b, n, m = centre_distance.shape
    block = np.zeros((b, n, count, 3))
    used = min(count, m)
    if used:
        order = np.argsort(centre_distance, axis=-1, kind="stable")[..., :used]
        world = np.arange(b)[:, None, None]
        block[..., :used, :2] = centers[world, order] - position_xy[:, :, None, :]
        block[..., :used, 2] = radius[world, order]
        if present is not None:
            block[..., :used, :] *= present[world, order][..., None]
    return block.reshape(b, n, 3 * count)
