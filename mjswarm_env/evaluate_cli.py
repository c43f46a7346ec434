"""``mjswarm-eval``: evaluate a controller on a configuration, print the paper-style table.

Writes ``results.json`` (and, with ``--video`` / ``--plot``, a video and a top-down map of the
first episode) to ``--out``; with ``--sweep PARAM`` runs the evaluation over a grid of PARAM
and writes ``sweep_PARAM.json`` and ``sweep_PARAM.png``. Also ``python -m
mjswarm_env.evaluate_cli``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

from . import registry
from .config import SCENARIOS, SwarmConfig
from .controller import Controller
from .evaluation import evaluate
from .sweeps import DEFAULT_GRIDS, sweep

CAMERAS = ("swarm", "overview", "top")    # video.CAMERAS, without importing the render stack

INFERENCE_NOTE = ("inference: wall time of the controller call divided by the {b} worlds it "
                  "serves (ms per control step of one world's {n}-drone swarm)")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mjswarm-eval", description=__doc__,
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    who = p.add_mutually_exclusive_group()
    who.add_argument("--controller", default="hover",
                     help="a registered controller (see --list-controllers) or "
                          "'package.module:factory'")
    who.add_argument("--policy", type=Path, help="a trained policy file (needs mjswarm_train)")
    p.add_argument("--list-controllers", action="store_true", help="list names and exit")
    env = p.add_argument_group("configuration")
    env.add_argument("--num-drones", type=int, default=8)
    env.add_argument("--num-neighbors", type=int, default=2)
    env.add_argument("--obstacle-density", type=float, default=0.2)
    env.add_argument("--obstacle-size", type=float, default=0.6, help="diameter (m)")
    env.add_argument("--scenario", default="mix",
                     help=f"one of {', '.join(SCENARIOS)}")
    env.add_argument("--thrust-noise", type=float, default=1.0)
    env.add_argument("--sensor-noise", type=float, default=1.0)
    env.add_argument("--episode-steps", type=int, default=1500, help="control steps (100 Hz)")
    run = p.add_argument_group("evaluation")
    run.add_argument("--episodes", type=int, default=20)
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--num-worlds", type=int, default=8, help="worlds stepped together")
    run.add_argument("--out", type=Path, default=Path("eval"), help="output folder")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    pics = p.add_argument_group("pictures (the 'render' extra)")
    pics.add_argument("--video", choices=("gif", "mp4"), nargs="?", const="gif",
                      help="write a video of the first episode (mp4 needs imageio-ffmpeg)")
    pics.add_argument("--camera", default="swarm", choices=CAMERAS,
                      help="swarm: framed on the flown volume; overview/top: scene cameras")
    pics.add_argument("--plot", action="store_true",
                      help="write a top-down trajectory map of the first episode")
    sw = p.add_argument_group("scaling sweep")
    sw.add_argument("--sweep", choices=sorted(DEFAULT_GRIDS), help="parameter to vary")
    sw.add_argument("--values", help="comma-separated values (default: the paper's grid)")
    return p


def config_from_args(args: argparse.Namespace) -> SwarmConfig:
    return SwarmConfig.from_kwargs(
        num_drones=args.num_drones, num_neighbors=args.num_neighbors,
        obstacle_density=args.obstacle_density, obstacle_size=args.obstacle_size,
        scenario=args.scenario, thrust_noise=args.thrust_noise,
        sensor_noise=args.sensor_noise, episode_steps=args.episode_steps)


def controller_factory(args: argparse.Namespace) -> tuple[str, Callable[[SwarmConfig],
                                                                         Controller]]:
    """(label, config -> controller) for ``--controller`` or ``--policy``."""
    if args.policy is not None:
        return f"policy {args.policy.name}", lambda c: registry.load_policy(str(args.policy), c)
    return args.controller, lambda c: registry.make_controller(args.controller, c)


def parse_values(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--values {text!r} is invalid; allowed: numbers separated by "
                         f"commas, e.g. 1,2,4,8") from None


def describe(config: SwarmConfig, episodes: int, seed: int) -> str:
    seconds = config.timing.episode_steps * config.timing.control_dt
    return (f"{config.num_drones} drones, K = {config.observation.num_neighbors}, density "
            f"{config.obstacles.density:g}, obstacle size {config.obstacles.size:g} m, "
            f"scenario {config.scenario.name}, {episodes} episodes of {seconds:g} s, "
            f"seed {seed}")


def run(args: argparse.Namespace) -> list[Path]:
    """Evaluate as ``args`` say; print the table; return the files written."""
    config = config_from_args(args)
    label, factory = controller_factory(args)
    progress = not args.no_progress
    if args.sweep:
        values = None if args.values is None else parse_values(args.values)
        result = sweep(factory, config, args.sweep, values, episodes=args.episodes,
                       seed=args.seed, num_worlds=args.num_worlds, progress=progress,
                       name=label)
        print(f"{label}: sweep over {args.sweep}; base {describe(config, args.episodes, args.seed)}")
        print(result.table())
        b = result.results[0].num_worlds
        print(INFERENCE_NOTE.format(b=b, n="N"))
        stem = args.out / f"sweep_{args.sweep}"
        return [result.save_json(stem.with_suffix(".json")), result.plot(stem.with_suffix(".png"))]
    pictures = args.video is not None or args.plot
    result = evaluate(factory(config), config, args.episodes, args.seed,
                      num_worlds=args.num_worlds, progress=progress,
                      record=1 if pictures else 0, name=label)
    print(f"{label}: {describe(config, args.episodes, args.seed)}")
    print(result.table())
    print(INFERENCE_NOTE.format(b=result.num_worlds, n=config.num_drones))
    written = [result.save_json(args.out / "results.json")]
    if pictures:
        trajectory = result.trajectories[0]
        if args.plot:
            from .plots import plot_trajectory
            written.append(plot_trajectory(trajectory, args.out / "trajectory.png",
                                           title=f"{label}, episode 0"))
        if args.video:
            from .video import VideoOptions, save_video
            written.append(save_video(trajectory, config, args.out / f"episode0.{args.video}",
                                      VideoOptions(camera=args.camera)))
    return written


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.list_controllers:
        print("\n".join(registry.controller_names()))
        return 0
    if args.values is not None and not args.sweep:
        parser.error("--values needs --sweep PARAM")
    if args.sweep and (args.video or args.plot):
        parser.error("--video and --plot apply to a single evaluation, not to --sweep")
    try:
        written = run(args)
    except (ValueError, RuntimeError) as exc:
        parser.error(str(exc))
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
