"""A short episode with the hover controller: prints the episode metrics, writes pictures.

``python -m mjswarm_env --help`` lists the options. The trainer's CLI will take this role
over once a trained policy exists.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from .baselines import HoverController
from .config import SwarmConfig
from .metrics import METRICS
from .pettingzoo_env import SwarmParallelEnv


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m mjswarm_env", description=__doc__,
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--num-drones", type=int, default=8)
    p.add_argument("--obstacle-density", type=float, default=0.2)
    p.add_argument("--obstacle-size", type=float, default=0.6, help="diameter (m)")
    p.add_argument("--scenario", default="mix", help="random_goals, same_goal or mix")
    p.add_argument("--seconds", type=float, default=3.0, help="episode length (s)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("demo"),
                   help="folder for final.png and episode.gif")
    p.add_argument("--no-render", action="store_true", help="skip the pictures")
    return p.parse_args(argv)


def run(args: argparse.Namespace) -> dict:
    config = SwarmConfig.from_kwargs(
        num_drones=args.num_drones, obstacle_density=args.obstacle_density,
        obstacle_size=args.obstacle_size, scenario=args.scenario,
        episode_steps=max(1, round(args.seconds / 0.01)))
    env = SwarmParallelEnv(config, render_mode=None if args.no_render else "rgb_array")
    controller = HoverController(env.layout)
    obs, _ = env.reset(seed=args.seed)
    frames, infos, steps = [], {}, 0
    start = time.perf_counter()
    try:
        while env.agents:
            batch = np.stack([obs[a] for a in env.agents])
            actions = dict(zip(env.agents, controller(batch)))
            obs, _, _, _, infos = env.step(actions)
            steps += 1
            if not args.no_render and steps % 4 == 0:
                frames.append(env.render())
        elapsed = time.perf_counter() - start
        if not args.no_render:
            import imageio.v3 as iio
            args.out.mkdir(parents=True, exist_ok=True)
            iio.imwrite(args.out / "final.png", frames[-1])
            iio.imwrite(args.out / "episode.gif", frames, duration=40, loop=0)
    finally:
        env.close()
    per_drone = [infos[a]["episode"] for a in env.possible_agents]
    summary = {k: float(np.mean([d[k] for d in per_drone])) for k in METRICS}
    summary["control_steps"] = steps
    summary["wall_seconds"] = elapsed
    return summary


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    summary = run(args)
    print(f"hover controller, {args.num_drones} drones, {args.seconds:g} s, "
          f"density {args.obstacle_density:g}, obstacle size {args.obstacle_size:g} m")
    print(json.dumps(summary, indent=2))
    if not args.no_render:
        print(f"wrote {args.out / 'final.png'} and {args.out / 'episode.gif'}")
