"""Acceleration -> rotor commands: the geometric (Lee / Mellinger) attitude stage, shared.

One implementation of the inner loop used by every classical baseline (hover, Lee position
control, SBC). A desired world acceleration gives the desired thrust direction; the SO(3)
attitude error and the body rates give body torques; the inverse of the X-layout mixer
(``crazyflie.MIXER``) turns collective thrust and torques into four rotor thrusts, which
are normalised by the maximum rotor thrust. Pure array functions over any leading shape.

Frames and units: world z up; body x forward, y left, z up; rotation matrices body -> world;
body rates in rad/s; accelerations in m/s^2; thrust in N; torques in N m.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import crazyflie as cf

#: MIXER_INV @ (collective N, tau_x, tau_y, tau_z N m) = rotor thrusts [4] N, order M1..M4.
MIXER_INV = np.linalg.inv(cf.MIXER)


def _positive_triple(owner: str, name: str, value: object) -> None:
    ok = (isinstance(value, tuple) and len(value) == 3
          and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                  and np.isfinite(v) and v > 0 for v in value))
    if not ok:
        raise ValueError(f"{owner}.{name} = {value!r} is invalid; allowed: a tuple of three "
                         f"positive finite numbers")


@dataclass(frozen=True, kw_only=True)
class AttitudeGains:
    """Gains of the attitude stage (per body axis x, y, z)."""
    attitude: tuple[float, float, float] = (3.2e-3, 3.2e-3, 1.2e-3)   # N m / rad
    rate: tuple[float, float, float] = (3.8e-4, 3.8e-4, 3.0e-4)       # N m s / rad

    def __post_init__(self) -> None:
        _positive_triple(type(self).__name__, "attitude", self.attitude)
        _positive_triple(type(self).__name__, "rate", self.rate)


def wrench_to_thrusts(wrench: np.ndarray) -> np.ndarray:
    """Rotor thrusts [..., 4] (N, unclipped) for body wrench [..., 4] =
    (collective thrust N, tau_x, tau_y, tau_z N m): the inverse of ``crazyflie.MIXER``."""
    return np.asarray(wrench) @ MIXER_INV.T


def thrusts_to_commands(thrust: np.ndarray) -> np.ndarray:
    """Normalised rotor commands [..., 4] in [0, 1] for rotor thrusts [..., 4] (N)."""
    return np.clip(np.asarray(thrust) / cf.MAX_ROTOR_THRUST, 0.0, 1.0)


def attitude_error(r_des: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Lee's SO(3) error e_R = vee(R_d^T R - R^T R_d) / 2, [..., 3] (body frame)."""
    err = np.swapaxes(r_des, -1, -2) @ rotation - np.swapaxes(rotation, -1, -2) @ r_des
    return 0.5 * np.stack([err[..., 2, 1], err[..., 0, 2], err[..., 1, 0]], axis=-1)


def attitude_thrust_to_commands(accel: np.ndarray, rotation: np.ndarray,
                                omega: np.ndarray, gains: AttitudeGains) -> np.ndarray:
    """Rotor commands [..., 4] in [0, 1] that realise world acceleration ``accel`` [..., 3].

    rotation: [..., 3, 3] body->world; omega: [..., 3] body rates (rad/s). The desired
    heading is the current one, so yaw is only damped. The collective thrust is the desired
    force projected on the current body z (Lee et al. 2010).
    """
    force = cf.MASS * (np.asarray(accel) + np.array([0.0, 0.0, cf.GRAVITY]))
    z_des = force / np.maximum(np.linalg.norm(force, axis=-1, keepdims=True), 1e-12)
    heading = rotation[..., :, 0]
    y_des = np.cross(z_des, heading)
    y_des /= np.maximum(np.linalg.norm(y_des, axis=-1, keepdims=True), 1e-12)
    r_des = np.stack([np.cross(y_des, z_des), y_des, z_des], axis=-1)
    e_r = attitude_error(r_des, rotation)
    torque = -np.asarray(gains.attitude) * e_r - np.asarray(gains.rate) * omega
    collective = np.einsum("...i,...i->...", force, rotation[..., :, 2])
    wrench = np.concatenate([collective[..., None], torque], axis=-1)
    return thrusts_to_commands(wrench_to_thrusts(wrench))
