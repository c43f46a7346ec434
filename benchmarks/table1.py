"""Reproduce the paper's Table I and the 32-drone sweeps (Fig. 4) for the classical baselines
and, with ``--policy``, a trained policy.

    python benchmarks/table1.py --episodes 20 --out benchmarks/results/table1
    python benchmarks/table1.py --quick            # a smoke run (minutes)
    python benchmarks/table1.py --policy runs/x/policy.zip

Base setting: 8 drones, 20 % density, 0.6 m cylinders, the "mix" scenario, paper noise.
Sweeps: 32 drones, density 0.2-0.8 at 0.6 m; size 0.6-0.85 at 80 %. Every controller sees
the same episode seeds (``evaluation.evaluate``). Writes ``table1.md`` (Markdown tables),
one JSON per evaluation, ``base_<controller>.png`` (one episode top-down) and
``sweep_<parameter>.png`` (success and collision rates vs the parameter).

Inference time is the harness's: controller call time per control step divided by the
number of worlds batched together (``--num-worlds``); use ``--num-worlds 1`` for the
unbatched whole-swarm figure the paper reports.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mjswarm_env import SwarmConfig
from mjswarm_env.evaluation import evaluate, format_table
from mjswarm_env.registry import layout_for, load_policy
from mjswarm_env.sweeps import sweep

BASELINES = {
    "sbc": "mjswarm_env.baselines.factories:sbc_factory",
    "straight_to_goal": "mjswarm_env.baselines.factories:straight_to_goal_factory",
    "hover": "mjswarm_env.registry:hover_factory",
}
DENSITIES = (0.2, 0.4, 0.6, 0.8)
SIZES = (0.6, 0.65, 0.7, 0.75, 0.8, 0.85)
PAPER = "| paper SBC (Table I) | 0.99 | 0.01 | | | | 7.1 | 21 | |"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=20, help="episodes per setting (20)")
    p.add_argument("--sweep-episodes", type=int, default=None,
                   help="episodes per sweep point (default: --episodes)")
    p.add_argument("--seed", type=int, default=0, help="evaluation seed (0)")
    p.add_argument("--num-worlds", type=int, default=4, help="worlds batched per call (4)")
    p.add_argument("--controllers", default="sbc,straight_to_goal,hover",
                   help=f"comma-separated, among {', '.join(BASELINES)}")
    p.add_argument("--policy", default=None, help="a trained policy to add (needs [train])")
    p.add_argument("--no-sweeps", action="store_true", help="only the base setting")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: 2 episodes, 2 sweep points each")
    p.add_argument("--out", type=Path, default=Path("benchmarks/results/table1"),
                   help="output folder (benchmarks/results/table1)")
    args = p.parse_args(argv)
    args.controllers = [c for c in args.controllers.split(",") if c]
    unknown = [c for c in args.controllers if c not in BASELINES]
    if unknown:
        p.error(f"unknown controllers {unknown}; allowed: {', '.join(BASELINES)}")
    if args.quick:
        args.episodes, args.sweep_episodes = 2, 2
    return args


def factories(args: argparse.Namespace) -> dict:
    """label -> factory(config) -> Controller."""
    from mjswarm_env.registry import make_controller
    out = {name: (lambda c, t=BASELINES[name]: make_controller(t, c))
           for name in args.controllers}
    if args.policy:
        out["policy"] = lambda c: load_policy(args.policy, c, layout_for(c))
    return out


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    from mjswarm_env.plots import plot_metric_vs_parameter, plot_trajectory
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    make = factories(args)
    base = SwarmConfig.from_kwargs(num_drones=8, obstacle_density=0.2, obstacle_size=0.6)
    lines = [f"# Table I reproduction (seed {args.seed}, {args.episodes} episodes, "
             f"{args.num_worlds} worlds per call)", "", "## Base: 8 drones, 20 %, 0.6 m", ""]
    rows = []
    for label, factory in make.items():
        res = evaluate(factory(base), base, args.episodes, args.seed,
                       num_worlds=args.num_worlds, record=1, name=label)
        res.save_json(out / f"base_{label}.json")
        if res.trajectories:
            plot_trajectory(res.trajectories[0], out / f"base_{label}.png",
                            title=f"{label}: base setting, episode 0")
        rows.append((label, res.aggregate))
        print(res.table(label), flush=True)
    lines += [format_table(rows, "controller"), PAPER, ""]
    if not args.no_sweeps:
        big = base.replace(num_drones=32)
        n_sweep = args.sweep_episodes or args.episodes
        grids = {"obstacle_density": (DENSITIES, big),
                 "obstacle_size": (SIZES, SwarmConfig.from_kwargs(
                     num_drones=32, obstacle_density=0.8, obstacle_size=0.6))}
        for parameter, (values, cfg) in grids.items():
            values = values[::max(1, len(values) - 1)] if args.quick else values
            curves = {}
            lines += [f"## 32 drones, {parameter} sweep", ""]
            for label, factory in make.items():
                res = sweep(factory, cfg, parameter, values, episodes=n_sweep,
                            seed=args.seed, num_worlds=args.num_worlds, name=label)
                res.save_json(out / f"sweep_{parameter}_{label}.json")
                curves[label] = res.curve()
                lines += [f"### {label}", "", res.table(), ""]
                print(res.table(), flush=True)
            plot_metric_vs_parameter(curves, parameter, out / f"sweep_{parameter}.png",
                                     metrics=("success_rate", "collision_rate",
                                              "flight_distance"))
    (out / "table1.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'table1.md'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
