"""A hover controller that reads only the observation: hold altitude, damp velocity.

Geometric (Lee-style) attitude control on SO(3): a desired acceleration gives the thrust
direction, the attitude error gives body torques, and the inverse of the X-layout mixer
turns collective thrust and torques into the four normalised rotor commands. Vectorised
over any leading shape [..., D].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import crazyflie as cf
from ..layout import ObservationLayout

MIXER_INV = np.linalg.inv(cf.MIXER)


@dataclass(frozen=True, kw_only=True)
class HoverGains:
    altitude: float = 4.0          # 1/s^2, altitude error -> vertical acceleration
    velocity: float = 2.5          # 1/s, velocity -> acceleration (damping)
    max_tilt_accel: float = 4.0    # m/s^2, horizontal acceleration limit
    attitude: tuple[float, float, float] = (3.2e-3, 3.2e-3, 1.2e-3)   # N m / rad
    rate: tuple[float, float, float] = (3.8e-4, 3.8e-4, 3.0e-4)       # N m s / rad


def attitude_thrust_to_commands(accel: np.ndarray, rotation: np.ndarray,
                                omega: np.ndarray, gains: HoverGains) -> np.ndarray:
    """Rotor commands [..., 4] in [0, 1] that realise world acceleration ``accel`` [..., 3].

    rotation: [..., 3, 3] body->world; omega: [..., 3] body rates (rad/s). The desired
    heading is the current one, so yaw is only damped.
    """
    force = cf.MASS * (accel + np.array([0.0, 0.0, cf.GRAVITY]))
    z_des = force / np.linalg.norm(force, axis=-1, keepdims=True)
    heading = rotation[..., :, 0]
    y_des = np.cross(z_des, heading)
    y_des /= np.linalg.norm(y_des, axis=-1, keepdims=True)
    r_des = np.stack([np.cross(y_des, z_des), y_des, z_des], axis=-1)
    err = np.swapaxes(r_des, -1, -2) @ rotation - np.swapaxes(rotation, -1, -2) @ r_des
    e_r = 0.5 * np.stack([err[..., 2, 1], err[..., 0, 2], err[..., 1, 0]], axis=-1)
    torque = -np.asarray(gains.attitude) * e_r - np.asarray(gains.rate) * omega
    collective = np.einsum("...i,...i->...", force, rotation[..., :, 2])
    wrench = np.concatenate([collective[..., None], torque], axis=-1)
    thrust = wrench @ MIXER_INV.T
    return np.clip(thrust / cf.MAX_ROTOR_THRUST, 0.0, 1.0)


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
