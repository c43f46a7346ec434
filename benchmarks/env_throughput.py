"""Environment throughput, measured side by side in one run (drone-steps per second).

For each swarm size N it times, interleaved over several repeats:
  raw        MuJoCo alone on exactly the env's compiled model: the same substeps per
             control step, a wrench written to ``xfrc_applied`` before each, nothing else;
  core/B     the batched core with B worlds (random actions, episode resets included);
  parallel   the PettingZoo ParallelEnv (dicts in and out);
  supersuit  PettingZoo -> SuperSuit -> SB3 VecEnv (only if supersuit is installed);
  trainer/B  the trainer's own SB3 VecEnv over the batched core with B worlds (only if
             mjswarm_train's dependencies are installed).
Every figure is single-process, single-thread: drone-steps/s per core. Ratios are to
``raw`` of the same N in the same run. Results go to ``benchmarks/results/`` as JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from datetime import datetime, timezone
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from mjswarm_env import SwarmConfig, SwarmCore, parallel_env  # noqa: E402
from mjswarm_env import crazyflie as cf  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"


def config_for(n: int, episode_steps: int) -> SwarmConfig:
    return SwarmConfig.from_kwargs(num_drones=n, num_neighbors=2, obstacle_density=0.2,
                                   obstacle_size=0.6, episode_steps=episode_steps)


def time_raw(cfg: SwarmConfig, steps: int) -> float:
    """MuJoCo alone on the env's model; returns drone-steps/s."""
    core = SwarmCore(cfg, 1)
    core.reset(seed=0)
    model, data = core.models[0], core.datas[0]
    xfrc = data.xfrc_applied[core.index.drone_bodies]
    wrench = np.zeros((cfg.num_drones, 6))
    wrench[:, 2] = cf.MASS * cf.GRAVITY
    start = time.perf_counter()
    for _ in range(steps):
        for _ in range(cfg.timing.substeps):
            xfrc[:] = wrench
            mujoco.mj_step(model, data)
    return steps * cfg.num_drones / (time.perf_counter() - start)


def time_core(cfg: SwarmConfig, worlds: int, steps: int) -> float:
    core = SwarmCore(cfg, worlds)
    core.reset(seed=0)
    actions = np.random.default_rng(0).uniform(0.3, 0.75, (16, worlds, cfg.num_drones, 4))
    start = time.perf_counter()
    for t in range(steps):
        _, _, done, _ = core.step(actions[t % 16])
        if done.any():
            core.reset(worlds=np.flatnonzero(done))
    return steps * worlds * cfg.num_drones / (time.perf_counter() - start)


def time_parallel(cfg: SwarmConfig, steps: int) -> float:
    env = parallel_env(config=cfg)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    for _ in range(steps):
        if not env.agents:
            env.reset()
        env.step({a: rng.uniform(0.3, 0.75, 4) for a in env.agents})
    return steps * cfg.num_drones / (time.perf_counter() - start)


def time_supersuit(cfg: SwarmConfig, steps: int) -> float | None:
    try:
        import supersuit as ss
    except ImportError:
        return None
    vec = ss.pettingzoo_env_to_vec_env_v1(parallel_env(config=cfg))
    vec = ss.concat_vec_envs_v1(vec, 1, num_cpus=0, base_class="stable_baselines3")
    vec.reset()
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    for _ in range(steps):
        vec.step(rng.uniform(0.3, 0.75, (vec.num_envs, 4)).astype(np.float32))
    elapsed = time.perf_counter() - start
    vec.close()
    return steps * cfg.num_drones / elapsed


def time_trainer_vec(cfg: SwarmConfig, worlds: int, steps: int) -> float | None:
    try:
        from mjswarm_train.vec_env import SwarmVecEnv
    except ImportError:
        return None
    vec = SwarmVecEnv(cfg, worlds)
    vec.seed(0)
    vec.reset()
    actions = np.random.default_rng(0).uniform(-0.4, 0.5, (16, vec.num_envs, 4)).astype(
        np.float32)
    start = time.perf_counter()
    for t in range(steps):
        vec.step(actions[t % 16])
    elapsed = time.perf_counter() - start
    vec.close()
    return steps * vec.num_envs / elapsed


def measure(n: int, args: argparse.Namespace) -> dict:
    cfg = config_for(n, args.episode_steps)
    # Keep every measurement about equally long: fewer steps for big batches.
    budget = args.drone_steps
    runs = {"raw": lambda: time_raw(cfg, max(20, budget // n)),
            "parallel": lambda: time_parallel(cfg, max(20, budget // n)),
            "supersuit": lambda: time_supersuit(cfg, max(20, budget // n))}
    for b in args.worlds:
        runs[f"core/B={b}"] = (lambda b=b: time_core(cfg, b, max(20, budget // (n * b))))
    trainer_b = max(args.worlds)
    runs[f"trainer/B={trainer_b}"] = lambda: time_trainer_vec(
        cfg, trainer_b, max(20, budget // (n * trainer_b)))
    samples: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(args.repeats):                      # interleaved repeats
        for name, fn in runs.items():
            value = fn()
            if value is not None:
                samples[name].append(value)
    medians = {k: statistics.median(v) for k, v in samples.items() if v}
    return {"num_drones": n, "median": medians, "samples": samples,
            "ratio_to_raw": {k: v / medians["raw"] for k, v in medians.items()}}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--drones", type=int, nargs="+", default=[1, 8, 32, 128])
    p.add_argument("--worlds", type=int, nargs="+", default=[1, 16, 64])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--drone-steps", type=int, default=40_000,
                   help="drone-steps per measurement (sets the number of control steps)")
    p.add_argument("--episode-steps", type=int, default=200,
                   help="episode length, short so that resets are part of the figure")
    p.add_argument("--out", type=Path, default=None, help="JSON file (default: results/)")
    args = p.parse_args()
    rows = [measure(n, args) for n in args.drones]
    names = list(rows[0]["median"])
    print(f"drone-steps/s per core (median of {args.repeats}), ratio to raw MuJoCo; "
          f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}")
    print("| N | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 1) + "|")
    for r in rows:
        cells = [f"{r['median'][k]:,.0f} ({r['ratio_to_raw'][k]:.2f})" if k in r["median"]
                 else "—" for k in names]
        print(f"| {r['num_drones']} | " + " | ".join(cells) + " |")
    out = args.out or RESULTS / f"env_throughput_{datetime.now(timezone.utc):%Y%m%dT%H%M%S}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()},
                               "mujoco": mujoco.__version__, "cores": os.cpu_count(),
                               "rows": rows}, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
