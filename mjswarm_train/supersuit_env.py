"""The SuperSuit path: PettingZoo ``ParallelEnv`` -> ``pettingzoo_env_to_vec_env_v1`` ->
``concat_vec_envs_v1(..., base_class="stable_baselines3")`` -> ``SuperSuitAdapter``.

Same slots and action mapping as ``SwarmVecEnv`` (slot ``s = b * N + i``, actions in
[-1, 1] -> rotor commands ``0.5 * (a + 1)``). The adapter fixes what SuperSuit leaves out
of SB3's VecEnv contract for this env:

- ``TimeLimit.truncated = True`` on every done slot (SuperSuit folds truncations into
  ``dones``; without it PPO would treat the 15 s time limit as a terminal state);
- the env's per-agent ``info["episode"]`` (the paper's metrics) moves to
  ``info["metrics"]`` and SB3's ``{"r", "l", "t"}`` takes its place;
- seeding: SuperSuit 3.11's ``SB3VecEnvWrapper.reset`` drops the seed, so ``reset`` seeds
  the concatenated env directly (copy j gets ``seed + j``, SuperSuit's rule; the direct
  VecEnv's world b uses ``SeedSequence(seed, (b,))`` instead, so only world 0 coincides).

It keeps every world in this process (``num_cpus=0``), so the curriculum can set each
copy's ``collision_scale``; collision replay needs the direct path.
"""
from __future__ import annotations

import time
import warnings

import numpy as np
import supersuit as ss
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnvWrapper

from mjswarm_env import SwarmConfig, SwarmParallelEnv

from .actions import to_thrust
from .stats import RolloutStats
from .vec_env import FLOOR_HEIGHT


class SuperSuitAdapter(VecEnvWrapper):
    """See the module docstring. ``venv`` is SuperSuit's ``SB3VecEnvWrapper``."""

    def __init__(self, venv, num_worlds: int, num_drones: int, layout) -> None:
        act_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        super().__init__(venv, action_space=act_space)
        self.num_worlds, self.num_drones, self.layout = num_worlds, num_drones, layout
        self.stats = RolloutStats()
        self.replay = None
        self._altitude = layout.own_field("altitude").start
        self._returns = np.zeros(self.num_envs)
        self._lengths = np.zeros(self.num_envs, dtype=np.int64)
        self._seed: int | None = None
        self._start = time.time()

    def get_attr(self, attr_name: str, indices=None):
        if attr_name == "render_mode":      # SuperSuit's wrapper does not answer it
            return [None] * (self.num_envs if indices is None else len(list(indices)))
        return super().get_attr(attr_name, indices)

    @property
    def _cores(self):
        return [v.par_env.core for v in self.venv.venv.vec_envs]

    @property
    def collision_scale(self) -> float:
        return self._cores[0].collision_scale

    @collision_scale.setter
    def collision_scale(self, value: float) -> None:
        for core in self._cores:
            core.collision_scale = value

    def seed(self, seed: int | None = None):
        self._seed = seed
        return [None if seed is None else seed + k for k in range(self.num_envs)]

    def reset(self) -> np.ndarray:
        obs, infos = self.venv.venv.reset(seed=self._seed)
        self.venv.reset_infos = infos
        self._seed = None
        self._returns[:] = 0.0
        self._lengths[:] = 0
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(to_thrust(np.asarray(actions)).astype(np.float32))

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self._returns += rewards
        self._lengths += 1
        names = infos[0].get("terms", {}).keys()
        terms = {k: np.array([info["terms"][k] for info in infos]) for k in names}
        # The observation of a done slot is already the next episode's: use the terminal one.
        last = np.stack([info.get("terminal_observation", o) for info, o in zip(infos, obs)])
        self.stats.add_step(rewards, terms, last[:, self._altitude] < FLOOR_HEIGHT)
        if dones.any():
            done = np.flatnonzero(dones)
            metrics = [infos[s].pop("episode", {}) for s in done]
            keys = metrics[0].keys() if metrics else ()
            self.stats.add_episodes({k: np.array([m[k] for m in metrics]) for k in keys},
                                    self._returns[done], len(done) // self.num_drones)
            for s, m in zip(done.tolist(), metrics):
                infos[s]["metrics"] = m
                infos[s]["TimeLimit.truncated"] = True
                infos[s]["episode"] = {"r": float(self._returns[s]),
                                       "l": int(self._lengths[s]),
                                       "t": round(time.time() - self._start, 6)}
            self._returns[done] = 0.0
            self._lengths[done] = 0
        return obs, rewards, dones, infos


class _FreshCopyEnv(SwarmParallelEnv):
    """Pickles as its config, so SuperSuit's copies (``concat_vec_envs_v1`` cloudpickles the
    env once per copy) are freshly built envs: a pickled ``SwarmCore`` loses the link
    between its cached array views and MuJoCo's memory (its rotations read zero)."""

    def __reduce__(self):
        return (_FreshCopyEnv, (self.config,))


def make_supersuit_vec_env(config: SwarmConfig, num_worlds: int) -> SuperSuitAdapter:
    """``num_worlds`` PettingZoo envs of ``config`` as one SB3 VecEnv of worlds x drones."""
    par = _FreshCopyEnv(config=config)
    vec = ss.pettingzoo_env_to_vec_env_v1(par)
    with warnings.catch_warnings():   # SuperSuit's wrapper has no render_mode attribute
        warnings.filterwarnings("ignore", message=".*render_mode.*")
        vec = ss.concat_vec_envs_v1(vec, num_worlds, num_cpus=0,
                                    base_class="stable_baselines3")
        return SuperSuitAdapter(vec, num_worlds, config.num_drones, par.layout)
