"""SB3 callbacks of the trainer; each does one job at a rollout boundary.

Order matters only in that ``CheckpointCallback`` runs last at a rollout start (after the
curriculum has set the scale), so that a resumed run starts exactly where it was saved.
"""
from __future__ import annotations

import json
import time
from typing import Callable

import torch
from stable_baselines3.common.callbacks import BaseCallback

from .curriculum import collision_scale
from .config import CurriculumSection


class ThreadsCallback(BaseCallback):
    """``rollout_threads`` torch threads while collecting, ``train_threads`` for updates
    (tiny per-step batches run fastest on one thread; the update uses all cores)."""

    def __init__(self, rollout_threads: int, train_threads: int) -> None:
        super().__init__()
        self.rollout_threads, self.train_threads = rollout_threads, train_threads

    def _on_rollout_start(self) -> None:
        torch.set_num_threads(self.rollout_threads)

    def _on_rollout_end(self) -> None:
        torch.set_num_threads(self.train_threads)

    def _on_step(self) -> bool:
        return True


class CurriculumCallback(BaseCallback):
    """Sets the env's ``collision_scale`` from SB3's step counter before every rollout."""

    def __init__(self, config: CurriculumSection, env) -> None:
        super().__init__()
        self.config, self.env = config, env

    def _on_rollout_start(self) -> None:
        self.env.collision_scale = collision_scale(self.config, self.model.num_timesteps)

    def _on_step(self) -> bool:
        return True


class StatsCallback(BaseCallback):
    """Logs the rollout's reward, reward terms, floor fraction, episode metrics, replay
    statistics, collision scale and throughput under ``swarm/``, ``replay/``, ``time/``."""

    def __init__(self, env, replay=None) -> None:
        super().__init__()
        self.env, self.replay = env, replay
        self._t_rollout = self._t_train = self._t_last = 0.0
        self._steps_last = 0

    def _on_training_start(self) -> None:
        self._t_last = time.perf_counter()
        self._steps_last = self.model.num_timesteps
        self._t_end = None

    def _on_rollout_start(self) -> None:
        now = time.perf_counter()
        if self._t_end is not None:
            self._t_train = now - self._t_end
        self._t_start = now

    def _on_rollout_end(self) -> None:
        now = time.perf_counter()
        self._t_end = now
        self._t_rollout = now - self._t_start
        stats = self.env.stats.pop()
        if self.replay is not None:
            self.replay.update_enabled(stats.get("floor_fraction", 1.0))
            for k, v in self.replay.stats().items():
                self.logger.record(f"replay/{k}", v)
        for k, v in stats.items():
            self.logger.record(f"swarm/{k}", v)
        self.logger.record("swarm/collision_scale", self.env.collision_scale)
        steps = self.model.num_timesteps - self._steps_last
        elapsed = now - self._t_last
        self.logger.record("time/drone_steps_per_s", steps / max(elapsed, 1e-9))
        self.logger.record("time/rollout_s", self._t_rollout)
        self.logger.record("time/update_s", self._t_train)
        self._t_last, self._steps_last = now, self.model.num_timesteps

    def _on_step(self) -> bool:
        return True


class PeriodicCallback(BaseCallback):
    """Calls ``fn(timesteps)`` at the first rollout start at or after every ``every``
    drone-steps (``every = 0``: never); ``last`` is the step of the previous call."""

    def __init__(self, every: int, fn: Callable[[int], None], last: int = 0) -> None:
        super().__init__()
        self.every, self.fn, self.last = every, fn, last

    def _on_rollout_start(self) -> None:
        t = self.model.num_timesteps
        if self.every and t - self.last >= self.every:
            self.last = t
            self.fn(t)

    def _on_step(self) -> bool:
        return True


def write_json(path, data) -> None:
    from pathlib import Path
    from .export import atomic_write_bytes
    atomic_write_bytes(Path(path), json.dumps(data, indent=2).encode())
