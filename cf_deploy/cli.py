"""``mjswarm-deploy`` / ``python -m cf_deploy``: an exported policy -> a Crazyflie app."""
from __future__ import annotations

import argparse
import sys

import numpy as np

from .policy_io import UnsupportedPolicyError


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mjswarm-deploy",
        description="Generate a Crazyflie 2.1 out-of-tree controller app (C, float32, no "
                    "malloc) from a policy exported by mjswarm_train (policy.json + "
                    "policy.safetensors; no pickle). The policy is validated first: "
                    "unsupported layers, sizes or observation variants are refused.")
    p.add_argument("policy", help="export directory (or its policy.json)")
    p.add_argument("-o", "--out", required=True, help="app folder to write")
    p.add_argument("--name", help="checkpoint name baked into the header (default: "
                                  "<export dir>@<timesteps>)")
    p.add_argument("--max-neighbors", type=int, default=16,
                   help="capacity of the on-board neighbour list (default 16)")
    p.add_argument("--max-obstacles", type=int, default=32,
                   help="capacity of the on-board cylinder list (default 32)")
    p.add_argument("--golden-seed", type=int, default=0, help="seed of the golden scene")
    p.add_argument("--onnx", metavar="PATH", help="also export the actor as ONNX to PATH "
                                                  "and check it with onnxruntime")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    from . import policy_io
    from .app import write_app
    for flag, value in (("--max-neighbors", args.max_neighbors),
                        ("--max-obstacles", args.max_obstacles)):
        if not 1 <= value <= 255:
            print(f"mjswarm-deploy: error: {flag} {value}: allowed 1 to 255", file=sys.stderr)
            return 2
    try:
        policy = policy_io.load(args.policy, args.name)
    except (UnsupportedPolicyError, ValueError) as err:
        print(f"mjswarm-deploy: error: {err}", file=sys.stderr)
        return 2
    out = write_app(policy, args.out, max_neighbors=args.max_neighbors,
                    max_obstacles=args.max_obstacles, golden_seed=args.golden_seed)
    print(f"wrote {out} ({policy.kind}, {policy.parameters} parameters, "
          f"observation {policy.layout.size})")
    if args.onnx:
        from .onnx_export import check_onnx, export_onnx
        path = export_onnx(policy.actor, policy.layout.size, args.onnx)
        rng = np.random.default_rng(0)
        obs = rng.normal(size=(256, policy.layout.size)).astype(np.float32)
        print(f"wrote {path}; onnxruntime vs torch max abs error "
              f"{check_onnx(policy.actor, path, obs):.3g}")
    return 0
