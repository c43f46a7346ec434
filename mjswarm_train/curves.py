"""Learning curves of a run directory as one PNG: ``python -m mjswarm_train.curves RUN``.

Reads ``RUN/progress.csv`` (training rollouts: episode success, collisions, distance to
goal, reward, collision-penalty scale) and ``RUN/eval.jsonl`` (the periodic evaluations
with the paper's metrics), both against drone-steps. Needs matplotlib (``render`` extra).
"""
from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

PANELS = (  # (title, [(column, label)], from eval.jsonl?)
    ("success rate", [("eval/success_rate", "evaluation"),
                      ("swarm/episode/success", "training episodes")]),
    ("collision rate", [("eval/collision_rate", "evaluation"),
                        ("swarm/episode/collided", "training episodes")]),
    ("final distance to goal (m)", [("eval/final_distance", "evaluation"),
                                    ("swarm/episode/final_distance", "training episodes")]),
    ("mean reward per drone-step", [("swarm/reward", "training")]),
)


def _append(points: list[tuple[float, float]], x: float, y: float) -> None:
    """Add a point; a resumed run logs from its checkpoint again, so points at or after a
    step that is logged anew are superseded."""
    while points and points[-1][0] >= x:
        points.pop()
    points.append((x, y))


def smooth(values: list[float], window: int) -> list[float]:
    """Trailing moving average over ``window`` points."""
    out, total = [], 0.0
    for k, v in enumerate(values):
        total += v - (values[k - window] if k >= window else 0.0)
        out.append(total / min(k + 1, window))
    return out


def read_progress(run: Path) -> dict[str, list[tuple[float, float]]]:
    """column -> [(drone-steps, value)] for every non-empty cell of progress.csv and of the
    evaluations (``eval/<metric>``)."""
    series: dict[str, list[tuple[float, float]]] = {}
    with open(run / "progress.csv", newline="") as f:
        for row in csv.DictReader(f):
            steps = row.get("time/total_timesteps")
            if not steps:
                continue
            for key, value in row.items():
                if value not in ("", None) and not key.startswith("eval/"):
                    _append(series.setdefault(key, []), float(steps), float(value))
    evals = run / "eval.jsonl"
    if evals.exists():
        for line in evals.read_text().splitlines():
            record = json.loads(line)
            for key, value in record.items():
                if isinstance(value, (int, float)) and key != "timesteps":
                    _append(series.setdefault(f"eval/{key}", []),
                            float(record["timesteps"]), float(value))
    return series


def plot(run: Path, out: Path, title: str | None = None, window: int = 10) -> Path:
    """Write the four panels; training series are smoothed over ``window`` rollouts."""
    from matplotlib.figure import Figure
    series = read_progress(run)
    fig = Figure(figsize=(10, 7), constrained_layout=True)
    axes = fig.subplots(2, 2).ravel()
    for ax, (name, lines) in zip(axes, PANELS):
        for column, label in lines:
            points = series.get(column, [])
            if points:
                xs, ys = zip(*points)
                evaluation = column.startswith("eval/")
                ax.plot(xs, ys if evaluation else smooth(list(ys), window),
                        marker="o" if evaluation else None, markersize=3,
                        label=label if evaluation else f"{label} (mean of {window})")
        ax.set_title(name)
        ax.set_xlabel("drone-steps")
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=8)
    fig.suptitle(title or run.name)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m mjswarm_train.curves", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", type=Path, help="run directory")
    p.add_argument("--out", type=Path, default=None, help="PNG (default RUN/curves.png)")
    p.add_argument("--title", default=None)
    args = p.parse_args(argv)
    for name in ("progress.csv",):
        if not (args.run / name).is_file():
            p.error(f"{args.run} has no {name}; is it a run directory?")
    print(f"wrote {plot(args.run, args.out or args.run / 'curves.png', args.title)}")


if __name__ == "__main__":
    main()
