"""Where the training time goes: ``python -m mjswarm_train.profile --preset cpu``.

Runs a few PPO iterations of a preset (``key=value`` overrides allowed) and splits the
wall time into the env (``step_wait`` of the VecEnv, including resets, replay and the
VecNormalize wrapper), the policy forward passes during collection (the rest of the
rollout: SB3's per-step work is almost all forward pass), and the PPO update. Prints
drone-steps per second end to end and the split. A benchmark, not a test.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time

import torch
from stable_baselines3.common.callbacks import BaseCallback

from .presets import PRESETS, resolve
from .trainer import Trainer


class _Timer(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.rollout = self.update = 0.0
        self._end: float | None = None

    def _on_rollout_start(self) -> None:
        now = time.perf_counter()
        if self._end is not None:
            self.update += now - self._end
        self._start = now

    def _on_rollout_end(self) -> None:
        self._end = time.perf_counter()
        self.rollout += self._end - self._start

    def _on_step(self) -> bool:
        return True


def profile(preset: str, overrides: list[str], iterations: int) -> dict[str, float]:
    config = resolve(preset=preset, overrides=[
        *overrides, "run.eval_every=0", "run.checkpoint_every=0"])
    total = config.rollout_size * (iterations + 1)
    with tempfile.TemporaryDirectory() as tmp:
        trainer = Trainer(config, tmp, console=False)
        env, env_time = trainer.venv, [0.0]
        inner = env.step_wait

        def timed_step_wait():
            t0 = time.perf_counter()
            out = inner()
            env_time[0] += time.perf_counter() - t0
            return out

        env.step_wait = timed_step_wait
        timer = _Timer()
        callbacks = trainer.callbacks()
        callbacks.callbacks.append(timer)
        start = time.perf_counter()
        trainer.model.learn(total, callback=callbacks)
        wall = time.perf_counter() - start
    steps = trainer.model.num_timesteps
    return {"preset": preset, "drone_steps": steps, "wall_s": wall,
            "drone_steps_per_s": steps / wall,
            "env_s": env_time[0], "policy_and_sb3_rollout_s": timer.rollout - env_time[0],
            "update_s": timer.update, "other_s": wall - timer.rollout - timer.update,
            "env_drone_steps_per_s": steps / env_time[0],
            "threads": torch.get_num_threads()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m mjswarm_train.profile",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", choices=PRESETS, default="cpu")
    p.add_argument("--iterations", type=int, default=6, help="PPO iterations to time")
    p.add_argument("overrides", nargs="*", metavar="section.key=value")
    args = p.parse_args(argv)
    result = profile(args.preset, args.overrides, args.iterations)
    w = result["wall_s"]
    print(json.dumps(result, indent=2))
    print(f"env {100 * result['env_s'] / w:.0f} %, policy forward + SB3 rollout "
          f"{100 * result['policy_and_sb3_rollout_s'] / w:.0f} %, PPO update "
          f"{100 * result['update_s'] / w:.0f} %, other {100 * result['other_s'] / w:.0f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
