"""The PettingZoo face, determinism across faces and batch sizes, snapshot/restore."""
import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

import mjswarm_env
from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env.metrics import METRICS

SHORT = dict(num_drones=3, episode_steps=40, obstacle_density=0.3)


def random_actions(seed, shape):
    return np.random.default_rng(seed).uniform(0.3, 0.8, shape)


def test_parallel_api():
    parallel_api_test(mjswarm_env.parallel_env(**SHORT), num_cycles=100)


def test_parallel_seed():
    parallel_seed_test(lambda: mjswarm_env.parallel_env(**SHORT), num_cycles=50)


def test_aec_api():
    api_test(mjswarm_env.env(**SHORT), num_cycles=50)


def test_keywords_agents_metadata_spaces():
    env = mjswarm_env.parallel_env(num_drones=4, num_neighbors=3, obstacle_density=0.25,
                                   obstacle_size=0.8, scenario="same_goal", thrust_noise=0.5,
                                   sensor_noise=0.0, render_mode=None)
    cfg = env.config
    assert (cfg.num_drones, cfg.observation.num_neighbors) == (4, 3)
    assert (cfg.obstacles.count, cfg.obstacles.radius) == (16, 0.4)
    assert (cfg.scenario.name, cfg.noise.thrust, cfg.noise.sensor) == ("same_goal", 0.5, 0.0)
    assert env.possible_agents == ["drone_0", "drone_1", "drone_2", "drone_3"]
    assert env.metadata["name"] and env.metadata["render_fps"] == 100
    assert env.observation_space("drone_1") is env.observation_space("drone_1")
    assert env.observation_space("drone_0").shape == (19 + 6 * 3 + 9,)
    assert env.action_space("drone_0").low.min() == 0 and env.action_space("drone_0").high.max() == 1
    with pytest.raises(ValueError, match="obstacles.density = 2"):
        mjswarm_env.parallel_env(obstacle_density=2)
    with pytest.raises(ValueError, match="render_mode"):
        mjswarm_env.parallel_env(render_mode="ascii")


def test_parallel_env_equals_core_for_any_batch():
    """World 0 of the core with B = 1 and B = 3, and the ParallelEnv: identical numbers."""
    seed, steps, n = 11, 30, 4
    env = mjswarm_env.parallel_env(num_drones=n)
    obs_env, _ = env.reset(seed=seed)
    cores = [SwarmCore(env.config, num_worlds=b) for b in (1, 3)]
    obs_cores = [c.reset(seed=seed) for c in cores]
    for o in obs_cores:
        np.testing.assert_array_equal(o[0], np.stack([obs_env[a] for a in env.agents]))
    for t in range(steps):
        act = random_actions(t, (n, 4))
        obs_env, rew_env, _, _, _ = env.step(dict(zip(env.agents, act)))
        for core in cores:
            batch = np.stack([act] + [random_actions(100 + t, (n, 4))] * (core.num_worlds - 1))
            obs, rew, _, _ = core.step(batch)
            np.testing.assert_array_equal(obs[0], np.stack([obs_env[a] for a in obs_env]))
            np.testing.assert_array_equal(rew[0], [rew_env[a] for a in obs_env])


def test_worlds_are_independent_of_batch_size():
    seed, n = 5, 3
    small, big = SwarmCore(SwarmConfig(num_drones=n), 2), SwarmCore(SwarmConfig(num_drones=n), 4)
    o_small, o_big = small.reset(seed=seed), big.reset(seed=seed)
    np.testing.assert_array_equal(o_small, o_big[:2])
    assert not np.array_equal(o_big[0], o_big[1])       # worlds draw different episodes
    for t in range(20):
        act = random_actions(t, (4, n, 4))
        o_small, r_small, _, _ = small.step(act[:2])
        o_big, r_big, _, _ = big.step(act)
        np.testing.assert_array_equal(o_small, o_big[:2])
        np.testing.assert_array_equal(r_small, r_big[:2])


def test_partial_reset_leaves_other_worlds_untouched():
    cfg = SwarmConfig(num_drones=3)
    both, alone = SwarmCore(cfg, 2), SwarmCore(cfg, 1)
    both.reset(seed=3)
    alone.reset(seed=3)
    for t in range(30):
        act = random_actions(t, (2, 3, 4))
        if t == 10:
            obs = both.reset(worlds=[1])
            np.testing.assert_array_equal(obs[0], last[0])
        last, rew, _, _ = both.step(act)
        ref, ref_rew, _, _ = alone.step(act[:1])
        np.testing.assert_array_equal(last[0], ref[0])
        np.testing.assert_array_equal(rew[0], ref_rew[0])


def _rollout(core, world_actions, steps, start):
    out = []
    for t in range(start, start + steps):
        obs, rew, done, info = core.step(world_actions(t))
        out.append((obs.copy(), rew.copy(), {k: v.copy() for k, v in info["terms"].items()}))
    return out


