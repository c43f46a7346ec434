"""mjswarm_train: multi-agent PPO (Stable-Baselines3, parameter sharing) for mjswarm.

Every drone of every world is one VecEnv slot of one shared policy. Entry points:
``mjswarm-train`` (``cli.py``), ``Trainer`` (``trainer.py``), ``TrainConfig`` and the
presets (``config.py``, ``presets.py``), ``SwarmVecEnv`` (``vec_env.py``) and the SuperSuit
path (``supersuit_env.py``), the paper's networks (``networks.py``, ``policy.py``),
collision replay (``replay.py``), the curriculum (``curriculum.py``), exports that load
without pickle and their ``Controller`` (``export.py``).

Imports of torch / SB3 happen in the submodules; ``import mjswarm_train`` is cheap.
"""
__all__ = ["TrainConfig", "Trainer", "SwarmVecEnv", "PolicyController", "load_policy",
           "export_policy", "resolve"]


def __getattr__(name):
    if name == "TrainConfig":
        from .config import TrainConfig
        return TrainConfig
    if name == "Trainer":
        from .trainer import Trainer
        return Trainer
    if name == "SwarmVecEnv":
        from .vec_env import SwarmVecEnv
        return SwarmVecEnv
    if name in ("PolicyController", "load_policy", "export_policy"):
        from . import export
        return getattr(export, name)
    if name == "resolve":
        from .presets import resolve
        return resolve
    raise AttributeError(name)
