"""The generator: CLI, validation (clear rejections), lossless weights, golden pair."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from cf_deploy import policy_io
from cf_deploy.cli import main
from cf_deploy.cwriter import c_float

PY = sys.executable


def test_help_runs():
    res = subprocess.run([PY, "-m", "cf_deploy", "--help"], capture_output=True, text=True)
    assert res.returncode == 0 and "policy.safetensors" in res.stdout and "--out" in res.stdout


def test_c_float_round_trips_float32():
    rng = np.random.default_rng(0)
    values = np.concatenate([rng.normal(size=5000) * 10.0 ** rng.integers(-30, 30, 5000),
                             [0.0, -0.0, 1.0, -2.0, 1e-45, 3.4e38, 0.1]]).astype(np.float32)
    for v in values:
        text = c_float(v)
        assert text.endswith("f") and re.search(r"[.e]", text)
        assert np.float32(float(text[:-1])) == v


def test_header_weights_are_the_exports(deploy_policy, deploy_app):
    data = (deploy_app / "src" / "mjs_policy_data.h").read_text()
    arrays = dict(re.findall(r"static const float (\w+)\[\d+\] = \{([^}]*)\}", data))
    w = np.array([float(x.strip()[:-1]) for x in arrays["mjs_own_encoder_0_w"].split(",")],
                 np.float32)
    ref = deploy_policy.actor.encoder.own_encoder[0].weight.detach().numpy().reshape(-1)
    np.testing.assert_array_equal(w, ref)
    cfg = (deploy_app / "src" / "mjs_policy_config.h").read_text()
    assert '#define MJS_CHECKPOINT_NAME "test-deploy"' in cfg
    assert "_Static_assert" in cfg and "#define MJS_OBS_DIM 40" in cfg


def test_golden_pair_is_env_and_torch(deploy_policy):
    from cf_deploy.golden import make_golden
    from cf_deploy.reference import env_observation
    from cf_deploy.cwriter import torch_actions
    g = make_golden(deploy_policy)
    assert len(g.scene["neighbors"]) == 7 and len(g.scene["cylinders"]) == 12
    np.testing.assert_array_equal(g.obs, env_observation(deploy_policy.obs_config, **g.scene))
    np.testing.assert_array_equal(g.action, torch_actions(deploy_policy.actor, g.obs[None])[0])


def _variant(src, tmp_path, edit_spec=None, edit_tensors=None):
    dst = tmp_path / "variant"
    shutil.copytree(src, dst)
    if edit_spec:
        spec = json.loads((dst / "policy.json").read_text())
        edit_spec(spec)
        (dst / "policy.json").write_text(json.dumps(spec))
    if edit_tensors:
        from safetensors.torch import load_file, save_file
        t = load_file(str(dst / "policy.safetensors"))
        edit_tensors(t)
        save_file(t, str(dst / "policy.safetensors"))
    return dst


@pytest.mark.parametrize("edit, message", [
    (lambda s: s["policy"].update(activation="softsign"), "policy.activation = 'softsign'"),
    (lambda s: s["policy"].update(kind="transformer"), "policy.kind = 'transformer'"),
    (lambda s: s["observation_layout"].update(obstacle_obs="nearest", num_obstacles=2),
     "obstacle_obs = 'nearest'"),
    (lambda s: s["observation_layout"].update(neighbor_obs="in_range"),
     "neighbor_obs = 'in_range'"),
    (lambda s: s.update(action_dim=6), "action_dim = 6"),
    (lambda s: s["action_mapping"].update(formula="thrust = a"), "action_mapping.formula"),
    (lambda s: s["policy"].update(hidden=1000), "policy.hidden = 1000"),
    (lambda s: s.update(version=7), "version 7"),
])
def test_rejects_unsupported_spec(deploy_export, tmp_path, capsys, edit, message):
    bad = _variant(deploy_export, tmp_path, edit_spec=edit)
    with pytest.raises(ValueError, match=re.escape(message)):
        policy_io.load(bad)
    assert main([str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "mjswarm-deploy: error:" in err and message in err
    assert not (tmp_path / "out").exists()


def test_rejects_bad_tensors(deploy_export, tmp_path):
    import torch

    def wrong_shape(t):
        t["head.0.weight"] = torch.zeros(16, 47)

    def extra(t):
        t["encoder.extra.weight"] = torch.zeros(3)

    def nan(t):
        t["action.bias"] = torch.full((4,), float("nan"))

    for edit, message in ((wrong_shape, "has shape (16, 47)"), (extra, "unexpected"),
                          (nan, "finite")):
        bad = _variant(deploy_export, tmp_path / edit.__name__, edit_tensors=edit)
        with pytest.raises(policy_io.UnsupportedPolicyError, match=re.escape(message)):
            policy_io.load(bad)


def test_missing_files_are_named(tmp_path):
    with pytest.raises(ValueError, match="policy.json"):
        policy_io.load(tmp_path)


def test_cli_writes_app(deploy_export, tmp_path, capsys):
    assert main([str(deploy_export), "-o", str(tmp_path / "app"), "--name", "x1"]) == 0
    spec = json.loads((deploy_export / "policy.json").read_text())
    from safetensors.numpy import load_file
    tensors = load_file(deploy_export / "policy.safetensors")
    count = sum(v.size for k, v in tensors.items() if not k.startswith("obs_"))
    assert f"{count} parameters" in capsys.readouterr().out
    assert spec["policy"]["hidden"] > 0
    assert (tmp_path / "app" / "src" / "mjs_policy_data.h").is_file()
