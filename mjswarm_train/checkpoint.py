"""Trainer checkpoints: atomic, complete, resumable exactly.

A checkpoint is a directory ``RUN/checkpoints/step_<timesteps>/`` holding

- ``model.zip``: SB3's own save of the PPO model (weights, optimiser state, step and update
  counters, the last observation and episode-start flags);
- ``state.pkl``: everything else the next rollout depends on: every world's
  ``WorldSnapshot`` and episode accumulators, the VecNormalize statistics, the collision
  replay buffer and its generator, the global NumPy / torch / ``random`` RNG states (SB3
  shuffles minibatches with ``np.random`` and samples actions with torch's generator), and
  the trainer's own counters.

It is written into a temporary sibling directory and renamed into place (atomic on POSIX),
then ``RUN/checkpoints/latest`` (a one-line text file naming it) is replaced atomically, so
a run killed at any moment leaves the previous checkpoint intact. ``state.pkl`` is a pickle
of the trainer's own objects: load checkpoints only from runs you trust (exports, which are
what you ship, load without pickle; see ``export.py``).
"""
from __future__ import annotations

import pickle
import random
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .export import atomic_write_bytes

LATEST = "latest"


def rng_state() -> dict[str, Any]:
    """The global RNG states SB3 draws from."""
    return {"numpy": np.random.get_state(), "torch": torch.get_rng_state(),
            "python": random.getstate()}


def set_rng_state(state: dict[str, Any]) -> None:
    np.random.set_state(state["numpy"])
    torch.set_rng_state(state["torch"])
    random.setstate(state["python"])


def save_checkpoint(run_dir: Path, model, state: dict[str, Any], keep: int) -> Path:
    """Write ``model`` + ``state`` as the newest checkpoint of ``run_dir``; keep the newest
    ``keep`` checkpoints. Returns the checkpoint directory."""
    root = Path(run_dir) / "checkpoints"
    root.mkdir(parents=True, exist_ok=True)
    name = f"step_{model.num_timesteps:013d}"
    final = root / name
    tmp = root / f".{name}.tmp"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    model.save(tmp / "model.zip")
    with open(tmp / "state.pkl", "wb") as f:
        pickle.dump(state, f, protocol=pickle.HIGHEST_PROTOCOL)
    if final.exists():
        shutil.rmtree(final)
    tmp.rename(final)
    atomic_write_bytes(root / LATEST, (name + "\n").encode())
    old = sorted(p for p in root.glob("step_*") if p.is_dir())[:-keep]
    for p in old:
        shutil.rmtree(p, ignore_errors=True)
    return final


def latest_checkpoint(run_dir: Path) -> Path:
    """The checkpoint ``latest`` names; a clear error when the run has none."""
    root = Path(run_dir) / "checkpoints"
    pointer = root / LATEST
    if not pointer.is_file():
        raise ValueError(f"{str(run_dir)!r} has no checkpoint (no {pointer}); is it a run "
                         f"directory of mjswarm-train?")
    path = root / pointer.read_text().strip()
    if not (path / "model.zip").is_file() or not (path / "state.pkl").is_file():
        raise ValueError(f"checkpoint {str(path)!r} is incomplete")
    return path


def load_state(checkpoint: Path) -> dict[str, Any]:
    with open(Path(checkpoint) / "state.pkl", "rb") as f:
        return pickle.load(f)
