"""Write the generated header ``mjs_policy_data.h`` of one validated policy.

The header holds the dimensions (with ``_Static_assert``s), the weights as ``static const
float`` arrays written losslessly (``%.9g``: nine significant digits round-trip every
float32), the input normalisation, the action mapping, the observation layout constants,
the checkpoint name and the golden pair, split in two files: ``mjs_policy_config.h`` (the
dimensions and asserts) and ``mjs_policy_data.h`` (arrays; it defines one ``static const mjs_policy_t
mjs_policy`` and ``mjs_obs_layout``; include it from exactly one C file.
"""
from __future__ import annotations

import re

import numpy as np
import torch
from torch import nn

from mjswarm_train.networks import ACTIVATIONS as TORCH_ACTIVATIONS

from .golden import Golden
from .policy_io import ACTIVATIONS, DeployPolicy, UnsupportedPolicyError

ARRAY_PER_LINE = 6


def c_float(value: float) -> str:
    """A C float literal that parses back to exactly ``np.float32(value)``."""
    v = float(np.float32(value))
    if not np.isfinite(v):
        raise UnsupportedPolicyError(f"non-finite value {v} cannot go into the header")
    text = "%.9g" % v
    if not re.search(r"[.eE]", text):
        text += ".0"
    return text + "f"


def c_array(name: str, values, comment: str = "") -> str:
    flat = np.asarray(values, dtype=np.float32).reshape(-1)
    items = [c_float(x) for x in flat]
    lines = [", ".join(items[i:i + ARRAY_PER_LINE]) for i in range(0, len(items),
                                                                   ARRAY_PER_LINE)]
    head = f"/* {comment} */\n" if comment else ""
    body = ",\n  ".join(lines) if lines else "0.0f"
    return f"{head}static const float {name}[{max(len(items), 1)}] = {{\n  {body}\n}};\n"


class _Emitter:
    def __init__(self, activation: str) -> None:
        self.activation = activation
        self.arrays: list[str] = []
        self.widths: list[int] = []
        self.macs = 0

    def dense(self, name: str, layer: nn.Linear) -> str:
        w = layer.weight.detach().numpy()
        b = layer.bias.detach().numpy() if layer.bias is not None else np.zeros(w.shape[0])
        self.arrays.append(c_array(f"{name}_w", w, f"{name}: weight [{w.shape[0]}][{w.shape[1]}]"))
        self.arrays.append(c_array(f"{name}_b", b))
        self.widths.append(w.shape[0])
        self.macs += w.size
        return f"{{{w.shape[1]}, {w.shape[0]}, {name}_w, {name}_b}}"

    def mlp(self, name: str, seq: nn.Sequential, where: str) -> tuple[str, str]:
        """(layer table definition, mjs_mlp_t initialiser) of a Linear/activation stack."""
        act_cls = TORCH_ACTIVATIONS[self.activation]
        layers, acts = [], 0
        for i, module in enumerate(seq):
            if isinstance(module, nn.Linear):
                layers.append(self.dense(f"{name}_{len(layers)}", module))
            elif type(module) is act_cls:
                if isinstance(module, nn.GELU) and module.approximate != "none":
                    raise UnsupportedPolicyError(f"{where}.{i}: GELU(approximate="
                                                 f"{module.approximate!r}); supported: 'none'")
                if isinstance(module, nn.ELU) and module.alpha != 1.0:
                    raise UnsupportedPolicyError(f"{where}.{i}: ELU(alpha={module.alpha}); "
                                                 f"supported: alpha 1.0")
                acts += 1
            else:
                raise UnsupportedPolicyError(f"{where}.{i}: layer {type(module).__name__} is "
                                             f"not supported; supported: Linear, "
                                             f"{act_cls.__name__}")
        if acts != len(layers) or any(isinstance(seq[j], nn.Linear) ==
                                      isinstance(seq[j + 1], nn.Linear)
                                      for j in range(len(seq) - 1)):
            raise UnsupportedPolicyError(f"{where}: expected Linear, activation pairs")
        if not layers:
            return "", "{0, 0, MJS_ACTIVATION}"
        table = (f"static const mjs_dense_t {name}_layers[{len(layers)}] = {{\n  "
                 + ",\n  ".join(layers) + "\n};\n")
        return table, f"{{{len(layers)}, {name}_layers, MJS_ACTIVATION}}"


