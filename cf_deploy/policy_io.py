"""Read an exported policy (``policy.json`` + ``policy.safetensors``, written by
``mjswarm_train.export``) and check that the on-board runtime can run it.

No pickle: the JSON is parsed, the tensors are read with ``safetensors``, and the actor is
rebuilt with the trainer's own ``networks.Actor`` (the source of truth for the network),
whose modules are then walked layer by layer. Anything the C runtime does not implement
raises ``UnsupportedPolicyError`` naming the field, the value and what is supported.
"""
from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mjswarm_env.config import ObservationConfig
from mjswarm_env.layout import OWN_FIELDS, ObservationLayout

FORMAT, VERSION = "mjswarm-policy", 1
SPEC_FILE, WEIGHTS_FILE = "policy.json", "policy.safetensors"
#: activation name -> MJS_ACT_* constant of runtime/mjs_nn.h
ACTIVATIONS = {"tanh": "MJS_ACT_TANH", "relu": "MJS_ACT_RELU", "elu": "MJS_ACT_ELU",
               "gelu": "MJS_ACT_GELU", "silu": "MJS_ACT_SILU"}
KINDS = ("attention", "mlp")
NEIGHBOR_OBS, OBSTACLE_OBS = ("k_nearest",), ("sdf",)
MAX_NEIGHBORS = 32            # K; the C neighbour selection's fixed bound
MAX_WIDTH = 256               # widest layer the generator accepts
ACTION_FORMULA = "thrust = 0.5 * (clip(a, -1, 1) + 1)"


class UnsupportedPolicyError(ValueError):
    """The export uses something the on-board runtime does not implement."""


def _fail(field: str, value: Any, allowed: str) -> None:
    raise UnsupportedPolicyError(f"{field} = {value!r} is not supported on board; "
                                 f"supported: {allowed}")


@dataclass
class DeployPolicy:
    """A validated export: its JSON ``spec``, the rebuilt torch ``actor`` (eval mode), the
    ``layout`` and the env's observation constants ``obs_config``."""
    name: str
    spec: dict[str, Any]
    actor: Any
    layout: ObservationLayout
    obs_config: ObservationConfig

    @property
    def kind(self) -> str:
        return self.spec["policy"]["kind"]

    @property
    def parameters(self) -> int:
        return int(sum(p.numel() for p in self.actor.parameters()))


def read_spec(root: Path) -> dict[str, Any]:
    spec_file, weights_file = root / SPEC_FILE, root / WEIGHTS_FILE
    for f in (spec_file, weights_file):
        if not f.is_file():
            raise ValueError(f"{str(f)!r} does not exist; an export directory holds "
                             f"{SPEC_FILE} and {WEIGHTS_FILE} (mjswarm_train.export)")
    try:
        spec = json.loads(spec_file.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"{spec_file}: not valid JSON ({err})") from None
    if not isinstance(spec, dict):
        raise ValueError(f"{spec_file}: expected a JSON object")
    if spec.get("format") != FORMAT or spec.get("version") != VERSION:
        raise ValueError(f"{spec_file}: format {spec.get('format')!r} version "
                         f"{spec.get('version')!r}; expected {FORMAT!r} version {VERSION}")
    for key in ("policy", "observation_layout", "action_dim", "action_mapping"):
        if key not in spec:
            raise ValueError(f"{spec_file}: the key {key!r} is missing")
    return spec


