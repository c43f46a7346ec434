"""Reward terms on hand-computed cases, and the reward, collisions and metrics of SwarmCore.

Collision scenes are built by writing the drones' qpos into world 0 after ``reset`` and
hovering them (noise off, hover command: thrust equals weight exactly, so they stay put).
Two drones stacked 6 cm apart are inside the reward's collision distance (10 cm) without
their 3 cm thick collision discs touching, so they stay in contact for as long as we like.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore, rewards
from mjswarm_env.observations import grid_obstacle_distance, pairwise_distance
from mjswarm_env import crazyflie as cf
from mjswarm_env.config import (AeroConfig, COLLISION_TERMS, DEFAULT_REWARD_WEIGHTS, SHAPED_TERMS,
                                MetricConfig, NoiseConfig, ObstacleConfig, RewardConfig,
                                ScenarioConfig, TimingConfig)

EPS = 1e-6
STACK_GAP = 0.06          # m, vertical centre distance of a stacked pair


# --------------------------------------------------------------------------- pure terms
def test_distance_is_minus_norm():
    rel = np.array([[[3.0, 4.0, 0.0], [0.0, 0.0, 0.0], [1.0, -2.0, 2.0]]])
    np.testing.assert_allclose(rewards.distance(rel), [[-5.0, 0.0, -3.0]])


def test_effort_is_minus_norm_of_commands():
    action = np.array([[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 0.0], [0.3, 0.0, 0.4, 0.0]])
    np.testing.assert_allclose(rewards.effort(action), [-2.0, 0.0, -0.5])


def test_floor_is_minus_one_on_the_floor():
    on_floor = np.array([[True, False, True]])
    out = rewards.floor(on_floor)
    assert out.dtype.kind == "f"
    np.testing.assert_array_equal(out, [[-1.0, 0.0, -1.0]])


def test_orientation_is_r33():
    c = math.sqrt(0.5)
    rot = np.stack([np.eye(3), np.diag([1.0, -1.0, -1.0]),           # upright, upside down
                    np.array([[1.0, 0.0, 0.0], [0.0, c, -c], [0.0, c, c]]),   # 45 deg roll
                    np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])])  # 90 pitch
    np.testing.assert_allclose(rewards.orientation(rot), [1.0, -1.0, c, 0.0], atol=1e-15)


def test_orientation_does_not_alias_its_input():
    rot = np.eye(3)[None].repeat(2, axis=0)
    out = rewards.orientation(rot)
    out[0] = 7.0
    assert rot[0, 2, 2] == 1.0


def test_spin_is_minus_norm():
    omega = np.array([[0.0, 3.0, 4.0], [0.0, 0.0, 0.0], [-2.0, 0.0, 0.0]])
    np.testing.assert_allclose(rewards.spin(omega), [-5.0, 0.0, -2.0])


def test_proximity_sums_closeness_of_valid_neighbours():
    reach = 0.2
    dist = np.array([[[0.1, 0.15, 0.3], [0.0, 0.05, np.inf], [0.2, 0.25, 1.0]]])
    valid = np.array([[[True, True, True], [True, True, False], [True, True, True]]])
    np.testing.assert_allclose(rewards.proximity(dist, valid, reach),
                               [[-(0.5 + 0.25), -(1.0 + 0.75), 0.0]])


def test_proximity_ignores_invalid_slots_whatever_their_distance():
    dist = np.array([[[0.05, 0.0], [0.1, 0.1]]])
    valid = np.array([[[False, False], [True, False]]])
    np.testing.assert_allclose(rewards.proximity(dist, valid, 0.2), [[0.0, -0.5]])


def test_collision_radius_matches_the_physics_disc():
    core = SwarmCore(SwarmConfig(num_drones=2))
    geom = mujoco.mj_name2id(core.models[0], mujoco.mjtObj.mjOBJ_GEOM, "drone0/collision")
    assert core.models[0].geom_size[geom, 0] == pytest.approx(cf.COLLISION_RADIUS)
    assert rewards.DRONE_COLLISION_DISTANCE == pytest.approx(2 * cf.COLLISION_RADIUS)
    assert rewards.FLOOR_HEIGHT == pytest.approx(cf.COLLISION_RADIUS)


@pytest.mark.parametrize("direction", [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, -2.0, 2.0]])
def test_drone_contacts_threshold(direction):
    u = np.array(direction) / np.linalg.norm(direction)
    d = rewards.DRONE_COLLISION_DISTANCE
    origin = np.array([1.0, -2.0, 3.0])
    pos = np.array([[origin, origin + (d - EPS) * u, origin + 5 * u,
                     origin + 5 * u + (d + EPS) * u]])
    contact = rewards.drone_contacts(pairwise_distance(pos))
    expected = np.zeros((1, 4, 4), dtype=bool)
    expected[0, 0, 1] = expected[0, 1, 0] = True
    np.testing.assert_array_equal(contact, expected)


def test_drone_contacts_is_symmetric_without_diagonal():
    pos = np.random.default_rng(3).uniform(0.0, 0.25, (3, 10, 3))
    contact = rewards.drone_contacts(pairwise_distance(pos))
    reach = rewards.DRONE_COLLISION_DISTANCE
    for b in range(3):
        for i in range(10):
            assert not contact[b, i, i]
            for j in range(10):
                if i != j:
                    close = math.dist(pos[b, i], pos[b, j]) <= reach
                    assert contact[b, i, j] == contact[b, j, i] == close
    assert contact.any() and not contact.all()


def test_obstacle_contacts_threshold_in_xy_only():
    centers = np.array([[[0.0, 0.0], [3.0, 1.0]]])
    radius = np.array([[0.3, 0.2]])
    reach0, reach1 = 0.3 + cf.COLLISION_RADIUS, 0.2 + cf.COLLISION_RADIUS
    c = math.sqrt(0.5)
    xy = np.array([[[reach0 - EPS, 0.0], [0.0, -(reach0 + EPS)],
                    [3.0 + c * (reach1 - EPS), 1.0 + c * (reach1 - EPS)],
                    [3.0 - (reach1 + EPS), 1.0], [10.0, 10.0]]])
    contact = rewards.obstacle_contacts(grid_obstacle_distance(xy, centers, radius, 0.1)[..., 4, :])
    expected = np.array([[[True, False], [False, False], [False, True], [False, False],
                          [False, False]]])
    np.testing.assert_array_equal(contact, expected)


def test_new_contacts_counts_pairs_that_started():
    previous = np.array([[[False, True, False], [True, False, False], [False, False, False]]])
    contact = np.array([[[False, True, True], [True, False, True], [True, True, False]]])
    np.testing.assert_array_equal(rewards.new_contacts(contact, previous), [[1, 1, 2]])
    np.testing.assert_array_equal(rewards.new_contacts(previous, contact), [[0, 0, 0]])
    np.testing.assert_array_equal(rewards.new_contacts(contact, contact), [[0, 0, 0]])


def test_default_weights_are_the_papers():
    assert dict(DEFAULT_REWARD_WEIGHTS) == {
        "distance": 1.0, "effort": 0.05, "floor": 1.0, "orientation": 1.0, "spin": 0.1,
        "proximity": 0.04, "drone_collision": 5.0, "obstacle_collision": 5.0}
    assert set(SHAPED_TERMS) | set(COLLISION_TERMS) == set(DEFAULT_REWARD_WEIGHTS)
    assert not set(SHAPED_TERMS) & set(COLLISION_TERMS)
    assert RewardConfig().shaping_scale == 0.005
    assert RewardConfig().proximity_range == pytest.approx(4 * 0.0325 * math.sqrt(2))


def test_term_factors_apply_weights_and_scales():
    weights = {name: float(i + 1) for i, name in enumerate(DEFAULT_REWARD_WEIGHTS)}
    shaping, collision = 0.01, 3.0
    factors = rewards.term_factors(weights, shaping, collision)
    assert factors.shape == (len(rewards.TERMS),)
    for i, name in enumerate(rewards.TERMS):
        scale = shaping if name in SHAPED_TERMS else collision
        assert factors[i] == pytest.approx(weights[name] * scale)
    assert rewards.term_factors(weights, shaping, 0.0)[rewards.TERMS.index("proximity")] == 0
    assert rewards.term_factors(weights, 0.0, collision)[rewards.TERMS.index("spin")] == 0


def test_term_factors_follow_the_default_weights():
    factors = dict(zip(rewards.TERMS, rewards.term_factors(DEFAULT_REWARD_WEIGHTS, 0.005, 0.5)))
    assert factors["drone_collision"] == pytest.approx(2.5)
    assert factors["distance"] == pytest.approx(0.005)
    assert factors["effort"] == pytest.approx(0.05 * 0.005)


# --------------------------------------------------------------------------- SwarmCore helpers
def make_core(num_drones: int, *, density: float = 0.0, num_worlds: int = 1,
              reward: RewardConfig | None = None, episode_steps: int = 1500,
              grace: float = 1.5, final_window: float = 1.0,
              noise: bool = False) -> SwarmCore:
    config = SwarmConfig(
        num_drones=num_drones,
        obstacles=ObstacleConfig(density=density),
        noise=NoiseConfig() if noise else NoiseConfig(thrust=0.0, sensor=0.0),
        aero=AeroConfig(downwash=noise),     # stacked test drones stay put without noise
        reward=reward if reward is not None else RewardConfig(),
        timing=TimingConfig(episode_steps=episode_steps),
        scenario=ScenarioConfig(name="random_goals"),
        metrics=MetricConfig(collision_grace=grace, final_window=final_window))
    return SwarmCore(config, num_worlds=num_worlds)


def drone_qpos(core: SwarmCore, world: int = 0) -> np.ndarray:
    """View [N, 7] of the drones' qpos in ``world``."""
    return core.datas[world].qpos[core.index.drone_qpos].reshape(core.num_drones, 7)


