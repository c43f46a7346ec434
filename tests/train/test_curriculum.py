"""The collision-penalty curriculum follows the step counter into the env."""
from __future__ import annotations

import pytest

from mjswarm_train.config import CurriculumSection
from mjswarm_train.curriculum import collision_scale
from mjswarm_train.trainer import Trainer

from .conftest import tiny_config


def test_schedule_ramps_linearly_then_holds():
    c = CurriculumSection(start_scale=0.2, ramp_steps=100)
    assert collision_scale(c, 0) == pytest.approx(0.2)
    assert collision_scale(c, 50) == pytest.approx(0.6)
    assert collision_scale(c, 100) == 1.0 and collision_scale(c, 10**9) == 1.0
    assert collision_scale(CurriculumSection(ramp_steps=0), 0) == 1.0
    assert CurriculumSection(ramp_steps=3e8).ramp_steps == 300_000_000
    with pytest.raises(ValueError, match="curriculum.start_scale"):
        CurriculumSection(start_scale=1.5)


def test_trainer_sets_the_env_scale_each_rollout(tmp_path):
    config = tiny_config(curriculum={"ramp_steps": 256, "start_scale": 0.0},
                         run={"total_timesteps": 192})
    trainer = Trainer(config, tmp_path, console=False)
    trainer.learn()
    # the last rollout started at 128 drone-steps
    assert trainer.base.collision_scale == pytest.approx(128 / 256)
    assert trainer.base.core.collision_scale == trainer.base.collision_scale
