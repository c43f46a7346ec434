"""Evaluation with the paper's metrics through the benchmark's own harness.

``evaluate(controller, config, episodes, seed)`` is ``mjswarm_env.evaluation.evaluate``
(episode e starts from ``episode_seed(seed, e)``, independent of the batch width) without
its progress bar, returning its ``aggregate``: ``success_rate``, ``collision_rate``,
``drone_collision_rate``, ``obstacle_collision_rate``, ``reached_rate``,
``final_distance`` (m), ``flight_distance`` (m), their per-episode standard deviations,
``inference_ms_*`` (controller time per control step of one world) and ``episodes``.
"""
from __future__ import annotations

from mjswarm_env import Controller, SwarmConfig
from mjswarm_env.evaluation import evaluate as harness_evaluate


def evaluate(controller: Controller, config: SwarmConfig, episodes: int = 100,
             seed: int = 0, num_worlds: int = 16) -> dict[str, float]:
    """See the module docstring."""
    result = harness_evaluate(controller, config, episodes, seed, num_worlds=num_worlds,
                              progress=False)
    return {k: float(v) for k, v in result.aggregate.items()}
