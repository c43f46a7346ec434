"""Rotor dynamics as pure NumPy functions over arrays [..., 4] (rotors M1..M4).

The pipeline per physics step: command -> first-order motor lag -> multiplicative
Ornstein-Uhlenbeck noise -> rotor thrusts (N) -> body wrench through ``crazyflie.MIXER``
-> world-frame wrench written to MuJoCo's ``xfrc_applied`` (applied at the centre of mass).
"""
from __future__ import annotations

import numpy as np

from . import crazyflie as cf


def motor_lag(level: np.ndarray, command: np.ndarray, decay: float) -> np.ndarray:
    """Exact first-order lag over one step: ``decay = exp(-dt / tau)``."""
    return command + (level - command) * decay


def ou_step(state: np.ndarray, normal: np.ndarray, theta: float, sigma: float) -> np.ndarray:
    """One discrete Ornstein-Uhlenbeck step towards 0: x + theta (0 - x) + sigma n."""
    return state - theta * state + sigma * normal


def rotor_thrust(level: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """Rotor thrusts (N) from lagged levels in [0, 1] and the multiplicative noise state."""
    return cf.MAX_ROTOR_THRUST * level * np.maximum(1.0 + noise, 0.0)


def world_wrench(thrust: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """World-frame wrench [..., 6] (force N, torque N m) of rotor thrusts [..., 4].

    rotation: [..., 3, 3] body->world. The collective thrust acts along body z; roll, pitch
    and yaw torques come from the rotor arms and the reaction torques (``MIXER``).
    """
    body = thrust @ cf.MIXER.T                                  # [..., 4]: Fz, tx, ty, tz
    force = rotation[..., :, 2] * body[..., :1]
    torque = np.einsum("...ij,...j->...i", rotation, body[..., 1:])
    return np.concatenate([force, torque], axis=-1)
