"""Checkpoints: resume continues the step counter, optimiser, curriculum, replay, RNG."""
from __future__ import annotations

import shutil

import numpy as np
import pytest
import torch

from mjswarm_train import checkpoint as ckpt
from mjswarm_train.trainer import Trainer

from .conftest import tiny_config


def _optimizer_tensors(model):
    state = model.policy.optimizer.state_dict()["state"]
    return [t for k in sorted(state) for t in (state[k]["exp_avg"], state[k]["exp_avg_sq"])]


def test_resume_continues_exactly(tmp_path):
    # one rollout = 16 steps x 2 worlds x 2 drones = 64 drone-steps
    config = tiny_config(run={"total_timesteps": 256, "checkpoint_every": 64},
                         replay={"mode": "always", "min_time": 0.0, "event_spacing": 0.0},
                         curriculum={"ramp_steps": 400, "start_scale": 0.1},
                         env={"obstacle_density": 0.5}, ppo={"lr_schedule": "linear"})
    a = Trainer(config, tmp_path / "a", console=False)
    a.learn()
    pointer = (tmp_path / "a" / "checkpoints" / "latest").read_text().strip()
    assert pointer == "step_0000000000192"
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    b = Trainer.resume(tmp_path / "b", console=False)
    assert b.model.num_timesteps == 192
    assert b.base.collision_scale == pytest.approx(0.1 + 0.9 * 192 / 400)
    b.learn()
    assert b.model.num_timesteps == a.model.num_timesteps == 256
    assert b.model._n_updates == a.model._n_updates
    lr = [g["lr"] for g in b.model.policy.optimizer.param_groups]
    assert lr == [g["lr"] for g in a.model.policy.optimizer.param_groups]
    for pa, pb in zip(a.model.policy.parameters(), b.model.policy.parameters()):
        assert torch.equal(pa, pb)
    for ta, tb in zip(_optimizer_tensors(a.model), _optimizer_tensors(b.model)):
        assert torch.equal(ta, tb)
    assert np.array_equal(a.model._last_obs, b.model._last_obs)
    assert a.base.collision_scale == b.base.collision_scale
    assert a.replay.counters == b.replay.counters
    assert np.array_equal(a.normalizer.obs_rms.mean, b.normalizer.obs_rms.mean)


def test_resume_without_checkpoint_and_incomplete_checkpoint(tmp_path):
    with pytest.raises(ValueError, match="no checkpoint"):
        ckpt.latest_checkpoint(tmp_path)
    root = tmp_path / "checkpoints"
    (root / "step_0000000000001").mkdir(parents=True)
    (root / "latest").write_text("step_0000000000001\n")
    with pytest.raises(ValueError, match="incomplete"):
        ckpt.latest_checkpoint(tmp_path)


def test_checkpoints_are_pruned_and_leftover_temp_is_ignored(tmp_path):
    config = tiny_config(run={"total_timesteps": 320, "checkpoint_every": 64,
                              "keep_checkpoints": 2})
    trainer = Trainer(config, tmp_path, console=False)
    (tmp_path / "checkpoints").mkdir(exist_ok=True)
    (tmp_path / "checkpoints" / ".step_0000000009999.tmp").mkdir()   # a killed write
    trainer.learn()
    kept = sorted(p.name for p in (tmp_path / "checkpoints").glob("step_*"))
    assert kept == ["step_0000000000192", "step_0000000000256"]
    assert ckpt.latest_checkpoint(tmp_path).name == "step_0000000000256"
