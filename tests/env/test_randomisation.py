"""Per-episode obstacle density and size drawn from ranges (training randomisation)."""
import mujoco
import numpy as np

from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env.config import NoiseConfig, ObservationConfig, ObstacleConfig, count_for
from mjswarm_env.scene import PARKED

RANGES = ObstacleConfig(density=0.2, density_range=(0.1, 0.5), size_range=(0.3, 0.85))


def make(n=4, worlds=3, **obs):
    cfg = SwarmConfig(num_drones=n, obstacles=RANGES, observation=ObservationConfig(**obs),
                      noise=NoiseConfig(thrust=0.0, sensor=0.0))
    return SwarmCore(cfg, worlds)


def test_each_episode_draws_its_density_and_size_and_parks_the_rest():
    core = make()
    assert core.index.num_obstacles == count_for(0.5)
    counts, radii = set(), set()
    for seed in range(6):
        core.reset(seed=seed)
        for b in range(core.num_worlds):
            count = int(core.arrays["obstacle_count"][b])
            radius = core.arrays["obstacle_radius"][b, 0]
            assert count_for(0.1) <= count <= count_for(0.5)
            assert 0.15 <= radius <= 0.425
            counts.add(count), radii.add(round(float(radius), 6))
            model, data = core.models[b], core.datas[b]
            mujoco.mj_kinematics(model, data)
            g = core.index.obstacle_geoms
            np.testing.assert_allclose(model.geom_size[g, 0], radius)
            np.testing.assert_allclose(data.geom_xpos[g[:count], :2],
                                       core.arrays["obstacle_xy"][b, :count])
            np.testing.assert_allclose(data.geom_xpos[g[count:]], [PARKED] * (len(g) - count))
            cells = core.arrays["obstacle_cells"][b]
            assert np.all(cells[count:] == -1) and len(set(cells[:count])) == count
    assert len(counts) > 2 and len(radii) > 2


def test_resized_cylinders_collide_at_their_new_radius():
    core = make(n=1, worlds=1)
    core.reset(seed=2)
    radius = core.arrays["obstacle_radius"][0, 0]
    axis = core.arrays["obstacle_xy"][0, 0]
    q = core.datas[0].qpos[core.index.drone_qpos].reshape(1, 7)
    for gap, touching in [(0.04, True), (0.06, False)]:
        q[0] = [axis[0] + radius + gap, axis[1], 2.0, 1, 0, 0, 0]
        mujoco.mj_forward(core.models[0], core.datas[0])
        assert (core.datas[0].ncon > 0) == touching     # disc radius 0.05


def test_observations_ignore_parked_cylinders():
    core = make(n=3, worlds=2, obstacle_obs="nearest", num_obstacles=40)
    obs = core.reset(seed=5)
    lay = core.layout
    for b in range(2):
        count = core.arrays["obstacle_count"][b]
        block = obs[b, :, lay.obstacles].reshape(3, 40, 3)
        assert np.all(block[:, count:] == 0) and np.all(block[:, :count, 2] > 0)
    sdf_core = make(n=3, worlds=2)
    obs = sdf_core.reset(seed=5)
    q = [sdf_core.datas[b].qpos[sdf_core.index.drone_qpos].reshape(3, 7) for b in range(2)]
    for b in range(2):
        count = sdf_core.arrays["obstacle_count"][b]
        c, r = sdf_core.arrays["obstacle_xy"][b, :count], sdf_core.arrays["obstacle_radius"][b, 0]
        centre = np.linalg.norm(q[b][:, None, :2] - c[None], axis=-1).min(axis=1) - r
        np.testing.assert_allclose(obs[b, :, sdf_core.layout.obstacles][:, 4],
                                   np.minimum(centre, 10.0), atol=1e-5)


def test_restore_brings_back_the_episode_size():
    core = make(n=2, worlds=1)
    core.reset(seed=1)
    snap = core.snapshot(0)
    size = core.models[0].geom_size[core.index.obstacle_geoms, 0].copy()
    core.reset(seed=2)
    assert not np.allclose(core.models[0].geom_size[core.index.obstacle_geoms, 0], size)
    core.restore(snap, 0)
    np.testing.assert_array_equal(core.models[0].geom_size[core.index.obstacle_geoms, 0], size)
