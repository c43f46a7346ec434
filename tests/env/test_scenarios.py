"""Test scenarios (paper IV-F): goals stay in free space, move when they should, repeat."""
import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore, arena
from mjswarm_env import crazyflie as cf
from mjswarm_env.config import NoiseConfig, ObstacleConfig, ScenarioConfig, TimingConfig
from mjswarm_env.scenarios import SCENARIOS, bezier

DT = 0.01


def goal_history(name, seed=0, n=4, steps=1500, density=0.3):
    cfg = SwarmConfig(num_drones=n, obstacles=ObstacleConfig(density=density),
                      noise=NoiseConfig(thrust=0.0, sensor=0.0),
                      timing=TimingConfig(episode_steps=steps),
                      scenario=ScenarioConfig(name=name))
    core = SwarmCore(cfg, 1)
    core.reset(seed=seed)
    hover = np.full((1, n, 4), cf.HOVER_COMMAND)
    goals = [core.arrays["goal"][0].copy()]
    for _ in range(steps - 1):
        core.step(hover)
        goals.append(core.arrays["goal"][0].copy())
        np.testing.assert_array_equal(core.datas[0].mocap_pos[core.index.goal_mocap], goals[-1])
    return core, np.stack(goals)                    # [T, N, 3]


def change_steps(goals):
    return np.flatnonzero(np.any(goals[1:] != goals[:-1], axis=(1, 2))) + 1


def assert_in_free_space(core, goals, clearance):
    xy = goals.reshape(-1, 3)
    centers = core.arrays["obstacle_xy"][0]
    assert np.all(arena.clearance(xy[:, :2], centers, core.config.obstacles.radius)
                  >= clearance - 1e-9)
    assert np.all(np.abs(xy[:, :2]) <= arena.ROOM_HALF - 0.5)
    lo, hi = core.config.scenario.goal_z
    assert np.all((xy[:, 2] >= lo) & (xy[:, 2] <= hi))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_swap_goals_permute_every_four_to_six_seconds(seed):
    core, goals = goal_history("swap_goals", seed)
    changes = change_steps(goals)
    assert len(changes) >= 2
    gaps = np.diff(np.concatenate([[0], changes]))
    assert np.all((gaps >= round(4 / DT)) & (gaps <= round(6 / DT)))
    first = goals[0]
    for t in changes:
        # the same set of goals, shuffled: every goal is one of the initial goals
        assert sorted(map(tuple, goals[t])) == sorted(map(tuple, first))
        assert not np.array_equal(goals[t], goals[t - 1])
    assert_in_free_space(core, goals, 1.0 - core.config.obstacles.radius)  # cell centres


@pytest.mark.parametrize("seed", [0, 3])
def test_dynamic_same_goal_jumps_to_other_free_cells(seed):
    core, goals = goal_history("dynamic_same_goal", seed)
    assert np.all(goals == goals[:, :1])            # shared by all drones
    changes = change_steps(goals)
    assert len(changes) >= 2
    gaps = np.diff(np.concatenate([[0], changes]))
    assert np.all((gaps >= 400) & (gaps <= 600))
    occupied = set(map(tuple, core.arrays["obstacle_xy"][0]))
    for t in np.concatenate([[0], changes]):
        xy = tuple(goals[t, 0, :2])
        assert any(np.allclose(xy, c) for c in arena.CELL_CENTERS) and xy not in occupied
    for t in changes:
        assert np.linalg.norm(goals[t, 0, :2] - goals[t - 1, 0, :2]) > 0.5


@pytest.mark.parametrize("seed", [0, 1, 4])
def test_pursuit_goal_moves_smoothly_on_bounded_curves_in_free_space(seed):
    core, goals = goal_history("pursuit_evasion", seed, density=0.2)
    g = goals[:, 0]
    assert np.all(goals == goals[:, :1])
    step = np.linalg.norm(np.diff(g, axis=0), axis=1)
    cfg = core.config.scenario
    curve_steps = round(cfg.curve_duration / DT)
    # a curve is at most max_travel long, so no step covers more than 2 x its mean speed
    assert step.max() <= 2 * cfg.max_travel / curve_steps + 1e-9
    for k in range(len(g) // curve_steps):
        segment = g[k * curve_steps:(k + 1) * curve_steps + 1]
        assert np.linalg.norm(np.diff(segment, axis=0), axis=1).sum() <= cfg.max_travel + 1e-9
    assert step.sum() > 0.5                          # it does move
    assert_in_free_space(core, goals, cfg.goal_clearance)


def test_bezier_endpoints_and_midpoint():
    p = np.array([[0.0, 0, 0], [1, 2, 0], [2, 0, 0]])
    np.testing.assert_allclose(bezier(p, 0.0), p[0])
    np.testing.assert_allclose(bezier(p, 1.0), p[2])
    np.testing.assert_allclose(bezier(p, 0.5), [1.0, 1.0, 0.0])


@pytest.mark.parametrize("name", ["swap_goals", "pursuit_evasion", "dynamic_same_goal"])
def test_scenarios_are_deterministic_and_restorable(name):
    _, first = goal_history(name, seed=7, steps=700)
    _, again = goal_history(name, seed=7, steps=700)
    np.testing.assert_array_equal(first, again)
    _, other = goal_history(name, seed=8, steps=700)
    assert not np.array_equal(first, other)
    # snapshot mid-episode, run on, restore: the goal sequence repeats exactly
    cfg = SwarmConfig(num_drones=3, scenario=ScenarioConfig(name=name))
    core = SwarmCore(cfg, 1)
    core.reset(seed=1)
    hover = np.full((1, 3, 4), cf.HOVER_COMMAND)
    for _ in range(350):
        core.step(hover)
    snap = core.snapshot(0)
    run = [core.step(hover)[0] for _ in range(400)]
    core.restore(snap, 0)
    rerun = [core.step(hover)[0] for _ in range(400)]
    for a, b in zip(run, rerun):
        np.testing.assert_array_equal(a, b)


def test_mix_draws_only_training_scenarios():
    core = SwarmCore(SwarmConfig(num_drones=2, scenario=ScenarioConfig(name="mix")), 8)
    core.reset(seed=0)
    drawn = {core.scenario(b) for b in range(8)}
    assert drawn == {"random_goals", "same_goal"}
    assert set(SCENARIOS) >= {"swap_goals", "pursuit_evasion", "dynamic_same_goal"}
