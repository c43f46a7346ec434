"""Configuration validation and the input checks of SwarmCore.

Contract checked (config.py, core.py): every field of every config dataclass rejects a bad
value on construction with a ValueError naming the field and the value; defaults are
valid; ``SwarmConfig.from_kwargs`` maps the flat keywords onto the tree; configs are
frozen. SwarmCore rejects malformed actions (wrong shape, NaN, inf) with a clear
ValueError and without touching its state, clips out-of-range commands to [0, 1], and
rejects bad world counts, world indices and collision scales.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env.config import (DEFAULT_REWARD_WEIGHTS, AeroConfig, MetricConfig, NoiseConfig,
                                ObservationConfig, ObstacleConfig, RewardConfig,
                                ScenarioConfig, TimingConfig)

NAN, INF = math.nan, math.inf
CONFIGS = [ObstacleConfig, ObservationConfig, NoiseConfig, AeroConfig, RewardConfig,
           TimingConfig, ScenarioConfig, MetricConfig, SwarmConfig]


# ---------------------------------------------------------------------------- bad values
def real_cases(factory, name, *out_of_range):
    """A real-valued field: out of range, NaN, inf, a string, a bool."""
    return [(factory, name, v) for v in (*out_of_range, NAN, INF, "0.5", True)]


def int_cases(factory, name, *out_of_range):
    """An integer field: out of range, a float, NaN, a string, a bool."""
    return [(factory, name, v) for v in (*out_of_range, 2.5, 3.0, NAN, "3", True, False)]


def interval_cases(factory, name):
    return [(factory, name, v) for v in (
        (3.0, 1.0),            # reversed
        (0.0, 2.0),            # below the 0.2 m floor clearance
        (1.0, 10.0),           # through the ceiling
        (1.0, NAN), (NAN, 2.0), (1.0, INF),
        (1.0,), (1.0, 2.0, 3.0), 2.0, "1-3", (1.0, True), ("1", 2.0))]


BAD_VALUES = [
    *real_cases(ObstacleConfig, "density", -0.1, 1.01),
    *real_cases(ObstacleConfig, "size", 0.0, -0.6, 1.0),        # diameter < a 1 m cell
    (ObstacleConfig, "density_range", (0.5, 0.2)),
    (ObstacleConfig, "density_range", (0.1, 1.5)),
    (ObstacleConfig, "size_range", (0.3, 1.2)),
    (ObstacleConfig, "size_range", [0.3, 0.6]),
    *int_cases(ObservationConfig, "num_neighbors", -1, 128),
    *real_cases(ObservationConfig, "rel_pos_clip", 0.0, -1.0),
    *real_cases(ObservationConfig, "rel_vel_clip", 0.0, -1.0),
    *real_cases(ObservationConfig, "sdf_spacing", 0.0, -0.1, 1.5),
    *real_cases(ObservationConfig, "sdf_clip", 0.0, -1.0),
    *real_cases(ObservationConfig, "neighbor_range", 0.0, -1.0),
    *int_cases(ObservationConfig, "num_obstacles", 0, 65),
    (ObservationConfig, "neighbor_obs", "all"),
    (ObservationConfig, "obstacle_obs", "lidar"),
    *real_cases(NoiseConfig, "thrust", -0.5),
    *real_cases(NoiseConfig, "sensor", -0.5),
    *real_cases(RewardConfig, "shaping_scale", -0.005),
    *real_cases(RewardConfig, "collision_scale", -1.0),
    *real_cases(RewardConfig, "proximity_range", 0.0, -0.184),
    *real_cases(TimingConfig, "physics_dt", 0.0, -0.005, 0.5),
    *int_cases(TimingConfig, "substeps", 0, -2),
    *int_cases(TimingConfig, "episode_steps", 0, -1500),
    (ScenarioConfig, "name", "swap"),
    (ScenarioConfig, "name", "Mix"),
    (ScenarioConfig, "name", ""),
    (ScenarioConfig, "name", 0),
    (ScenarioConfig, "name", None),
    *real_cases(ScenarioConfig, "random_goal_radius", 0.0, -0.5),
    *real_cases(ScenarioConfig, "same_goal_radius", 0.0, -1.0),
    *interval_cases(ScenarioConfig, "spawn_z"),
    *interval_cases(ScenarioConfig, "goal_z"),
    *real_cases(ScenarioConfig, "spawn_jitter", -0.1, 0.5),     # > 0.2 leaves the cell
    (ScenarioConfig, "change_interval", (6.0, 4.0)),
    (ScenarioConfig, "change_interval", 5.0),
    *real_cases(ScenarioConfig, "curve_duration", 0.0, -6.0),
    *real_cases(ScenarioConfig, "max_travel", 0.0, 50.0),
    *real_cases(ScenarioConfig, "goal_clearance", -0.1, 2.0),
    *real_cases(MetricConfig, "collision_grace", -1.5),
    *int_cases(MetricConfig, "goal_window", 0, -5),
    *real_cases(MetricConfig, "final_window", 0.0, -1.0),
    *int_cases(SwarmConfig, "num_drones", 0, -8, 129),
    (SwarmConfig, "obstacles", {"density": 0.2}),
    (SwarmConfig, "observation", None),
    (SwarmConfig, "noise", RewardConfig()),
    (SwarmConfig, "reward", NoiseConfig()),
    (SwarmConfig, "timing", 0.005),
    (SwarmConfig, "scenario", "mix"),
    (SwarmConfig, "metrics", MetricConfig),       # the class, not an instance
    (SwarmConfig, "aero", NoiseConfig()),
    (AeroConfig, "downwash", "yes"),
    (AeroConfig, "downwash", 1),
    *real_cases(AeroConfig, "downwash_length", 0.0, -0.7),
    *real_cases(AeroConfig, "downwash_radius", 0.0, 1.5),
]

# Reward weights: (weights, text the message must contain besides "weights").
BAD_WEIGHTS = [
    ({"bogus": 1.0}, "bogus"),                                 # unknown term
    ({"distance": 1.0, "speed": 0.1}, "speed"),
    ({"distance": -1.0}, "-1.0"),
    ({"effort": NAN}, "nan"),
    ({"spin": INF}, "inf"),
    ({"floor": "1"}, "'1'"),
    ({"orientation": True}, "True"),
    ([("distance", 1.0)], "[('distance', 1.0)]"),              # not a mapping
    (1.0, "1.0"),
]


def case_id(case) -> str:
    factory, name, value = case
    return f"{factory.__name__}.{name}={value!r}"


@pytest.mark.parametrize("factory, name, value", BAD_VALUES,
                         ids=[case_id(c) for c in BAD_VALUES])
def test_a_bad_field_value_is_rejected_naming_field_and_value(factory, name, value):
    with pytest.raises(ValueError) as error:
        factory(**{name: value})
    message = str(error.value)
    assert name in message, message
    assert repr(value) in message, message
    assert "allowed" in message, message


@pytest.mark.parametrize("weights, fragment", BAD_WEIGHTS,
                         ids=[repr(w) for w, _ in BAD_WEIGHTS])
def test_bad_reward_weights_are_rejected(weights, fragment):
    with pytest.raises(ValueError) as error:
        RewardConfig(weights=weights)
    message = str(error.value)
    assert "weights" in message and fragment in message, message


def test_every_field_has_a_bad_value_case():
    covered = {(f, n) for f, n, _ in BAD_VALUES} | {(RewardConfig, "weights")}
    missing = [(c.__name__, f.name) for c in CONFIGS for f in dataclasses.fields(c)
               if (c, f.name) not in covered]
    assert not missing


@pytest.mark.parametrize("factory, name, value", [
    (SwarmConfig, "num_drones", np.int64(4)),
    (TimingConfig, "substeps", np.int32(3)),
    (NoiseConfig, "thrust", np.float32(0.5)),
], ids=["np.int64 num_drones", "np.int32 substeps", "np.float32 thrust"])
def test_numpy_scalars_are_accepted(factory, name, value):
    assert getattr(factory(**{name: value}), name) == value


# ---------------------------------------------------------------------------- good values
@pytest.mark.parametrize("factory", CONFIGS, ids=lambda c: c.__name__)
def test_defaults_are_valid(factory):
    config = factory()
    assert dataclasses.replace(config) == config        # re-validates every field


def test_default_tree_is_the_papers_setup():
    config = SwarmConfig()
    assert config.num_drones == 8
    assert config.obstacles.count == 12 and config.obstacles.radius == pytest.approx(0.3)
    assert config.observation.num_neighbors == 2
    assert config.timing.episode_steps == 1500
    assert dict(config.reward.weights) == dict(DEFAULT_REWARD_WEIGHTS)


@pytest.mark.parametrize("factory, values", [
    (ObstacleConfig, {"density": 0.0}),
    (ObstacleConfig, {"density": 1.0, "size": 0.95}),
    (ObservationConfig, {"num_neighbors": 0}),
    (NoiseConfig, {"thrust": 0, "sensor": 0}),                 # ints for real fields
    (RewardConfig, {"weights": {"distance": 0.0}, "collision_scale": 0.0}),
    (TimingConfig, {"substeps": 1, "physics_dt": 0.002}),
    (ScenarioConfig, {"name": "same_goal", "spawn_z": (2, 2), "spawn_jitter": 0.0}),
    (ScenarioConfig, {"name": "random_goals", "goal_z": (0.2, 9.8)}),
    (MetricConfig, {"collision_grace": 0.0, "goal_window": 1}),
    (SwarmConfig, {"num_drones": 1}),
], ids=lambda v: v.__name__ if isinstance(v, type) else repr(v))
def test_boundary_values_are_accepted(factory, values):
    config = factory(**values)
    for name, value in values.items():
        if name != "weights":
            assert getattr(config, name) == value


def test_partial_reward_weights_are_merged_with_the_defaults_and_copied():
    weights = {"distance": 2.0}
    config = RewardConfig(weights=weights)
    weights["distance"] = 3.0                   # the caller's dict is not kept
    assert config.weights["distance"] == 2.0
    assert {k: v for k, v in config.weights.items() if k != "distance"} == \
        {k: v for k, v in DEFAULT_REWARD_WEIGHTS.items() if k != "distance"}
    assert list(config.weights) == list(DEFAULT_REWARD_WEIGHTS)


def test_from_kwargs_maps_every_keyword_onto_the_tree():
    config = SwarmConfig.from_kwargs(
        num_drones=5, num_neighbors=3, obstacle_density=0.3, obstacle_size=0.4,
        scenario="same_goal", thrust_noise=0.5, sensor_noise=2.0, episode_steps=700,
        collision_scale=0.25)
    expected = SwarmConfig(
        num_drones=5,
        obstacles=ObstacleConfig(density=0.3, size=0.4),
        observation=ObservationConfig(num_neighbors=3),
        noise=NoiseConfig(thrust=0.5, sensor=2.0),
        reward=RewardConfig(collision_scale=0.25),
        timing=TimingConfig(episode_steps=700),
        scenario=ScenarioConfig(name="same_goal"),
    )
    assert config == expected
    assert config.observation.num_neighbors == 3
    assert config.obstacles.density == 0.3 and config.obstacles.size == 0.4
    assert config.scenario.name == "same_goal"
    assert (config.noise.thrust, config.noise.sensor) == (0.5, 2.0)
    assert config.timing.episode_steps == 700
    assert config.reward.collision_scale == 0.25
    assert SwarmConfig.from_kwargs() == SwarmConfig()


def test_from_kwargs_validates_and_rejects_unknown_keywords():
    with pytest.raises(ValueError, match="density"):
        SwarmConfig.from_kwargs(obstacle_density=2.0)
    with pytest.raises(TypeError):
        SwarmConfig.from_kwargs(num_agents=4)


@pytest.mark.parametrize("factory", CONFIGS, ids=lambda c: c.__name__)
def test_configs_are_frozen_and_keyword_only(factory):
    config = factory()
    name = dataclasses.fields(factory)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(config, name, getattr(config, name))
    with pytest.raises(TypeError):
        factory(getattr(config, name))


def test_reward_weights_cannot_be_mutated():
    config = RewardConfig()
    with pytest.raises(TypeError):
        config.weights["distance"] = 0.0
    assert config.weights["distance"] == DEFAULT_REWARD_WEIGHTS["distance"]


def test_replace_validates():
    with pytest.raises(ValueError, match="num_drones"):
        SwarmConfig().replace(num_drones=0)


# ---------------------------------------------------------------------------- the core
B, N = 2, 3


def make_core(seed: int = 7) -> SwarmCore:
    """Noise on (default), so a call that consumed random numbers would show."""
    core = SwarmCore(SwarmConfig(num_drones=N), num_worlds=B)
    core.reset(seed=seed)
    return core


def valid_actions(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(0.4, 0.7, (B, N, 4))


def assert_same_step(a, b) -> None:
    """Two step results (obs, reward, done, info) are identical."""
    for x, y in zip(a[:3], b[:3]):
        np.testing.assert_array_equal(x, y)
    for term in a[3]["terms"]:
        np.testing.assert_array_equal(a[3]["terms"][term], b[3]["terms"][term])


def with_nan(a):
    a[1, 2, 3] = np.nan
    return a


def with_inf(sign):
    def edit(a):
        a[0, 1, 0] = sign * np.inf
        return a
    return edit


BAD_ACTIONS = [
    pytest.param(lambda a: a[..., :3], "shape", id="three rotors"),
    pytest.param(lambda a: a[0], "shape", id="no world axis"),
    pytest.param(lambda a: a[:, :2], "shape", id="too few drones"),
    pytest.param(lambda a: np.concatenate([a, a]), "shape", id="too many worlds"),
    pytest.param(lambda a: a.reshape(-1), "shape", id="flat"),
    pytest.param(lambda a: 0.5, "shape", id="scalar"),
    pytest.param(with_nan, "NaN", id="NaN"),
    pytest.param(with_inf(+1), "inf", id="+inf"),
    pytest.param(with_inf(-1), "inf", id="-inf"),
]


@pytest.mark.parametrize("corrupt, fragment", BAD_ACTIONS)
def test_bad_actions_raise_and_leave_the_core_untouched(corrupt, fragment):
    rng = np.random.default_rng(0)
    core, reference = make_core(), make_core()
    first = valid_actions(rng)
    core.step(first)
    reference.step(first)
    with pytest.raises(ValueError, match=fragment):
        core.step(corrupt(valid_actions(rng)))
    np.testing.assert_array_equal(core.arrays["motor"], reference.arrays["motor"])
    np.testing.assert_array_equal(core.arrays["step"], reference.arrays["step"])
    following = valid_actions(rng)
    assert_same_step(core.step(following), reference.step(following))


def test_shape_error_states_the_expected_shape():
    core = make_core()
    with pytest.raises(ValueError) as error:
        core.step(np.zeros((B, N, 3)))
    assert str((B, N, 4)) in str(error.value) and str((B, N, 3)) in str(error.value)


@pytest.mark.parametrize("outside, inside", [(2.0, 1.0), (-1.0, 0.0), (1e9, 1.0)])
def test_out_of_range_commands_are_clipped(outside, inside):
    core, reference = make_core(), make_core()
    assert_same_step(core.step(np.full((B, N, 4), outside)),
                     reference.step(np.full((B, N, 4), inside)))
    np.testing.assert_array_equal(core.arrays["motor"], reference.arrays["motor"])


def test_mixed_out_of_range_commands_are_clipped_per_rotor():
    rng = np.random.default_rng(1)
    wild = rng.uniform(-1.0, 2.0, (B, N, 4))
    core, reference = make_core(), make_core()
    for _ in range(3):
        assert_same_step(core.step(wild), reference.step(np.clip(wild, 0.0, 1.0)))


@pytest.mark.parametrize("num_worlds", [0, -1, 1.5, True, "2", None])
def test_bad_world_counts_are_rejected(num_worlds):
    with pytest.raises(ValueError, match="num_worlds"):
        SwarmCore(SwarmConfig(num_drones=1), num_worlds=num_worlds)


@pytest.mark.parametrize("worlds", [[5], [2], [-1]])
def test_resetting_a_missing_world_is_rejected(worlds):
    core = make_core()
    with pytest.raises(ValueError, match=rf"worlds \[{worlds[0]}\] do not exist"):
        core.reset(worlds=worlds)


def test_a_rejected_reset_changes_nothing():
    rng = np.random.default_rng(2)
    core = make_core()
    for _ in range(3):
        core.step(valid_actions(rng))
    before = [d.qpos.copy() for d in core.datas], core.arrays["step"].copy()
    with pytest.raises(ValueError):
        core.reset(seed=1, worlds=[0, 5])
    for data, qpos in zip(core.datas, before[0]):
        np.testing.assert_array_equal(data.qpos, qpos)
    np.testing.assert_array_equal(core.arrays["step"], before[1])


@pytest.mark.parametrize("value", [-1, -1e-9, 1e4, NAN, INF, True, "1", None])
def test_bad_collision_scale_is_rejected_and_not_applied(value):
    core = make_core()
    core.collision_scale = 0.5
    with pytest.raises(ValueError, match="collision_scale"):
        core.collision_scale = value
    assert core.collision_scale == 0.5


def test_collision_scale_starts_from_the_config_and_can_be_set():
    core = SwarmCore(SwarmConfig(num_drones=1, reward=RewardConfig(collision_scale=0.3)))
    assert core.collision_scale == 0.3
    core.collision_scale = 0
    assert core.collision_scale == 0.0