def place(core: SwarmCore, drone: int, position, world: int = 0) -> None:
    """Put a drone at rest, upright, at ``position`` and recompute MuJoCo's derived state.

    The core's last position moves too, so the jump is not counted as flight distance."""
    qpos = drone_qpos(core, world)
    qpos[drone, :3] = position
    qpos[drone, 3:] = [1.0, 0.0, 0.0, 0.0]
    qvel = core.datas[world].qvel[core.index.drone_qvel].reshape(core.num_drones, 6)
    qvel[drone] = 0.0
    core.arrays["last_pos"][world, drone] = position
    mujoco.mj_forward(core.models[world], core.datas[world])


def hover(core: SwarmCore) -> np.ndarray:
    return np.full((core.num_worlds, core.num_drones, 4), cf.HOVER_COMMAND)


def stack_pair(core: SwarmCore) -> np.ndarray:
    """Drones 0 and 1 stacked STACK_GAP apart above drone 0's spawn; returns the lower one."""
    base = drone_qpos(core)[0, :3].copy()
    base[2] = 2.0
    place(core, 0, base)
    place(core, 1, base + [0.0, 0.0, STACK_GAP])
    return base


def disable_physical_contact(core: SwarmCore, drone: int, world: int = 0) -> None:
    """Let a drone pass through cylinders (so a geometric contact can last)."""
    geom = mujoco.mj_name2id(core.models[world], mujoco.mjtObj.mjOBJ_GEOM,
                             f"drone{drone}/collision")
    core.models[world].geom_contype[geom] = 0
    core.models[world].geom_conaffinity[geom] = 0