@pytest.mark.parametrize("scenario", ["random_goals", "same_goal"])
def test_snapshot_restore_is_bit_exact(scenario):
    cfg = SwarmConfig.from_kwargs(num_drones=4, scenario=scenario, obstacle_density=0.4)
    core = SwarmCore(cfg, 1)
    core.reset(seed=21)
    acts = lambda t: random_actions(t, (1, 4, 4))   # noqa: E731
    _rollout(core, acts, 60, 0)
    snap = core.snapshot(0)
    obs_at_snap = core.arrays["obs"][0].copy()
    first = _rollout(core, acts, 40, 60)
    # Scramble the world: a new episode, then restore.
    core.reset(seed=99)
    np.testing.assert_array_equal(core.restore(snap, 0), obs_at_snap)
    second = _rollout(core, acts, 40, 60)
    for (o1, r1, t1), (o2, r2, t2) in zip(first, second):
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        for k in t1:
            np.testing.assert_array_equal(t1[k], t2[k])


def test_snapshot_moves_between_worlds():
    """A snapshot of world 0 restored into world 1 continues exactly as world 0 does."""
    core = SwarmCore(SwarmConfig(num_drones=3, ), 2)
    core.reset(seed=8)
    for t in range(25):
        core.step(random_actions(t, (2, 3, 4)))
    core.restore(core.snapshot(0), 1)
    np.testing.assert_array_equal(core.datas[0].mocap_pos, core.datas[1].mocap_pos)
    for t in range(25):
        act = random_actions(t, (1, 3, 4))
        obs, rew, _, _ = core.step(np.concatenate([act, act]))
        np.testing.assert_array_equal(obs[0], obs[1])
        np.testing.assert_array_equal(rew[0], rew[1])


def test_episode_end_reports_metrics_and_empties_agents():
    env = mjswarm_env.parallel_env(num_drones=2, episode_steps=120)
    obs, infos = env.reset(seed=0)
    assert all("scenario" in i for i in infos.values())
    steps = 0
    while env.agents:
        obs, rew, term, trunc, infos = env.step({a: np.full(4, 0.526) for a in env.agents})
        steps += 1
        assert not any(term.values())
        assert all("terms" in infos[a] for a in infos)
    assert steps == 120 and all(trunc.values())
    for a in env.possible_agents:
        ep = infos[a]["episode"]
        assert set(METRICS) <= set(ep)
        assert ep["success"] == (ep["reached"] and not ep["collided"])
        assert ep["flight_distance"] >= 0
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_step_rejects_bad_action_dicts():
    env = mjswarm_env.parallel_env(num_drones=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="missing"):
        env.step({"drone_0": np.zeros(4)})
    with pytest.raises(ValueError, match="4 rotor commands"):
        env.step({"drone_0": np.zeros(3), "drone_1": np.zeros(4)})
    with pytest.raises(ValueError, match="NaN"):
        env.step({"drone_0": np.full(4, np.nan), "drone_1": np.zeros(4)})


def test_rgb_array_render_shows_the_room():
    env = mjswarm_env.parallel_env(num_drones=4, render_mode="rgb_array")
    env.reset(seed=0)
    try:
        frame = env.render()
        assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
        assert frame.std() > 10                       # not a blank image
        env.step({a: np.ones(4) for a in env.agents})
        for _ in range(20):
            env.step({a: np.ones(4) for a in env.agents})
        assert not np.array_equal(frame, env.render())  # drones moved
    finally:
        env.close()


def test_human_render_without_display_raises(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = mjswarm_env.parallel_env(num_drones=1, render_mode="human")
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match="display"):
        env.render()
    env.close()


def test_render_time_drone_visuals_follow_the_drones():
    import mujoco
    from mjswarm_env.render import add_drone_geoms
    from mjswarm_env.scene import drone_visual
    core = SwarmCore(SwarmConfig(num_drones=3), 1)
    core.reset(seed=2)
    model, data = core.models[0], core.datas[0]
    scene = mujoco.MjvScene(model, maxgeom=1000)
    mujoco.mjv_updateScene(model, data, mujoco.MjvOption(), None, mujoco.MjvCamera(),
                           mujoco.mjtCatBit.mjCAT_ALL, scene)
    before = scene.ngeom
    visual = drone_visual()
    add_drone_geoms(scene, data, core.index, visual)
    assert scene.ngeom == before + 3 * len(visual.type)
    # the first visual geom of drone 1 sits at its body pose times the template offset
    g = scene.geoms[before + len(visual.type)]
    body = core.index.drone_bodies.start + 1
    expected = data.xpos[body] + data.xmat[body].reshape(3, 3) @ visual.pos[0]
    np.testing.assert_allclose(g.pos, expected, atol=1e-6)


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_core_survives_pickling_and_deepcopy(how):
    import copy
    import pickle
    core = SwarmCore(SwarmConfig(num_drones=3), 2)
    core.reset(seed=4)
    core.collision_scale = 0.3
    for t in range(15):
        core.step(random_actions(t, (2, 3, 4)))
    clone = pickle.loads(pickle.dumps(core)) if how == "pickle" else copy.deepcopy(core)
    assert clone.collision_scale == 0.3
    for t in range(15, 40):
        act = random_actions(t, (2, 3, 4))
        obs, rew, _, info = core.step(act)
        obs2, rew2, _, info2 = clone.step(act)
        np.testing.assert_array_equal(obs, obs2)
        np.testing.assert_array_equal(rew, rew2)
        np.testing.assert_array_equal(info["new_drone_collisions"],
                                      info2["new_drone_collisions"])
