"""Collision replay: events are stored before collisions and restore bit-identical worlds."""
from __future__ import annotations

import pickle

import numpy as np

from mjswarm_env import SwarmCore
from mjswarm_train.config import ReplaySection
from mjswarm_train.replay import CollisionReplay
from mjswarm_train.vec_env import SwarmVecEnv

from .conftest import tiny_config

DT = 0.01


def _replay(**kw) -> CollisionReplay:
    cfg = ReplaySection(mode="always", checkpoint_interval=0.05, history=0.3, rewind=0.1,
                        min_time=0.0, event_spacing=0.0, **kw)
    return CollisionReplay(cfg, DT, num_worlds=2, rng=np.random.default_rng(0))


def _core():
    swarm = tiny_config(env={"num_drones": 3, "episode_steps": 200}).env.swarm_config()
    core = SwarmCore(swarm, 2)
    core.reset(seed=5)
    return core


def test_checkpoint_history_and_event_rewind():
    core, rep = _core(), _replay()
    rep.on_episode_start(core, np.arange(2), np.zeros(2, bool))
    actions = np.full((2, 3, 4), 0.55)
    for _ in range(30):
        core.step(actions)
        rep.on_step(core, np.zeros(2, bool))
    steps = [s for s, _ in rep.history[0]]
    assert steps == [5, 10, 15, 20, 25, 30, 30][:len(steps)] or steps[-1] == 30
    assert len(rep.history[0]) <= rep.keep + 1 and all(s % 5 == 0 for s in steps)
    rep.on_step(core, np.array([True, False]))
    assert len(rep.buffer) == 1 and rep.buffer[0].step == 20    # 30 - rewind (10 steps)
    assert rep.counters["events_stored"] == 1


def test_replay_events_restore_bit_identical_worlds():
    core, rep = _core(), _replay()
    rep.on_episode_start(core, np.arange(2), np.zeros(2, bool))
    rng = np.random.default_rng(1)
    actions = [rng.uniform(0.3, 0.8, (2, 3, 4)) for _ in range(60)]
    trajectory = {}
    for t, a in enumerate(actions):
        obs, rew, _, _ = core.step(a)
        trajectory[t + 1] = (obs.copy(), rew.copy())
        rep.on_step(core, np.array([t == 29, False]))
    event = rep.buffer[0]
    # restore into the *other* world through a pickle round trip (as in a checkpoint)
    snap = pickle.loads(pickle.dumps(event.snapshot))
    obs0 = core.restore(snap, world=1)
    assert np.array_equal(obs0, trajectory[event.step][0][0])
    for t in range(event.step, 60):
        a = np.stack([actions[t][1], actions[t][0]])      # world 1 now replays world 0
        obs, rew, _, _ = core.step(a)
        assert np.array_equal(obs[1], trajectory[t + 1][0][0])
        assert np.array_equal(rew[1], trajectory[t + 1][1][0])


def test_draw_probability_retirement_and_capacity():
    core, rep = _core(), _replay(capacity=2, max_replays=3, replay_prob=1.0)
    rep.on_episode_start(core, np.arange(2), np.zeros(2, bool))
    for _ in range(20):
        core.step(np.full((2, 3, 4), 0.55))
        rep.on_step(core, np.array([True, True]))
    assert len(rep.buffer) == 2 and rep.counters["events_evicted"] >= 1
    drawn = 0
    while rep.buffer:
        drawn += len(rep.draw(np.array([0])))
    assert drawn == 6 and rep.counters["events_retired"] == 2
    never = _replay(replay_prob=0.0)
    never.buffer = list(rep.buffer)
    assert never.draw(np.array([0, 1])) == {}


def test_replayed_episodes_store_nothing_and_auto_mode_waits_for_flight():
    core = _core()
    rep = CollisionReplay(ReplaySection(mode="auto", enable_floor_fraction=0.1), DT, 2,
                          np.random.default_rng(0))
    assert not rep.enabled
    rep.update_enabled(0.5)
    assert not rep.enabled
    rep.update_enabled(0.05)
    assert rep.enabled
    rep2 = _replay()
    rep2.on_episode_start(core, np.arange(2), np.array([True, True]))
    for _ in range(20):
        core.step(np.full((2, 3, 4), 0.55))
        rep2.on_step(core, np.array([True, True]))
    assert rep2.buffer == []


def test_vec_env_restarts_worlds_from_replay_events():
    swarm = tiny_config(env={"num_drones": 2, "episode_steps": 30}).env.swarm_config()
    rep = CollisionReplay(ReplaySection(mode="always", replay_prob=1.0, min_time=0.0,
                                        event_spacing=0.0, rewind=0.0, history=0.5,
                                        checkpoint_interval=0.05), 0.01, 1,
                          np.random.default_rng(0))
    env = SwarmVecEnv(swarm, 1, replay=rep)
    env.seed(0)
    env.reset()
    # force an event: pretend a collision started at step 10
    for _ in range(10):
        env.step(np.zeros((2, 4), np.float32))
    rep.on_step(env.core, np.array([True]))
    assert len(rep.buffer) == 1
    stored = rep.buffer[0]
    for _ in range(20):
        obs, _, dones, infos = env.step(np.zeros((2, 4), np.float32))
    assert dones.all() and rep.is_replay[0]
    assert env.core.arrays["step"][0] == stored.step
    assert np.array_equal(obs, stored.snapshot.arrays["obs"].reshape(2, -1))
    assert rep.stats()["replays_started"] == 1.0