# --------------------------------------------------------------------------- SwarmCore reward
def test_reward_is_the_sum_of_the_terms_every_step():
    core = make_core(8, density=0.3, num_worlds=2, noise=True)
    core.reset(seed=11)
    rng = np.random.default_rng(12)
    for _ in range(40):
        _, reward, _, info = core.step(rng.uniform(-0.2, 1.2, (2, 8, 4)))
        terms = info["terms"]
        assert set(terms) == set(DEFAULT_REWARD_WEIGHTS)
        assert reward.shape == (2, 8)
        total = np.zeros((2, 8))
        for name in DEFAULT_REWARD_WEIGHTS:
            assert terms[name].shape == (2, 8)
            total += terms[name]
        np.testing.assert_allclose(reward, total, rtol=1e-12, atol=1e-15)


def test_shaped_terms_match_the_mujoco_state():
    weights = {"distance": 2.0, "effort": 0.3, "floor": 4.0, "orientation": 1.5, "spin": 0.7}
    core = make_core(4, density=0.2, reward=RewardConfig(weights=weights, shaping_scale=0.01))
    core.reset(seed=4)
    floor_pos = drone_qpos(core)[3, :3].copy()
    place(core, 3, [floor_pos[0], floor_pos[1], cf.COLLISION_HALF_HEIGHT])   # on the floor
    rng = np.random.default_rng(5)
    saw_floor = saw_tilt = False
    for _ in range(30):
        actions = rng.uniform(-0.3, 1.3, (1, 4, 4))
        actions[0, 3] = 0.0                                   # drone 3 stays on the floor
        _, _, _, info = core.step(actions)
        terms = info["terms"]
        qpos = drone_qpos(core)
        qvel = core.datas[0].qvel[core.index.drone_qvel].reshape(4, 6)
        for i in range(4):
            pos, quat = qpos[i, :3], qpos[i, 3:]
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, quat)
            command = [min(max(a, 0.0), 1.0) for a in actions[0, i]]
            on_floor = pos[2] <= cf.COLLISION_RADIUS
            expected = {
                "distance": -math.dist(pos, core.arrays["goal"][0, i]),
                "effort": -math.sqrt(sum(c * c for c in command)),
                "floor": -1.0 if on_floor else 0.0,
                "orientation": rot[8],
                "spin": -math.sqrt(sum(w * w for w in qvel[i, 3:])),
            }
            for name, value in expected.items():
                assert terms[name][0, i] == pytest.approx(weights[name] * 0.01 * value,
                                                          rel=1e-9, abs=1e-12), name
            saw_floor |= on_floor
            saw_tilt |= rot[8] < 0.999
    assert saw_floor and saw_tilt


