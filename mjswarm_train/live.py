"""The live SB3 model as an ``mjswarm_env.Controller`` (for evaluation during training)."""
from __future__ import annotations

import numpy as np

from mjswarm_env import WorldState

from .actions import to_thrust


class LiveController:
    """``__call__(obs[B, N, D], state) -> [B, N, 4]`` rotor commands from ``model``'s mean
    action, after ``normalizer`` (a ``VecNormalize``, statistics not updated) if given."""

    def __init__(self, model, normalizer=None) -> None:
        self.model, self.normalizer = model, normalizer

    def reset(self, num_worlds: int, num_drones: int) -> None:
        """Memoryless policy."""

    def policy_actions(self, obs: np.ndarray) -> np.ndarray:
        """SB3's deterministic (clipped) actions in [-1, 1] for obs [..., D]: [..., 4]."""
        flat = np.asarray(obs, dtype=np.float32).reshape(-1, obs.shape[-1])
        if self.normalizer is not None:
            flat = self.normalizer.normalize_obs(flat)
        action, _ = self.model.predict(flat, deterministic=True)
        return action.reshape(*obs.shape[:-1], -1)

    def __call__(self, obs: np.ndarray, state: WorldState | None = None) -> np.ndarray:
        return to_thrust(self.policy_actions(obs).astype(np.float64))
