"""Export of a trained actor that loads without unpickling, and its ``Controller``.

An export is two files in one directory:

- ``policy.safetensors``: the actor's tensors (``networks.Actor`` state dict: the actor's
  encoder, head MLP, action layer and log-std in float32; the input normalisation's
  ``obs_mean`` / ``obs_var`` in float64);
- ``policy.json``: the description: ``format``/``version``, the network (``policy``: kind,
  hidden, heads, activation, head_layers), ``observation_layout``
  (``ObservationLayout.to_dict()``), ``action_dim``, ``action_mapping`` (policy output
  a in [-1, 1] -> rotor command 0.5 * (a + 1) in [0, 1]), the parameter count, the env
  config it was trained in and the training step count.

``load_policy(dir)`` rebuilds the actor from the JSON and reads the tensors with
``safetensors`` (no pickle, no code execution). ``PolicyController`` runs it as an
``mjswarm_env.Controller``: ``obs[B, N, D] -> rotor commands [B, N, 4]`` with the mean
action (deterministic).
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.torch import load_file, save_file

from mjswarm_env import ObservationLayout, WorldState

from .actions import ACTION_MAPPING
from .config import TrainConfig
from .networks import Actor

FORMAT, VERSION = "mjswarm-policy", 1
WEIGHTS, SPEC = "policy.safetensors", "policy.json"


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same directory + rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def policy_spec(config: TrainConfig, layout: ObservationLayout,
                timesteps: int = 0) -> dict[str, Any]:
    """The JSON description of a policy trained with ``config`` over ``layout``."""
    p = config.policy
    return {
        "format": FORMAT, "version": VERSION,
        "policy": {"kind": p.kind, "hidden": p.hidden, "heads": p.heads,
                   "activation": p.activation, "head_layers": list(p.head_layers)},
        "observation_layout": layout.to_dict(),
        "action_dim": 4,
        "action_mapping": dict(ACTION_MAPPING),
        "env": config.to_dict()["env"],
        "timesteps": int(timesteps),
    }


def actor_from_sb3(model, spec: dict[str, Any]) -> Actor:
    """An ``Actor`` holding a copy of the SB3 PPO model's actor weights."""
    policy = model.policy
    actor = Actor(spec)
    actor.encoder.load_state_dict(policy.pi_features_extractor.encoder.state_dict())
    actor.head.load_state_dict(policy.mlp_extractor.policy_net.state_dict())
    actor.action.load_state_dict(policy.action_net.state_dict())
    with torch.no_grad():
        actor.log_std.copy_(policy.log_std)
    return actor.eval()


def export_policy(model, config: TrainConfig, layout: ObservationLayout, out_dir: str | Path,
                  normalizer=None, timesteps: int | None = None) -> Path:
    """Write ``policy.safetensors`` + ``policy.json`` into ``out_dir``; returns the dir.

    ``normalizer``: the SB3 ``VecNormalize`` the model was trained behind (its observation
    statistics become the actor's input normalisation), or None.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec = policy_spec(config, layout, model.num_timesteps if timesteps is None else timesteps)
    if normalizer is not None and normalizer.norm_obs:
        spec["input_normalization"] = {"clip": float(normalizer.clip_obs),
                                       "epsilon": float(normalizer.epsilon)}
    actor = actor_from_sb3(model, spec)
    if normalizer is not None and normalizer.norm_obs:
        with torch.no_grad():
            actor.obs_mean.copy_(torch.from_numpy(np.asarray(normalizer.obs_rms.mean,
                                                             dtype=np.float64)))
            actor.obs_var.copy_(torch.from_numpy(np.asarray(normalizer.obs_rms.var,
                                                            dtype=np.float64)))
    spec["parameters"] = int(sum(p.numel() for p in actor.parameters()))
    tensors = {k: v.detach().contiguous().clone() for k, v in actor.state_dict().items()}
    tmp = out / f".{WEIGHTS}.tmp"
    save_file(tensors, str(tmp), metadata={"format": FORMAT, "version": str(VERSION)})
    os.replace(tmp, out / WEIGHTS)
    atomic_write_bytes(out / SPEC, json.dumps(spec, indent=2).encode())
    return out


def load_policy(path: str | Path) -> tuple[Actor, dict[str, Any]]:
    """Rebuild an exported actor (directory, or its ``policy.json``) without unpickling."""
    root = Path(path)
    if root.is_file():
        root = root.parent
    spec_file, weights_file = root / SPEC, root / WEIGHTS
    for f in (spec_file, weights_file):
        if not f.is_file():
            raise ValueError(f"{str(f)!r} does not exist; an export holds {SPEC} and {WEIGHTS}")
    spec = json.loads(spec_file.read_text())
    if spec.get("format") != FORMAT or spec.get("version") != VERSION:
        raise ValueError(f"{spec_file}: format {spec.get('format')!r} version "
                         f"{spec.get('version')!r}; expected {FORMAT!r} version {VERSION}")
    actor = Actor(spec)
    actor.load_state_dict(load_file(str(weights_file)), strict=True)
    return actor.eval(), spec


class PolicyController:
    """An exported (or live) actor as an ``mjswarm_env.Controller``.

    ``__call__(obs[B, N, D], state) -> [B, N, 4]`` float64 rotor commands in [0, 1]
    (mean action mapped by ``0.5 * (clip(a, -1, 1) + 1)``); ``state`` is not read.
    """

    def __init__(self, actor: Actor, layout: ObservationLayout | None = None) -> None:
        self.actor = actor.eval()
        self.layout = layout
        self.obs_size = None if layout is None else layout.size

    @classmethod
    def load(cls, path: str | Path) -> "PolicyController":
        actor, spec = load_policy(path)
        return cls(actor, ObservationLayout.from_dict(spec["observation_layout"]))

    def reset(self, num_worlds: int, num_drones: int) -> None:
        """The policy is memoryless: nothing to forget."""

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """Policy-space means in [-1, 1] (clipped) for obs [..., D]: [..., 4]."""
        obs = np.asarray(obs, dtype=np.float32)
        if self.obs_size is not None and obs.shape[-1] != self.obs_size:
            raise ValueError(f"observations have {obs.shape[-1]} values per drone; this "
                             f"policy's layout expects {self.obs_size}")
        flat = torch.from_numpy(np.ascontiguousarray(obs.reshape(-1, obs.shape[-1])))
        with torch.no_grad():
            mean = self.actor(flat).numpy()
        return np.clip(mean, -1.0, 1.0).reshape(*obs.shape[:-1], -1)

    def __call__(self, obs: np.ndarray, state: WorldState | None = None) -> np.ndarray:
        return 0.5 * (self.actions(obs).astype(np.float64) + 1.0)
