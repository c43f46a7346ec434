"""The paper's evaluation protocol in one call: ``evaluate(controller, config, episodes, seed)``.

Episodes run batched over B worlds of ``SwarmCore``. Episode ``e`` always starts from the
state that ``SwarmCore(config).reset(seed=episode_seed(seed, e))`` produces (it is made in a
one-world "seeder" core and moved into its batch slot with ``snapshot``/``restore``), so
per-episode results depend on ``(seed, e)`` only, never on B or on the slot an episode ran
in. Each batch starts with ``controller.reset(B, N)``; per control step the harness calls
``actions = controller(obs, core.world_state())``.

Metrics come from ``info["metrics"]`` at each episode's end (``metrics.py``): rates are means
over all drones of all episodes, distances means over drones. Inference time is the wall
time of the controller call alone (observation handed over -> actions returned), divided by
B: one call serves B worlds, so the figure is the cost of one control step of one world's
whole swarm when batched B wide.
"""
from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .config import SwarmConfig
from .controller import Controller
from .core import SwarmCore
from .metrics import METRICS

#: Aggregate keys: name -> per-drone metric it averages (the rates are fractions of drones).
AGGREGATES = {
    "success_rate": "success",
    "collision_rate": "collided",
    "drone_collision_rate": "collided_drone",
    "obstacle_collision_rate": "collided_obstacle",
    "reached_rate": "reached",
    "final_distance": "final_distance",
    "flight_distance": "flight_distance",
}


def episode_seed(seed: int, episode: int) -> int:
    """The reset seed of episode ``episode`` of an evaluation seeded ``seed`` (a uint32)."""
    return int(np.random.SeedSequence(seed, spawn_key=(episode,)).generate_state(1)[0])


@dataclass(frozen=True, kw_only=True)
class EpisodeResult:
    """One episode: its seed, scenario, length and per-drone metrics ([N] arrays)."""
    episode: int
    seed: int
    scenario: str
    steps: int                   # control steps until the episode ended
    unstable: bool               # MuJoCo reported the world unstable (truncated early)
    metrics: Mapping[str, np.ndarray]

    def to_dict(self) -> dict[str, Any]:
        return {"episode": self.episode, "seed": self.seed, "scenario": self.scenario,
                "steps": self.steps, "unstable": self.unstable,
                "metrics": {k: np.asarray(v).tolist() for k, v in self.metrics.items()}}


@dataclass(frozen=True, kw_only=True)
class Trajectory:
    """The recorded states of one episode, for pictures (T = control steps recorded).

    Row 0 is the state after reset, row t the state after control step t.
    """
    episode: int
    qpos: np.ndarray              # [T+1, N, 7] drone position (m) and quaternion (w, x, y, z)
    goal: np.ndarray              # [T+1, N, 3] m
    drone_contact: np.ndarray     # [T+1, N] bool, centre within collision range of a drone
    obstacle_contact: np.ndarray  # [T+1, N] bool, centre within collision range of a cylinder
    obstacle_xy: np.ndarray       # [M, 2] m, cylinder axes
    obstacle_radius: np.ndarray   # [M] m
    goal_radius: float            # m
    control_dt: float             # s between rows

    @property
    def position(self) -> np.ndarray:
        """[T+1, N, 3] drone positions (m)."""
        return self.qpos[..., :3]

    def collision_onsets(self, kind: str = "drone") -> np.ndarray:
        """[T+1, N] bool: a ``kind`` ("drone" or "obstacle") contact began at this row."""
        if kind not in ("drone", "obstacle"):
            raise ValueError(f"kind = {kind!r} is invalid; allowed: 'drone', 'obstacle'")
        c = self.drone_contact if kind == "drone" else self.obstacle_contact
        before = np.concatenate([np.zeros_like(c[:1]), c[:-1]])
        return c & ~before

    def save_npz(self, path: str | Path) -> None:
        np.savez_compressed(path, **{k: np.asarray(getattr(self, k)) for k in (
            "episode", "qpos", "goal", "drone_contact", "obstacle_contact", "obstacle_xy",
            "obstacle_radius", "goal_radius", "control_dt")})

    @classmethod
    def load_npz(cls, path: str | Path) -> "Trajectory":
        with np.load(path) as f:
            return cls(episode=int(f["episode"]), qpos=f["qpos"], goal=f["goal"],
                       drone_contact=f["drone_contact"], obstacle_contact=f["obstacle_contact"],
                       obstacle_xy=f["obstacle_xy"], obstacle_radius=f["obstacle_radius"],
                       goal_radius=float(f["goal_radius"]), control_dt=float(f["control_dt"]))


