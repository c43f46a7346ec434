"""Collision replay (paper section III-D) on ``SwarmCore.snapshot`` / ``restore``.

Per world, a checkpoint (a ``WorldSnapshot``) every ``checkpoint_interval`` s of simulated
time; the last ``history`` s are kept. When a drone of a world starts a collision after
``min_time`` s, the newest checkpoint at least ``rewind`` s older than the collision is
stored as an event (at most one per ``event_spacing`` s of an episode; episodes that are
themselves replays store nothing). When a world's episode ends it restarts from a stored
event with probability ``replay_prob``; an event is dropped after ``max_replays`` replays
and the oldest is dropped when ``capacity`` is exceeded. It adds no physics: a replayed
world is exactly the world that was snapshotted.

All decisions are vectorised over worlds except the MuJoCo snapshot/restore calls, which
are per world (one call each, never per drone). Randomness: one ``numpy.random.Generator``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mjswarm_env import SwarmCore, WorldSnapshot

from .config import ReplaySection


@dataclass
class ReplayEvent:
    """A stored world state and how often it was replayed."""
    snapshot: WorldSnapshot
    step: int                 # control step of the episode the snapshot was taken at
    replays: int = 0


class CollisionReplay:
    """The replay buffer and the per-world checkpoint history of one ``SwarmCore``."""

    def __init__(self, config: ReplaySection, control_dt: float, num_worlds: int,
                 rng: np.random.Generator) -> None:
        self.config = config
        self.num_worlds = num_worlds
        self.rng = rng
        self.interval = max(1, round(config.checkpoint_interval / control_dt))  # steps
        self.keep = max(1, math.ceil(config.history / config.checkpoint_interval))
        self.rewind = round(config.rewind / control_dt)
        self.min_step = round(config.min_time / control_dt)
        self.spacing = round(config.event_spacing / control_dt)
        self.enabled = config.mode == "always"
        self.buffer: list[ReplayEvent] = []
        self.history: list[list[tuple[int, WorldSnapshot]]] = [[] for _ in range(num_worlds)]
        self.last_event = np.full(num_worlds, -10**9, dtype=np.int64)
        self.is_replay = np.zeros(num_worlds, dtype=bool)
        self.counters = {"events_stored": 0, "replays_started": 0, "events_retired": 0,
                         "events_evicted": 0}

    # ------------------------------------------------------------------ switching on
    def update_enabled(self, floor_fraction: float) -> None:
        """``mode="auto"``: switch on (for good) once the drones can fly, i.e. the fraction
        of drone-steps on the floor fell below ``enable_floor_fraction``."""
        if self.config.mode == "auto" and not self.enabled \
                and floor_fraction < self.config.enable_floor_fraction:
            self.enabled = True

    # ------------------------------------------------------------------ recording
    def on_episode_start(self, core: SwarmCore, worlds: np.ndarray, replayed: np.ndarray) -> None:
        """Worlds that just started an episode (fresh, or ``replayed`` from the buffer)."""
        steps = core.arrays["step"]
        for b, rep in zip(worlds.tolist(), replayed.tolist()):
            self.history[b] = [(int(steps[b]), core.snapshot(b))]
            self.last_event[b] = -10**9
            self.is_replay[b] = rep

    def on_step(self, core: SwarmCore, new_collision: np.ndarray) -> None:
        """After ``core.step`` (before any reset). new_collision: [B] bool, a collision
        started in the world this step."""
        steps = core.arrays["step"]
        due = np.flatnonzero(steps % self.interval == 0)
        for b in due.tolist():
            hist = self.history[b]
            hist.append((int(steps[b]), core.snapshot(b)))
            if len(hist) > self.keep + 1:
                del hist[0]
        if not self.enabled:
            return
        store = (new_collision & ~self.is_replay & (steps > self.min_step)
                 & (steps - self.last_event >= self.spacing))
        for b in np.flatnonzero(store).tolist():
            target = int(steps[b]) - self.rewind
            older = [(s, snap) for s, snap in self.history[b] if s <= target]
            if not older:
                continue
            s, snap = older[-1]
            self.buffer.append(ReplayEvent(snapshot=snap, step=s))
            self.last_event[b] = steps[b]
            self.counters["events_stored"] += 1
            if len(self.buffer) > self.config.capacity:
                del self.buffer[0]
                self.counters["events_evicted"] += 1

    # ------------------------------------------------------------------ replaying
    def draw(self, worlds: np.ndarray) -> dict[int, WorldSnapshot]:
        """For worlds about to start a new episode: which restart from which stored event.

        Returns ``{world: snapshot}`` for the replayed ones; the others need a fresh reset.
        Retires an event after ``max_replays``.
        """
        if not self.enabled or not self.buffer or len(worlds) == 0:
            return {}
        chosen: dict[int, WorldSnapshot] = {}
        replay = self.rng.random(len(worlds)) < self.config.replay_prob
        for b in worlds[replay].tolist():
            if not self.buffer:
                break
            k = int(self.rng.integers(len(self.buffer)))
            event = self.buffer[k]
            event.replays += 1
            chosen[b] = event.snapshot
            self.counters["replays_started"] += 1
            if event.replays >= self.config.max_replays:
                del self.buffer[k]
                self.counters["events_retired"] += 1
        return chosen

    # ------------------------------------------------------------------ reporting, state
    def stats(self) -> dict[str, float]:
        """Counters since the start, buffer size, and whether replay is on."""
        return {**{k: float(v) for k, v in self.counters.items()},
                "buffer_size": float(len(self.buffer)), "enabled": float(self.enabled),
                "replay_worlds": float(self.is_replay.mean())}

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue exactly (pickled into trainer checkpoints)."""
        return {"buffer": self.buffer, "history": self.history,
                "last_event": self.last_event.copy(), "is_replay": self.is_replay.copy(),
                "enabled": self.enabled, "counters": dict(self.counters),
                "rng": self.rng.bit_generator.state}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.buffer = list(state["buffer"])
        self.history = [list(h) for h in state["history"]]
        self.last_event = np.array(state["last_event"], dtype=np.int64)
        self.is_replay = np.array(state["is_replay"], dtype=bool)
        self.enabled = bool(state["enabled"])
        self.counters = dict(state["counters"])
        self.rng.bit_generator.state = state["rng"]
