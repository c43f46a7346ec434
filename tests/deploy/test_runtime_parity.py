"""The hand-written C network against the trainer's torch actor (host gcc -O2)."""
from __future__ import annotations

import numpy as np
import torch

from cf_deploy.cwriter import torch_actions

from .conftest import c_forward, compile_shared, make_export, HARNESS

N_RANDOM = 12_000


def _random_obs(rng, layout, n):
    """Observations spanning the env's ranges, plus wide Gaussian noise (saturates the
    normalisation clip and the tanh)."""
    obs = rng.normal(scale=2.0, size=(n, layout.size))
    obs[: n // 4] *= 10.0
    return obs.astype(np.float32)


def test_network_matches_torch_on_random_observations(deploy_policy, runtime_lib):
    rng = np.random.default_rng(1)
    obs = _random_obs(rng, deploy_policy.layout, N_RANDOM)
    ref = torch_actions(deploy_policy.actor, obs)
    actions, forces = c_forward(runtime_lib, obs)
    err = np.abs(actions - ref).max()
    print(f"C vs torch, {N_RANDOM} observations: max abs action error {err:.3g}, "
          f"action std {ref.std():.3g}")
    assert ref.std() > 0.1, "test policy too flat to be a meaningful check"
    assert err <= 1e-5
    expected = 0.5 * (np.clip(ref, -1, 1) + 1)
    assert np.abs(forces - expected).max() <= 1e-5
    assert (forces >= 0).all() and (forces <= 1).all()


def test_network_matches_torch_on_env_observations(deploy_policy, runtime_lib):
    from mjswarm_env import SwarmCore
    config = deploy_policy.obs_config
    core = SwarmCore(_swarm_config(deploy_policy), 2)
    obs = [core.reset(seed=3)]
    rng = np.random.default_rng(2)
    for _ in range(30):
        o, *_ = core.step(rng.uniform(0.4, 0.7, (2, core.num_drones, 4)))
        obs.append(o)
    flat = np.concatenate(obs).reshape(-1, config.layout.size)
    err = np.abs(c_forward(runtime_lib, flat)[0] - torch_actions(deploy_policy.actor, flat)).max()
    assert err <= 1e-5


def _swarm_config(policy):
    from mjswarm_train.config import EnvSection
    return EnvSection(**policy.spec["env"]).swarm_config()


def test_other_architectures_match_torch(tmp_path):
    """MLP kind, relu/elu/gelu/silu, K = 0 (one token), two heads, two head layers, no
    normalisation: the runtime follows networks.Actor for each."""
    from cf_deploy import policy_io
    from cf_deploy.app import write_app
    cases = [
        ({"kind": "mlp", "activation": "relu", "head_layers": [12, 8]}, {}),
        ({"activation": "elu", "heads": 2, "hidden": 8}, {"num_neighbors": 0,
                                                           "num_drones": 2}),
        ({"activation": "gelu", "head_layers": []}, {"num_neighbors": 3}),
        ({"activation": "silu", "heads": 4, "hidden": 16}, {}),
    ]
    rng = np.random.default_rng(5)
    for i, (policy, env) in enumerate(cases):
        export = make_export(tmp_path / f"e{i}", policy=policy, env=env, seed=i + 1)
        pol = policy_io.load(export)
        app = write_app(pol, tmp_path / f"app{i}")
        src = app / "src"
        lib = compile_shared([src / "mjs_nn.c", src / "mjs_obs.c", src / "mjs_policy.c",
                              HARNESS / "host_shim.c"], [src], tmp_path / f"lib{i}.so")
        obs = _random_obs(rng, pol.layout, 2000)
        ref = torch_actions(pol.actor, obs)
        # unbounded activations give outputs of tens: float32 precision is relative there,
        # and erff/expm1f of libm differ from torch's by a few ulp
        err = (np.abs(c_forward(lib, obs)[0] - ref) / np.maximum(1.0, np.abs(ref))).max()
        print(f"{policy} {env}: max error relative to max(1, |a|) {err:.3g}")
        assert ref.std() > 0.05 and err <= 5e-5, (policy, env, err)


def test_without_input_normalization(tmp_path):
    from cf_deploy import policy_io
    from cf_deploy.app import write_app
    from mjswarm_train.export import load_policy
    export = make_export(tmp_path / "e", seed=9)
    spec_file = export / "policy.json"
    import json
    spec = json.loads(spec_file.read_text())
    spec.pop("input_normalization")
    spec_file.write_text(json.dumps(spec))
    pol = policy_io.load(export)
    assert not pol.actor.normalize
    app = write_app(pol, tmp_path / "app")
    assert "mjs_obs_mean_hi" not in (app / "src" / "mjs_policy_data.h").read_text()
    src = app / "src"
    lib = compile_shared([src / "mjs_nn.c", src / "mjs_obs.c", src / "mjs_policy.c",
                          HARNESS / "host_shim.c"], [src], tmp_path / "lib.so")
    obs = np.random.default_rng(0).normal(size=(1000, 40)).astype(np.float32)
    actor, _ = load_policy(export)
    with torch.no_grad():
        ref = actor(torch.from_numpy(obs)).numpy()
    assert np.abs(c_forward(lib, obs)[0] - ref).max() <= 1e-5
