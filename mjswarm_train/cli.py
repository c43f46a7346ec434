"""``mjswarm-train``: train a swarm policy with PPO from a preset or a YAML file.

Examples::

    mjswarm-train --preset quick                       # one drone, no obstacles, minutes
    mjswarm-train --preset cpu run.total_timesteps=2e7 --run-dir runs/base
    mjswarm-train --config my.yaml policy.hidden=32 ppo.n_epochs=2
    mjswarm-train --resume runs/base                   # continue from the last checkpoint
    mjswarm-train --preset paper --print-config        # show the resolved config, exit
    mjswarm-train --evaluate runs/base/policy --episodes 100
"""
from __future__ import annotations

import argparse
import json
import sys
from datetime import datetime
from pathlib import Path

from mjswarm_env.evaluation import format_table

from .presets import PRESETS, dump, preset_text, resolve

EPILOG = """\
overrides:
  section.key=value pairs after the options, applied in order after the preset or file;
  values are YAML (1e6, [64, 64], true, {distance: 2.0}); nested keys work for
  env.reward_weights.<term>=<weight>. Unknown sections or keys, and invalid values, are
  rejected with the list of what is allowed. Sections:
    env        num_drones, num_neighbors, obstacle_density, obstacle_size, scenario,
               thrust_noise, sensor_noise, episode_steps, reward_weights, shaping_scale
    vec_env    backend (direct|supersuit), num_worlds, normalize_obs, normalize_reward,
               clip_obs
    policy     kind (attention|mlp), hidden, heads, activation, head_layers,
               separate_critic, log_std_init, ortho_init
    ppo        learning_rate, lr_schedule (constant|linear), n_steps, batch_size, n_epochs, gamma, gae_lambda, clip_range,
               ent_coef, vf_coef, max_grad_norm, target_kl
    replay     mode (auto|always|off), checkpoint_interval, history, rewind, min_time,
               event_spacing, capacity, replay_prob, max_replays, enable_floor_fraction
    curriculum start_scale, ramp_steps
    run        total_timesteps, seed, threads, rollout_threads, eval_every, eval_episodes,
               checkpoint_every, keep_checkpoints, progress_bar
  Step counts are drone-steps (one slot of one world for one control step).

presets: quick (1 drone, no obstacles: learns to reach a goal in minutes), cpu (8 drones,
  20 % obstacles, a small attention model for a 2-core machine), paper (the paper's
  sizes and PPO settings), deploy (the on-board model: hidden 10, one head).
  --show-preset NAME prints one.

run directory: config.yaml, progress.csv, tb/ (tensorboard --logdir RUN/tb), eval.jsonl,
  checkpoints/, policy/ (policy.safetensors + policy.json), summary.json.
"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mjswarm-train", description=__doc__.split("\n\n")[0].replace("``", ""),
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", choices=PRESETS, help="a shipped preset (default: quick)")
    src.add_argument("--config", metavar="FILE", help="a YAML config file")
    src.add_argument("--resume", metavar="RUN_DIR",
                     help="continue RUN_DIR from its latest checkpoint with its config.yaml "
                          "(overrides are not allowed: the run continues exactly)")
    src.add_argument("--show-preset", choices=PRESETS, metavar="NAME",
                     help="print a preset's YAML and exit")
    src.add_argument("--evaluate", metavar="POLICY_DIR",
                     help="evaluate an exported policy (RUN/policy) and exit")
    p.add_argument("--run-dir", metavar="DIR",
                   help="where to write the run (default: runs/<name>-<date-time>)")
    p.add_argument("--print-config", action="store_true",
                   help="print the resolved config and exit")
    p.add_argument("--episodes", type=int, default=100,
                   help="episodes for --evaluate and the final evaluation (default 100)")
    p.add_argument("--episode-steps", type=int, default=None,
                   help="with --evaluate: control steps per episode (default: the policy's "
                        "training env; the paper's is 1500)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("overrides", nargs="*", metavar="section.key=value",
                   help="config overrides (see below)")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return _run(args, parser)
    except ValueError as err:
        print(f"mjswarm-train: error: {err}", file=sys.stderr)
        return 2


def _run(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.show_preset:
        print(preset_text(args.show_preset), end="")
        return 0
    if args.evaluate:
        from .evaluate import evaluate
        from .export import PolicyController, load_policy
        from .config import EnvSection
        _, spec = load_policy(args.evaluate)
        env = EnvSection(**spec["env"])
        if args.episode_steps is not None:
            env = EnvSection(**{**spec["env"], "episode_steps": args.episode_steps})
        result = evaluate(PolicyController.load(args.evaluate), env.swarm_config(),
                          args.episodes, seed=0)
        print(json.dumps(result, indent=2))
        print(format_table([(args.evaluate, result)], "policy"))
        return 0
    if args.resume:
        if args.overrides:
            raise ValueError("--resume continues a run exactly; overrides "
                             f"{args.overrides} are not allowed (start a new run instead)")
        from .trainer import Trainer
        trainer = Trainer.resume(args.resume, console=True, progress=not args.no_progress)
        summary = trainer.train(final_episodes=args.episodes)
        print(json.dumps(summary, indent=2))
        print(format_table([(summary["name"], summary["final_eval"])], "policy"))
        return 0
    config = resolve(preset=args.preset or ("quick" if not args.config else None),
                     path=args.config, overrides=args.overrides)
    if args.print_config:
        print(dump(config), end="")
        return 0
    run_dir = Path(args.run_dir) if args.run_dir else Path("runs") / (
        f"{config.name}-{datetime.now().strftime('%Y%m%d-%H%M%S')}")
    if (run_dir / "checkpoints").exists():
        raise ValueError(f"{str(run_dir)!r} already holds a run; use --resume {run_dir} "
                         f"or another --run-dir")
    from .trainer import Trainer
    trainer = Trainer(config, run_dir, console=True, progress=not args.no_progress)
    print(f"[mjswarm-train] run directory: {run_dir}", file=sys.stderr)
    summary = trainer.train(final_episodes=args.episodes)
    print(json.dumps(summary, indent=2))
    print(format_table([(summary["name"], summary["final_eval"])], "policy"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
