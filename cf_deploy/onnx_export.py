"""ONNX export of an exported actor (the same ``networks.Actor`` torch runs), checked with
onnxruntime.

The graph maps ``obs`` [batch, D] float32 (raw env observations) to ``action`` [batch, 4]
float32 (unclipped means in policy space; the motor mapping 0.5 * (clip(a) + 1) is left
to the caller, as in the C header).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

OPSET = 17


def export_onnx(actor, obs_dim: int, path: str | Path) -> Path:
    """Write ``path`` (.onnx) with a dynamic batch axis; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    example = torch.zeros(1, obs_dim, dtype=torch.float32)
    torch.onnx.export(actor.eval(), (example,), str(path), input_names=["obs"],
                      output_names=["action"], opset_version=OPSET, dynamo=False,
                      dynamic_axes={"obs": {0: "batch"}, "action": {0: "batch"}})
    return path


def onnx_actions(path: str | Path, obs: np.ndarray) -> np.ndarray:
    """Run the ONNX model with onnxruntime (CPU) on obs [n, D]: [n, 4]."""
    import onnxruntime as ort
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    return session.run(["action"], {"obs": np.ascontiguousarray(obs, dtype=np.float32)})[0]


def check_onnx(actor, path: str | Path, obs: np.ndarray) -> float:
    """Max abs difference between onnxruntime and torch on obs [n, D]."""
    with torch.no_grad():
        ref = actor(torch.from_numpy(np.ascontiguousarray(obs, dtype=np.float32))).numpy()
    return float(np.abs(onnx_actions(path, obs) - ref).max())
