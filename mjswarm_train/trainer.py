"""One training run: build the VecEnv, the PPO model and the callbacks from a
``TrainConfig``, train (or resume), evaluate, export.

Run directory ``RUN/``::

    config.yaml        the resolved configuration (``--config RUN/config.yaml`` repeats it)
    progress.csv       one row per PPO iteration: swarm/* (reward, terms/*, episode/*),
                       replay/*, time/* (drone_steps_per_s, rollout_s, update_s), train/*
                       (SB3's losses), eval/* (when an evaluation ran)
    tb/                TensorBoard event files of the same scalars
    eval.jsonl         one JSON line per periodic evaluation (paper metrics)
    checkpoints/       step_<n>/{model.zip, state.pkl} and ``latest`` (see checkpoint.py)
    policy/            the final export: policy.safetensors + policy.json (see export.py)
    summary.json       final evaluation of the export, steps, wall time
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import KVWriter, Logger, TensorBoardOutputFormat
from stable_baselines3.common.vec_env import VecNormalize

from . import checkpoint as ckpt
from .callbacks import (CurriculumCallback, PeriodicCallback, StatsCallback,
                        ThreadsCallback)
from .config import TrainConfig
from .curriculum import collision_scale
from .evaluate import evaluate
from .export import PolicyController, atomic_write_bytes, export_policy
from .live import LiveController
from .logging_utils import AppendingCSV
from .policy import policy_kwargs
from .presets import dump
from .replay import CollisionReplay
from .supersuit_env import make_supersuit_vec_env
from .vec_env import SwarmVecEnv

EVAL_SEED_OFFSET = 1_000_003


def make_env(config: TrainConfig):
    """(base VecEnv, wrapped VecEnv the model sees, replay or None)."""
    swarm = config.env.swarm_config()
    replay = None
    if config.vec_env.backend == "direct":
        if config.replay.mode != "off":
            replay = CollisionReplay(config.replay, swarm.timing.control_dt,
                                     config.vec_env.num_worlds,
                                     np.random.default_rng([config.run.seed, 7]))
        base = SwarmVecEnv(swarm, config.vec_env.num_worlds, replay=replay)
    else:
        base = make_supersuit_vec_env(swarm, config.vec_env.num_worlds)
    venv = base
    if config.vec_env.normalize_obs or config.vec_env.normalize_reward:
        venv = VecNormalize(base, norm_obs=config.vec_env.normalize_obs,
                            norm_reward=config.vec_env.normalize_reward,
                            clip_obs=config.vec_env.clip_obs, gamma=config.ppo.gamma)
    return base, venv, replay


class LinearSchedule:
    """SB3 learning-rate schedule ``lr * progress_remaining`` (picklable)."""

    def __init__(self, lr: float) -> None:
        self.lr = lr

    def __call__(self, progress_remaining: float) -> float:
        return self.lr * progress_remaining


def make_model(config: TrainConfig, venv, layout) -> PPO:
    p = config.ppo
    lr = LinearSchedule(p.learning_rate) if p.lr_schedule == "linear" else p.learning_rate
    return PPO("MlpPolicy", venv, learning_rate=lr, n_steps=p.n_steps,
               batch_size=p.batch_size, n_epochs=p.n_epochs, gamma=p.gamma,
               gae_lambda=p.gae_lambda, clip_range=p.clip_range, ent_coef=p.ent_coef,
               vf_coef=p.vf_coef, max_grad_norm=p.max_grad_norm, target_kl=p.target_kl,
               policy_kwargs=policy_kwargs(config.policy, layout), seed=config.run.seed,
               device="cpu", verbose=0)


class ConsoleSummary(KVWriter):
    """One compact line per ``every_s`` seconds instead of SB3's full table."""

    KEYS = (("time/total_timesteps", "steps", "{:.0f}"),
            ("time/drone_steps_per_s", "steps/s", "{:.0f}"),
            ("swarm/reward", "reward", "{:.4f}"),
            ("swarm/episode/success", "success", "{:.2f}"),
            ("swarm/episode/collided", "collision", "{:.2f}"),
            ("swarm/episode/final_distance", "dist", "{:.2f}"),
            ("eval/success_rate", "eval_success", "{:.2f}"))

    def __init__(self, every_s: float = 30.0) -> None:
        self.every_s, self._last = every_s, -1e9

    def write(self, key_values, key_excluded, step=0) -> None:
        now = time.time()
        if now - self._last < self.every_s and "eval/success_rate" not in key_values:
            return
        self._last = now
        parts = [f"{label}={fmt.format(key_values[k])}" for k, label, fmt in self.KEYS
                 if isinstance(key_values.get(k), (int, float))]
        print("[mjswarm-train] " + " ".join(parts), file=sys.stderr, flush=True)

    def close(self) -> None:
        pass


