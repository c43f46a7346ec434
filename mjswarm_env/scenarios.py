"""Training scenarios: where the goals are at the start of an episode.

A scenario is a function ``(rng, occupied_cells, obstacle_radius, num_drones, config)
-> (goals [N, 3] in metres, goal-reached radius in metres)``. To add one, write such a
function and register it in ``SCENARIOS``; ``mix`` draws one of the registered training
scenarios per episode with equal probability.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from . import arena
from .config import ScenarioConfig

GoalFn = Callable[[np.random.Generator, np.ndarray, float, int, ScenarioConfig],
                  tuple[np.ndarray, float]]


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


SCENARIOS: dict[str, GoalFn] = {"random_goals": random_goals, "same_goal": same_goal}


def draw(name: str, rng: np.random.Generator) -> str:
    """The scenario of one episode: ``name`` itself, or for ``mix`` one drawn uniformly."""
    if name == "mix":
        keys = sorted(SCENARIOS)
        return keys[int(rng.integers(len(keys)))]
    return name
