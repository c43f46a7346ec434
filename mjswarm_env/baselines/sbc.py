"""SBC: safety barrier certificates (Wang, Ames & Egerstedt 2017) as a ``Controller``.

Per control step and per drone i, decentralised (from the true state of its neighbours
within the sensing range and the nearby cylinders):

    u_i = argmin ||u - u_nom||^2  s.t.  barrier rows (``barriers.py``), |u_k| <= a_max

with u_nom = -k_p clamp(p - g, e_max) - k_v v, then u_i goes through the Lee attitude stage
(``lee.AccelerationTracker``) to rotor commands. Batched: all rows of all drones are built
at once in NumPy; a drone whose box-clipped u_nom already satisfies every row needs no QP
(that clipped point is then the exact QP optimum); the rest are solved one small QP each
(the libraries have no batch API; ``stats`` counts the calls).

Fallback: if a QP is infeasible or the solver fails, the drone brakes,
u = clip(-v / brake_time, -a_max, a_max); this is counted in ``stats["fallbacks"]`` and
never raises.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..controller import WorldState
from ..validation import number
from . import barriers
from .lee import AccelerationTracker, LeeGains, clamp_norm
from .qp import make_solver


@dataclass(frozen=True, kw_only=True)
class SBCConfig:
    """SBC parameters (QuadSwarm's values by default). SI units, world frame."""
    a_max: float = 5.0                 # m/s^2, per-axis acceleration limit
    gamma: float = 0.1                 # barrier class-K gain: h' >= -gamma h^3
    safety_radius: float = 0.15        # m, per drone (Ds = 0.3 m between two drones)
    sensing_range: float = 5.0         # m, neighbours closer than this give a row
    obstacle_range: float = 5.0        # m, cylinders whose surface is closer give a row
    room_low: tuple[float, float, float] = (-5.0, -5.0, 0.0)    # m
    room_high: tuple[float, float, float] = (5.0, 5.0, 10.0)    # m
    position_gain: float = 4.5         # 1/s^2, nominal PD
    velocity_gain: float = 3.5         # 1/s
    max_position_error: float = 4.0    # m, clamp on p - g in the nominal PD
    brake_time: float = 0.1            # s, fallback u = clip(-v / brake_time)
    min_margin: float = 1e-4           # m, floor on d - Ds inside the square roots
    tolerance: float = 1e-9            # row violation that counts as "needs a QP"
    solver: str = "daqp"               # QP back-end (``qp.make_solver``)

    def __post_init__(self) -> None:
        number("SBCConfig", "a_max", self.a_max, 0.0, 9.0, lo_open=True)
        number("SBCConfig", "gamma", self.gamma, 0.0, 1e3, lo_open=True)
        number("SBCConfig", "safety_radius", self.safety_radius, 0.0, 2.0, lo_open=True)
        number("SBCConfig", "sensing_range", self.sensing_range, 0.0, 100.0, lo_open=True)
        number("SBCConfig", "obstacle_range", self.obstacle_range, 0.0, 100.0, lo_open=True)
        number("SBCConfig", "position_gain", self.position_gain, 0.0, 1e3, lo_open=True)
        number("SBCConfig", "velocity_gain", self.velocity_gain, 0.0, 1e3, lo_open=True)
        number("SBCConfig", "max_position_error", self.max_position_error, 0.0, 100.0, lo_open=True)
        number("SBCConfig", "brake_time", self.brake_time, 0.0, 10.0, lo_open=True)
        number("SBCConfig", "min_margin", self.min_margin, 0.0, 1.0, lo_open=True)
        number("SBCConfig", "tolerance", self.tolerance, 0.0, 1.0)
        for name in ("room_low", "room_high"):
            v = getattr(self, name)
            if not (isinstance(v, tuple) and len(v) == 3 and all(
                    isinstance(x, (int, float)) and not isinstance(x, bool)
                    and math.isfinite(x) for x in v)):
                raise ValueError(f"SBCConfig.{name} = {v!r} is invalid; allowed: a tuple "
                                 f"of three finite numbers (m)")
        if not all(h - lo > 2 * self.safety_radius
                   for lo, h in zip(self.room_low, self.room_high)):
            raise ValueError(f"SBCConfig.room_low = {self.room_low!r}, room_high = "
                             f"{self.room_high!r} are invalid; allowed: high - low > "
                             f"2 * safety_radius on every axis")
        if not isinstance(self.solver, str) or not self.solver:
            raise ValueError(f"SBCConfig.solver = {self.solver!r} is invalid; allowed: "
                             f"'daqp', 'quadprog' or a qpsolvers solver name")


def nominal_acceleration(position: np.ndarray, velocity: np.ndarray, goal: np.ndarray,
                         config: SBCConfig) -> np.ndarray:
    """u_nom [..., 3] = -k_p clamp(p - g, e_max) - k_v v (m/s^2, world frame)."""
    error = clamp_norm(np.asarray(position) - goal, config.max_position_error)
    return -config.position_gain * error - config.velocity_gain * np.asarray(velocity)


def barrier_rows(state: WorldState, config: SBCConfig) -> barriers.Rows:
    """All rows of all drones: G [B, N, R, 3], b [B, N, R], active [B, N, R] with
    R = N + M + 6 (neighbours incl. the inactive self row, cylinders, walls)."""
    c, p, v = config, state.position, state.velocity
    return barriers.stack_rows(
        barriers.neighbor_rows(p, v, c.a_max, c.gamma, 2 * c.safety_radius,
                               c.sensing_range, c.min_margin),
        barriers.obstacle_rows(p, v, state.obstacle_xy, state.obstacle_radius, c.a_max,
                               c.gamma, c.safety_radius, c.obstacle_range, c.min_margin),
        barriers.wall_rows(p, v, np.asarray(c.room_low), np.asarray(c.room_high), c.a_max,
                           c.gamma, c.safety_radius, c.min_margin))


def brake(velocity: np.ndarray, config: SBCConfig) -> np.ndarray:
    """The fallback acceleration [..., 3]: clip(-v / brake_time, -a_max, a_max)."""
    return np.clip(-np.asarray(velocity) / config.brake_time, -config.a_max, config.a_max)


class SBCController:
    """A ``Controller`` running SBC for every drone; reads the true ``WorldState``.

    ``stats``: control steps, drone-steps, QPs solved, fallbacks since ``reset``.
    """

    name = "sbc"

    def __init__(self, config: SBCConfig | None = None) -> None:
        self.config = config or SBCConfig()
        self._solve = make_solver(self.config.solver)
        a = self.config.a_max
        # The tracker must not clip what SBC certified: box |u_k| <= a -> |u_xy| <= a sqrt 2.
        self._tracker = AccelerationTracker(LeeGains(max_horizontal_accel=a * math.sqrt(2),
                                                     max_vertical_accel=a))
        self.stats = {"steps": 0, "drone_steps": 0, "qp": 0, "fallbacks": 0}

    def reset(self, num_worlds: int = 0, num_drones: int = 0) -> None:
        self.stats = dict.fromkeys(self.stats, 0)

    def safe_acceleration(self, state: WorldState) -> np.ndarray:
        """The SBC acceleration [B, N, 3] (m/s^2, world frame) of every drone."""
        c = self.config
        u_nom = nominal_acceleration(state.position, state.velocity, state.goal, c)
        g, b, active = barrier_rows(state, c)
        u = np.clip(u_nom, -c.a_max, c.a_max)
        violated = active & (np.einsum("...rk,...k->...r", g, u) > b + c.tolerance)
        todo = np.argwhere(violated.any(axis=-1))
        fallback = brake(state.velocity, c)
        for w, i in todo:
            rows = active[w, i]
            x = self._solve(u_nom[w, i], g[w, i][rows], b[w, i][rows], c.a_max)
            if x is None:
                u[w, i] = fallback[w, i]
                self.stats["fallbacks"] += 1
            else:
                u[w, i] = x
        self.stats["steps"] += 1
        self.stats["drone_steps"] += u.shape[0] * u.shape[1]
        self.stats["qp"] += len(todo)
        return u

    def __call__(self, obs: np.ndarray, state: WorldState) -> np.ndarray:
        return self._tracker(self.safe_acceleration(state), state)
