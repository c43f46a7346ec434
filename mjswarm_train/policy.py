"""The networks of ``networks.py`` on SB3's extension points.

``SwarmExtractor`` is an SB3 ``BaseFeaturesExtractor``; ``policy_kwargs(config, layout)``
gives the ``policy_kwargs`` for ``PPO("MlpPolicy", ...)``: the extractor, one per actor and
critic when ``separate_critic`` (SB3's ``share_features_extractor=False``), the head MLP
``head_layers`` for both, the activation, ``log_std_init`` and ``ortho_init``.
"""
from __future__ import annotations

from typing import Any

import torch
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from mjswarm_env import ObservationLayout

from .config import PolicySection
from .networks import ACTIVATIONS, check_layout, make_encoder


class SwarmExtractor(BaseFeaturesExtractor):
    """Attention or MLP encoder over the flat observation ``[batch, D]``."""

    def __init__(self, observation_space: spaces.Box, layout: dict[str, Any],
                 kind: str = "attention", hidden: int = 64, heads: int = 4,
                 activation: str = "tanh") -> None:
        expected = ObservationLayout.from_dict(layout).size
        if observation_space.shape != (expected,):
            raise ValueError(f"observation space shape {observation_space.shape} does not "
                             f"match the layout's size ({expected},)")
        encoder = make_encoder(kind, layout, hidden, heads, activation)
        super().__init__(observation_space, encoder.features_dim)
        self.encoder = encoder

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.encoder(observations)


def policy_kwargs(config: PolicySection, layout: ObservationLayout) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` for the configured network over ``layout``."""
    check_layout(layout, config.kind)
    return {
        "features_extractor_class": SwarmExtractor,
        "features_extractor_kwargs": {"layout": layout.to_dict(), "kind": config.kind,
                                      "hidden": config.hidden, "heads": config.heads,
                                      "activation": config.activation},
        "share_features_extractor": not config.separate_critic,
        "net_arch": {"pi": list(config.head_layers), "vf": list(config.head_layers)},
        "activation_fn": ACTIVATIONS[config.activation],
        "log_std_init": config.log_std_init,
        "ortho_init": config.ortho_init,
    }