class Trainer:
    """See the module docstring. ``Trainer(config, run_dir).train()`` or
    ``Trainer.resume(run_dir).train()``."""

    def __init__(self, config: TrainConfig, run_dir: str | Path, *, console: bool = True,
                 progress: bool = True, _checkpoint: Path | None = None) -> None:
        self.config, self.run_dir = config, Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        torch.set_num_threads(config.run.threads)
        self.base, self.venv, self.replay = make_env(config)
        self.layout = self.base.layout
        self.normalizer = self.venv if isinstance(self.venv, VecNormalize) else None
        self.last_eval = self.last_checkpoint = 0
        self.console = console
        self.progress = progress and console and config.run.progress_bar
        if _checkpoint is None:
            atomic_write_bytes(self.run_dir / "config.yaml", dump(config).encode())
            self.model = make_model(config, self.venv, self.layout)
        else:
            self.model = PPO.load(_checkpoint / "model.zip", env=self.venv, device="cpu",
                                  force_reset=False)
            self._load_state(ckpt.load_state(_checkpoint))
        self.model.set_logger(self._logger())

    # ------------------------------------------------------------------ resume
    @classmethod
    def resume(cls, run_dir: str | Path, **kwargs: Any) -> "Trainer":
        """Continue ``run_dir`` from its latest checkpoint with its saved config."""
        from .presets import resolve
        run_dir = Path(run_dir)
        if not (run_dir / "config.yaml").is_file():
            raise ValueError(f"{str(run_dir)!r} is not a run directory (no config.yaml)")
        config = resolve(path=run_dir / "config.yaml")
        return cls(config, run_dir, _checkpoint=ckpt.latest_checkpoint(run_dir), **kwargs)

    def state(self) -> dict[str, Any]:
        """Everything besides ``model.zip`` that the next rollout depends on."""
        state: dict[str, Any] = {"rng": ckpt.rng_state(), "last_eval": self.last_eval,
                                 "timesteps": self.model.num_timesteps}
        if isinstance(self.base, SwarmVecEnv):
            state["env"] = self.base.state_dict()
        if self.replay is not None:
            state["replay"] = self.replay.state_dict()
        if self.normalizer is not None:
            n = self.normalizer
            state["normalizer"] = {"obs_rms": n.obs_rms, "ret_rms": n.ret_rms,
                                   "returns": n.returns, "old_obs": n.old_obs,
                                   "old_reward": n.old_reward}
        return state

    def _load_state(self, state: dict[str, Any]) -> None:
        if "env" in state:
            self.base.load_state_dict(state["env"])
        if self.replay is not None and "replay" in state:
            self.replay.load_state_dict(state["replay"])
        if self.normalizer is not None and "normalizer" in state:
            for k, v in state["normalizer"].items():
                setattr(self.normalizer, k, v)
        self.last_eval = self.last_checkpoint = int(state["timesteps"])
        self.last_eval = int(state["last_eval"])
        ckpt.set_rng_state(state["rng"])

    # ------------------------------------------------------------------ pieces
    def _logger(self) -> Logger:
        formats: list[KVWriter] = [AppendingCSV(self.run_dir / "progress.csv"),
                                   TensorBoardOutputFormat(str(self.run_dir / "tb"))]
        if self.console:
            formats.append(ConsoleSummary())
        return Logger(str(self.run_dir), formats)

    def evaluate_live(self, episodes: int | None = None) -> dict[str, float]:
        """The live model on fresh worlds, collision penalties at full scale."""
        torch.set_num_threads(self.config.run.rollout_threads)
        result = evaluate(LiveController(self.model, self.normalizer),
                          self.config.eval_swarm_config(),
                          episodes or self.config.run.eval_episodes,
                          seed=self.config.run.seed + EVAL_SEED_OFFSET)
        torch.set_num_threads(self.config.run.threads)
        return result

    def _periodic_eval(self, timesteps: int) -> None:
        result = self.evaluate_live()
        for k, v in result.items():
            self.model.logger.record(f"eval/{k}", v)
        with open(self.run_dir / "eval.jsonl", "a") as f:
            f.write(json.dumps({"timesteps": timesteps, **result}) + "\n")

    def save_checkpoint(self, timesteps: int | None = None) -> Path:
        return ckpt.save_checkpoint(self.run_dir, self.model, self.state(),
                                    self.config.run.keep_checkpoints)

    def callbacks(self) -> CallbackList:
        run = self.config.run
        return CallbackList([
            ThreadsCallback(run.rollout_threads, run.threads),
            CurriculumCallback(self.config.curriculum, self.base),
            StatsCallback(self.base, self.replay),
            PeriodicCallback(run.eval_every, self._periodic_eval, last=self.last_eval),
            # last at a rollout start: the saved state is exactly what the next rollout uses
            PeriodicCallback(run.checkpoint_every, self.save_checkpoint,
                             last=self.last_checkpoint),
        ])

    # ------------------------------------------------------------------ the run
    def learn(self, total_timesteps: int | None = None) -> None:
        """Train until ``total_timesteps`` (default ``run.total_timesteps``) drone-steps."""
        target = self.config.run.total_timesteps if total_timesteps is None else total_timesteps
        remaining = target - self.model.num_timesteps
        if remaining <= 0:
            return
        self.base.collision_scale = collision_scale(self.config.curriculum,
                                                    self.model.num_timesteps)
        fresh = self.model.num_timesteps == 0
        self.model.learn(remaining, callback=self.callbacks(), reset_num_timesteps=fresh,
                         progress_bar=self.progress)

    def train(self, final_episodes: int | None = None) -> dict[str, Any]:
        """Learn, checkpoint, export to ``RUN/policy``, evaluate the export; returns the
        summary (also written to ``RUN/summary.json``)."""
        start = time.time()
        steps0 = self.model.num_timesteps
        self.learn()
        wall = time.time() - start
        self.save_checkpoint()
        policy_dir = self.export()
        torch.set_num_threads(self.config.run.rollout_threads)
        result = evaluate(PolicyController.load(policy_dir), self.config.eval_swarm_config(),
                          final_episodes or self.config.run.eval_episodes,
                          seed=self.config.run.seed + EVAL_SEED_OFFSET)
        summary = {"name": self.config.name, "timesteps": self.model.num_timesteps,
                   "wall_s_this_session": wall,
                   "drone_steps_per_s_this_session":
                       (self.model.num_timesteps - steps0) / max(wall, 1e-9),
                   "final_eval": result, "policy": str(policy_dir)}
        atomic_write_bytes(self.run_dir / "summary.json",
                           json.dumps(summary, indent=2).encode())
        return summary

    def export(self, out_dir: str | Path | None = None) -> Path:
        return export_policy(self.model, self.config, self.layout,
                             out_dir or self.run_dir / "policy", normalizer=self.normalizer)
