"""Observation math against brute-force references (plain Python loops, written here).

The pure functions of ``mjswarm_env.observations`` are checked on random arrays; the whole
observation of ``SwarmCore`` is rebuilt drone by drone from the MuJoCo state (``xpos``,
``xmat``, ``mj_objectVelocity``) and compared with what ``step`` returns.
"""
from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env.config import NoiseConfig, ObservationConfig, ObstacleConfig
from mjswarm_env.observations import (grid_obstacle_distance, nearest_neighbors,
                                      neighbor_block, obstacle_sdf, pairwise_distance,
                                      quat_to_rotmat)


def knn(position, k):
    return nearest_neighbors(pairwise_distance(position), k)


def sdf_of(xy, centers, radius, spacing, clip):
    return obstacle_sdf(grid_obstacle_distance(xy, centers, radius, spacing), clip)

RNG_SEED = 20240613


# --------------------------------------------------------------------------- references
def random_unit_quats(rng: np.random.Generator, count: int) -> np.ndarray:
    q = rng.standard_normal((count, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def rodrigues_rotmat(quat) -> np.ndarray:
    """Rotation matrix of a unit quaternion (w, x, y, z) through its axis and angle."""
    w, x, y, z = (float(v) for v in quat)
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-15:
        return np.eye(3)
    angle = 2.0 * math.atan2(s, w)
    ux, uy, uz = x / s, y / s, z / s
    skew = np.array([[0.0, -uz, uy], [uz, 0.0, -ux], [-uy, ux, 0.0]])
    return np.eye(3) + math.sin(angle) * skew + (1.0 - math.cos(angle)) * (skew @ skew)


def hamilton(p, q) -> np.ndarray:
    """Quaternion product p * q, both (w, x, y, z)."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array([pw * qw - px * qx - py * qy - pz * qz,
                     pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy - px * qz + py * qw + pz * qx,
                     pw * qz + px * qy - py * qx + pz * qw])


def brute_neighbors(pos, k: int) -> list[list[tuple[float, int]]]:
    """Per drone, the k nearest others as (distance, index): nearest first, ties by index."""
    n = len(pos)
    result = []
    for i in range(n):
        ranked = []
        for j in range(n):
            if j != i:
                d2 = sum((float(pos[j][c]) - float(pos[i][c])) ** 2 for c in range(3))
                ranked.append((d2, j))
        ranked.sort()
        result.append([(math.sqrt(d2), j) for d2, j in ranked[:k]])
    return result


def clip(value: float, bound: float) -> float:
    return max(-bound, min(bound, value))


def brute_neighbor_block(pos, vel, k: int, pos_clip: float, vel_clip: float) -> np.ndarray:
    """[N, 6k]: per slot neighbour - self position then velocity, clipped; padding zeros."""
    n = len(pos)
    block = np.zeros((n, 6 * k))
    for i, neighbours in enumerate(brute_neighbors(pos, k)):
        for slot, (_, j) in enumerate(neighbours):
            for c in range(3):
                block[i, 6 * slot + c] = clip(pos[j][c] - pos[i][c], pos_clip)
                block[i, 6 * slot + 3 + c] = clip(vel[j][c] - vel[i][c], vel_clip)
    return block


def brute_sdf(xy, centers, radius, spacing: float, sdf_clip: float) -> np.ndarray:
    """[N, 9]: grid point 3 * ix + iy at offset ((ix - 1) s, (iy - 1) s)."""
    out = np.zeros((len(xy), 9))
    for i, (x, y) in enumerate(xy):
        for ix in range(3):
            for iy in range(3):
                px, py = x + (ix - 1) * spacing, y + (iy - 1) * spacing
                best = math.inf
                for (cx, cy), r in zip(centers, radius):
                    best = min(best, math.hypot(px - cx, py - cy) - r)
                out[i, 3 * ix + iy] = min(best, sdf_clip)
    return out


# --------------------------------------------------------------------------- quat_to_rotmat
def test_rotmat_matches_rodrigues_on_random_quaternions():
    quats = random_unit_quats(np.random.default_rng(RNG_SEED), 200)
    rot = quat_to_rotmat(quats)
    assert rot.shape == (200, 3, 3)
    for q, r in zip(quats, rot):
        np.testing.assert_allclose(r, rodrigues_rotmat(q), atol=1e-12)
        np.testing.assert_allclose(quat_to_rotmat(-q), r, atol=1e-12)   # q and -q agree


def test_rotmat_is_orthonormal_with_det_one():
    rot = quat_to_rotmat(random_unit_quats(np.random.default_rng(RNG_SEED + 1), 200))
    for r in rot:
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)


def test_rotmat_matches_mujoco_body_to_world():
    for q in random_unit_quats(np.random.default_rng(RNG_SEED + 2), 50):
        expected = np.zeros(9)
        mujoco.mju_quat2Mat(expected, q)
        np.testing.assert_allclose(quat_to_rotmat(q), expected.reshape(3, 3), atol=1e-12)


def test_rotmat_of_composition_is_product():
    rng = np.random.default_rng(RNG_SEED + 3)
    for p, q in zip(random_unit_quats(rng, 50), random_unit_quats(rng, 50)):
        np.testing.assert_allclose(quat_to_rotmat(hamilton(p, q)),
                                   quat_to_rotmat(p) @ quat_to_rotmat(q), atol=1e-12)


def test_rotmat_known_cases():
    c = math.sqrt(0.5)
    yaw90 = quat_to_rotmat(np.array([c, 0.0, 0.0, c]))
    np.testing.assert_allclose(yaw90 @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(yaw90 @ [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(quat_to_rotmat(np.array([1.0, 0.0, 0.0, 0.0])), np.eye(3))
    roll180 = quat_to_rotmat(np.array([0.0, 1.0, 0.0, 0.0]))
    np.testing.assert_allclose(roll180, np.diag([1.0, -1.0, -1.0]), atol=1e-12)
    pitch90 = quat_to_rotmat(np.array([c, 0.0, c, 0.0]))        # nose down: body x -> -z
    np.testing.assert_allclose(pitch90 @ [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], atol=1e-12)


def test_rotmat_keeps_batch_shape():
    quats = random_unit_quats(np.random.default_rng(RNG_SEED + 4), 6).reshape(2, 3, 4)
    rot = quat_to_rotmat(quats)
    assert rot.shape == (2, 3, 3, 3)
    np.testing.assert_allclose(rot[1, 2], rodrigues_rotmat(quats[1, 2]), atol=1e-12)


# --------------------------------------------------------------------------- neighbours
NEIGHBOR_SHAPES = [(1, 1, 0), (1, 1, 2), (2, 2, 1), (2, 5, 0), (2, 5, 2), (3, 5, 4),
                   (2, 5, 7), (1, 12, 3), (2, 3, 10), (1, 30, 6)]


def check_neighbors(pos, vel, k, pos_clip, vel_clip):
    b, n, _ = pos.shape
    index, distance, valid = knn(pos, k)
    assert index.shape == distance.shape == valid.shape == (b, n, k)
    assert valid.dtype == bool
    block = neighbor_block(pos, vel, index, valid, pos_clip, vel_clip)
    assert block.shape == (b, n, 6 * k)
    for w in range(b):
        for i, expected in enumerate(brute_neighbors(pos[w], k)):
            m = len(expected)
            assert m == min(k, n - 1)
            assert list(index[w, i, :m]) == [j for _, j in expected]
            np.testing.assert_allclose(distance[w, i, :m], [d for d, _ in expected],
                                       rtol=1e-12)
            assert valid[w, i, :m].all() and not valid[w, i, m:].any()
            assert (index[w, i, m:] == 0).all() and np.isinf(distance[w, i, m:]).all()
        np.testing.assert_allclose(
            block[w], brute_neighbor_block(pos[w], vel[w], k, pos_clip, vel_clip),
            atol=1e-12)
    return block


@pytest.mark.parametrize("b,n,k", NEIGHBOR_SHAPES)
def test_neighbors_match_brute_force(b, n, k):
    rng = np.random.default_rng([RNG_SEED, b, n, k])
    pos = rng.uniform(-4.0, 4.0, (b, n, 3))
    vel = rng.normal(0.0, 2.0, (b, n, 3))
    check_neighbors(pos, vel, k, pos_clip=10.0, vel_clip=6.0)


@pytest.mark.parametrize("b,n,k", [(2, 6, 2), (1, 9, 8), (2, 4, 6)])
def test_neighbor_block_clips_each_component(b, n, k):
    rng = np.random.default_rng([RNG_SEED, 7, b, n, k])
    pos = rng.uniform(-3.0, 3.0, (b, n, 3))
    vel = rng.normal(0.0, 1.0, (b, n, 3))
    pos_clip, vel_clip = 0.8, 0.3
    block = check_neighbors(pos, vel, k, pos_clip, vel_clip).reshape(b, n, k, 6)
    rel_p, rel_v = block[..., :3], block[..., 3:]
    assert np.abs(rel_p).max() <= pos_clip and np.abs(rel_v).max() <= vel_clip
    # The case exercises the clip: some components sit on it, some inside it.
    assert np.isclose(np.abs(rel_p), pos_clip).any() and np.isclose(np.abs(rel_v), vel_clip).any()
    assert ((np.abs(rel_p) > 0) & (np.abs(rel_p) < pos_clip)).any()


def test_neighbors_break_ties_by_lower_index():
    # Integer lattice: equal squared distances are exactly equal in floating point.
    pos = np.array([[[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 0, -1], [2, 0, 0],
                     [0, -2, 0]]], dtype=float)
    vel = np.zeros_like(pos)
    index, distance, valid = knn(pos, 6)
    assert list(index[0, 0]) == [1, 2, 3, 4, 5, 6]
    np.testing.assert_array_equal(distance[0, 0], [1, 1, 1, 1, 2, 2])
    # Drone 1 sees 0 and 5 at distance 1 (0 first), then 2, 3 and 4 farther.
    assert list(index[0, 1, :2]) == [0, 5]
    check_neighbors(pos, vel, 6, 10.0, 6.0)


def test_neighbor_relative_values_are_neighbour_minus_self():
    pos = np.array([[[1.0, 2.0, 3.0], [1.5, 1.0, 3.25]]])
    vel = np.array([[[0.1, 0.2, 0.3], [-0.4, 0.5, 0.0]]])
    index, _, valid = knn(pos, 1)
    block = neighbor_block(pos, vel, index, valid, 10.0, 6.0)
    np.testing.assert_allclose(block[0, 0], [0.5, -1.0, 0.25, -0.5, 0.3, -0.3])
    np.testing.assert_allclose(block[0, 1], [-0.5, 1.0, -0.25, 0.5, -0.3, 0.3])


def test_padding_slots_are_zero_even_when_drone_zero_is_far():
    # Padding points at index 0; its contents must not leak into the block.
    pos = np.array([[[5.0, 5.0, 5.0], [0.0, 0.0, 1.0]]])
    vel = np.array([[[3.0, 3.0, 3.0], [0.0, 0.0, 0.0]]])
    index, distance, valid = knn(pos, 3)
    block = neighbor_block(pos, vel, index, valid, 10.0, 6.0)
    assert valid.sum() == 2
    np.testing.assert_array_equal(block[..., 6:], 0.0)
    np.testing.assert_allclose(block[0, 1, :6], [5.0, 5.0, 4.0, 3.0, 3.0, 3.0])


# --------------------------------------------------------------------------- SDF
@pytest.mark.parametrize("b,n,m", [(1, 1, 1), (2, 5, 3), (3, 8, 12), (1, 20, 40)])
@pytest.mark.parametrize("spacing,sdf_clip", [(0.1, 10.0), (0.25, 1.0)])
def test_sdf_matches_brute_force(b, n, m, spacing, sdf_clip):
    rng = np.random.default_rng([RNG_SEED, 11, b, n, m])
    xy = rng.uniform(-4.0, 4.0, (b, n, 2))
    centers = rng.uniform(-4.0, 4.0, (b, m, 2))
    radius = rng.uniform(0.1, 0.5, (b, m))
    sdf = sdf_of(xy, centers, radius, spacing, sdf_clip)
    assert sdf.shape == (b, n, 9)
    for w in range(b):
        np.testing.assert_allclose(sdf[w], brute_sdf(xy[w], centers[w], radius[w], spacing,
                                                     sdf_clip), atol=1e-12)


def test_sdf_grid_order_is_x_outer():
    # One cylinder of radius 0.2 far to +x: the ix = 2 column is closest, ix = 0 farthest.
    sdf = sdf_of(np.zeros((1, 1, 2)), np.array([[[3.0, 0.0]]]), np.array([[0.2]]),
                       0.1, 10.0)[0, 0]
    for iy in range(3):
        assert sdf[3 * 2 + iy] < sdf[3 * 1 + iy] < sdf[3 * 0 + iy]
    assert sdf[3 * 2 + 1] == pytest.approx(3.0 - 0.1 - 0.2)
    assert sdf[3 * 0 + 1] == pytest.approx(3.0 + 0.1 - 0.2)
    assert sdf[3 * 1 + 0] == pytest.approx(math.hypot(3.0, 0.1) - 0.2)


def test_sdf_is_negative_inside_a_cylinder():
    centers = np.array([[[1.0, -2.0], [3.0, 3.0]]])
    radius = np.array([[0.3, 0.4]])
    xy = np.array([[[1.0, -2.0], [1.15, -2.0]]])
    sdf = sdf_of(xy, centers, radius, 0.1, 10.0)
    assert sdf[0, 0, 4] == pytest.approx(-0.3)          # on the axis
    assert (sdf[0, 0] < 0).all() and (sdf[0, 1] < 0).all()
    assert sdf[0, 1, 4] == pytest.approx(0.15 - 0.3)
    assert sdf[0, 1, 3 * 2 + 1] == pytest.approx(0.25 - 0.3)


def test_sdf_without_cylinders_reads_clip():
    xy = np.random.default_rng(RNG_SEED + 5).uniform(-4, 4, (2, 6, 2))
    sdf = sdf_of(xy, np.zeros((2, 0, 2)), np.zeros((2, 0)), 0.1, 7.5)
    assert sdf.shape == (2, 6, 9)
    np.testing.assert_array_equal(sdf, 7.5)


def test_sdf_is_clipped_above_only():
    centers = np.array([[[0.0, 0.0]]])
    radius = np.array([[0.3]])
    xy = np.array([[[0.0, 0.0], [0.5, 0.0], [4.0, 4.0]]])
    sdf = sdf_of(xy, centers, radius, 0.1, 0.5)
    assert sdf[0, 0, 4] == pytest.approx(-0.3)          # negative values are not clipped
    assert sdf[0, 1, 4] == pytest.approx(0.2)
    np.testing.assert_array_equal(sdf[0, 2], 0.5)


# --------------------------------------------------------------------------- through SwarmCore
def drone_body_ids(core: SwarmCore) -> list[int]:
    return list(range(core.index.drone_bodies.start, core.index.drone_bodies.stop))


def brute_observation(core: SwarmCore, world: int) -> tuple[np.ndarray, np.ndarray]:
    """The world's observation [N, D] rebuilt from MuJoCo, and world-frame omegas [N, 3]."""
    model = core.models[world]
    data = copy.copy(core.datas[world])              # scratch copy: forward it, not the core's
    mujoco.mj_forward(model, data)
    cfg = core.config.observation
    n, k = core.num_drones, cfg.num_neighbors
    qpos0, qvel0 = core.index.drone_qpos.start, core.index.drone_qvel.start
    pos, vel, rows = [], [], []
    omega_world = np.zeros((n, 3))
    for i, body in enumerate(drone_body_ids(core)):
        qpos = data.qpos[qpos0 + 7 * i: qpos0 + 7 * i + 7]
        qvel = data.qvel[qvel0 + 6 * i: qvel0 + 6 * i + 6]
        np.testing.assert_allclose(data.xpos[body], qpos[:3], atol=1e-12)
        local, world_vel = np.zeros(6), np.zeros(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, local, 1)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, world_vel, 0)
        # Free-joint qvel: linear velocity in the world frame, angular in the body frame.
        np.testing.assert_allclose(qvel[3:6], local[:3], atol=1e-9)
        np.testing.assert_allclose(qvel[:3], world_vel[3:], atol=1e-9)
        omega_world[i] = world_vel[:3]
        p = data.xpos[body].copy()
        goal = core.arrays["goal"][world, i]
        rot = data.xmat[body].copy()                  # body -> world, row-major
        pos.append(p)
        vel.append(world_vel[3:].copy())
        rows.append(np.concatenate([p - goal, world_vel[3:], rot, local[:3], [p[2]]]))
    own = np.array(rows)
    neigh = brute_neighbor_block(pos, vel, k, cfg.rel_pos_clip, cfg.rel_vel_clip)
    sdf = brute_sdf([p[:2] for p in pos], core.arrays["obstacle_xy"][world],
                    core.arrays["obstacle_radius"][world], cfg.sdf_spacing, cfg.sdf_clip)
    return np.concatenate([own, neigh, sdf], axis=1), omega_world


def noiseless_core(num_drones: int, num_neighbors: int, num_worlds: int = 2, **obs_kwargs):
    config = SwarmConfig(num_drones=num_drones,
                         noise=NoiseConfig(thrust=0.0, sensor=0.0),
                         obstacles=ObstacleConfig(density=0.3, size=0.6),
                         observation=ObservationConfig(num_neighbors=num_neighbors,
                                                       **obs_kwargs))
    return SwarmCore(config, num_worlds=num_worlds)


def assert_obs_matches_state(core: SwarmCore, obs: np.ndarray) -> np.ndarray:
    assert obs.dtype == np.float32
    assert obs.shape == (core.num_worlds, core.num_drones, core.obs_size)
    omegas = []
    for w in range(core.num_worlds):
        expected, omega_world = brute_observation(core, w)
        np.testing.assert_allclose(obs[w], expected, rtol=2e-6, atol=2e-6)
        omegas.append(omega_world)
    return np.stack(omegas)


@pytest.mark.parametrize("num_drones,num_neighbors,obs_kwargs", [
    (8, 2, {}),
    (8, 0, {}),
    (6, 9, {}),                                           # K > N - 1: padded slots
    (8, 3, {"rel_pos_clip": 1.5, "rel_vel_clip": 0.02, "sdf_clip": 0.7}),
    (1, 2, {}),
])
def test_core_observation_matches_mujoco_state(num_drones, num_neighbors, obs_kwargs):
    core = noiseless_core(num_drones, num_neighbors, **obs_kwargs)
    rng = np.random.default_rng([RNG_SEED, 21, num_drones, num_neighbors])
    obs = core.reset(seed=5)
    assert_obs_matches_state(core, obs)
    for _ in range(12):
        actions = rng.uniform(0.35, 0.7, (core.num_worlds, core.num_drones, 4))
        obs, *_ = core.step(actions)
        omega_world = assert_obs_matches_state(core, obs)
    omega_body = obs[..., core.layout.own_field("angular_velocity")]
    # The drones spin, and body and world frames differ (random yaw), so the check above
    # tells the body-frame angular velocity from the world-frame one.
    assert np.abs(omega_body).max() > 1e-2
    assert np.abs(omega_body - omega_world).max() > 1e-3


def test_core_observation_layout_slices():
    core = noiseless_core(5, 2)
    assert core.obs_size == core.layout.size == 40
    core.reset(seed=3)
    rng = np.random.default_rng(RNG_SEED + 22)
    for _ in range(5):
        obs, *_ = core.step(rng.uniform(0.4, 0.65, (2, 5, 4)))
    layout = core.layout
    assert (layout.own.start, layout.own.stop) == (0, 19)
    assert (layout.neighbors.start, layout.neighbors.stop) == (19, 31)
    assert (layout.obstacles.start, layout.obstacles.stop) == (31, 40)
    for w in range(2):
        expected, _ = brute_observation(core, w)
        qpos = core.datas[w].qpos[core.index.drone_qpos].reshape(-1, 7)
        for i in range(core.num_drones):
            o, p = obs[w, i], qpos[i, :3]
            np.testing.assert_allclose(o[layout.own_field("rel_goal")],
                                       p - core.arrays["goal"][w, i], atol=2e-6)
            np.testing.assert_allclose(o[layout.own_field("altitude")], [p[2]], atol=2e-6)
            np.testing.assert_allclose(o[layout.own_field("rotation")], expected[i, 6:15],
                                       atol=2e-6)
            np.testing.assert_allclose(o[layout.own_field("velocity")], expected[i, 3:6],
                                       atol=2e-6)
            np.testing.assert_allclose(o[layout.own_field("angular_velocity")],
                                       expected[i, 15:18], atol=2e-6)
            np.testing.assert_allclose(o[layout.own], expected[i, :19], atol=2e-6)
            np.testing.assert_allclose(o[layout.neighbors], expected[i, 19:31], atol=2e-6)
            np.testing.assert_allclose(o[layout.obstacles], expected[i, 31:40], atol=2e-6)


@pytest.mark.parametrize("k", [0, 1, 2, 5])
def test_layout_size_and_sections_tile_the_vector(k):
    core = noiseless_core(3, k, num_worlds=1)
    layout = core.layout
    assert layout.size == 19 + 6 * k + 9 == core.obs_size
    assert layout.own.stop == layout.neighbors.start
    assert layout.neighbors.stop == layout.obstacles.start
    assert layout.obstacles.stop == layout.size
    fields = ["rel_goal", "velocity", "rotation", "angular_velocity", "altitude"]
    covered = []
    for name in fields:
        covered.extend(range(layout.size)[layout.own_field(name)])
    assert covered == list(range(19))
    assert core.reset(seed=0).shape == (1, 3, layout.size)


def test_sensor_noise_touches_only_the_own_state():
    """FACTS: sensor noise on position, velocity and gyro of the own state; neighbour and
    obstacle blocks (and the rotation) use the true state."""
    config = SwarmConfig(num_drones=32, noise=NoiseConfig(thrust=0.0, sensor=1.0),
                         obstacles=ObstacleConfig(density=0.3))
    core = SwarmCore(config, num_worlds=2)
    layout = core.layout
    rng = np.random.default_rng(RNG_SEED + 30)
    obs = core.reset(seed=9)
    errors = {"rel_goal": [], "velocity": [], "angular_velocity": [], "altitude": []}
    for _ in range(10):
        for w in range(2):
            expected, _ = brute_observation(core, w)
            for section in (layout.neighbors, layout.obstacles, layout.own_field("rotation")):
                np.testing.assert_allclose(obs[w][:, section], expected[:, section],
                                           rtol=2e-6, atol=2e-6)
            for name in errors:
                s = layout.own_field(name)
                errors[name].append(obs[w][:, s] - expected[:, s])
        obs, *_ = core.step(rng.uniform(0.45, 0.6, (2, 32, 4)))
    sigma = {"rel_goal": 0.005, "velocity": 0.01, "angular_velocity": 0.000175,
             "altitude": 0.005}
    for name, chunks in errors.items():
        err = np.concatenate([c.ravel() for c in chunks])
        assert abs(err.mean()) < 0.15 * sigma[name], name
        assert np.std(err) == pytest.approx(sigma[name], rel=0.15), name
