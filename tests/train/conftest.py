"""Shared helpers of the trainer tests: skip without the ``train`` extra, tiny configs."""
from __future__ import annotations

import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")
pytest.importorskip("supersuit")
pytest.importorskip("safetensors")
pytest.importorskip("yaml")

from mjswarm_train.config import TrainConfig  # noqa: E402


def tiny_dict(**sections) -> dict:
    """A config small enough for a learn() call in about a second."""
    data = {
        "name": "tiny",
        "env": {"num_drones": 2, "obstacle_density": 0.2, "episode_steps": 40},
        "vec_env": {"num_worlds": 2},
        "policy": {"hidden": 8, "heads": 2, "head_layers": [8]},
        "ppo": {"n_steps": 16, "batch_size": 32, "n_epochs": 2},
        "replay": {"mode": "off"},
        "curriculum": {"ramp_steps": 1000},
        "run": {"total_timesteps": 128, "eval_every": 0, "eval_episodes": 2,
                "checkpoint_every": 0, "progress_bar": False, "threads": 1},
    }
    for key, value in sections.items():
        data[key] = {**data.get(key, {}), **value}
    return data


def tiny_config(**sections) -> TrainConfig:
    return TrainConfig.from_dict(tiny_dict(**sections))