def collision_terms_of_pair(core: SwarmCore, steps: int) -> list[dict[str, np.ndarray]]:
    history = []
    for _ in range(steps):
        _, _, _, info = core.step(hover(core))
        q = drone_qpos(core)
        assert np.linalg.norm(q[0, :3] - q[1, :3]) == pytest.approx(STACK_GAP, abs=1e-6)
        history.append({k: v[0].copy() for k, v in info["terms"].items()})
    return history


def test_drone_collision_is_penalised_once_per_contact():
    core = make_core(3)
    core.reset(seed=21)
    base = stack_pair(core)
    penalty = -DEFAULT_REWARD_WEIGHTS["drone_collision"]
    history = collision_terms_of_pair(core, 15)
    np.testing.assert_allclose(history[0]["drone_collision"], [penalty, penalty, 0.0])
    for terms in history[1:]:
        np.testing.assert_array_equal(terms["drone_collision"], 0.0)
    # Separate the pair, then bring it back together: a new collision, penalised once more.
    place(core, 1, base + [0.0, 0.0, 0.5])
    _, _, _, info = core.step(hover(core))
    np.testing.assert_array_equal(info["terms"]["drone_collision"], 0.0)
    place(core, 1, base + [0.0, 0.0, STACK_GAP])
    history = collision_terms_of_pair(core, 5)
    np.testing.assert_allclose(history[0]["drone_collision"], [penalty, penalty, 0.0])
    for terms in history[1:]:
        np.testing.assert_array_equal(terms["drone_collision"], 0.0)


