"""Ablation observations (paper IV-A) against brute-force references."""
import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env.config import NoiseConfig, ObservationConfig, ObstacleConfig
from mjswarm_env.layout import ObservationLayout
from mjswarm_env.observations import nearest_obstacles, surface_distance


def core_with(n=6, **obs):
    cfg = SwarmConfig(num_drones=n, observation=ObservationConfig(**obs),
                      obstacles=ObstacleConfig(density=0.3),
                      noise=NoiseConfig(thrust=0.0, sensor=0.0))
    core = SwarmCore(cfg, 2)
    return core, core.reset(seed=3)


def true_state(core, b):
    q = core.datas[b].qpos[core.index.drone_qpos].reshape(core.num_drones, 7)
    v = core.datas[b].qvel[core.index.drone_qvel].reshape(core.num_drones, 6)
    return q[:, :3], v[:, :3]


@pytest.mark.parametrize("reach", [0.8, 2.0, 4.0])
def test_in_range_neighbors_with_mask_match_brute_force(reach):
    k = 4
    core, obs = core_with(n=7, num_neighbors=k, neighbor_obs="in_range", neighbor_range=reach)
    lay = core.layout
    assert lay.size == 19 + 6 * k + k + 9 == obs.shape[-1]
    for b in range(2):
        pos, vel = true_state(core, b)
        for i in range(core.num_drones):
            others = [j for j in range(core.num_drones) if j != i]
            d = {j: np.linalg.norm(pos[j] - pos[i]) for j in others}
            sensed = sorted((j for j in others if d[j] <= reach), key=lambda j: (d[j], j))[:k]
            mask = obs[b, i, lay.neighbor_mask]
            np.testing.assert_array_equal(mask, [1.0] * len(sensed) + [0.0] * (k - len(sensed)))
            block = obs[b, i, lay.neighbors].reshape(k, 6)
            for s, j in enumerate(sensed):
                np.testing.assert_allclose(block[s, :3], np.clip(pos[j] - pos[i], -10, 10),
                                           atol=1e-5)
                np.testing.assert_allclose(block[s, 3:], np.clip(vel[j] - vel[i], -6, 6),
                                           atol=1e-5)
            assert not block[len(sensed):].any()


def test_some_neighbors_fall_outside_a_short_range():
    core, obs = core_with(n=8, num_neighbors=7, neighbor_obs="in_range", neighbor_range=2.5)
    mask = obs[..., core.layout.neighbor_mask]
    assert 0 < mask.sum() < mask.size          # the range really filters


@pytest.mark.parametrize("count", [1, 3, 30])
def test_nearest_obstacles_match_brute_force(count):
    core, obs = core_with(n=5, obstacle_obs="nearest", num_obstacles=count)
    lay = core.layout
    assert lay.obstacles.stop - lay.obstacles.start == 3 * count
    centers, radii = core.arrays["obstacle_xy"], core.arrays["obstacle_radius"]
    for b in range(2):
        pos, _ = true_state(core, b)
        for i in range(core.num_drones):
            surf = [np.linalg.norm(c - pos[i, :2]) - r for c, r in zip(centers[b], radii[b])]
            order = sorted(range(len(surf)), key=lambda m: (surf[m], m))[:count]
            block = obs[b, i, lay.obstacles].reshape(count, 3)
            for s, m in enumerate(order):
                np.testing.assert_allclose(block[s, :2], centers[b, m] - pos[i, :2], atol=1e-5)
                assert block[s, 2] == pytest.approx(radii[b, m])
            assert not block[len(order):].any()         # zero padding beyond M


def test_nearest_obstacles_without_obstacles_is_all_zero():
    xy = np.zeros((1, 2, 2))
    block = nearest_obstacles(xy, np.zeros((1, 0, 2)), np.zeros((1, 0)),
                              surface_distance(xy[:, :, None], np.zeros((1, 0, 2)),
                                               np.zeros((1, 0)))[..., 0, :], 2)
    assert block.shape == (1, 2, 6) and not block.any()


def test_layout_round_trips_and_rejects_unknown_kinds():
    lay = ObservationLayout(3, neighbor_obs="in_range", obstacle_obs="nearest", num_obstacles=4)
    again = ObservationLayout.from_dict(lay.to_dict())
    assert again == lay and again.size == 19 + 18 + 3 + 12
    with pytest.raises(ValueError, match="neighbor_obs"):
        ObservationLayout(2, neighbor_obs="all")
    with pytest.raises(ValueError, match="observation.obstacle_obs"):
        ObservationConfig(obstacle_obs="lidar")
