"""Safety-barrier rows of SBC (Wang, Ames & Egerstedt 2017) as pure array functions.

Each robot is a double integrator p'' = u with |u_k| <= a. For a pair at distance
d = |dp| (dp = p_i - p_j, dv = v_i - v_j) and safety distance Ds, the barrier

    h = sqrt(2 A (d - Ds)) + dp.dv / d,      A = a_i + a_j

is >= 0 exactly when the two can still stop before closing to Ds by braking at their
combined limit along the line of sight. Enforcing h' >= -gamma h^3 is linear in the relative
acceleration du:

    -dp.du <= b = gamma h^3 d - (dp.dv / d)^2 + |dv|^2 + A (dp.dv) / sqrt(2 A (d - Ds))

and robot i takes the share a_i / (a_i + a_j) of b with du replaced by its own u_i (half for
equal limits; the whole of it against a static obstacle, whose a_j = 0 so A = a_i).
Cylinders use the 2-D distance to the axis; walls the distance to the plane (h = sqrt(2 a
(d - Ds)) + n.v, row -n.u <= gamma h^3 + a n.v / sqrt(2 a (d - Ds))).

Every function returns rows ``(G [..., R, 3], b [..., R], active [..., R])`` meaning
``G u <= b`` for the active rows, over a leading batch [B, N]. ``d - Ds`` is floored at
``min_margin`` (a robot already inside the safety distance gets a very stiff row, which
usually makes the QP infeasible while closing: then the caller brakes).
"""
from __future__ import annotations

import numpy as np

Rows = tuple[np.ndarray, np.ndarray, np.ndarray]


def _pair_terms(dp: np.ndarray, dv: np.ndarray, ds: np.ndarray | float, accel_sum: float,
                gamma: float, min_margin: float) -> tuple[np.ndarray, np.ndarray]:
    """b of the pair rows and d, for relative position / velocity [..., 3]."""
    d = np.maximum(np.linalg.norm(dp, axis=-1), 1e-9)
    rate = np.einsum("...k,...k->...", dp, dv) / d                  # d' (m/s)
    root = np.sqrt(2.0 * accel_sum * np.maximum(d - ds, min_margin))
    h = root + rate
    b = (gamma * h ** 3 * d - rate ** 2 + np.einsum("...k,...k->...", dv, dv)
         + accel_sum * rate * d / root)
    return b, d


def neighbor_rows(position: np.ndarray, velocity: np.ndarray, a_max: float, gamma: float,
                  safety_distance: float, sensing_range: float, min_margin: float) -> Rows:
    """Rows [B, N, N, ...] of each drone i against every drone j (active: j != i, within
    ``sensing_range``). position, velocity: [B, N, 3] world frame. Equal limits a_max, so
    A = 2 a_max and each drone takes half of b."""
    dp = position[..., :, None, :] - position[..., None, :, :]
    dv = velocity[..., :, None, :] - velocity[..., None, :, :]
    b, d = _pair_terms(dp, dv, safety_distance, 2.0 * a_max, gamma, min_margin)
    n = position.shape[-2]
    active = (d < sensing_range) & ~np.eye(n, dtype=bool)
    return -dp, 0.5 * b, active


def obstacle_rows(position: np.ndarray, velocity: np.ndarray, obstacle_xy: np.ndarray,
                  obstacle_radius: np.ndarray, a_max: float, gamma: float,
                  safety_radius: float, sensing_range: float, min_margin: float) -> Rows:
    """Rows [B, N, M, ...] of each drone against each vertical cylinder (2-D distance to the
    axis; active within ``sensing_range`` of the surface). obstacle_xy [B, M, 2],
    obstacle_radius [B, M] (m). A static obstacle: A = a_max and the drone takes all of b."""
    dp = np.zeros(position.shape[:-1] + (obstacle_xy.shape[-2], 3))
    dp[..., :2] = position[..., :, None, :2] - obstacle_xy[..., None, :, :]
    dv = np.zeros_like(dp)
    dv[..., :2] = velocity[..., :, None, :2]
    ds = obstacle_radius[..., None, :] + safety_radius
    b, d = _pair_terms(dp, dv, ds, a_max, gamma, min_margin)
    active = d - obstacle_radius[..., None, :] < sensing_range
    return -dp, b, active


#: inward normals of the six walls of an axis-aligned box: x-, x+, y-, y+, z-, z+.
WALL_NORMALS = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1],
                         [0, 0, -1]])


def wall_rows(position: np.ndarray, velocity: np.ndarray, low: np.ndarray,
              high: np.ndarray, a_max: float, gamma: float, safety_radius: float,
              min_margin: float) -> Rows:
    """Rows [B, N, 6, ...] keeping each drone ``safety_radius`` inside the box [low, high]
    (m, world frame); always active."""
    offsets = np.array([low[0], -high[0], low[1], -high[1], low[2], -high[2]])
    d = position @ WALL_NORMALS.T - offsets                          # [B, N, 6]
    rate = velocity @ WALL_NORMALS.T
    root = np.sqrt(2.0 * a_max * np.maximum(d - safety_radius, min_margin))
    h = root + rate
    b = gamma * h ** 3 + a_max * rate / root
    g = np.broadcast_to(-WALL_NORMALS, b.shape + (3,))
    return g, b, np.ones(b.shape, dtype=bool)


def stack_rows(*parts: Rows) -> Rows:
    """Concatenate row sets along the row axis: G [B, N, R, 3], b [B, N, R], active."""
    return (np.concatenate([p[0] for p in parts], axis=-2),
            np.concatenate([p[1] for p in parts], axis=-1),
            np.concatenate([p[2] for p in parts], axis=-1))
