"""ONNX export of the deploy actor, checked with onnxruntime against torch."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")


def test_onnx_matches_torch(deploy_policy, tmp_path):
    from cf_deploy.onnx_export import check_onnx, export_onnx
    path = export_onnx(deploy_policy.actor, deploy_policy.layout.size, tmp_path / "a.onnx")
    import onnx
    onnx.checker.check_model(onnx.load(str(path)))
    obs = np.random.default_rng(0).normal(scale=3.0, size=(4000, 40)).astype(np.float32)
    err = check_onnx(deploy_policy.actor, path, obs)
    print(f"onnxruntime vs torch, 4000 observations: max abs error {err:.3g}")
    assert err <= 1e-5
