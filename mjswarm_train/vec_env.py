"""``SwarmVecEnv``: an SB3 ``VecEnv`` over one batched ``SwarmCore`` (no dicts, no copies
of the world per slot).

Slots: every drone of every world is one slot, slot ``s = b * N + i`` (world b, drone i);
all slots share one policy (parameter sharing). Observations ``[B * N, D]`` float32 in the
env's ``ObservationLayout``; actions ``[B * N, 4]`` in [-1, 1], mapped to rotor commands
``0.5 * (a + 1)`` (``actions.py``).

SB3's VecEnv contract: a world whose episode ends (time limit or instability; this env has
no terminal states, every end is a truncation) is reset in the same ``step_wait`` call; its
slots report ``done=True``, ``info["terminal_observation"]`` (the last observation before
the reset), ``info["TimeLimit.truncated"] = True`` (so PPO bootstraps from the value of the
terminal observation), and SB3's ``info["episode"] = {"r", "l", "t"}`` plus
``info["metrics"]`` (the paper's per-drone episode metrics). The returned observation of a
done slot is the first of its next episode.

Optional collision replay (``replay.CollisionReplay``): a reset world may instead restart
from a stored pre-collision state. The curriculum sets ``collision_scale``.
"""
from __future__ import annotations

import time
from typing import Any, Sequence

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env.metrics import METRICS

from .actions import to_thrust
from .replay import CollisionReplay
from .stats import RolloutStats

FLOOR_HEIGHT = 0.05   # m, a drone whose observed altitude is below this counts as on the floor


class SwarmVecEnv(VecEnv):
    """B worlds x N drones of ``config`` as B*N SB3 slots (see the module docstring)."""

    def __init__(self, config: SwarmConfig, num_worlds: int,
                 replay: CollisionReplay | None = None) -> None:
        self.core = SwarmCore(config, num_worlds=num_worlds)
        self.num_worlds, self.num_drones = num_worlds, self.core.num_drones
        self.layout = self.core.layout
        self.replay = replay
        self.stats = RolloutStats()
        self.render_mode = None
        obs_space = spaces.Box(-np.inf, np.inf, shape=(self.layout.size,), dtype=np.float32)
        act_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        super().__init__(num_worlds * self.num_drones, obs_space, act_space)
        self._altitude = self.layout.own_field("altitude").start
        self._actions: np.ndarray | None = None
        self._returns = np.zeros((num_worlds, self.num_drones))
        self._lengths = np.zeros(num_worlds, dtype=np.int64)
        self._start_time = time.time()

    # ------------------------------------------------------------------ curriculum
    @property
    def collision_scale(self) -> float:
        return self.core.collision_scale

    @collision_scale.setter
    def collision_scale(self, value: float) -> None:
        self.core.collision_scale = value

    # ------------------------------------------------------------------ VecEnv
    def reset(self) -> np.ndarray:
        """New episodes in every world; seeded by ``seed()`` if it was called (world b of
        seed s draws from ``SeedSequence(s, (b,))``, as the env documents)."""
        seed = self._seeds[0]
        obs = self.core.reset(seed=seed)
        self._reset_seeds()
        self._returns[:] = 0.0
        self._lengths[:] = 0
        if self.replay is not None:
            worlds = np.arange(self.num_worlds)
            self.replay.on_episode_start(self.core, worlds, np.zeros(self.num_worlds, bool))
        return obs.reshape(self.num_envs, -1)

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seed the next ``reset``: one seed for the whole core (slot k reports seed + k)."""
        return super().seed(seed)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        b, n = self.num_worlds, self.num_drones
        thrust = to_thrust(self._actions.reshape(b, n, 4))
        self._actions = None
        obs, reward, done, info = self.core.step(thrust)
        self._returns += reward
        self._lengths += 1
        self.stats.add_step(reward, info["terms"], obs[..., self._altitude] < FLOOR_HEIGHT)
        if self.replay is not None:
            # a drone-drone or drone-cylinder contact started this step, per world
            started = (info["new_drone_collisions"] > 0) | (info["new_obstacle_collisions"] > 0)
            self.replay.on_step(self.core, started.any(axis=1))
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        dones = np.repeat(done, n)
        if done.any():
            obs = self._finish(obs, done, info, infos)
        return obs.reshape(self.num_envs, -1), reward.reshape(-1).astype(np.float32), \
            dones, infos

    def _finish(self, obs: np.ndarray, done: np.ndarray, info: dict,
                infos: list[dict[str, Any]]) -> np.ndarray:
        """Fill the SB3 infos of finished worlds and start their next episodes."""
        n = self.num_drones
        worlds = np.flatnonzero(done)
        metrics = info["metrics"]
        self.stats.add_episodes({k: metrics[k][worlds].reshape(-1) for k in METRICS},
                                self._returns[worlds].reshape(-1), len(worlds))
        elapsed = round(time.time() - self._start_time, 6)
        for w in worlds.tolist():
            length = int(self._lengths[w])
            for i in range(n):      # only finished worlds: once per episode, not per step
                infos[w * n + i].update({
                    "terminal_observation": obs[w, i].copy(),
                    "TimeLimit.truncated": True,
                    "episode": {"r": float(self._returns[w, i]), "l": length, "t": elapsed},
                    "metrics": {k: metrics[k][w, i].item() for k in METRICS},
                    "unstable": bool(info["unstable"][w]),
                })
        obs = obs.copy()
        restored = self.replay.draw(worlds) if self.replay is not None else {}
        fresh = [w for w in worlds.tolist() if w not in restored]
        if fresh:
            reset_obs = self.core.reset(worlds=fresh)
            obs[fresh] = reset_obs[fresh]
        for w, snap in restored.items():
            obs[w] = self.core.restore(snap, w)
        if self.replay is not None:
            self.replay.on_episode_start(self.core, worlds,
                                         np.isin(worlds, list(restored)))
        self._returns[worlds] = 0.0
        self._lengths[worlds] = 0
        return obs

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict[str, Any]:
        """Every world's snapshot plus the episode accumulators (for trainer checkpoints)."""
        return {"worlds": [self.core.snapshot(w) for w in range(self.num_worlds)],
                "returns": self._returns.copy(), "lengths": self._lengths.copy(),
                "collision_scale": self.core.collision_scale}

    def load_state_dict(self, state: dict[str, Any]) -> np.ndarray:
        """Restore ``state_dict()``; returns the current observations [B * N, D]."""
        if len(state["worlds"]) != self.num_worlds:
            raise ValueError(f"checkpoint holds {len(state['worlds'])} worlds; this env has "
                             f"{self.num_worlds}")
        obs = np.stack([self.core.restore(s, w) for w, s in enumerate(state["worlds"])])
        self._returns[:] = state["returns"]
        self._lengths[:] = state["lengths"]
        self.core.collision_scale = state["collision_scale"]
        return obs.reshape(self.num_envs, -1)

    # ------------------------------------------------------------------ VecEnv plumbing
    def close(self) -> None:
        pass

    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        value = getattr(self, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self):
        raise NotImplementedError("SwarmVecEnv does not render; use mjswarm_env's "
                                  "parallel_env(render_mode='rgb_array')")