@dataclass(frozen=True, kw_only=True)
class EvaluationResult:
    """Per-episode results, inference timings and recorded trajectories of one evaluation."""
    controller: str
    config: SwarmConfig
    seed: int
    num_worlds: int
    episodes: tuple[EpisodeResult, ...]
    inference_ms: np.ndarray      # [steps] controller call time / B per control step (ms)
    trajectories: tuple[Trajectory, ...] = ()
    wall_seconds: float = 0.0

    def per_drone(self, metric: str) -> np.ndarray:
        """[episodes, N] values of one per-drone metric."""
        return np.stack([np.asarray(e.metrics[metric], dtype=float) for e in self.episodes])

    @property
    def aggregate(self) -> dict[str, float]:
        """The paper's metrics (means over drones and episodes) and inference statistics."""
        out = {name: float(self.per_drone(m).mean()) for name, m in AGGREGATES.items()}
        for name, m in AGGREGATES.items():
            out[f"{name}_episode_std"] = float(self.per_drone(m).mean(axis=1).std())
        t = self.inference_ms
        out.update(
            inference_ms_median=float(np.median(t)) if len(t) else float("nan"),
            inference_ms_p95=float(np.percentile(t, 95)) if len(t) else float("nan"),
            inference_ms_mean=float(np.mean(t)) if len(t) else float("nan"),
            episodes=len(self.episodes), drones=self.config.num_drones,
            unstable_episodes=sum(e.unstable for e in self.episodes))
        return out

    def table(self, title: str | None = None) -> str:
        """The paper-style Markdown table (one row)."""
        return format_table([(title or self.controller, self.aggregate)], "controller")

    def to_dict(self) -> dict[str, Any]:
        return {
            "controller": self.controller, "seed": self.seed, "num_worlds": self.num_worlds,
            "config": config_to_dict(self.config),
            "inference_note": "controller call time divided by num_worlds (one control step "
                              "of one world's swarm, batched num_worlds wide), in ms",
            "aggregate": self.aggregate, "wall_seconds": self.wall_seconds,
            "episodes": [e.to_dict() for e in self.episodes],
        }

    def save_json(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=1))
        return path


TABLE_COLUMNS = (("success", "success_rate", "{:.3f}"), ("collision", "collision_rate", "{:.3f}"),
                 ("drone coll.", "drone_collision_rate", "{:.3f}"),
                 ("obstacle coll.", "obstacle_collision_rate", "{:.3f}"),
                 ("final dist. (m)", "final_distance", "{:.2f}"),
                 ("flight dist. (m)", "flight_distance", "{:.2f}"),
                 ("inference ms (median / p95)", None, None), ("episodes", "episodes", "{}"))


