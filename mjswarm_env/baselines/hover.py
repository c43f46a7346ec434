"""A hover controller that reads only the observation: hold altitude, damp velocity.

The acceleration goes through the shared geometric attitude stage (``attitude.py``).
Vectorised over any leading shape [..., D].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..layout import ObservationLayout
from .attitude import AttitudeGains, attitude_thrust_to_commands


@dataclass(frozen=True, kw_only=True)
class HoverGains(AttitudeGains):
    """Altitude-hold gains plus the attitude stage's (``AttitudeGains``)."""
    altitude: float = 4.0          # 1/s^2, altitude error -> vertical acceleration
    velocity: float = 2.5          # 1/s, velocity -> acceleration (damping)
    max_tilt_accel: float = 4.0    # m/s^2, horizontal acceleration limit


class HoverController:
    """Holds each drone at the altitude of its first observation since ``reset``.

    A ``Controller``: ``__call__(obs[..., D], state=None) -> actions[..., 4]`` for any batch
    shape; it reads only the observation.
    """

    def __init__(self, layout: ObservationLayout, gains: HoverGains | None = None) -> None:
        self.layout = layout
        self.gains = gains or HoverGains()
        self._z_ref: np.ndarray | None = None

    def reset(self, num_worlds: int = 0, num_drones: int = 0) -> None:
        self._z_ref = None

    def __call__(self, obs: np.ndarray, state: object = None) -> np.ndarray:
        lay, g = self.layout, self.gains
        obs = np.asarray(obs, dtype=np.float64)
        z = obs[..., lay.own_field("altitude")][..., 0]
        if self._z_ref is None or self._z_ref.shape != z.shape:
            self._z_ref = z.copy()
        vel = obs[..., lay.own_field("velocity")]
        rot = obs[..., lay.own_field("rotation")].reshape(obs.shape[:-1] + (3, 3))
        omega = obs[..., lay.own_field("angular_velocity")]
        accel = -g.velocity * vel
        accel[..., 2] += g.altitude * (self._z_ref - z)
        horizontal = np.linalg.norm(accel[..., :2], axis=-1, keepdims=True)
        accel[..., :2] *= np.minimum(1.0, g.max_tilt_accel / np.maximum(horizontal, 1e-9))
        return attitude_thrust_to_commands(accel, rot, omega, g)
