"""Evaluation with the paper's metrics (section IV) of any ``mjswarm_env.Controller``.

``evaluate(controller, config, episodes, seed)`` runs ``episodes`` episodes of
``config.num_drones`` drones in batches of up to ``max_worlds`` worlds of one
``SwarmCore`` (world b of batch k seeded ``SeedSequence(seed + k, (b,))``), collision
penalties at full scale, and returns per-drone means:
``success``, ``collision`` (any drone or cylinder collision after the grace period),
``collision_drone``, ``collision_obstacle``, ``reached``, ``final_distance`` (m, mean over
the final second), ``flight_distance`` (m), ``inference_ms`` (controller time per call,
for the whole batch) and ``episodes``.
"""
from __future__ import annotations

import time

import numpy as np

from mjswarm_env import Controller, SwarmConfig, SwarmCore

RESULT_KEYS = ("success", "collision", "collision_drone", "collision_obstacle", "reached",
               "final_distance", "flight_distance")


def evaluate(controller: Controller, config: SwarmConfig, episodes: int = 100,
             seed: int = 0, max_worlds: int = 16) -> dict[str, float]:
    """See the module docstring."""
    if episodes < 1:
        raise ValueError(f"episodes = {episodes!r} is invalid; allowed: an integer >= 1")
    config = config.replace(reward=config.reward.__class__(
        weights=dict(config.reward.weights), shaping_scale=config.reward.shaping_scale,
        collision_scale=1.0, proximity_range=config.reward.proximity_range))
    collected: dict[str, list[np.ndarray]] = {k: [] for k in RESULT_KEYS}
    calls, seconds = 0, 0.0
    done_episodes, batch = 0, 0
    core: SwarmCore | None = None
    while done_episodes < episodes:
        worlds = min(max_worlds, episodes - done_episodes)
        if core is None or core.num_worlds != worlds:
            core = SwarmCore(config, num_worlds=worlds)
        obs = core.reset(seed=seed + batch)
        controller.reset(worlds, core.num_drones)
        finished = np.zeros(worlds, dtype=bool)
        while not finished.all():
            start = time.perf_counter()
            action = controller(obs, core.world_state())
            seconds += time.perf_counter() - start
            calls += 1
            obs, _, done, info = core.step(action)
            new = done & ~finished
            if new.any():
                m = info["metrics"]
                rows = {"success": m["success"], "collision": m["collided"],
                        "collision_drone": m["collided_drone"],
                        "collision_obstacle": m["collided_obstacle"], "reached": m["reached"],
                        "final_distance": m["final_distance"],
                        "flight_distance": m["flight_distance"]}
                for k, v in rows.items():
                    collected[k].append(np.asarray(v, dtype=np.float64)[new].reshape(-1))
                finished |= new
        done_episodes += worlds
        batch += 1
    out = {k: float(np.concatenate(v).mean()) for k, v in collected.items()}
    out["inference_ms"] = 1e3 * seconds / max(calls, 1)
    out["episodes"] = float(done_episodes)
    return out
