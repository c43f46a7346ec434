"""The room and its grid: obstacle layouts, spawns and goals as pure functions of an RNG.

World frame: x, y in [-5, 5] m, z in [0, 10] m, z up. Obstacles stand on the centres of the
64 one-metre cells of the central 8 x 8 m area (cell ``c`` has centre
``(-3.5 + c // 8, -3.5 + c % 8)``). Spawns and goals use the centres of the free cells.
"""
from __future__ import annotations

import numpy as np

ROOM_HALF = 5.0              # m, x and y in [-ROOM_HALF, ROOM_HALF]
ROOM_HEIGHT = 10.0           # m
GRID_CELLS = 8               # per side of the obstacle area
CELL_SIZE = 1.0              # m
MIN_LEVEL_GAP = 0.2          # m, vertical gap between drones sharing a cell

#: [64, 2] xy centres of the obstacle-area cells.
CELL_CENTERS = np.stack(np.meshgrid(
    (np.arange(GRID_CELLS) - (GRID_CELLS - 1) / 2) * CELL_SIZE,
    (np.arange(GRID_CELLS) - (GRID_CELLS - 1) / 2) * CELL_SIZE, indexing="ij"),
    axis=-1).reshape(-1, 2)


def sample_obstacle_cells(rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` distinct occupied cell indices, sorted; shape [count]."""
    return np.sort(rng.choice(len(CELL_CENTERS), size=count, replace=False))


def free_cells(occupied: np.ndarray) -> np.ndarray:
    """Indices of the cells not in ``occupied``."""
    mask = np.ones(len(CELL_CENTERS), dtype=bool)
    mask[occupied] = False
    return np.flatnonzero(mask)


def sample_points(rng: np.random.Generator, cells: np.ndarray, count: int,
                  z_range: tuple[float, float], jitter: float) -> np.ndarray:
    """``count`` points [count, 3] on the centres of ``cells``, never closer than 0.2 m.

    Points go to distinct cells while there are enough; beyond that, drones share cells on
    separate height bands of ``z_range`` (band gap ``MIN_LEVEL_GAP``). Horizontal jitter is
    uniform in [-jitter, jitter] (jitter <= 0.2, so points in different cells stay >= 0.6 m
    apart).
    """
    if len(cells) == 0:
        raise ValueError("no free cell to place drones or goals on; lower obstacle_density")
    levels = -(-count // len(cells))
    lo, hi = z_range
    band = (hi - lo) / levels
    if levels > 1 and band < MIN_LEVEL_GAP:
        raise ValueError(f"{count} drones do not fit on {len(cells)} free cells between "
                         f"z = {lo} and {hi} m with {MIN_LEVEL_GAP} m between them; "
                         f"use fewer drones or a lower obstacle_density")
    slot = np.arange(count)
    cell = rng.permutation(cells)[slot % len(cells)]
    level = slot // len(cells)
    margin = MIN_LEVEL_GAP / 2 if levels > 1 else 0.0
    z = lo + level * band + margin + rng.uniform(0, 1, count) * (band - 2 * margin)
    xy = CELL_CENTERS[cell] + rng.uniform(-jitter, jitter, (count, 2))
    return np.column_stack([xy, z])


def clearance(points_xy: np.ndarray, centers: np.ndarray, radius: float) -> np.ndarray:
    """Distance [P] from each point [P, 2] to the nearest cylinder surface (inf if none)."""
    if len(centers) == 0:
        return np.full(len(points_xy), np.inf)
    d = np.linalg.norm(points_xy[:, None, :] - centers[None, :, :], axis=-1)
    return d.min(axis=1) - radius


def farthest_free_point(rng: np.random.Generator, occupied: np.ndarray, radius: float,
                        z_range: tuple[float, float]) -> np.ndarray:
    """The free cell centre farthest from any obstacle or wall (ties broken by ``rng``); [3].

    This is the paper's same-goal position, "the position within the room that is farthest
    away from any obstacles", searched over the free cells of the obstacle area. Walls count
    as obstacles, so an empty room puts the goal next to its centre.
    """
    cells = free_cells(occupied)
    if len(cells) == 0:
        raise ValueError("no free cell for the shared goal; lower obstacle_density")
    xy = CELL_CENTERS[cells]
    c = np.minimum(clearance(xy, CELL_CENTERS[occupied], radius),
                   ROOM_HALF - np.abs(xy).max(axis=1))
    best = cells[np.flatnonzero(c >= c.max() - 1e-9)]
    chosen = best[rng.integers(len(best))]
    return np.array([*CELL_CENTERS[chosen], rng.uniform(*z_range)])
