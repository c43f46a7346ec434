"""The features extractor: exact split by the layout, shapes per preset, variants."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy

from mjswarm_env import ObservationLayout, SwarmCore
from mjswarm_train.config import EnvSection, PolicySection
from mjswarm_train.networks import (AttentionEncoder, MLPEncoder, UnsupportedLayoutError,
                                    check_layout)
from mjswarm_train.policy import policy_kwargs
from mjswarm_train.presets import PRESETS, resolve


def _inputs_seen(encoder: AttentionEncoder, obs: torch.Tensor) -> dict[str, torch.Tensor]:
    seen: dict[str, torch.Tensor] = {}
    hooks = [getattr(encoder, f"{name}_encoder").register_forward_hook(
        lambda mod, inp, out, name=name: seen.__setitem__(name, inp[0].detach().clone()))
        for name in ("own", "neighbor", "obstacle")]
    encoder(obs)
    for h in hooks:
        h.remove()
    return seen


@pytest.mark.parametrize("k", [1, 2, 4])
def test_extractor_splits_exactly_by_layout(k):
    layout = ObservationLayout(k)
    enc = AttentionEncoder(layout.to_dict(), hidden=8, heads=2)
    rng = np.random.default_rng(k)
    obs = torch.from_numpy(rng.standard_normal((5, layout.size)).astype(np.float32))
    base = _inputs_seen(enc, obs)
    # each encoder sees exactly its slice
    assert torch.equal(base["own"], obs[:, layout.own])
    assert torch.equal(base["neighbor"], obs[:, layout.neighbors])
    assert torch.equal(base["obstacle"], obs[:, layout.obstacles])
    sections = {"own": layout.own, "neighbor": layout.neighbors,
                "obstacle": layout.obstacles}
    for changed, sl in sections.items():
        other = obs.clone()
        other[:, sl] += 1.0
        seen = _inputs_seen(enc, other)
        for name in sections:
            same = torch.equal(seen[name], base[name])
            assert same == (name != changed), (changed, name)


def test_attention_features_dim_and_no_neighbour_token_for_k0():
    enc = AttentionEncoder(ObservationLayout(2).to_dict(), hidden=12, heads=3)
    assert enc(torch.zeros(3, 40)).shape == (3, 36)
    enc0 = AttentionEncoder(ObservationLayout(0).to_dict(), hidden=12, heads=3)
    assert enc0.neighbor_encoder is None
    assert enc0(torch.zeros(3, ObservationLayout(0).size)).shape == (3, 24)


@pytest.mark.parametrize("name", PRESETS)
def test_policy_shapes_for_every_preset(name):
    config = resolve(preset=name)
    layout = ObservationLayout(config.env.num_neighbors)
    space = spaces.Box(-np.inf, np.inf, (layout.size,), np.float32)
    act = spaces.Box(-1.0, 1.0, (4,), np.float32)
    policy = ActorCriticPolicy(space, act, lambda _: 1e-4,
                               **policy_kwargs(config.policy, layout))
    assert policy.share_features_extractor is (not config.policy.separate_critic)
    assert policy.pi_features_extractor is not policy.vf_features_extractor
    batch = torch.zeros(7, layout.size)
    actions, values, log_prob = policy(batch)
    assert actions.shape == (7, 4) and values.shape == (7, 1) and log_prob.shape == (7,)
    p = config.policy
    tokens = 2 if config.env.num_neighbors else 1
    expected = p.hidden * (1 + tokens) if p.kind == "attention" else p.hidden
    assert policy.pi_features_extractor.features_dim == expected
    assert torch.allclose(policy.log_std, torch.full((4,), p.log_std_init))


@pytest.mark.parametrize("observation", [{"neighbor_obs": "in_range"},
                                         {"obstacle_obs": "nearest", "num_obstacles": 4}])
def test_ablation_layouts_are_read(observation):
    try:
        swarm = EnvSection(num_drones=3, observation=observation).swarm_config()
    except ValueError as err:       # an env without the ablation observations
        pytest.skip(f"env does not offer {observation}: {err}")
    core = SwarmCore(swarm, 1)
    obs = torch.from_numpy(core.reset(seed=0)[0])
    for kind in ("attention", "mlp"):
        kwargs = policy_kwargs(PolicySection(kind=kind, hidden=8, heads=2), core.layout)
        ex = kwargs["features_extractor_class"](
            spaces.Box(-np.inf, np.inf, (core.layout.size,), np.float32),
            **kwargs["features_extractor_kwargs"])
        assert ex(obs).shape == (3, ex.features_dim)


def test_unimplemented_layout_variant_raises_clearly():
    fake = SimpleNamespace(neighbor_obs="lidar", obstacle_obs="sdf")
    with pytest.raises(UnsupportedLayoutError, match="neighbor_obs = 'lidar'.*mlp"):
        check_layout(fake, "attention")
    check_layout(fake, "mlp")     # the flat MLP reads any layout


def test_mlp_encoder_reads_the_whole_vector():
    layout = ObservationLayout(2)
    enc = MLPEncoder(layout.to_dict(), hidden=8)
    assert enc(torch.zeros(2, layout.size)).shape == (2, 8)


def test_extractor_rejects_mismatched_observation_space():
    from mjswarm_train.policy import SwarmExtractor
    with pytest.raises(ValueError, match="does not match"):
        SwarmExtractor(spaces.Box(-1, 1, (39,), np.float32), ObservationLayout(2).to_dict())