def test_proximity_term_of_a_close_pair():
    core = make_core(3)
    core.reset(seed=22)
    stack_pair(core)
    reach = core.config.reward.proximity_range
    expected = -DEFAULT_REWARD_WEIGHTS["proximity"] * (1.0 - STACK_GAP / reach)
    for terms in collision_terms_of_pair(core, 5):
        np.testing.assert_allclose(terms["proximity"], [expected, expected, 0.0], rtol=1e-6)


def test_obstacle_collision_is_penalised_once_per_contact():
    core = make_core(2, density=0.2)
    core.reset(seed=23)
    disable_physical_contact(core, 0)
    center = core.arrays["obstacle_xy"][0, 0]
    reach = core.arrays["obstacle_radius"][0, 0] + cf.COLLISION_RADIUS
    penalty = -DEFAULT_REWARD_WEIGHTS["obstacle_collision"]
    for _ in range(2):                                          # two separate contacts
        place(core, 0, [center[0] + reach - 0.01, center[1], 2.0])
        for step in range(8):
            _, _, _, info = core.step(hover(core))
            expected = penalty if step == 0 else 0.0
            np.testing.assert_allclose(info["terms"]["obstacle_collision"][0], [expected, 0.0])
        place(core, 0, [center[0] + reach + 0.01, center[1], 2.0])    # just outside
        for _ in range(3):
            _, _, _, info = core.step(hover(core))
            np.testing.assert_array_equal(info["terms"]["obstacle_collision"], 0.0)


@pytest.mark.parametrize("scale", [0.0, 0.25, 2.5])
def test_collision_scale_scales_the_collision_terms(scale):
    reference, scaled = make_core(3), make_core(3)
    scaled.collision_scale = scale
    assert scaled.collision_scale == scale
    for core in (reference, scaled):
        core.reset(seed=24)
        stack_pair(core)
    ref_hist = collision_terms_of_pair(reference, 4)
    new_hist = collision_terms_of_pair(scaled, 4)
    assert ref_hist[0]["drone_collision"][0] < 0 and ref_hist[0]["proximity"][0] < 0
    for ref, new in zip(ref_hist, new_hist):
        for name in COLLISION_TERMS:
            np.testing.assert_allclose(new[name], scale * ref[name], rtol=1e-12)
        for name in SHAPED_TERMS:
            np.testing.assert_allclose(new[name], ref[name], rtol=1e-12)


def test_collision_scale_initial_value_and_validation():
    core = make_core(2, reward=RewardConfig(collision_scale=0.5))
    assert core.collision_scale == 0.5
    for bad in (-0.1, 1e4, float("nan"), True, "1"):
        with pytest.raises(ValueError):
            core.collision_scale = bad
    assert core.collision_scale == 0.5


# --------------------------------------------------------------------------- metrics
def metrics_scene(episode_steps: int, grace: float) -> tuple[SwarmCore, list]:
    """Drones 0 and 1 stacked (in contact) at their goals, drone 2 alone at its goal,
    drone 3 hovering 3 m below its goal. Runs the episode; returns the core and infos."""
    core = make_core(4, episode_steps=episode_steps, grace=grace)
    core.reset(seed=31)
    stack_pair(core)
    qpos = drone_qpos(core)
    core.arrays["goal"][0, :3] = qpos[:3, :3]
    core.arrays["goal"][0, 3] = qpos[3, :3] + [0.0, 0.0, 3.0]
    infos = []
    for step in range(episode_steps):
        _, _, done, info = core.step(hover(core))
        assert done[0] == (step == episode_steps - 1)
        assert ("metrics" in info) == done[0]
        infos.append(info)
    return core, infos


