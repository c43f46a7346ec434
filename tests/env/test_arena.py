"""Obstacle layouts, spawns and goals: the arena functions and what SwarmCore resets to.

Contract checked (arena.py, FACTS.md): int(64 * density) cylinders on distinct cells of
the 8 x 8 grid; spawns and goals on free cell centres (spawns jittered), never inside a
cylinder (xy distance to every axis > radius + 0.05 m) and never within 0.2 m of each
other; drones share a cell only on height bands at least 0.2 m apart, and a clear
ValueError says when they cannot fit; the shared goal sits on the free cell with the most
clearance; everything is a function of the seed.
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore, arena, scenarios
from mjswarm_env.config import NoiseConfig, ObstacleConfig, ScenarioConfig

DENSITIES = (0.0, 0.2, 0.35, 0.5, 0.65, 0.8)
NUM_DRONES = (1, 8, 32, 128)
SIZES = (0.3, 0.6, 0.85)
SPAWN_Z, GOAL_Z = ScenarioConfig().spawn_z, ScenarioConfig().goal_z
MIN_GAP = 0.2                 # m, between any two spawns / any two goals
OBSTACLE_MARGIN = 0.05        # m, beyond the cylinder radius


# --------------------------------------------------------------------------- helpers
def cell_center(c: int) -> tuple[float, float]:
    return (-3.5 + c // 8, -3.5 + c % 8)


def cell_of(x: float, y: float) -> int:
    """The grid cell a point (within 0.5 m of a cell centre) belongs to."""
    return 8 * math.floor(x + 4.0) + math.floor(y + 4.0)


def obstacle_count(density: float) -> int:
    return int(64 * density)


def fits(n: int, free: int, z_range) -> bool:
    """Distinct cells for all, or ceil(n / free) height bands at least MIN_GAP tall."""
    levels = -(-n // free)
    return levels == 1 or (z_range[1] - z_range[0]) / levels >= MIN_GAP


def assert_points_valid(points, centers, radius, z_range, cells, jitter):
    """Every point on a listed cell (within jitter), in z_range, off the cylinders, and at
    least MIN_GAP from every other point."""
    points = np.asarray(points)
    for p in points:
        assert z_range[0] - 1e-12 <= p[2] <= z_range[1] + 1e-12
        assert any(abs(p[0] - cx) <= jitter + 1e-12 and abs(p[1] - cy) <= jitter + 1e-12
                   for cx, cy in (cell_center(c) for c in cells))
        for cx, cy in centers:
            assert math.hypot(p[0] - cx, p[1] - cy) > radius + OBSTACLE_MARGIN
    gaps = np.linalg.norm(points[:, None] - points[None], axis=-1)
    gaps[np.diag_indices(len(points))] = np.inf
    assert gaps.min() >= MIN_GAP - 1e-9


def assert_obstacle_layout(xy, density):
    """xy [M, 2]: int(64 density) cylinders, each on a distinct grid cell centre."""
    assert len(xy) == obstacle_count(density)
    cells = []
    for x, y in xy:
        matches = [c for c in range(64) if np.allclose(cell_center(c), (x, y), atol=1e-12)]
        assert len(matches) == 1
        cells.append(matches[0])
    assert len(set(cells)) == len(cells)
    return cells


def brute_clearance(cell: int, obstacle_cells, radius: float) -> float:
    """Distance from a cell centre to the nearest cylinder surface or wall."""
    x, y = cell_center(cell)
    best = arena.ROOM_HALF - max(abs(x), abs(y))
    for c in obstacle_cells:
        ox, oy = cell_center(c)
        best = min(best, math.hypot(x - ox, y - oy) - radius)
    return best


def make_core(n: int, density: float, size: float, scenario: str = "mix",
              num_worlds: int = 1) -> SwarmCore:
    config = SwarmConfig(num_drones=n, obstacles=ObstacleConfig(density=density, size=size),
                         noise=NoiseConfig(thrust=0.0, sensor=0.0),
                         scenario=ScenarioConfig(name=scenario))
    return SwarmCore(config, num_worlds=num_worlds)


def world_state(core: SwarmCore, world: int = 0):
    """(spawn positions [N, 3], quaternions [N, 4], velocities [N, 6]) read from MuJoCo."""
    data, n = core.datas[world], core.num_drones
    qpos = data.qpos[core.index.drone_qpos].reshape(n, 7)
    qvel = data.qvel[core.index.drone_qvel].reshape(n, 6)
    return qpos[:, :3].copy(), qpos[:, 3:].copy(), qvel.copy()


# --------------------------------------------------------------------------- the grid
def test_cell_centers_are_the_8x8_grid():
    assert arena.CELL_CENTERS.shape == (64, 2)
    for c in range(64):
        np.testing.assert_allclose(arena.CELL_CENTERS[c], cell_center(c))


@pytest.mark.parametrize("density", DENSITIES + (1.0,))
def test_obstacle_cells_are_distinct_and_counted(density):
    for seed in range(20):
        cells = arena.sample_obstacle_cells(np.random.default_rng(seed), obstacle_count(density))
        assert len(cells) == obstacle_count(density) == len(set(cells.tolist()))
        assert all(0 <= c < 64 for c in cells)
        assert list(cells) == sorted(cells)
        free = arena.free_cells(cells)
        assert sorted(set(free.tolist()) | set(cells.tolist())) == list(range(64))
        assert not set(free.tolist()) & set(cells.tolist())


def test_obstacle_cells_vary_with_the_seed():
    layouts = {tuple(arena.sample_obstacle_cells(np.random.default_rng(s), 12))
               for s in range(20)}
    assert len(layouts) == 20


# --------------------------------------------------------------------------- sample_points
@pytest.mark.parametrize("density", DENSITIES)
@pytest.mark.parametrize("n", NUM_DRONES)
@pytest.mark.parametrize("size", SIZES)
def test_sampled_spawns_and_goals_are_valid(density, n, size):
    radius = size / 2
    for seed in range(12):
        rng = np.random.default_rng([seed, n])
        occupied = arena.sample_obstacle_cells(rng, obstacle_count(density))
        centers = arena.CELL_CENTERS[occupied]
        free = arena.free_cells(occupied)
        for z_range, jitter in ((SPAWN_Z, 0.1), (GOAL_Z, 0.0), (SPAWN_Z, 0.2)):
            if not fits(n, len(free), z_range):
                with pytest.raises(ValueError, match="do not fit"):
                    arena.sample_points(rng, free, n, z_range, jitter)
                continue
            points = arena.sample_points(rng, free, n, z_range, jitter)
            assert points.shape == (n, 3)
            assert_points_valid(points, centers, radius, z_range, free, jitter)
            if n <= len(free):                        # distinct cells while there are enough
                assert len({cell_of(x, y) for x, y, _ in points}) == n


def test_the_capacity_cases_of_the_matrix_include_both_outcomes():
    # 128 drones on 13 free cells: 10 bands fit in 2 m of spawn heights, not in 1.5 m of goals.
    assert fits(128, 64 - obstacle_count(0.8), SPAWN_Z)
    assert not fits(128, 64 - obstacle_count(0.8), GOAL_Z)


def test_random_goals_scenario_gives_valid_goals():
    config = ScenarioConfig()
    for seed in range(30):
        rng = np.random.default_rng(seed)
        occupied = arena.sample_obstacle_cells(rng, 16)
        goals, goal_radius = scenarios.random_goals(rng, occupied, 0.3, 24, config)
        assert goal_radius == config.random_goal_radius
        assert_points_valid(goals, arena.CELL_CENTERS[occupied], 0.3, config.goal_z,
                            arena.free_cells(occupied), 0.0)


def test_sample_points_errors_are_clear():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="no free cell"):
        arena.sample_points(rng, np.array([], dtype=np.int64), 4, SPAWN_Z, 0.1)
    free = arena.free_cells(arena.sample_obstacle_cells(rng, obstacle_count(0.8)))
    with pytest.raises(ValueError, match="128 drones do not fit on 13 free cells"):
        arena.sample_points(rng, free, 128, GOAL_Z, 0.0)


# --------------------------------------------------------------------------- same goal
@pytest.mark.parametrize("density", DENSITIES)
@pytest.mark.parametrize("size", SIZES)
def test_same_goal_is_the_free_cell_with_most_clearance(density, size):
    radius, config = size / 2, ScenarioConfig()
    for seed in range(15):
        rng = np.random.default_rng([seed, 99])
        occupied = arena.sample_obstacle_cells(rng, obstacle_count(density))
        goals, goal_radius = scenarios.same_goal(rng, occupied, radius, 6, config)
        assert goal_radius == config.same_goal_radius
        assert (goals == goals[0]).all()
        goal = goals[0]
        assert config.goal_z[0] <= goal[2] <= config.goal_z[1]
        free = [c for c in range(64) if c not in set(occupied.tolist())]
        on = [c for c in free if np.allclose(cell_center(c), goal[:2], atol=1e-12)]
        assert len(on) == 1, "the shared goal must sit on a free cell centre"
        best = max(brute_clearance(c, occupied, radius) for c in free)
        assert brute_clearance(on[0], occupied, radius) >= best - 1e-9
        for cx, cy in arena.CELL_CENTERS[occupied]:
            assert math.hypot(goal[0] - cx, goal[1] - cy) > radius + OBSTACLE_MARGIN


def test_same_goal_in_an_empty_room_is_a_central_cell_and_ties_vary():
    central = {(-0.5, -0.5), (-0.5, 0.5), (0.5, -0.5), (0.5, 0.5)}
    seen = set()
    for seed in range(40):
        goal = arena.farthest_free_point(np.random.default_rng(seed), np.array([], dtype=int),
                                         0.3, GOAL_Z)
        seen.add((float(goal[0]), float(goal[1])))
    assert seen == central


def test_same_goal_without_free_cells_raises():
    with pytest.raises(ValueError, match="no free cell"):
        arena.farthest_free_point(np.random.default_rng(0), np.arange(64), 0.3, GOAL_Z)


# --------------------------------------------------------------------------- scenarios
def test_mix_draws_both_training_scenarios():
    drawn = [scenarios.draw("mix", np.random.default_rng(s)) for s in range(40)]
    assert set(drawn) == {"random_goals", "same_goal"}
    for name in ("random_goals", "same_goal"):
        assert scenarios.draw(name, np.random.default_rng(0)) == name


def test_core_mix_episodes_have_the_goals_of_their_scenario():
    core = make_core(8, 0.2, 0.6, scenario="mix")
    seen = set()
    for seed in range(40):
        core.reset(seed=seed)
        name = core.scenario(0)
        seen.add(name)
        goals = core.arrays["goal"][0]
        if name == "same_goal":
            assert (goals == goals[0]).all()
            assert core.arrays["goal_radius"][0] == ScenarioConfig().same_goal_radius
        else:
            assert len({tuple(g) for g in goals}) == 8
            assert core.arrays["goal_radius"][0] == ScenarioConfig().random_goal_radius
    assert seen == {"random_goals", "same_goal"}


# --------------------------------------------------------------------------- SwarmCore resets
CORE_CASES = [(n, density, size)
              for n, (density, size) in itertools.product(
                  NUM_DRONES, [(0.0, 0.3), (0.2, 0.6), (0.35, 0.85), (0.5, 0.45), (0.8, 0.85)])]


@pytest.mark.parametrize("n,density,size", CORE_CASES)
def test_core_resets_are_valid(n, density, size):
    free = 64 - obstacle_count(density)
    scenario = "mix" if fits(n, free, GOAL_Z) else "same_goal"
    core = make_core(n, density, size, scenario=scenario)
    radius = size / 2
    obstacle_geoms = core.index.obstacle_geoms
    for seed in range(8):
        core.reset(seed=seed)
        xy = core.arrays["obstacle_xy"][0]
        obstacle_cells = assert_obstacle_layout(xy, density)
        free_cells = [c for c in range(64) if c not in obstacle_cells]
        np.testing.assert_allclose(core.arrays["obstacle_radius"][0], radius)
        # The MuJoCo cylinders stand where the arrays say, with the configured radius.
        model, data = core.models[0], core.datas[0]
        np.testing.assert_allclose(data.geom_xpos[obstacle_geoms, :2], xy)
        np.testing.assert_allclose(model.geom_size[obstacle_geoms, 0], radius)
        spawn, quat, qvel = world_state(core)
        assert_points_valid(spawn, xy, radius, SPAWN_Z, free_cells,
                            core.config.scenario.spawn_jitter)
        np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0)
        np.testing.assert_array_equal(quat[:, 1:3], 0.0)        # upright, yaw only
        np.testing.assert_array_equal(qvel, 0.0)
        goals = core.arrays["goal"][0]
        mocap = core.datas[0].mocap_pos[core.index.goal_mocap]
        np.testing.assert_array_equal(mocap, goals)
        if core.scenario(0) == "same_goal":
            assert (goals == goals[0]).all()
            assert_points_valid(goals[:1], xy, radius, GOAL_Z, free_cells, 0.0)
        else:
            assert_points_valid(goals, xy, radius, GOAL_Z, free_cells, 0.0)


def test_core_reset_raises_when_random_goals_do_not_fit():
    core = make_core(128, 0.8, 0.6, scenario="random_goals")
    with pytest.raises(ValueError, match="do not fit"):
        core.reset(seed=0)


def test_core_reset_raises_without_free_cells():
    core = make_core(4, 1.0, 0.6, scenario="random_goals")
    with pytest.raises(ValueError, match="no free cell"):
        core.reset(seed=0)


# --------------------------------------------------------------------------- determinism
def episode_fingerprint(core: SwarmCore, world: int = 0) -> dict[str, np.ndarray]:
    spawn, quat, _ = world_state(core, world)
    return {"spawn": spawn, "quat": quat, "goal": core.arrays["goal"][world].copy(),
            "obstacles": core.arrays["obstacle_xy"][world].copy(),
            "obs": core.arrays["obs"][world].copy()}


def assert_same(a: dict, b: dict) -> None:
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_arena_functions_are_deterministic_for_a_seed():
    def draw(seed):
        rng = np.random.default_rng(seed)
        occupied = arena.sample_obstacle_cells(rng, 12)
        free = arena.free_cells(occupied)
        return (occupied, arena.sample_points(rng, free, 32, SPAWN_Z, 0.1),
                arena.farthest_free_point(rng, occupied, 0.3, GOAL_Z))

    for x, y in zip(draw(5), draw(5)):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(draw(5)[1], draw(6)[1])


def test_core_reset_is_deterministic_for_a_seed():
    a, b = make_core(16, 0.2, 0.6), make_core(16, 0.2, 0.6)
    a.reset(seed=42)
    b.reset(seed=42)
    assert_same(episode_fingerprint(a), episode_fingerprint(b))
    assert a.scenario(0) == b.scenario(0)
    b.reset(seed=43)
    assert not np.array_equal(episode_fingerprint(a)["spawn"], episode_fingerprint(b)["spawn"])


def test_core_world_streams_do_not_depend_on_the_number_of_worlds():
    single, triple = make_core(8, 0.35, 0.6), make_core(8, 0.35, 0.6, num_worlds=3)
    single.reset(seed=7)
    triple.reset(seed=7)
    assert_same(episode_fingerprint(single), episode_fingerprint(triple, 0))
    spawns = [episode_fingerprint(triple, w)["spawn"] for w in range(3)]
    assert not np.array_equal(spawns[0], spawns[1])
    assert not np.array_equal(spawns[1], spawns[2])


def test_core_worlds_of_neighbouring_seeds_do_not_share_streams():
    # World b of seed s must not replay world 0 of seed s + b (as "seed + b" seeding would).
    pair, single = make_core(8, 0.35, 0.6, num_worlds=2), make_core(8, 0.35, 0.6)
    pair.reset(seed=7)
    single.reset(seed=8)
    assert not np.array_equal(episode_fingerprint(pair, 1)["spawn"],
                              episode_fingerprint(single)["spawn"])


def test_core_reset_without_seed_continues_the_stream():
    a, b = make_core(8, 0.2, 0.6), make_core(8, 0.2, 0.6)
    a.reset(seed=3)
    first = episode_fingerprint(a)
    a.reset()
    second = episode_fingerprint(a)
    assert not np.array_equal(first["spawn"], second["spawn"])
    b.reset(seed=3)
    b.reset()
    assert_same(second, episode_fingerprint(b))
