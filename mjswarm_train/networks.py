"""The paper's networks as plain torch modules (no SB3): used inside SB3 as features
extractors (``policy.py``) and rebuilt from an export's JSON (``export.py``).

Shapes: ``obs`` is ``[batch, D]`` float32 in the env's ``ObservationLayout``; every
extractor returns ``[batch, features_dim]``.

``AttentionEncoder`` (paper section III-C, Fig. 3): own state (19) -> 2-layer MLP -> e_own;
neighbours (the layout's ``neighbors`` block, 6K, followed by its ``neighbor_mask`` block
when ``neighbor_obs="in_range"``) -> 2-layer MLP -> token 1; obstacles (the ``obstacles``
block: the 9-point SDF, or 3L values with ``obstacle_obs="nearest"``) -> 2-layer MLP ->
token 2; multi-head self-attention over the tokens with a residual connection and
LayerNorm; output ``concat(e_own, token 1', token 2')``, so
``features_dim = hidden * (1 + tokens)``. With K = 0 the neighbour token is absent. The
mask is an input feature, not a hard mask, so the encoder works unchanged behind SB3's
observation normalisation.

``MLPEncoder``: the "no attention" ablation, a 2-layer MLP over the whole observation.
"""
from __future__ import annotations

from typing import Any

import torch
from torch import nn

from mjswarm_env import ObservationLayout

ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU,
                                           "gelu": nn.GELU, "silu": nn.SiLU}
#: Observation variants the attention encoder reads; others raise ``UnsupportedLayoutError``.
ATTENTION_SUPPORTS = {"neighbor_obs": ("k_nearest", "in_range"),
                      "obstacle_obs": ("sdf", "nearest")}


class UnsupportedLayoutError(ValueError):
    """The observation layout uses a variant this network does not implement yet."""


def mlp(sizes: list[int], activation: str, final_activation: bool = True) -> nn.Sequential:
    """Linear layers of ``sizes`` (input first), activation after each (and the last if
    ``final_activation``)."""
    act = ACTIVATIONS[activation]
    layers: list[nn.Module] = []
    for k, (i, o) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(nn.Linear(i, o))
        if final_activation or k < len(sizes) - 2:
            layers.append(act())
    return nn.Sequential(*layers)


def check_layout(layout: ObservationLayout, kind: str) -> None:
    """Raise ``UnsupportedLayoutError`` naming the variant when ``kind`` cannot read it."""
    if kind == "mlp":
        return      # reads the flat vector; any variant of known size works
    for field, allowed in ATTENTION_SUPPORTS.items():
        value = getattr(layout, field)
        if value not in allowed:
            raise UnsupportedLayoutError(
                f"observation layout {field} = {value!r} is not implemented by the "
                f"attention policy yet; implemented: {list(allowed)} (use policy.kind = "
                f"'mlp', which reads any layout as a flat vector)")


class AttentionEncoder(nn.Module):
    """See the module docstring. ``layout`` is ``ObservationLayout.to_dict()`` data."""

    def __init__(self, layout: dict[str, Any], hidden: int = 64, heads: int = 4,
                 activation: str = "tanh") -> None:
        super().__init__()
        lay = ObservationLayout.from_dict(layout)
        check_layout(lay, "attention")
        mask = getattr(lay, "neighbor_mask", None)     # absent in older layouts
        neighbor_stop = mask.stop if mask is not None else lay.neighbors.stop
        self.own_slice = lay.own
        self.neighbor_slice = slice(lay.neighbors.start, neighbor_stop)
        self.obstacle_slice = lay.obstacles
        own_n = lay.own.stop - lay.own.start
        neigh_n = self.neighbor_slice.stop - self.neighbor_slice.start
        obst_n = lay.obstacles.stop - lay.obstacles.start
        self.own_encoder = mlp([own_n, hidden, hidden], activation)
        self.neighbor_encoder = mlp([neigh_n, hidden, hidden], activation) if neigh_n else None
        self.obstacle_encoder = mlp([obst_n, hidden, hidden], activation)
        self.num_tokens = 1 + (self.neighbor_encoder is not None)
        self.attention = nn.MultiheadAttention(hidden, heads, batch_first=True)
        self.norm = nn.LayerNorm(hidden)
        self.features_dim = hidden * (1 + self.num_tokens)

    def split(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """obs [batch, D] -> (own, neighbours, obstacles) views by the layout."""
        return (obs[:, self.own_slice], obs[:, self.neighbor_slice],
                obs[:, self.obstacle_slice])

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        own, neighbors, obstacles = self.split(obs)
        tokens = [self.obstacle_encoder(obstacles)]
        if self.neighbor_encoder is not None:
            tokens.insert(0, self.neighbor_encoder(neighbors))
        t = torch.stack(tokens, dim=1)                       # [batch, tokens, hidden]
        attended, _ = self.attention(t, t, t, need_weights=False)
        t = self.norm(t + attended)
        return torch.cat([self.own_encoder(own), t.flatten(1)], dim=1)


class MLPEncoder(nn.Module):
    """2-layer MLP over the whole flat observation ("no attention" ablation)."""

    def __init__(self, layout: dict[str, Any], hidden: int = 64,
                 activation: str = "tanh") -> None:
        super().__init__()
        size = ObservationLayout.from_dict(layout).size
        self.net = mlp([size, hidden, hidden], activation)
        self.features_dim = hidden

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs)


def make_encoder(kind: str, layout: dict[str, Any], hidden: int, heads: int,
                 activation: str) -> nn.Module:
    if kind == "attention":
        return AttentionEncoder(layout, hidden, heads, activation)
    if kind == "mlp":
        return MLPEncoder(layout, hidden, activation)
    raise ValueError(f"policy kind {kind!r} is invalid; allowed: 'attention', 'mlp'")


class Actor(nn.Module):
    """The deterministic actor of an export: [input normalisation] -> encoder -> head MLP
    -> 4 means in policy space.

    ``forward(obs[batch, D]) -> [batch, 4]`` unclipped Gaussian means of raw (env)
    observations. With ``spec["input_normalization"]`` (VecNormalize's statistics) the
    observation is first mapped to ``clip((obs - obs_mean) / sqrt(obs_var + epsilon),
    -clip, clip)``. ``log_std`` [4] is kept for completeness (the controller acts with the
    mean).
    """

    def __init__(self, spec: dict[str, Any]) -> None:
        super().__init__()
        p = spec["policy"]
        size = spec["observation_layout"]["size"]
        norm = spec.get("input_normalization")
        self.normalize = norm is not None
        self.clip = float(norm["clip"]) if norm else 0.0
        self.epsilon = float(norm["epsilon"]) if norm else 0.0
        # float64 like VecNormalize, so normalised inputs match SB3's bit for bit
        self.register_buffer("obs_mean", torch.zeros(size, dtype=torch.float64))
        self.register_buffer("obs_var", torch.ones(size, dtype=torch.float64))
        self.encoder = make_encoder(p["kind"], spec["observation_layout"], p["hidden"],
                                    p["heads"], p["activation"])
        sizes = [self.encoder.features_dim, *p["head_layers"]]
        self.head = mlp(sizes, p["activation"]) if p["head_layers"] else nn.Sequential()
        self.action = nn.Linear(sizes[-1], spec["action_dim"])
        self.log_std = nn.Parameter(torch.zeros(spec["action_dim"]))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        if self.normalize:
            x = (obs.double() - self.obs_mean) / torch.sqrt(self.obs_var + self.epsilon)
            obs = torch.clamp(x, -self.clip, self.clip).float()
        return self.action(self.head(self.encoder(obs)))
