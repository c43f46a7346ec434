"""Static pictures with matplotlib: a top-down map of an episode and metric-vs-parameter curves.

Both draw from recorded arrays (``evaluation.Trajectory``, sweep rows) onto a
``matplotlib.figure.Figure`` without pyplot, so no global backend or figure state is touched.
Needs the ``render`` extra (matplotlib).
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .arena import ROOM_HALF
from .evaluation import Trajectory
from .scene import drone_color

#: Paper-style labels of the aggregate metrics.
METRIC_LABELS = {
    "success_rate": "success rate", "collision_rate": "collision rate",
    "drone_collision_rate": "drone collision rate",
    "obstacle_collision_rate": "obstacle collision rate", "reached_rate": "goal reached",
    "final_distance": "distance to goal, final second (m)",
    "flight_distance": "flight distance (m)", "inference_ms_median": "inference (ms)",
}
PARAMETER_LABELS = {"num_drones": "number of robots", "num_neighbors": "sensed neighbours K",
                    "obstacle_density": "obstacle density", "obstacle_size": "obstacle size (m)"}


def _figure(width: float, height: float):
    from matplotlib.figure import Figure
    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def plot_trajectory(trajectory: Trajectory, path: str | Path, *,
                    title: str | None = None) -> Path:
    """Top-down PNG of one episode: room, cylinders (true radius), spawns, goals, paths and
    the places where collisions began; one colour per drone (as in the renders)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Rectangle
    pos = trajectory.position
    n = pos.shape[1]
    colors = [drone_color(i, n)[:3] for i in range(n)]
    fig = _figure(6.4, 6.0)
    ax = fig.subplots()
    ax.add_patch(Rectangle((-ROOM_HALF, -ROOM_HALF), 2 * ROOM_HALF, 2 * ROOM_HALF,
                           fill=False, lw=1.5, ec="0.3"))
    for (x, y), r in zip(trajectory.obstacle_xy, trajectory.obstacle_radius):
        ax.add_patch(Circle((x, y), r, fc="#b89f7a", ec="#6b5a40", lw=0.8, alpha=0.8))
    for i, c in enumerate(colors):
        ax.plot(pos[:, i, 0], pos[:, i, 1], color=c, lw=1.2)
        ax.scatter(pos[0, i, 0], pos[0, i, 1], color=c, marker="o", s=28, ec="k", lw=0.5,
                   zorder=3)
        goal = trajectory.goal[-1, i, :2]
        ax.scatter(*goal, color=c, marker="*", s=110, ec="k", lw=0.5, zorder=3)
        ax.add_patch(Circle(goal, trajectory.goal_radius, fill=False, ec=c, ls="--", lw=0.8))
    for kind, marker, color in (("drone", "X", "red"), ("obstacle", "^", "black")):
        t, i = np.nonzero(trajectory.collision_onsets(kind))
        if len(t):
            ax.scatter(pos[t, i, 0], pos[t, i, 1], marker=marker, s=70, color=color,
                       zorder=4)
    legend = [Line2D([], [], ls="", marker="o", mfc="w", mec="k", label="spawn"),
              Line2D([], [], ls="", marker="*", ms=11, mfc="w", mec="k", label="goal (final)"),
              Line2D([], [], ls="", marker="X", ms=8, color="red", label="drone collision"),
              Line2D([], [], ls="", marker="^", ms=8, color="black",
                     label="obstacle collision")]
    ax.legend(handles=legend, loc="upper right", fontsize=8, framealpha=0.9)
    ax.set_xlim(-ROOM_HALF - 0.2, ROOM_HALF + 0.2)
    ax.set_ylim(-ROOM_HALF - 0.2, ROOM_HALF + 0.2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    seconds = (len(pos) - 1) * trajectory.control_dt
    ax.set_title(title or f"episode {trajectory.episode}: {n} drones, {seconds:g} s")
    return _save(fig, path)


def plot_metric_vs_parameter(curves: Mapping[str, tuple[Sequence[float], Sequence[Mapping]]],
                             parameter: str, path: str | Path, *,
                             metrics: Sequence[str] = ("success_rate", "collision_rate"),
                             log_x: bool | None = None) -> Path:
    """The paper's scaling figures: one panel per metric, one curve per label.

    curves: label -> (parameter values, aggregate dicts in the same order), e.g. from
    ``SweepResult.curve()``; log_x defaults to True for ``num_drones`` and ``num_neighbors``.
    """
    if not curves:
        raise ValueError("curves is empty; allowed: at least one label -> (values, rows)")
    unknown = [m for m in metrics if m not in METRIC_LABELS]
    if unknown:
        raise ValueError(f"metrics {unknown} are invalid; allowed: {list(METRIC_LABELS)}")
    if log_x is None:
        log_x = parameter in ("num_drones", "num_neighbors")
    fig = _figure(3.6 * len(metrics), 3.2)
    axes = np.atleast_1d(fig.subplots(1, len(metrics)))
    for ax, metric in zip(axes, metrics):
        for label, (values, rows) in curves.items():
            ax.plot(values, [row[metric] for row in rows], marker="o", label=label)
        if log_x:
            ax.set_xscale("log", base=2)
            ax.minorticks_off()
        ticks = sorted({float(v) for values, _ in curves.values() for v in values})
        ax.set_xticks(ticks, [f"{v:g}" for v in ticks])
        if metric.endswith("_rate"):
            ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(PARAMETER_LABELS.get(parameter, parameter))
        ax.set_ylabel(METRIC_LABELS[metric])
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    return _save(fig, path)
