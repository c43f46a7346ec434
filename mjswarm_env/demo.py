"""``python -m mjswarm_env``: one 3 s episode of the hover controller on the base setting,
its paper-style metrics, a video and a top-down plot in ``demo/``.

It is ``mjswarm-eval`` with demo defaults; any of its options can follow and override them
(``python -m mjswarm_env --num-drones 16 --out pictures``; ``--help`` lists them).
"""
from __future__ import annotations

from . import evaluate_cli

DEMO_ARGS = ["--controller", "hover", "--episodes", "1", "--num-worlds", "1",
             "--episode-steps", "300", "--video", "gif", "--plot", "--out", "demo",
             "--no-progress"]


def main(argv: list[str] | None = None) -> int:
    import sys
    return evaluate_cli.main(DEMO_ARGS + list(sys.argv[1:] if argv is None else argv))