def format_table(rows: Sequence[tuple[Any, Mapping[str, float]]], first: str) -> str:
    """Markdown table of aggregate dicts, one row per ``(label, aggregate)``."""
    head = [first] + [c[0] for c in TABLE_COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for label, agg in rows:
        cells = [str(label)]
        for _, key, fmt in TABLE_COLUMNS:
            cells.append(fmt.format(agg[key]) if key else
                         f"{agg['inference_ms_median']:.3f} / {agg['inference_ms_p95']:.3f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def config_to_dict(obj: Any) -> Any:
    """A config tree as plain JSON data (dataclasses -> dicts, tuples -> lists)."""
    if hasattr(obj, "__dataclass_fields__"):
        return {f: config_to_dict(getattr(obj, f)) for f in obj.__dataclass_fields__}
    if isinstance(obj, Mapping):
        return {str(k): config_to_dict(v) for k, v in obj.items()}
    if isinstance(obj, (tuple, list)):
        return [config_to_dict(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


class _Progress:
    """tqdm when installed, else a line on stderr every tenth of the episodes."""

    def __init__(self, total: int, enabled: bool, label: str) -> None:
        self.total, self.done, self._bar, self.enabled = total, 0, None, enabled
        self._next = 0
        if not enabled:
            return
        try:
            from tqdm.auto import tqdm
            self._bar = tqdm(total=total, desc=label, unit="episode")
        except ImportError:
            self._label = label

    def update(self, n: int) -> None:
        if not self.enabled or n == 0:
            return
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        elif self.done >= self._next or self.done == self.total:
            print(f"{self._label}: {self.done}/{self.total} episodes", file=sys.stderr)
            self._next = self.done + max(1, self.total // 10)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _record_set(record: int | Iterable[int], episodes: int) -> set[int]:
    if isinstance(record, bool):
        raise ValueError(f"record = {record!r} is invalid; allowed: a count or episode indices")
    if isinstance(record, (int, np.integer)):
        if record < 0:
            raise ValueError(f"record = {record} is invalid; allowed: a count >= 0")
        return set(range(min(int(record), episodes)))
    chosen = {int(e) for e in record}
    wrong = sorted(e for e in chosen if not 0 <= e < episodes)
    if wrong:
        raise ValueError(f"record episodes {wrong} do not exist; allowed: 0..{episodes - 1}")
    return chosen


def _check_int(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ValueError(f"{name} = {value!r} is invalid; allowed: an integer >= {lo}")
    return int(value)


def evaluate(controller: Controller, config: SwarmConfig, episodes: int, seed: int, *,
             num_worlds: int = 8, progress: bool = True, record: int | Iterable[int] = 0,
             name: str | None = None) -> EvaluationResult:
    """Run ``episodes`` episodes of ``config`` under ``controller``; see the module docstring.

    num_worlds: B, worlds stepped together (the last batch is padded with repeats of its
    last episode, whose results are dropped); record: the number of leading episodes, or the
    episode indices, whose ``Trajectory`` is kept; name: the controller's label in tables.
    """
    if not isinstance(config, SwarmConfig):
        raise ValueError(f"config = {config!r} is invalid; allowed: a SwarmConfig")
    episodes = _check_int("episodes", episodes, 1)
    seed = _check_int("seed", seed, 0)
    b_worlds = min(_check_int("num_worlds", num_worlds, 1), episodes)
    recorded = _record_set(record, episodes)
    core, seeder = SwarmCore(config, b_worlds), SwarmCore(config, 1)
    bar = _Progress(episodes, progress, name or type(controller).__name__)
    results: list[EpisodeResult] = []
    trajectories: list[Trajectory] = []
    timings: list[float] = []
    start = time.perf_counter()
    try:
        for first in range(0, episodes, b_worlds):
            ids = list(range(first, min(first + b_worlds, episodes)))
            res, traj, t = _run_batch(controller, core, seeder, ids, seed, recorded)
            results += res
            trajectories += traj
            timings += t
            bar.update(len(ids))
    finally:
        bar.close()
    return EvaluationResult(
        controller=name or type(controller).__name__, config=config, seed=seed,
        num_worlds=b_worlds, episodes=tuple(results),
        inference_ms=np.asarray(timings) * 1e3 / b_worlds,
        trajectories=tuple(sorted(trajectories, key=lambda tr: tr.episode)),
        wall_seconds=time.perf_counter() - start)


def _run_batch(controller: Controller, core: SwarmCore, seeder: SwarmCore, ids: list[int],
               seed: int, recorded: set[int]
               ) -> tuple[list[EpisodeResult], list[Trajectory], list[float]]:
    """Episodes ``ids`` (at most B) side by side until every one has ended."""
    b_worlds, n = core.num_worlds, core.num_drones
    obs = np.empty((b_worlds, n, core.obs_size), dtype=np.float32)
    for b in range(b_worlds):
        seeder.reset(seed=episode_seed(seed, ids[min(b, len(ids) - 1)]))
        obs[b] = core.restore(seeder.snapshot(0), world=b)
    real = np.arange(b_worlds) < len(ids)
    slots = [b for b in range(len(ids)) if ids[b] in recorded]
    rec: dict[int, dict[str, list]] = {b: _new_record(core, b) for b in slots}
    finished = np.zeros(b_worlds, dtype=bool)
    results: dict[int, EpisodeResult] = {}
    timings: list[float] = []
    controller.reset(b_worlds, n)
    while not finished[real].all():
        state = core.world_state()
        t0 = time.perf_counter()
        actions = controller(obs, state)
        timings.append(time.perf_counter() - t0)
        obs, _, done, info = core.step(actions)
        for b in slots:
            if not finished[b]:
                _append_record(rec[b], core, b)
        for b in np.flatnonzero(done & ~finished & real):
            results[b] = EpisodeResult(
                episode=ids[b], seed=episode_seed(seed, ids[b]), scenario=core.scenario(b),
                steps=int(core.arrays["step"][b]), unstable=bool(info["unstable"][b]),
                metrics={k: np.array(info["metrics"][k][b]) for k in METRICS})
        finished |= done
    trajectories = [_finish_record(rec[b], core, b, ids[b]) for b in slots]
    return [results[b] for b in range(len(ids))], trajectories, timings


def _new_record(core: SwarmCore, b: int) -> dict[str, list]:
    rec: dict[str, list] = {k: [] for k in ("qpos", "goal", "drone", "obstacle")}
    _append_record(rec, core, b)
    return rec


def _append_record(rec: dict[str, list], core: SwarmCore, b: int) -> None:
    n, a = core.num_drones, core.arrays
    rec["qpos"].append(core.datas[b].qpos[core.index.drone_qpos].reshape(n, 7).copy())
    rec["goal"].append(a["goal"][b].copy())
    rec["drone"].append(a["drone_contact"][b].any(axis=-1))
    rec["obstacle"].append(a["obstacle_contact"][b].any(axis=-1))


def _finish_record(rec: dict[str, list], core: SwarmCore, b: int, episode: int) -> Trajectory:
    a = core.arrays
    return Trajectory(
        episode=episode, qpos=np.stack(rec["qpos"]), goal=np.stack(rec["goal"]),
        drone_contact=np.stack(rec["drone"]), obstacle_contact=np.stack(rec["obstacle"]),
        obstacle_xy=a["obstacle_xy"][b].copy(), obstacle_radius=a["obstacle_radius"][b].copy(),
        goal_radius=float(a["goal_radius"][b]), control_dt=core.config.timing.control_dt)
