"""The direct VecEnv's SB3 contract, the SuperSuit path, and tiny learn() runs."""
from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecEnv

from mjswarm_env import SwarmCore
from mjswarm_train.actions import to_policy, to_thrust
from mjswarm_train.supersuit_env import make_supersuit_vec_env
from mjswarm_train.trainer import Trainer
from mjswarm_train.vec_env import SwarmVecEnv

from .conftest import tiny_config


def _swarm(episode_steps=6, drones=3):
    return tiny_config(env={"num_drones": drones, "episode_steps": episode_steps}
                       ).env.swarm_config()


def test_action_mapping_round_trip_and_clip():
    a = np.array([-1.0, 0.0, 1.0, 3.0])
    assert np.allclose(to_thrust(a), [0.0, 0.5, 1.0, 1.0])
    assert np.allclose(to_thrust(to_policy(np.array([0.2, 0.7]))), [0.2, 0.7])


def test_direct_vec_env_contract():
    swarm = _swarm()
    env = SwarmVecEnv(swarm, num_worlds=2)
    assert isinstance(env, VecEnv) and env.num_envs == 6
    env.seed(3)
    obs = env.reset()
    assert obs.shape == (6, env.layout.size) and obs.dtype == np.float32
    reference = SwarmCore(swarm, 2)
    assert np.array_equal(obs, reference.reset(seed=3).reshape(6, -1))
    actions = np.zeros((6, 4), dtype=np.float32)
    for step in range(1, 7):
        obs, rew, dones, infos = env.step(actions)
        ref_obs, ref_rew, ref_done, _ = reference.step(np.full((2, 3, 4), 0.5))
        assert rew.shape == (6,) and dones.shape == (6,)
        assert np.allclose(rew, ref_rew.reshape(-1))
        if step < 6:
            assert not dones.any() and np.array_equal(obs, ref_obs.reshape(6, -1))
    assert dones.all()
    for s, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True
        assert np.array_equal(info["terminal_observation"], ref_obs.reshape(6, -1)[s])
        assert info["episode"]["l"] == 6
        assert set(info["metrics"]) >= {"success", "collided", "final_distance"}
    # auto-reset: the returned observation is the first of the next episode
    assert env.core.arrays["step"].tolist() == [0, 0]
    assert not np.array_equal(obs, ref_obs.reshape(6, -1))
    stats = env.stats.pop()
    assert stats["episodes"] == 2 and "terms/distance" in stats and "episode/success" in stats


def test_direct_and_supersuit_paths_give_the_same_observations():
    swarm = _swarm(episode_steps=5)
    direct = SwarmVecEnv(swarm, num_worlds=1)
    ss = make_supersuit_vec_env(swarm, num_worlds=1)
    for env in (direct, ss):
        env.seed(11)
    o1, o2 = direct.reset(), ss.reset()
    assert np.array_equal(o1, o2)
    rng = np.random.default_rng(0)
    for _ in range(8):      # crosses an episode end and the auto-reset
        a = rng.uniform(-1, 1, (3, 4)).astype(np.float32)
        r1, r2 = direct.step(a), ss.step(a)
        assert np.array_equal(r1[0], r2[0])
        assert np.allclose(r1[1], r2[1], rtol=1e-6, atol=1e-7)
        assert np.array_equal(r1[2], r2[2])
        for i1, i2 in zip(r1[3], r2[3]):
            assert i1.get("TimeLimit.truncated") == i2.get("TimeLimit.truncated")
            if "terminal_observation" in i1:
                assert np.array_equal(i1["terminal_observation"], i2["terminal_observation"])
                assert i1["metrics"] == pytest.approx(i2["metrics"])


def test_supersuit_curriculum_reaches_every_copy():
    ss = make_supersuit_vec_env(_swarm(), num_worlds=2)
    ss.collision_scale = 0.25
    assert [c.collision_scale for c in ss._cores] == [0.25, 0.25]


@pytest.mark.parametrize("backend", ["direct", "supersuit"])
def test_tiny_learn_through_each_path(tmp_path, backend):
    config = tiny_config(vec_env={"backend": backend})
    trainer = Trainer(config, tmp_path / backend, console=False)
    trainer.learn()
    assert trainer.model.num_timesteps >= config.run.total_timesteps
    rows = (tmp_path / backend / "progress.csv").read_text().splitlines()
    header = rows[0].split(",")
    for key in ("swarm/reward", "swarm/terms/distance", "swarm/terms/drone_collision",
                "time/drone_steps_per_s", "swarm/collision_scale"):
        assert key in header
    assert len(rows) >= 3
