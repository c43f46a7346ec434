"""The golden observation -> action pair of a generated header.

A fixed random scene (seeded) of on-board inputs; its observation from ``mjswarm_env``
(``reference.env_observation``) and the actor's action from torch. On the drone,
``controllerOutOfTreeTest`` rebuilds the observation from the inputs with the C builder,
runs the C network and compares both with these values.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .reference import env_observation, random_scene

GOLDEN_NEIGHBORS, GOLDEN_CYLINDERS = 7, 12      # the paper's 8 drones, 20 % density
TOLERANCE = 1e-4                                 # on-board check, absolute


@dataclass
class Golden:
    scene: dict[str, np.ndarray]
    obs: np.ndarray          # [D] float32, from mjswarm_env
    action: np.ndarray       # [4] float32, torch actor mean (unclipped)
    forces: np.ndarray       # [4] float32, 0.5 * (clip(a, -1, 1) + 1)

    def c_text(self) -> str:
        from .cwriter import c_array, c_float
        s = self.scene
        nb = "".join(f"  {{{{{', '.join(c_float(v) for v in row[:3])}}}, "
                     f"{{{', '.join(c_float(v) for v in row[3:])}}}}},\n" for row in s["neighbors"])
        cy = "".join(f"  {{{c_float(r[0])}, {c_float(r[1])}, {c_float(r[2])}}},\n"
                     for r in s["cylinders"])
        vec = lambda a: ", ".join(c_float(v) for v in a)  # noqa: E731
        return (f"/* Golden pair: inputs -> observation (mjswarm_env) -> action (torch). */\n"
                f"#define MJS_GOLDEN_TOLERANCE {c_float(TOLERANCE)}\n"
                f"#define MJS_GOLDEN_NUM_NEIGHBORS {len(s['neighbors'])}\n"
                f"#define MJS_GOLDEN_NUM_CYLINDERS {len(s['cylinders'])}\n"
                f"static const mjs_own_input_t mjs_golden_own = {{\n"
                f"  {{{vec(s['position'])}}}, {{{vec(s['velocity'])}}},\n"
                f"  {{{vec(s['quat_xyzw'])}}}, {{{vec(s['gyro_dps'])}}}, {{{vec(s['goal'])}}}\n}};\n"
                f"static const mjs_neighbor_t mjs_golden_neighbors[{max(len(s['neighbors']), 1)}] = {{\n"
                f"{nb or '  {{0}}'}\n}};\n"
                f"static const mjs_cylinder_t mjs_golden_cylinders[{max(len(s['cylinders']), 1)}] = {{\n"
                f"{cy or '  {0}'}\n}};\n"
                + c_array("mjs_golden_obs", self.obs)
                + c_array("mjs_golden_action", self.action)
                + c_array("mjs_golden_forces", self.forces))


def make_golden(policy, seed: int = 0, max_neighbors: int = GOLDEN_NEIGHBORS,
                max_obstacles: int = GOLDEN_CYLINDERS) -> Golden:
    from .cwriter import torch_actions
    rng = np.random.default_rng([seed, 1820])
    scene = random_scene(rng, min(GOLDEN_NEIGHBORS, max_neighbors),
                         min(GOLDEN_CYLINDERS, max_obstacles))
    obs = env_observation(policy.obs_config, **scene)
    action = torch_actions(policy.actor, obs[None])[0]
    forces = (0.5 * (np.clip(action, -1.0, 1.0) + 1.0)).astype(np.float32)
    return Golden(scene=scene, obs=obs, action=action.astype(np.float32), forces=forces)
