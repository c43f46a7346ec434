"""Export: loads without pickle, acts like the live model, runs in the harness."""
from __future__ import annotations

import json
import pickle

import numpy as np
import pytest
import torch

from mjswarm_env import Controller, SwarmCore
from mjswarm_train.evaluate import evaluate
from mjswarm_train.export import PolicyController, load_policy
from mjswarm_train.live import LiveController
from mjswarm_train.trainer import Trainer

from .conftest import tiny_config


@pytest.fixture(scope="module", params=["attention", "mlp"])
def trained(request, tmp_path_factory):
    config = tiny_config(policy={"kind": request.param})
    trainer = Trainer(config, tmp_path_factory.mktemp(request.param), console=False)
    trainer.learn()
    return trainer, trainer.export()


def test_export_loads_without_unpickling(trained, monkeypatch):
    _, path = trained

    def refuse(*args, **kwargs):
        raise AssertionError("the export must not be unpickled")

    monkeypatch.setattr(pickle, "load", refuse)
    monkeypatch.setattr(pickle, "loads", refuse)
    monkeypatch.setattr(pickle, "Unpickler", refuse)
    monkeypatch.setattr(torch, "load", refuse)
    actor, spec = load_policy(path)
    assert spec["action_mapping"]["formula"].startswith("thrust = 0.5")
    assert spec["observation_layout"]["size"] == 40
    assert spec["parameters"] == sum(p.numel() for p in actor.parameters())
    assert "input_normalization" in spec
    json.dumps(spec)


def test_exported_policy_acts_like_the_live_model(trained):
    trainer, path = trained
    exported = PolicyController.load(path)
    live = LiveController(trainer.model, trainer.normalizer)
    assert isinstance(exported, Controller) and isinstance(live, Controller)
    core = SwarmCore(trainer.config.env.swarm_config(), 3)
    obs = core.reset(seed=9)
    rng = np.random.default_rng(0)
    for _ in range(5):
        a_live, a_exp = live(obs, core.world_state()), exported(obs, core.world_state())
        assert a_exp.shape == (3, 2, 4) and (a_exp >= 0).all() and (a_exp <= 1).all()
        np.testing.assert_allclose(a_exp, a_live, rtol=0, atol=1e-6)
        obs, *_ = core.step(rng.uniform(0, 1, (3, 2, 4)))
    # the mean action of SB3's policy, then the documented mapping
    flat = trainer.normalizer.normalize_obs(obs.reshape(-1, obs.shape[-1]))
    sb3, _ = trainer.model.predict(flat, deterministic=True)
    np.testing.assert_allclose(exported.actions(obs).reshape(-1, 4), sb3, atol=1e-6)


def test_exported_policy_runs_in_the_harness(trained):
    trainer, path = trained
    config = trainer.config.env.swarm_config().replace(
        timing=trainer.config.env.swarm_config().timing.__class__(episode_steps=20))
    result = evaluate(PolicyController.load(path), config, episodes=3, seed=0, num_worlds=2)
    assert result["episodes"] == 3
    assert 0.0 <= result["success_rate"] <= 1.0 and result["final_distance"] > 0


def test_controller_rejects_wrong_observation_size(trained):
    _, path = trained
    with pytest.raises(ValueError, match="expects 40"):
        PolicyController.load(path)(np.zeros((1, 2, 39), np.float32))


def test_load_policy_errors(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_policy(tmp_path)