def _split(mean: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    hi = mean.astype(np.float32)
    return hi, (mean - hi.astype(np.float64)).astype(np.float32)


def header(policy: DeployPolicy, golden: Golden, max_neighbors: int,
           max_obstacles: int) -> tuple[str, str]:
    """The texts of ``mjs_policy_config.h`` (dimensions, static asserts) and
    ``mjs_policy_data.h`` (weights, layout constants, golden pair)."""
    actor, spec, lay, oc = policy.actor, policy.spec, policy.layout, policy.obs_config
    p = spec["policy"]
    em = _Emitter(p["activation"])
    enc = actor.encoder
    tables: list[str] = []
    fields: dict[str, str] = {}
    hidden = int(p["hidden"])
    if policy.kind == "attention":
        for key, attr in (("own_encoder", "own_encoder"), ("neighbor_encoder",
                                                           "neighbor_encoder"),
                          ("obstacle_encoder", "obstacle_encoder")):
            seq = getattr(enc, attr)
            if seq is None:
                fields[key] = "{0, 0, MJS_ACTIVATION}"
                continue
            table, init = em.mlp(f"mjs_{key}", seq, f"encoder.{attr}")
            tables.append(table)
            fields[key] = init
        att = enc.attention
        if att.in_proj_weight is None or att.dropout != 0.0 or att.bias_k is not None:
            raise UnsupportedPolicyError("encoder.attention: only a packed in-projection "
                                         "without bias_k/bias_v or dropout is supported")
        em.arrays.append(c_array("mjs_att_in_w", att.in_proj_weight.detach().numpy(),
                                 f"attention in_proj_weight [{3 * hidden}][{hidden}]"))
        em.arrays.append(c_array("mjs_att_in_b", att.in_proj_bias.detach().numpy()))
        em.macs += 3 * hidden * hidden * enc.num_tokens
        out_init = em.dense("mjs_att_out", att.out_proj)
        em.macs += hidden * hidden * (enc.num_tokens - 1)
        fields["attention"] = (f"{{{hidden}, {att.num_heads}, mjs_att_in_w, mjs_att_in_b, "
                               f"{out_init}}}")
        em.arrays.append(c_array("mjs_norm_w", enc.norm.weight.detach().numpy(),
                                 "LayerNorm weight, bias"))
        em.arrays.append(c_array("mjs_norm_b", enc.norm.bias.detach().numpy()))
        num_tokens, features = enc.num_tokens, hidden * (1 + enc.num_tokens)
        norm_eps = float(enc.norm.eps)
    else:
        table, init = em.mlp("mjs_flat_encoder", enc.net, "encoder.net")
        tables.append(table)
        fields["flat_encoder"] = init
        num_tokens, features, norm_eps = 1, hidden, 1e-5
    table, head_init = em.mlp("mjs_head", actor.head, "head")
    tables.append(table)
    action_init = em.dense("mjs_action", actor.action)
    max_width = max(em.widths + [features])

    norm = spec.get("input_normalization")
    if norm:
        mean = actor.obs_mean.detach().numpy().astype(np.float64)
        var = actor.obs_var.detach().numpy().astype(np.float64)
        hi, lo = _split(mean)
        em.arrays.append(c_array("mjs_obs_mean_hi", hi, "VecNormalize mean (hi + lo = "
                                                        "float64 mean), 1 / sqrt(var + eps)"))
        em.arrays.append(c_array("mjs_obs_mean_lo", lo))
        em.arrays.append(c_array("mjs_obs_inv_std", 1.0 / np.sqrt(var + float(norm["epsilon"]))))
        norm_init = (f".normalize = 1, .obs_mean_hi = mjs_obs_mean_hi, .obs_mean_lo = "
                     f"mjs_obs_mean_lo, .obs_inv_std = mjs_obs_inv_std, .obs_clip = "
                     f"{c_float(norm['clip'])}")
    else:
        norm_init = ".normalize = 0"

    sec = lay.sections
    own, nb, ob = sec["own"], sec["neighbors"], sec["obstacles"]
    policy_init = [
        f".kind = MJS_KIND_{policy.kind.upper()}",
        ".obs_dim = MJS_OBS_DIM, .action_dim = MJS_ACTION_DIM, .hidden = MJS_HIDDEN",
        ".num_tokens = MJS_NUM_TOKENS, .max_width = MJS_MAX_WIDTH",
        norm_init,
        f".own_start = {own.start}, .own_size = {own.stop - own.start}",
        f".neighbor_start = {nb.start}, .neighbor_size = {nb.stop - nb.start}",
        f".obstacle_start = {ob.start}, .obstacle_size = {ob.stop - ob.start}",
    ]
    for key in ("own_encoder", "neighbor_encoder", "obstacle_encoder", "attention",
                "flat_encoder"):
        if key in fields:
            policy_init.append(f".{key} = {fields[key]}")
    if policy.kind == "attention":
        policy_init.append(".norm_weight = mjs_norm_w, .norm_bias = mjs_norm_b")
    policy_init += [f".norm_eps = {c_float(norm_eps)}", f".head = {head_init}",
                    f".action = {action_init}"]
    name = policy.name.replace("\\", "/").replace('"', "'")
    out = [f"""/*
 * mjs_policy_config.h: GENERATED by `python -m cf_deploy` from {name!s}. Do not edit.
 *
 * Policy: {policy.kind}, hidden {hidden}, heads {p.get('heads')}, activation {p['activation']},
 * head layers {list(p.get('head_layers', []))}, {policy.parameters} parameters
 * (about {em.macs} multiply-adds per inference). Observation: {lay.size} values,
 * K = {lay.num_neighbors} neighbours, 3 x 3 SDF.
 * Action mapping: {spec['action_mapping']['formula']} -> normalizedForces M1..M4.
 */
#ifndef MJS_POLICY_CONFIG_H
#define MJS_POLICY_CONFIG_H

#include "mjs_nn.h"
#include "mjs_obs.h"
#include "mjs_policy.h"

#define MJS_CHECKPOINT_NAME "{name}"
#define MJS_OBS_DIM {lay.size}
#define MJS_ACTION_DIM 4
#define MJS_HIDDEN {hidden}
#define MJS_NUM_TOKENS {num_tokens}
#define MJS_MAX_WIDTH {max_width}
#define MJS_NUM_NEIGHBORS {lay.num_neighbors}
#define MJS_MAX_NEIGHBOR_LIST {max_neighbors}
#define MJS_MAX_OBSTACLE_LIST {max_obstacles}
#define MJS_ACTIVATION {ACTIVATIONS[p['activation']]}
#define MJS_PARAMETERS {policy.parameters}
#define MJS_POLICY_WORK MJS_POLICY_WORK_FLOATS(MJS_OBS_DIM, MJS_NUM_TOKENS, MJS_HIDDEN, MJS_MAX_WIDTH)

_Static_assert(MJS_OBS_DIM == MJS_OWN_SIZE + MJS_NEIGHBOR_SIZE * MJS_NUM_NEIGHBORS + MJS_SDF_SIZE,
               "observation size must match the layout (own + 6K + SDF)");
_Static_assert({own.start} == 0 && {nb.start} == MJS_OWN_SIZE && {ob.start} == MJS_OWN_SIZE + MJS_NEIGHBOR_SIZE * MJS_NUM_NEIGHBORS,
               "layout blocks in the env's order");
_Static_assert(MJS_NUM_TOKENS >= 1 && MJS_NUM_TOKENS <= 2 && MJS_NUM_TOKENS <= MJS_MAX_TOKENS,
               "one or two attention tokens");
_Static_assert(MJS_ACTION_DIM == 4, "one normalised force per motor");
_Static_assert(MJS_MAX_WIDTH >= MJS_HIDDEN, "scratch holds a hidden layer");
"""]
    if policy.kind == "attention":
        out.append(f'_Static_assert(MJS_HIDDEN % {enc.attention.num_heads} == 0, '
                   f'"heads divide the embedding");\n')
    out.append("\n#endif /* MJS_POLICY_CONFIG_H */\n")
    config_text = "".join(out)
    out = [f"/* mjs_policy_data.h: GENERATED by `python -m cf_deploy` from {name}. Do not "
           f"edit.\n * Weights, layout constants and the golden pair; include from one C file "
           f"only. */\n#ifndef MJS_POLICY_DATA_H\n#define MJS_POLICY_DATA_H\n\n"
           f'#include "mjs_policy_config.h"\n\n']
    out.extend(em.arrays)
    out.append("\n")
    out.extend(t for t in tables if t)
    out.append("\nstatic const mjs_policy_t mjs_policy = {\n  "
               + ",\n  ".join(policy_init) + "\n};\n\n")
    out.append(f"""static const mjs_obs_layout_t mjs_obs_layout = {{
  MJS_NUM_NEIGHBORS, {own.start}, {nb.start}, {ob.start},
  {c_float(oc.rel_pos_clip)}, {c_float(oc.rel_vel_clip)}, {c_float(oc.sdf_spacing)}, {c_float(oc.sdf_clip)}
}};

""")
    out.append(golden.c_text())
    out.append("\n#endif /* MJS_POLICY_DATA_H */\n")
    return config_text, "".join(out)


def torch_actions(actor, obs: np.ndarray) -> np.ndarray:
    """Unclipped actor means [n, 4] (float32) of observations [n, D]."""
    with torch.no_grad():
        return actor(torch.from_numpy(np.ascontiguousarray(obs, dtype=np.float32))).numpy()
