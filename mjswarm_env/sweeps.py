"""Scaling sweeps (the paper's figures): ``evaluate`` over a grid of one parameter.

``sweep(factory, config, "num_drones", [1, 2, 4, 8])`` evaluates a fresh controller
(``factory(config)``, since e.g. the observation size depends on K) on ``config`` with the
parameter replaced, every point with the same episode seeds. The result gives the table
(``table()``), JSON (``save_json``) and the plot (``plot(path)``, needs matplotlib).
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from .config import SwarmConfig
from .controller import Controller
from .evaluation import EvaluationResult, config_to_dict, evaluate, format_table

#: Parameters a sweep can vary, with the paper's ranges as default grids.
DEFAULT_GRIDS: dict[str, tuple[float, ...]] = {
    "num_drones": (1, 2, 4, 8, 16, 32, 64, 128),
    "num_neighbors": (1, 2, 4, 8, 16, 31),
    "obstacle_density": (0.0, 0.2, 0.4, 0.6, 0.8),
    "obstacle_size": (0.3, 0.45, 0.6, 0.75, 0.85),
}
INTEGER_PARAMETERS = ("num_drones", "num_neighbors")


def check_parameter(parameter: str) -> None:
    """Raise ``ValueError`` unless ``parameter`` is one a sweep can vary."""
    if parameter not in DEFAULT_GRIDS:
        raise ValueError(f"sweep parameter {parameter!r} is invalid; allowed: "
                         f"{', '.join(DEFAULT_GRIDS)}")


def with_parameter(config: SwarmConfig, parameter: str, value: float) -> SwarmConfig:
    """``config`` with one sweep parameter replaced (validated by the config tree)."""
    check_parameter(parameter)
    if parameter in INTEGER_PARAMETERS:
        if float(value) != int(value):
            raise ValueError(f"{parameter} = {value!r} is invalid; allowed: an integer")
        value = int(value)
    if parameter == "num_drones":
        return config.replace(num_drones=value)
    if parameter == "num_neighbors":
        return config.replace(observation=dataclasses.replace(config.observation,
                                                              num_neighbors=value))
    key = {"obstacle_density": "density", "obstacle_size": "size"}[parameter]
    return config.replace(obstacles=dataclasses.replace(config.obstacles,
                                                        **{key: float(value)}))


@dataclass(frozen=True, kw_only=True)
class SweepResult:
    """One ``EvaluationResult`` per value of the swept parameter."""
    parameter: str
    values: tuple[float, ...]
    results: tuple[EvaluationResult, ...]

    @property
    def label(self) -> str:
        return self.results[0].controller

    def curve(self) -> tuple[tuple[float, ...], list[dict[str, float]]]:
        """(values, aggregate dicts): the input of ``plots.plot_metric_vs_parameter``."""
        return self.values, [r.aggregate for r in self.results]

    def table(self) -> str:
        return format_table([(f"{v:g}", r.aggregate) for v, r in zip(self.values, self.results)],
                            self.parameter)

    def to_dict(self) -> dict[str, Any]:
        return {"parameter": self.parameter, "values": list(self.values),
                "controller": self.label, "base_config": config_to_dict(self.results[0].config),
                "rows": [{"value": v, **r.aggregate} for v, r in zip(self.values, self.results)],
                "evaluations": [r.to_dict() for r in self.results]}

    def save_json(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=1))
        return path

    def plot(self, path: str | Path, metrics: Sequence[str] = ("success_rate",
                                                                "collision_rate")) -> Path:
        from .plots import plot_metric_vs_parameter
        return plot_metric_vs_parameter({self.label: self.curve()}, self.parameter, path,
                                        metrics=metrics)


def sweep(factory: Callable[[SwarmConfig], Controller], config: SwarmConfig, parameter: str,
          values: Sequence[float] | None = None, *, episodes: int, seed: int,
          num_worlds: int = 8, progress: bool = True, name: str | None = None) -> SweepResult:
    """Evaluate ``factory(c)`` on ``c = with_parameter(config, parameter, v)`` for each v.

    values default to ``DEFAULT_GRIDS[parameter]``; every configuration is checked before
    the first episode runs, so a bad value fails fast.
    """
    check_parameter(parameter)
    values = tuple(DEFAULT_GRIDS[parameter] if values is None else values)
    if not values:
        raise ValueError("values is empty; allowed: at least one value")
    configs = [with_parameter(config, parameter, v) for v in values]
    results = tuple(evaluate(factory(c), c, episodes, seed, num_worlds=num_worlds,
                             progress=progress, name=name) for c in configs)
    return SweepResult(parameter=parameter, values=values, results=results)