def check_spec(spec: dict[str, Any]) -> tuple[ObservationLayout, ObservationConfig]:
    """Validate the JSON description; returns the layout and the observation constants."""
    p = spec["policy"]
    if p.get("kind") not in KINDS:
        _fail("policy.kind", p.get("kind"), str(list(KINDS)))
    if p.get("activation") not in ACTIVATIONS:
        _fail("policy.activation", p.get("activation"), str(list(ACTIVATIONS)))
    hidden, heads = p.get("hidden"), p.get("heads")
    if not isinstance(hidden, int) or not 1 <= hidden <= MAX_WIDTH:
        _fail("policy.hidden", hidden, f"an integer in [1, {MAX_WIDTH}]")
    if p["kind"] == "attention" and (not isinstance(heads, int) or heads < 1
                                     or hidden % heads):
        _fail("policy.heads", heads, f"a positive divisor of hidden = {hidden}")
    for i, w in enumerate(p.get("head_layers", [])):
        if not isinstance(w, int) or not 1 <= w <= MAX_WIDTH:
            _fail(f"policy.head_layers[{i}]", w, f"an integer in [1, {MAX_WIDTH}]")
    if spec["action_dim"] != 4:
        _fail("action_dim", spec["action_dim"], "4 (one normalised force per motor)")
    formula = spec["action_mapping"].get("formula")
    if formula != ACTION_FORMULA:
        _fail("action_mapping.formula", formula, repr(ACTION_FORMULA))
    lay = spec["observation_layout"]
    if lay.get("neighbor_obs", "k_nearest") not in NEIGHBOR_OBS:
        _fail("observation_layout.neighbor_obs", lay.get("neighbor_obs"),
              f"{list(NEIGHBOR_OBS)} (the paper's K nearest; the in_range ablation has no "
              f"on-board builder)")
    if lay.get("obstacle_obs", "sdf") not in OBSTACLE_OBS:
        _fail("observation_layout.obstacle_obs", lay.get("obstacle_obs"),
              f"{list(OBSTACLE_OBS)} (the paper's 3 x 3 SDF; the nearest-obstacles ablation "
              f"has no on-board builder)")
    own = [tuple(f) for f in lay.get("own_fields", [list(f) for f in OWN_FIELDS])]
    if own != list(OWN_FIELDS):
        _fail("observation_layout.own_fields", own, str(list(OWN_FIELDS)))
    layout = ObservationLayout.from_dict(lay)
    if not 0 <= layout.num_neighbors <= MAX_NEIGHBORS:
        _fail("observation_layout.num_neighbors", layout.num_neighbors,
              f"0 to {MAX_NEIGHBORS}")
    if "sections" in lay:
        mine = {k: [s.start, s.stop] for k, s in layout.sections.items()}
        if {k: list(v) for k, v in lay["sections"].items()} != mine:
            raise UnsupportedPolicyError(f"observation_layout.sections {lay['sections']} "
                                         f"differ from this mjswarm_env's {mine}")
    env = spec.get("env", {})
    overrides = dict(env.get("observation", {}))
    fields = {f.name for f in dataclasses.fields(ObservationConfig)}
    unknown = sorted(set(overrides) - fields)
    if unknown:
        raise UnsupportedPolicyError(f"env.observation keys {unknown} are unknown to this "
                                     f"mjswarm_env; known: {sorted(fields)}")
    obs_config = ObservationConfig(**{"num_neighbors": layout.num_neighbors, **overrides})
    if obs_config.layout != layout:
        raise UnsupportedPolicyError(f"env.observation {overrides} implies the layout "
                                     f"{obs_config.layout}, the export says {layout}")
    norm = spec.get("input_normalization")
    if norm is not None:
        for key in ("clip", "epsilon"):
            value = norm.get(key)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                _fail(f"input_normalization.{key}", value, "a finite number >= 0")
    return layout, obs_config


def load(path: str | Path, name: str | None = None) -> DeployPolicy:
    """Load and validate the export in ``path`` (its directory or its ``policy.json``)."""
    import torch
    from safetensors.torch import load_file
    from mjswarm_train.networks import Actor

    root = Path(path)
    if root.is_file():
        root = root.parent
    spec = read_spec(root)
    layout, obs_config = check_spec(spec)
    actor = Actor(spec)
    tensors = load_file(str(root / WEIGHTS_FILE))
    expected = actor.state_dict()
    missing = sorted(set(expected) - set(tensors))
    extra = sorted(set(tensors) - set(expected))
    if missing or extra:
        raise UnsupportedPolicyError(f"{root / WEIGHTS_FILE}: tensors missing {missing}, "
                                     f"unexpected {extra} for the described network")
    for key, ref in expected.items():
        got = tensors[key]
        if tuple(got.shape) != tuple(ref.shape):
            raise UnsupportedPolicyError(f"tensor {key!r} has shape {tuple(got.shape)}; "
                                         f"the described network needs {tuple(ref.shape)}")
        if not got.is_floating_point() or not torch.isfinite(got).all():
            raise UnsupportedPolicyError(f"tensor {key!r} must hold finite floats")
    actor.load_state_dict(tensors, strict=True)
    actor.eval()
    if actor.normalize and bool((actor.obs_var < 0).any()):
        raise UnsupportedPolicyError("obs_var has negative entries")
    label = name or spec.get("name") or f"{root.name}@{spec.get('timesteps', 0)}"
    return DeployPolicy(name=str(label), spec=spec, actor=actor, layout=layout,
                        obs_config=obs_config)


def float32(values) -> np.ndarray:
    return np.asarray(values, dtype=np.float32)
