"""Scenarios: where the goals are when an episode starts, and how they move.

A scenario is a small class with ``start(world) -> (goals [N, 3] m, goal radius m)`` and,
for moving goals, ``advance(world, goals) -> new goals or None`` called after every control
step. ``world`` is a ``WorldView`` of one world: its generator, obstacle cells, clock and a
small float vector ``state`` that the scenario may use as it likes (it is part of the
world's snapshot). To add a scenario, copy one of the classes below and register an
instance in ``SCENARIOS``.

Training scenarios (drawn by ``mix``): ``random_goals``, ``same_goal``. Unseen test
scenarios (paper IV-F): ``swap_goals``, ``pursuit_evasion``, ``dynamic_same_goal``. Goals
stay in free space: on free cell centres, or on curves that keep ``goal_clearance`` from
every cylinder and 0.5 m from the walls.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import arena
from .config import ScenarioConfig

STATE_SIZE = 12          # per-world scenario state: next event, curve start/steps, 3 points
NEXT, CURVE_START, CURVE_STEPS, CURVE = 0, 1, 2, slice(3, 12)
TRAINING = ("random_goals", "same_goal")
WALL_MARGIN = 0.5        # m, moving goals stay this far from the walls


@dataclass
class WorldView:
    """What a scenario sees of one world."""
    rng: np.random.Generator
    occupied: np.ndarray          # [M] occupied cell indices (arena.CELL_CENTERS)
    obstacle_radius: float        # m
    num_drones: int
    config: ScenarioConfig
    control_dt: float             # s
    step: int                     # control steps completed in this episode
    state: np.ndarray             # [STATE_SIZE] view into the core's arrays

    def steps_after(self, seconds: tuple[float, float]) -> int:
        """Control steps until an event drawn uniformly in ``seconds`` (low, high)."""
        return self.step + max(1, round(self.rng.uniform(*seconds) / self.control_dt))

    def free_point(self) -> np.ndarray:
        """A random free cell centre at a height drawn from ``goal_z``; [3] m."""
        cells = arena.free_cells(self.occupied)
        if len(cells) == 0:
            raise ValueError("no free cell for a goal; lower obstacle_density")
        xy = arena.CELL_CENTERS[cells[self.rng.integers(len(cells))]]
        return np.array([*xy, self.rng.uniform(*self.config.goal_z)])


def random_goals(rng: np.random.Generator, occupied: np.ndarray, radius: float, n: int,
                 config: ScenarioConfig) -> tuple[np.ndarray, float]:
    """Each drone its own goal on a free cell centre, z uniform in ``goal_z``."""
    goals = arena.sample_points(rng, arena.free_cells(occupied), n, config.goal_z, 0.0)
    return goals, config.random_goal_radius


def same_goal(rng: np.random.Generator, occupied: np.ndarray, radius: float, n: int,
              config: ScenarioConfig) -> tuple[np.ndarray, float]:
    """One shared goal at the free point farthest from obstacles and walls."""
    goal = arena.farthest_free_point(rng, occupied, radius, config.goal_z)
    return np.tile(goal, (n, 1)), config.same_goal_radius


class Scenario:
    """A static scenario; subclasses with moving goals set ``dynamic`` and ``advance``."""
    name = ""
    dynamic = False

    def start(self, w: WorldView) -> tuple[np.ndarray, float]:
        raise NotImplementedError

    def advance(self, w: WorldView, goals: np.ndarray) -> np.ndarray | None:
        return None


class RandomGoals(Scenario):
    name = "random_goals"

    def start(self, w: WorldView) -> tuple[np.ndarray, float]:
        return random_goals(w.rng, w.occupied, w.obstacle_radius, w.num_drones, w.config)


class SameGoal(Scenario):
    name = "same_goal"

    def start(self, w: WorldView) -> tuple[np.ndarray, float]:
        return same_goal(w.rng, w.occupied, w.obstacle_radius, w.num_drones, w.config)


class SwapGoals(Scenario):
    """Random goals, shuffled among the drones every ``change_interval`` seconds."""
    name = "swap_goals"
    dynamic = True

    def start(self, w: WorldView) -> tuple[np.ndarray, float]:
        w.state[NEXT] = w.steps_after(w.config.change_interval)
        return random_goals(w.rng, w.occupied, w.obstacle_radius, w.num_drones, w.config)

    def advance(self, w: WorldView, goals: np.ndarray) -> np.ndarray | None:
        if w.step < w.state[NEXT]:
            return None
        w.state[NEXT] = w.steps_after(w.config.change_interval)
        order = w.rng.permutation(w.num_drones)
        if w.num_drones > 1 and np.array_equal(order, np.arange(w.num_drones)):
            order = np.roll(order, 1)           # a shuffle that moves nothing is no event
        return goals[order]


class DynamicSameGoal(Scenario):
    """One shared goal that jumps to another free cell every ``change_interval`` seconds."""
    name = "dynamic_same_goal"
    dynamic = True

    def start(self, w: WorldView) -> tuple[np.ndarray, float]:
        w.state[NEXT] = w.steps_after(w.config.change_interval)
        return np.tile(w.free_point(), (w.num_drones, 1)), w.config.same_goal_radius

    def advance(self, w: WorldView, goals: np.ndarray) -> np.ndarray | None:
        if w.step < w.state[NEXT]:
            return None
        w.state[NEXT] = w.steps_after(w.config.change_interval)
        point = w.free_point()
        for _ in range(16):                      # another cell than the current one
            if np.linalg.norm(point[:2] - goals[0, :2]) > 0.5:
                break
            point = w.free_point()
        return np.tile(point, (w.num_drones, 1))


def bezier(points: np.ndarray, t: np.ndarray | float) -> np.ndarray:
    """Degree-2 Bezier curve of control points [3, 3] at t in [0, 1]: [..., 3]."""
    t = np.asarray(t, dtype=float)[..., None]
    return (1 - t) ** 2 * points[0] + 2 * (1 - t) * t * points[1] + t * t * points[2]


class PursuitEvasion(Scenario):
    """A shared goal flying along random degree-2 Bezier curves, a new one every
    ``curve_duration`` seconds, each at most ``max_travel`` long (control polygon bound)."""
    name = "pursuit_evasion"
    dynamic = True
    samples = 32                                  # points checked along a candidate curve
    tries = 50

    def start(self, w: WorldView) -> tuple[np.ndarray, float]:
        goal = w.free_point()
        self._new_curve(w, goal)
        return np.tile(goal, (w.num_drones, 1)), w.config.same_goal_radius

    def advance(self, w: WorldView, goals: np.ndarray) -> np.ndarray | None:
        t = (w.step - w.state[CURVE_START]) / w.state[CURVE_STEPS]
        points = w.state[CURVE].reshape(3, 3)
        if t >= 1.0:
            self._new_curve(w, points[2])
            t, points = 0.0, w.state[CURVE].reshape(3, 3)
        return np.tile(bezier(points, min(t, 1.0)), (w.num_drones, 1))

    def _new_curve(self, w: WorldView, start: np.ndarray) -> None:
        cfg = w.config
        curve = np.tile(start, (3, 1))            # fallback: hold still for one period
        for _ in range(self.tries):
            end = start + np.append(w.rng.uniform(-1, 1, 2) * cfg.max_travel / 2, 0.0)
            end[2] = w.rng.uniform(*cfg.goal_z)
            mid = 0.5 * (start + end) + np.append(w.rng.uniform(-1, 1, 2), 0.0)
            mid[2] = w.rng.uniform(*cfg.goal_z)
            candidate = np.stack([start, mid, end])
            polygon = np.linalg.norm(np.diff(candidate, axis=0), axis=1).sum()
            if polygon <= cfg.max_travel and self._free(w, candidate):
                curve = candidate
                break
        w.state[CURVE] = curve.reshape(-1)
        w.state[CURVE_START] = w.step
        w.state[CURVE_STEPS] = max(1, round(cfg.curve_duration / w.control_dt))

    def _free(self, w: WorldView, curve: np.ndarray) -> bool:
        path = bezier(curve, np.linspace(0.0, 1.0, self.samples))
        inside = np.all(np.abs(path[:, :2]) <= arena.ROOM_HALF - WALL_MARGIN)
        centers = arena.CELL_CENTERS[w.occupied]
        clear = arena.clearance(path[:, :2], centers, w.obstacle_radius)
        return bool(inside and np.all(clear >= w.config.goal_clearance))


SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    RandomGoals(), SameGoal(), SwapGoals(), DynamicSameGoal(), PursuitEvasion())}


def draw(name: str, rng: np.random.Generator) -> str:
    """The scenario of one episode: ``name`` itself, or for ``mix`` one of ``TRAINING``."""
    if name == "mix":
        return TRAINING[int(rng.integers(len(TRAINING)))]
    return name
