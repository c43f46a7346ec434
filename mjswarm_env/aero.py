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

UNIFORMS = 7            # random numbers per drone and control step: jitter 3, omega dir 3, magnitude 1


def downwash_wrench(position: np.ndarray, rotation: np.ndarray, uniforms: np.ndarray,
                    length: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """World-frame wrench [B, N, 6] (N, N m) on every drone, and which are affected [B, N].

    position: [B, N, 3] (m); rotation: [B, N, 3, 3] body->world; uniforms: [B, N, 7] in
    [0, 1) drawn from each world's generator (the noise of the drone being pushed).
    """
    up = rotation[..., :, 2]                                              # [B, N, 3]: z_i
    rel = position[:, None, :, :] - position[:, :, None, :]                # [B, i, j, 3]: j - i
    along = np.einsum("bijk,bik->bij", rel, up)
    dist2 = np.einsum("bijk,bijk->bij", rel, rel)
    across2 = np.maximum(dist2 - along * along, 0.0)
    inside = (along < 0.0) & (along > -length) & (across2 < radius * radius)
    n = position.shape[1]
    inside[:, np.arange(n), np.arange(n)] = False
    affected = inside.any(axis=1)                                          # [B, j]
    wrench = np.zeros(position.shape[:2] + (6,))
    if not affected.any():
        return wrench, affected
    u = 2.0 * uniforms - 1.0                                               # [-1, 1)
    dist = np.sqrt(dist2)
    accel = np.maximum((7.0 - 10.0 * dist) / 17.0 + 0.03 * u[:, None, :, 6], 1e-6) * inside
    push = -(up[:, :, None, :] + 0.1 * u[:, None, :, 0:3])                 # [B, i, j, 3]
    push /= np.linalg.norm(push, axis=-1, keepdims=True)
    wrench[..., :3] = cf.MASS * np.einsum("bij,bijk->bjk", accel, push)
    spin = np.maximum(0.3 * (dist - 1.0) ** 2 + 0.1 * u[:, None, :, 6], 1e-6) * inside
    axis = u[..., 3:6] / np.maximum(np.linalg.norm(u[..., 3:6], axis=-1, keepdims=True), 1e-9)
    body_alpha = spin.sum(axis=1)[..., None] * axis                        # [B, j, 3] rad/s^2
    torque_body = body_alpha * np.asarray(cf.INERTIA)
    wrench[..., 3:] = np.einsum("bjkl,bjl->bjk", rotation, torque_body)
    return wrench, affected
