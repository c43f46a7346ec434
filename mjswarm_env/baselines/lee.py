"""Mellinger / Lee geometric position control from the true state, and the "straight to
goal" floor of the baseline tables.

Position loop: a_des = -k_p clamp(p - g) - k_v v (world frame), the position error clamped to
``max_position_error`` and the horizontal and vertical parts of a_des limited so the
attitude stage keeps torque authority; the attitude stage (``attitude.py``) turns a_des into
four normalised rotor commands. Vectorised over [B, N]; no per-drone loop.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..controller import WorldState
from ..validation import number
from .attitude import AttitudeGains, attitude_thrust_to_commands


@dataclass(frozen=True, kw_only=True)
class LeeGains(AttitudeGains):
    """Position-loop gains (tuned on our Crazyflie model, see README_SECTION.md) plus the
    attitude stage's. Units: k_p 1/s^2, k_v 1/s, distances m, accelerations m/s^2."""
    position: float = 4.5           # k_p
    velocity: float = 3.5           # k_v
    max_position_error: float = 4.0  # m, |p - g| clamp: cruise speed ~ k_p / k_v * this
    max_horizontal_accel: float = 6.0   # m/s^2 (tilt ~31 deg)
    max_vertical_accel: float = 6.0     # m/s^2 (up or down)

    def __post_init__(self) -> None:
        super().__post_init__()
        name = type(self).__name__
        number(name, "position", self.position, 0.0, 1e3, lo_open=True)
        number(name, "velocity", self.velocity, 0.0, 1e3, lo_open=True)
        number(name, "max_position_error", self.max_position_error, 0.0, 100.0, lo_open=True)
        number(name, "max_horizontal_accel", self.max_horizontal_accel, 0.0, 50.0, lo_open=True)
        number(name, "max_vertical_accel", self.max_vertical_accel, 0.0, 9.81, lo_open=True)


def clamp_norm(x: np.ndarray, limit: float | np.ndarray) -> np.ndarray:
    """``x`` [..., k] scaled down where its Euclidean norm exceeds ``limit``."""
    norm = np.linalg.norm(x, axis=-1, keepdims=True)
    return x * np.minimum(1.0, limit / np.maximum(norm, 1e-12))


def limit_acceleration(accel: np.ndarray, horizontal: float, vertical: float) -> np.ndarray:
    """World acceleration [..., 3] with its xy norm clamped to ``horizontal`` and z to
    +-``vertical`` (m/s^2)."""
    out = np.array(accel, dtype=np.float64, copy=True)
    out[..., :2] = clamp_norm(out[..., :2], horizontal)
    out[..., 2] = np.clip(out[..., 2], -vertical, vertical)
    return out


def lee_acceleration(position: np.ndarray, velocity: np.ndarray, goal: np.ndarray,
                     gains: LeeGains) -> np.ndarray:
    """Desired world acceleration [..., 3] (m/s^2) toward ``goal`` at rest; inputs [..., 3]
    in m and m/s (world frame)."""
    error = clamp_norm(np.asarray(position) - goal, gains.max_position_error)
    accel = -gains.position * error - gains.velocity * np.asarray(velocity)
    return limit_acceleration(accel, gains.max_horizontal_accel, gains.max_vertical_accel)


class AccelerationTracker:
    """Turns desired accelerations [B, N, 3] into rotor commands [B, N, 4] through the
    attitude stage, after the same limits as the Lee position loop."""

    def __init__(self, gains: LeeGains | None = None) -> None:
        self.gains = gains or LeeGains()

    def __call__(self, accel: np.ndarray, state: WorldState) -> np.ndarray:
        g = self.gains
        accel = limit_acceleration(accel, g.max_horizontal_accel, g.max_vertical_accel)
        return attitude_thrust_to_commands(accel, state.rotation, state.angular_velocity, g)


class LeeController:
    """A ``Controller``: every drone flies straight to its goal, no avoidance.

    Reads the true ``WorldState`` (position, velocity, rotation, body rates, goal); ignores
    the observation. This is the "straight to goal" floor of the tables.
    """

    name = "straight_to_goal"

    def __init__(self, gains: LeeGains | None = None) -> None:
        self.gains = gains or LeeGains()
        self._tracker = AccelerationTracker(self.gains)

    def reset(self, num_worlds: int = 0, num_drones: int = 0) -> None:
        """Stateless: nothing to forget."""

    def __call__(self, obs: np.ndarray, state: WorldState) -> np.ndarray:
        accel = lee_acceleration(state.position, state.velocity, state.goal, self.gains)
        return self._tracker(accel, state)


#: The "straight to goal" floor is the Lee controller aimed at the goal.
StraightToGoalController = LeeController
