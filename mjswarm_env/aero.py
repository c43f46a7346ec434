"""Aerodynamic downwash between drones (QuadSwarm's model), a pure array function.

A drone j inside the downwash cylinder of drone i (below i along i's body z axis, at most
``length`` = 0.7 m, within ``radius`` = 0.1 m of that axis) is pushed along -z_i by an
acceleration fitted to Neural-Swarm's measurements (Shi et al. 2020, Fig. 3: 10 g of force
at 0.2 m down to 4 g at 0.5 m on a 34 g vehicle): a(d) = (7 - 10 d) / 17 m/s^2 at centre
distance d, plus uniform noise of +-0.03 m/s^2, with the push direction jittered by +-0.1
per axis; and it gets a random-direction angular acceleration of 0.3 (d - 1)^2 +- 0.1
rad/s^2. Contributions of several drones above add up.
"""
from __future__ import annotations

import numpy as np

from . import crazyflie as cf
from . import observations

UNIFORMS = 7            # random numbers per drone and control step: jitter 3, omega dir 3, magnitude 1


def downwash_wrench(position: np.ndarray, rotation: np.ndarray, uniforms: np.ndarray,
                    length: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """World-frame wrench [B, N, 6] (N, N m) on every drone, and which are affected [B, N].

    position: [B, N, 3] (m); rotation: [B, N, 3, 3] body->world; uniforms: [B, N, 7] in
    [0, 1) drawn from each world's generator (the noise of the drone being pushed).
    The cylinder test is dense ([B, N, N] from one matmul); the push is evaluated only for
    the few pairs inside a cylinder.
    """
    up = rotation[..., :, 2]                                               # [B, N, 3]: z_i
    # along[b, i, j] = (p_j - p_i) . z_i, the depth of j below (negative) or above i
    along = up @ np.swapaxes(position, 1, 2) - np.einsum("bik,bik->bi", up, position)[..., None]
    dist = observations.pairwise_distance(position)                        # inf on i == j
    inside = (along < 0.0) & (along > -length) & (dist * dist - along * along < radius ** 2)
    wrench = np.zeros(position.shape[:2] + (6,))
    affected = inside.any(axis=1)                                          # [B, j]
    w, i, j = np.nonzero(inside)
    if len(w) == 0:
        return wrench, affected
    d = dist[w, i, j]
    u = 2.0 * uniforms[w, j] - 1.0                                         # [P, 7] in [-1, 1)
    accel = np.maximum((7.0 - 10.0 * d) / 17.0 + 0.03 * u[:, 6], 1e-6)
    push = -(up[w, i] + 0.1 * u[:, 0:3])
    push /= np.linalg.norm(push, axis=-1, keepdims=True)
    np.add.at(wrench[..., :3], (w, j), cf.MASS * accel[:, None] * push)
    spin = np.zeros(position.shape[:2])
    np.add.at(spin, (w, j), np.maximum(0.3 * (d - 1.0) ** 2 + 0.1 * u[:, 6], 1e-6))
    u_all = 2.0 * uniforms[..., 3:6] - 1.0
    axis = u_all / np.maximum(np.linalg.norm(u_all, axis=-1, keepdims=True), 1e-9)
    torque_body = spin[..., None] * axis * np.asarray(cf.INERTIA)          # I * alpha
    wrench[..., 3:] = np.einsum("bjkl,bjl->bjk", rotation, torque_body)
    return wrench, affected
