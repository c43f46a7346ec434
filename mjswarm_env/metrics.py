"""Episode metrics (paper section IV, FACTS.md) as pure updates of per-world arrays.

Per drone: ``reached`` (mean distance over the last ``goal_window`` steps below the goal
radius, sticky), ``collided_drone`` / ``collided_obstacle`` (a new collision after the
grace period), ``success`` (reached and never collided), ``final_distance`` (distance to
goal averaged over the final second) and ``flight_distance`` (path length, m).
"""
from __future__ import annotations

import numpy as np

METRICS = ("reached", "collided_drone", "collided_obstacle", "collided", "success",
           "final_distance", "flight_distance")


def metric_arrays(b: int, n: int, window: int) -> dict[str, np.ndarray]:
    """Fresh accumulators for B worlds of N drones."""
    return {
        "reached": np.zeros((b, n), dtype=bool),
        "collided_drone": np.zeros((b, n), dtype=bool),
        "collided_obstacle": np.zeros((b, n), dtype=bool),
        "flight_distance": np.zeros((b, n)),
        "final_sum": np.zeros((b, n)),
        "final_count": np.zeros(b, dtype=np.int64),
        "recent_distance": np.zeros((b, window, n)),
    }


def update(acc: dict[str, np.ndarray], *, step: np.ndarray, distance: np.ndarray,
           moved: np.ndarray, goal_radius: np.ndarray, new_drone: np.ndarray,
           new_obstacle: np.ndarray, grace_steps: int, final_start: int) -> None:
    """Fold one control step into ``acc`` in place.

    step: [B] control steps completed, this one included (1-based); distance: [B, N] to the
    goal (m); moved: [B, N] path length of this step (m); goal_radius: [B] (m);
    new_drone / new_obstacle: [B, N] counts of collisions that started this step.
    """
    window = acc["recent_distance"].shape[1]
    acc["recent_distance"][np.arange(len(step)), (step - 1) % window] = distance
    full = (step >= window)[:, None]
    mean_recent = acc["recent_distance"].mean(axis=1)
    acc["reached"] |= full & (mean_recent < goal_radius[:, None])
    counted = (step > grace_steps)[:, None]
    acc["collided_drone"] |= counted & (new_drone > 0)
    acc["collided_obstacle"] |= counted & (new_obstacle > 0)
    acc["flight_distance"] += moved
    final = step > final_start
    acc["final_sum"] += final[:, None] * distance
    acc["final_count"] += final


def summary(acc: dict[str, np.ndarray], distance: np.ndarray) -> dict[str, np.ndarray]:
    """Per-drone metrics [B, N]; ``distance`` [B, N] stands in where no final-second step
    was recorded (an episode truncated early)."""
    count = acc["final_count"][:, None]
    final = np.where(count > 0, acc["final_sum"] / np.maximum(count, 1), distance)
    collided = acc["collided_drone"] | acc["collided_obstacle"]
    return {
        "reached": acc["reached"].copy(),
        "collided_drone": acc["collided_drone"].copy(),
        "collided_obstacle": acc["collided_obstacle"].copy(),
        "collided": collided,
        "success": acc["reached"] & ~collided,
        "final_distance": final,
        "flight_distance": acc["flight_distance"].copy(),
    }
