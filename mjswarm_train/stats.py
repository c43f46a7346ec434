"""Array-wise accumulators of what the trainer logs (no per-drone Python loops).

``RolloutStats`` sums the reward, each reward term and the floor contact over drone-steps,
and collects the paper's episode metrics of finished episodes; ``pop()`` returns means and
clears. Keys: ``reward``, ``terms/<name>`` (per drone-step), ``floor_fraction``,
``episode/<metric>`` (per drone, over episodes finished since the last pop),
``episode/return``, ``episodes``.
"""
from __future__ import annotations

import numpy as np

from mjswarm_env.metrics import METRICS


class RolloutStats:
    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self._sums: dict[str, float] = {}
        self._count = 0
        self._metric_sums: dict[str, float] = {}
        self._drone_episodes = 0
        self._episodes = 0
        self._floor = 0.0

    def add_step(self, reward: np.ndarray, terms: dict[str, np.ndarray],
                 on_floor: np.ndarray) -> None:
        """reward: [S] or [B, N]; terms: name -> same shape; on_floor: same shape, bool."""
        self._count += reward.size
        self._sums["reward"] = self._sums.get("reward", 0.0) + float(reward.sum())
        for name, value in terms.items():
            self._sums[f"terms/{name}"] = self._sums.get(f"terms/{name}", 0.0) + float(value.sum())
        self._floor += float(np.count_nonzero(on_floor))

    def add_episodes(self, metrics: dict[str, np.ndarray], returns: np.ndarray,
                     worlds: int) -> None:
        """metrics: name -> [E] per finished drone-episode; returns: [E]; worlds: count."""
        self._drone_episodes += returns.size
        self._episodes += worlds
        for name in METRICS:
            if name in metrics:
                self._metric_sums[name] = self._metric_sums.get(name, 0.0) + float(
                    np.asarray(metrics[name], dtype=np.float64).sum())
        self._metric_sums["return"] = self._metric_sums.get("return", 0.0) + float(returns.sum())

    @property
    def floor_fraction(self) -> float:
        return self._floor / self._count if self._count else 1.0

    def pop(self) -> dict[str, float]:
        out: dict[str, float] = {}
        if self._count:
            out.update({k: v / self._count for k, v in self._sums.items()})
            out["floor_fraction"] = self.floor_fraction
        if self._drone_episodes:
            out.update({f"episode/{k}": v / self._drone_episodes
                        for k, v in self._metric_sums.items()})
        out["episodes"] = float(self._episodes)
        self.clear()
        return out
