"""The PettingZoo face: ``SwarmCore`` with one world, per-agent dicts at the edge only.

Agents are ``drone_0`` ... ``drone_{N-1}``. Observations and actions are float32 boxes
(see ``layout.py`` and the README). Episodes end by truncation after ``episode_steps``
control steps (or when MuJoCo reports the world unstable); collisions never terminate.
"""
from __future__ import annotations

import functools
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from .config import SwarmConfig
from .core import SwarmCore
from .metrics import METRICS
from .render import HumanViewer, OffscreenRenderer

RENDER_MODES = ("rgb_array", "human")


class SwarmParallelEnv(ParallelEnv):
    metadata = {"name": "mjswarm_v0", "render_modes": list(RENDER_MODES), "render_fps": 100,
                "is_parallelizable": True}

    def __init__(self, config: SwarmConfig | None = None, render_mode: str | None = None,
                 **kwargs: Any) -> None:
        if config is not None and kwargs:
            raise ValueError(f"pass either config or keyword options, not both "
                             f"(got {sorted(kwargs)})")
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode = {render_mode!r} is invalid; allowed: None, "
                             f"{', '.join(map(repr, RENDER_MODES))}")
        self.config = config if config is not None else SwarmConfig.from_kwargs(**kwargs)
        self.render_mode = render_mode
        self.core = SwarmCore(self.config, num_worlds=1)
        self.layout = self.core.layout
        self.possible_agents = [f"drone_{i}" for i in range(self.config.num_drones)]
        self.agents: list[str] = []
        self._agent_set: set[str] = set()
        self.metadata = {**self.metadata,
                         "render_fps": round(1.0 / self.config.timing.control_dt)}
        self._viewer: OffscreenRenderer | HumanViewer | None = None

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Box:
        return spaces.Box(-np.inf, np.inf, shape=(self.layout.size,), dtype=np.float32)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Box:
        return spaces.Box(0.0, 1.0, shape=(4,), dtype=np.float32)

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs = self.core.reset(seed=seed)[0]
        self.agents = list(self.possible_agents)
        self._agent_set = set(self.agents)
        infos = {a: {"scenario": self.core.scenario(0)} for a in self.agents}
        return dict(zip(self.agents, obs)), infos

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        if actions.keys() != self._agent_set:
            missing = [a for a in self.agents if a not in actions]
            unknown = [a for a in actions if a not in self._agent_set]
            raise ValueError(f"actions must have one entry per live agent; missing "
                             f"{missing}, unknown {unknown}")
        try:
            batch = np.array([actions[a] for a in self.agents], dtype=np.float64)
        except ValueError:
            batch = np.empty(0)     # ragged: reported below
        if batch.shape != (len(self.agents), 4):
            bad = {a: np.shape(actions[a]) for a in self.agents if np.size(actions[a]) != 4}
            raise ValueError(f"each action must hold 4 rotor commands; got shapes {bad}")
        obs, reward, done, info = self.core.step(batch[None])
        truncated = bool(done[0])
        # Per-agent dicts at the edge only, built from bulk .tolist() conversions.
        names = list(info["terms"])
        rows = np.stack([info["terms"][k][0] for k in names], axis=1).tolist()
        infos = {a: {"terms": dict(zip(names, row))} for a, row in zip(self.agents, rows)}
        if truncated:
            episode = {k: info["metrics"][k][0].tolist() for k in METRICS}
            for i, a in enumerate(self.agents):
                infos[a]["episode"] = {k: episode[k][i] for k in METRICS}
                infos[a]["unstable"] = bool(info["unstable"][0])
        observations = dict(zip(self.agents, obs[0]))
        rewards = dict(zip(self.agents, reward[0].tolist()))
        terminations = dict.fromkeys(self.agents, False)
        truncations = dict.fromkeys(self.agents, truncated)
        if truncated:
            self.agents = []
            self._agent_set = set()
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            return None
        model, data = self.core.models[0], self.core.datas[0]
        if self._viewer is None:
            index = self.core.index
            self._viewer = (OffscreenRenderer(model, index=index)
                            if self.render_mode == "rgb_array" else HumanViewer(model, data, index))
        return self._viewer.render(data) if self.render_mode == "rgb_array" \
            else self._viewer.render()

    def state(self) -> np.ndarray:
        """Global state: every drone's observation, flattened [N * D]."""
        return self.core.arrays["obs"][0].reshape(-1).copy()

    def close(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


def parallel_env(**kwargs: Any) -> SwarmParallelEnv:
    """The swarm as a PettingZoo ``ParallelEnv``; keywords as ``SwarmConfig.from_kwargs``
    plus ``render_mode`` and ``config``."""
    return SwarmParallelEnv(**kwargs)


def env(**kwargs: Any):
    """The swarm as a PettingZoo AEC env (PettingZoo's parallel-to-AEC conversion)."""
    return parallel_to_aec(parallel_env(**kwargs))
