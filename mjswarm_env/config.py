"""The one typed configuration tree of the benchmark.

Every node is a frozen, keyword-only dataclass validated on construction: a bad value raises
``ValueError`` naming the field, the value and what is allowed. Derived values are
properties. ``SwarmConfig.from_kwargs`` maps the PettingZoo keyword names onto the tree.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from . import crazyflie as cf
from .layout import NEIGHBOR_OBS, OBSTACLE_OBS, ObservationLayout
from .validation import fail as _fail
from .validation import interval as _interval
from .validation import number as _number

SCENARIOS = ("random_goals", "same_goal", "mix", "swap_goals", "pursuit_evasion",
             "dynamic_same_goal")
MAX_DRONES = 128

#: Reward terms in the order they are reported, with the paper's weights (FACTS.md). The
#: five shaped terms are further multiplied by ``RewardConfig.shaping_scale``.
DEFAULT_REWARD_WEIGHTS = MappingProxyType({
    "distance": 1.0,
    "effort": 0.05,
    "floor": 1.0,
    "orientation": 1.0,
    "spin": 0.1,
    "proximity": 0.04,
    "drone_collision": 5.0,
    "obstacle_collision": 5.0,
})
SHAPED_TERMS = ("distance", "effort", "floor", "orientation", "spin")
COLLISION_TERMS = ("proximity", "drone_collision", "obstacle_collision")


def count_for(density: float) -> int:
    """Occupied cells of the 64 for a density: int(64 * density)."""
    return int(64 * density + 1e-9)


@dataclass(frozen=True, kw_only=True)
class ObstacleConfig:
    """Floor-to-ceiling cylinders on the cells of the central 8 x 8 m grid.

    With ``density_range`` / ``size_range`` each episode draws its density / diameter
    uniformly from the range instead (training-time randomisation); the scene then holds
    the largest count and parks the unused cylinders far outside the room.
    """
    density: float = 0.2          # fraction of the 64 cells occupied: int(64 * density)
    size: float = 0.6             # m, cylinder diameter
    density_range: tuple[float, float] | None = None
    size_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        _number("obstacles", "density", self.density, 0.0, 1.0)
        _number("obstacles", "size", self.size, 0.05, 0.95)
        if self.density_range is not None:
            _interval("obstacles", "density_range", self.density_range, 0.0, 1.0)
        if self.size_range is not None:
            _interval("obstacles", "size_range", self.size_range, 0.05, 0.95)

    @property
    def count(self) -> int:
        """Cylinders in the scene: the largest count an episode can draw."""
        density = self.density if self.density_range is None else self.density_range[1]
        return count_for(density)

    def draw(self, rng: np.random.Generator) -> tuple[int, float]:
        """(cylinder count, radius in m) of one episode; no draw without ranges."""
        count = self.count if self.density_range is None else \
            count_for(rng.uniform(*self.density_range))
        size = self.size if self.size_range is None else rng.uniform(*self.size_range)
        return count, 0.5 * size

    @property
    def radius(self) -> float:
        return 0.5 * self.size


@dataclass(frozen=True, kw_only=True)
class ObservationConfig:
    """Per-drone observation: own state, K nearest neighbours, 3 x 3 SDF (the paper's).

    Ablations (paper section IV-A): ``neighbor_obs="in_range"`` senses every neighbour
    within ``neighbor_range`` (at most ``num_neighbors``) with a validity mask;
    ``obstacle_obs="nearest"`` observes the ``num_obstacles`` nearest cylinders instead
    of the SDF. ``layout`` describes the resulting vector.
    """
    num_neighbors: int = 2
    rel_pos_clip: float = 10.0    # m, neighbour relative position clipped per axis
    rel_vel_clip: float = 6.0     # m/s, neighbour relative velocity clipped per axis
    sdf_spacing: float = 0.1      # m, grid spacing of the 3 x 3 SDF
    sdf_clip: float = 10.0        # m, SDF values above this (or with no obstacle) read this
    neighbor_obs: str = "k_nearest"
    neighbor_range: float = 4.0   # m, sensing range of neighbor_obs="in_range"
    obstacle_obs: str = "sdf"
    num_obstacles: int = 2        # L nearest cylinders of obstacle_obs="nearest"

    @property
    def layout(self) -> ObservationLayout:
        return ObservationLayout(
            self.num_neighbors, neighbor_obs=self.neighbor_obs, obstacle_obs=self.obstacle_obs,
            num_obstacles=self.num_obstacles if self.obstacle_obs == "nearest" else 0)

    def __post_init__(self) -> None:
        if self.neighbor_obs not in NEIGHBOR_OBS:
            _fail("observation", "neighbor_obs", self.neighbor_obs, f"one of {NEIGHBOR_OBS}")
        if self.obstacle_obs not in OBSTACLE_OBS:
            _fail("observation", "obstacle_obs", self.obstacle_obs, f"one of {OBSTACLE_OBS}")
        _number("observation", "neighbor_range", self.neighbor_range, 0.0, 100.0, lo_open=True)
        _number("observation", "num_obstacles", self.num_obstacles, 1, 64, integer=True)
        _number("observation", "num_neighbors", self.num_neighbors, 0, MAX_DRONES - 1,
                integer=True)
        _number("observation", "rel_pos_clip", self.rel_pos_clip, 0.0, 100.0, lo_open=True)
        _number("observation", "rel_vel_clip", self.rel_vel_clip, 0.0, 100.0, lo_open=True)
        _number("observation", "sdf_spacing", self.sdf_spacing, 0.0, 1.0, lo_open=True)
        _number("observation", "sdf_clip", self.sdf_clip, 0.0, 100.0, lo_open=True)


@dataclass(frozen=True, kw_only=True)
class NoiseConfig:
    """Scale factors on the paper's noise levels: 1 = the paper's values, 0 = off."""
    thrust: float = 1.0
    sensor: float = 1.0

    def __post_init__(self) -> None:
        _number("noise", "thrust", self.thrust, 0.0, 100.0)
        _number("noise", "sensor", self.sensor, 0.0, 100.0)


@dataclass(frozen=True, kw_only=True)
class AeroConfig:
    """Aerodynamic interaction between drones (``aero.py``): QuadSwarm's downwash model,
    on in the paper's configuration."""
    downwash: bool = True
    downwash_length: float = 0.7    # m, depth of the cylinder below a drone
    downwash_radius: float = 0.1    # m

    def __post_init__(self) -> None:
        if not isinstance(self.downwash, (bool, np.bool_)):
            _fail("aero", "downwash", self.downwash, "True or False")
        _number("aero", "downwash_length", self.downwash_length, 0.0, 10.0, lo_open=True)
        _number("aero", "downwash_radius", self.downwash_radius, 0.0, 1.0, lo_open=True)


def _rebuild(cls: type, kwargs: dict[str, Any]) -> Any:
    return cls(**kwargs)


@dataclass(frozen=True, kw_only=True)
class RewardConfig:
    """Reward weights keyed by term name (positive magnitudes; signs are in the terms)."""
    weights: Mapping[str, float] = field(default_factory=lambda: DEFAULT_REWARD_WEIGHTS)
    shaping_scale: float = 0.005  # multiplies the SHAPED_TERMS (QuadSwarm's dt factor)
    collision_scale: float = 1.0  # initial scale of COLLISION_TERMS (curriculum anneals it)
    proximity_range: float = 4 * cf.ARM   # m, d_rclose (0.184)

    def __post_init__(self) -> None:
        if not isinstance(self.weights, Mapping):
            _fail("reward", "weights", self.weights, "a mapping of term name to weight")
        unknown = set(self.weights) - set(DEFAULT_REWARD_WEIGHTS)
        if unknown:
            _fail("reward", "weights", sorted(unknown),
                  f"term names among {list(DEFAULT_REWARD_WEIGHTS)}")
        merged = {**DEFAULT_REWARD_WEIGHTS, **self.weights}
        for name, w in merged.items():
            _number("reward", f"weights[{name!r}]", w, 0.0, 1e6)
        object.__setattr__(self, "weights", MappingProxyType(
            {name: float(merged[name]) for name in DEFAULT_REWARD_WEIGHTS}))
        _number("reward", "shaping_scale", self.shaping_scale, 0.0, 1e3)
        _number("reward", "collision_scale", self.collision_scale, 0.0, 1e3)
        _number("reward", "proximity_range", self.proximity_range, 0.0, 10.0, lo_open=True)

    def __reduce__(self):
        # The read-only weights mapping does not pickle; rebuild from a plain dict.
        kwargs = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        kwargs["weights"] = dict(self.weights)
        return _rebuild, (type(self), kwargs)


@dataclass(frozen=True, kw_only=True)
class TimingConfig:
    physics_dt: float = 0.005     # s (200 Hz)
    substeps: int = 2             # physics steps per control step (100 Hz control)
    episode_steps: int = 1500     # control steps per episode (15 s), then truncation

    def __post_init__(self) -> None:
        _number("timing", "physics_dt", self.physics_dt, 1e-4, 0.02)
        _number("timing", "substeps", self.substeps, 1, 100, integer=True)
        _number("timing", "episode_steps", self.episode_steps, 1, 10**7, integer=True)

    @property
    def control_dt(self) -> float:
        return self.physics_dt * self.substeps


@dataclass(frozen=True, kw_only=True)
class ScenarioConfig:
    """Training scenario and the goal/spawn distributions (heights in metres)."""
    name: str = "mix"
    random_goal_radius: float = 0.5   # m, goal-reached radius of random_goals
    same_goal_radius: float = 1.0     # m, goal-reached radius of same_goal
    spawn_z: tuple[float, float] = (1.0, 3.0)
    goal_z: tuple[float, float] = (1.5, 3.0)
    spawn_jitter: float = 0.1         # m, uniform xy jitter around a cell centre
    # test scenarios (scenarios.py)
    change_interval: tuple[float, float] = (4.0, 6.0)   # s, swap / jump of the goals
    curve_duration: float = 6.0       # s per Bezier curve of pursuit_evasion
    max_travel: float = 5.0           # m, bound on one curve's length
    goal_clearance: float = 0.3       # m, moving goals keep this from cylinder surfaces

    def __post_init__(self) -> None:
        if self.name not in SCENARIOS:
            _fail("scenario", "name", self.name, f"one of {list(SCENARIOS)}")
        _number("scenario", "random_goal_radius", self.random_goal_radius, 0, 10, lo_open=True)
        _number("scenario", "same_goal_radius", self.same_goal_radius, 0, 10, lo_open=True)
        _interval("scenario", "spawn_z", self.spawn_z, 0.2, 9.8)
        _interval("scenario", "goal_z", self.goal_z, 0.2, 9.8)
        _number("scenario", "spawn_jitter", self.spawn_jitter, 0.0, 0.2)
        _interval("scenario", "change_interval", self.change_interval, 0.01, 1e4)
        _number("scenario", "curve_duration", self.curve_duration, 0.01, 1e4)
        _number("scenario", "max_travel", self.max_travel, 0.1, 20.0)
        _number("scenario", "goal_clearance", self.goal_clearance, 0.0, 1.0)


@dataclass(frozen=True, kw_only=True)
class MetricConfig:
    collision_grace: float = 1.5      # s, collisions before this are not counted in metrics
    goal_window: int = 5              # control steps averaged for "reached goal"
    final_window: float = 1.0         # s, window of the final distance to goal

    def __post_init__(self) -> None:
        _number("metrics", "collision_grace", self.collision_grace, 0.0, 1e4)
        _number("metrics", "goal_window", self.goal_window, 1, 10**4, integer=True)
        _number("metrics", "final_window", self.final_window, 0.0, 1e4, lo_open=True)


@dataclass(frozen=True, kw_only=True)
class SwarmConfig:
    """Root of the tree: everything that defines an environment."""
    num_drones: int = 8
    obstacles: ObstacleConfig = field(default_factory=ObstacleConfig)
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    aero: AeroConfig = field(default_factory=AeroConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    timing: TimingConfig = field(default_factory=TimingConfig)
    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    metrics: MetricConfig = field(default_factory=MetricConfig)

    def __post_init__(self) -> None:
        _number("config", "num_drones", self.num_drones, 1, MAX_DRONES, integer=True)
        for name, kind in (("obstacles", ObstacleConfig), ("observation", ObservationConfig),
                           ("noise", NoiseConfig), ("aero", AeroConfig),
                           ("reward", RewardConfig),
                           ("timing", TimingConfig), ("scenario", ScenarioConfig),
                           ("metrics", MetricConfig)):
            if not isinstance(getattr(self, name), kind):
                _fail("config", name, getattr(self, name), f"a {kind.__name__}")

    @classmethod
    def from_kwargs(cls, *, num_drones: int = 8, num_neighbors: int = 2,
                    obstacle_density: float = 0.2, obstacle_size: float = 0.6,
                    scenario: str = "mix", thrust_noise: float = 1.0,
                    sensor_noise: float = 1.0, episode_steps: int = 1500,
                    collision_scale: float = 1.0, downwash: bool = True) -> "SwarmConfig":
        """The flat keyword names of ``mjswarm_env.parallel_env`` mapped onto the tree."""
        return cls(
            num_drones=num_drones,
            obstacles=ObstacleConfig(density=obstacle_density, size=obstacle_size),
            observation=ObservationConfig(num_neighbors=num_neighbors),
            noise=NoiseConfig(thrust=thrust_noise, sensor=sensor_noise),
            aero=AeroConfig(downwash=downwash),
            reward=RewardConfig(collision_scale=collision_scale),
            timing=TimingConfig(episode_steps=episode_steps),
            scenario=ScenarioConfig(name=scenario),
        )

    def replace(self, **changes: Any) -> "SwarmConfig":
        return dataclasses.replace(self, **changes)