def test_metrics_with_collisions_counted():
    _, infos = metrics_scene(episode_steps=20, grace=0.0)
    m = {k: v[0] for k, v in infos[-1]["metrics"].items()}
    np.testing.assert_array_equal(m["reached"], [True, True, True, False])
    np.testing.assert_array_equal(m["collided_drone"], [True, True, False, False])
    np.testing.assert_array_equal(m["collided_obstacle"], False)
    np.testing.assert_array_equal(m["collided"], [True, True, False, False])
    np.testing.assert_array_equal(m["success"], [False, False, True, False])
    np.testing.assert_allclose(m["final_distance"], [0.0, 0.0, 0.0, 3.0], atol=1e-6)
    np.testing.assert_allclose(m["flight_distance"], 0.0, atol=1e-6)


def test_metrics_ignore_collisions_in_the_grace_period():
    _, infos = metrics_scene(episode_steps=20, grace=1.5)           # 1.5 s > 20 steps
    m = {k: v[0] for k, v in infos[-1]["metrics"].items()}
    np.testing.assert_array_equal(m["collided"], False)
    np.testing.assert_array_equal(m["success"], [True, True, True, False])


def test_goal_needs_a_full_window_to_count_as_reached():
    window = MetricConfig().goal_window
    _, infos = metrics_scene(episode_steps=window - 1, grace=0.0)
    np.testing.assert_array_equal(infos[-1]["metrics"]["reached"], False)
    _, infos = metrics_scene(episode_steps=window, grace=0.0)
    np.testing.assert_array_equal(infos[-1]["metrics"]["reached"][0], [True, True, True, False])


@pytest.mark.parametrize("steps,final_window,final_steps", [
    (20, 1.0, 20),                    # episode shorter than the final window: every step
    (60, 0.2, 20),                    # 0.2 s at 100 Hz: the last 20 control steps
])
def test_flight_and_final_distance_of_moving_drones(steps, final_window, final_steps):
    core = make_core(3, density=0.2, episode_steps=steps, final_window=final_window)
    core.reset(seed=32)
    rng = np.random.default_rng(33)
    previous = drone_qpos(core)[:, :3].copy()
    path, distance_sum = np.zeros(3), np.zeros(3)
    for step in range(steps):
        _, _, done, info = core.step(rng.uniform(0.3, 0.8, (1, 3, 4)))
        pos = drone_qpos(core)[:, :3].copy()
        for i in range(3):
            path[i] += math.dist(pos[i], previous[i])
            if step >= steps - final_steps:
                distance_sum[i] += math.dist(pos[i], core.arrays["goal"][0, i])
        previous = pos
    assert done[0]
    m = info["metrics"]
    assert path.min() > 1e-3
    np.testing.assert_allclose(m["flight_distance"][0], path, rtol=1e-9)
    np.testing.assert_allclose(m["final_distance"][0], distance_sum / final_steps,
                               rtol=1e-9)


def test_metrics_count_obstacle_collisions():
    core = make_core(2, density=0.2, episode_steps=10, grace=0.0)
    core.reset(seed=34)
    disable_physical_contact(core, 0)
    center = core.arrays["obstacle_xy"][0, 0]
    reach = core.arrays["obstacle_radius"][0, 0] + cf.COLLISION_RADIUS
    place(core, 0, [center[0] + reach - 0.01, center[1], 2.0])
    core.arrays["goal"][0] = drone_qpos(core)[:, :3]            # both drones at their goals
    for _ in range(10):
        _, _, done, info = core.step(hover(core))
    assert done[0]
    m = {k: v[0] for k, v in info["metrics"].items()}
    np.testing.assert_array_equal(m["reached"], [True, True])
    np.testing.assert_array_equal(m["collided_obstacle"], [True, False])
    np.testing.assert_array_equal(m["collided_drone"], [False, False])
    np.testing.assert_array_equal(m["success"], [False, True])
