"""Classical baselines: the shared attitude stage and mixer inverse, the Lee position
controller, SBC (barrier rows, QP, fallback) and the floors, on the true SwarmCore physics.

Contract (README_SECTION.md of the baselines, FACTS.md): the mixer inverse undoes
``crazyflie.MIXER``; zero acceleration commands the hover level; the Lee controller flies a
drone 4 m to its goal and settles; SBC keeps drones apart and off cylinders where flying
straight to the goal does not, and falls back to braking instead of raising.
"""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore, WorldState
from mjswarm_env import crazyflie as cf
from mjswarm_env.baselines import (HoverController, LeeController, SBCConfig,
                                   SBCController, StraightToGoalController,
                                   attitude_thrust_to_commands)
from mjswarm_env.baselines.attitude import (MIXER_INV, AttitudeGains,
                                            wrench_to_thrusts)
from mjswarm_env.baselines.barriers import neighbor_rows
from mjswarm_env.baselines.sbc import brake
from mjswarm_env.config import NoiseConfig, ObstacleConfig

#: SBC's default QP solver comes with the ``baselines`` extra (pip install ".[baselines]").
needs_daqp = pytest.mark.skipif(importlib.util.find_spec("daqp") is None,
                                reason="daqp not installed (the baselines extra)")
G = 9.81
HOVER = 1.0 / 1.9                     # FACTS.md: thrust-to-weight 1.9


# ---------------------------------------------------------------------------- helpers
def make_core(num_drones: int, *, density: float = 0.0, noise: float = 1.0,
              seed: int = 0) -> SwarmCore:
    config = SwarmConfig(num_drones=num_drones,
                         noise=NoiseConfig(thrust=noise, sensor=noise),
                         obstacles=ObstacleConfig(density=density))
    core = SwarmCore(config, num_worlds=1)
    core.reset(seed=seed)
    return core


def place(core: SwarmCore, positions, goals) -> None:
    """Put drone i at rest, level, at positions[i] with goal goals[i] (world 0)."""
    n = core.num_drones
    data = core.datas[0]
    qpos = data.qpos[core.index.drone_qpos].reshape(n, 7)
    qvel = data.qvel[core.index.drone_qvel].reshape(n, 6)
    qpos[:, :3] = positions
    qpos[:, 3:] = [1.0, 0.0, 0.0, 0.0]
    qvel[:] = 0.0
    core.arrays["goal"][0] = goals
    core.arrays["last_pos"][0] = positions


def fly(core: SwarmCore, controller, steps: int):
    """Positions [T, N, 3] after each control step and the last info."""
    controller.reset(core.num_worlds, core.num_drones)
    obs = core.arrays["obs"].copy()
    out, info = [], {}
    for _ in range(steps):
        obs, _, _, info = core.step(controller(obs, core.world_state()))
        out.append(core.world_state().position[0].copy())
    return np.array(out), info


def min_pair_distance(traj: np.ndarray) -> float:
    d = np.linalg.norm(traj[:, :, None] - traj[:, None], axis=-1)
    n = traj.shape[1]
    return float(d[:, ~np.eye(n, dtype=bool)].min())


# ---------------------------------------------------------------------------- attitude
def test_mixer_inverse_round_trips_rotor_thrusts_and_wrenches():
    rng = np.random.default_rng(0)
    thrusts = rng.uniform(0.0, cf.MAX_ROTOR_THRUST, (5, 4))
    wrench = thrusts @ cf.MIXER.T
    np.testing.assert_allclose(wrench_to_thrusts(wrench), thrusts, atol=1e-12)
    np.testing.assert_allclose(MIXER_INV @ cf.MIXER, np.eye(4), atol=1e-9)
    # a pure collective thrust is shared equally by the four rotors
    np.testing.assert_allclose(wrench_to_thrusts([0.4, 0, 0, 0]), [0.1] * 4)


def test_zero_acceleration_level_and_still_commands_the_hover_thrust():
    cmd = attitude_thrust_to_commands(np.zeros((2, 3, 3)), np.broadcast_to(np.eye(3), (2, 3, 3, 3)),
                                      np.zeros((2, 3, 3)), AttitudeGains())
    np.testing.assert_allclose(cmd, HOVER, rtol=1e-9)
    # the four rotor thrusts add up to the weight
    np.testing.assert_allclose(cmd.sum(-1) * cf.MAX_ROTOR_THRUST, cf.MASS * G, rtol=1e-9)


def test_a_roll_rate_is_damped_by_the_rotors_that_oppose_it():
    """Positive body roll rate (about +x): the left rotors (M3, M4, y > 0) must push less
    than the right ones (M1, M2), so that tau_x = sum(y_i T_i) is negative."""
    cmd = attitude_thrust_to_commands(np.zeros(3), np.eye(3), np.array([5.0, 0, 0]),
                                      AttitudeGains())
    assert cmd[0] > HOVER > cmd[3] and cmd[1] > HOVER > cmd[2]


def test_hover_controller_still_holds_its_altitude():
    core = make_core(4)
    z0 = core.world_state().position[0, :, 2].copy()
    traj, _ = fly(core, HoverController(core.layout), 200)
    assert np.abs(traj[:, :, 2] - z0).max() < 0.05


# ---------------------------------------------------------------------------- Lee
def test_lee_controller_flies_4_m_to_a_goal_and_settles():
    core = make_core(1)                                  # paper noise on
    start = np.array([[-2.0, 0.5, 1.5]])
    goal = start + [4.0, 0.0, 0.0]
    place(core, start, goal)
    traj, _ = fly(core, LeeController(), 400)
    err = np.linalg.norm(traj - goal, axis=-1)[:, 0]
    assert traj[:, 0, 0].max() - goal[0, 0] < 0.1       # overshoot below 10 cm
    assert err[300:].max() < 0.1                        # settled within 3 s
    assert np.abs(traj[:, 0, 2] - 1.5).max() < 0.15     # altitude held on the way


def test_straight_to_goal_is_the_lee_controller():
    assert StraightToGoalController is LeeController


# ---------------------------------------------------------------------------- SBC math
def test_pair_row_is_the_barrier_derivative_condition():
    """For a double integrator, h' + gamma h^3 = (dp.du + b) / d, with b the full pair bound:
    the QP row -dp.du <= b is exactly h' >= -gamma h^3 (finite-difference check)."""
    rng = np.random.default_rng(3)
    a_max, gamma, ds = 5.0, 0.1, 0.3
    p, v, u = rng.normal(size=(3, 2, 3)) * np.array([2.0, 1.0, 3.0])[:, None, None]

    def h(p, v):
        dp, dv = p[0] - p[1], v[0] - v[1]
        d = np.linalg.norm(dp)
        return np.sqrt(4 * a_max * (d - ds)) + dp @ dv / d

    g, half_b, active = neighbor_rows(p, v, a_max, gamma, ds, 100.0, 1e-6)
    dt = 1e-6
    h_dot = (h(p + dt * v + 0.5 * dt**2 * u, v + dt * u) - h(p, v)) / dt
    dp, du = p[0] - p[1], u[0] - u[1]
    d = np.linalg.norm(dp)
    assert d > ds + 0.5 and active[0, 1] and active[1, 0] and not active[0, 0]
    np.testing.assert_allclose(g[0, 1], -dp)
    np.testing.assert_allclose(h_dot + gamma * h(p, v) ** 3, (dp @ du + 2 * half_b[0, 1]) / d,
                               rtol=1e-4)


def test_sbc_config_rejects_bad_values_by_name():
    with pytest.raises(ValueError, match="a_max"):
        SBCConfig(a_max=-1.0)
    with pytest.raises(ValueError, match="gamma"):
        SBCConfig(gamma=float("nan"))
    with pytest.raises(ValueError, match="room_low"):
        SBCConfig(room_low=(0.0, 0.0, 0.0), room_high=(0.2, 5.0, 5.0))
    with pytest.raises(ImportError, match="baselines"):
        SBCController(SBCConfig(solver="no_such_solver"))


@needs_daqp
def test_infeasible_configuration_brakes_without_exception():
    """Two drones 0.2 m apart (inside Ds = 0.3 m) closing at 6 m/s: no acceleration within
    the box satisfies the barrier, so both brake."""
    pos = np.array([[[0.0, 0.0, 2.0], [0.2, 0.0, 2.0]]])
    vel = np.array([[[3.0, 0.0, 0.0], [-3.0, 0.0, 0.0]]])
    state = WorldState(position=pos, velocity=vel,
                       rotation=np.broadcast_to(np.eye(3), (1, 2, 3, 3)).copy(),
                       angular_velocity=np.zeros((1, 2, 3)), goal=pos[:, ::-1].copy(),
                       obstacle_xy=np.zeros((1, 0, 2)), obstacle_radius=np.zeros((1, 0)),
                       control_dt=0.01)
    sbc = SBCController()
    u = sbc.safe_acceleration(state)
    np.testing.assert_allclose(u, brake(vel, sbc.config))
    assert sbc.stats["fallbacks"] == 2
    cmd = sbc(None, state)
    assert cmd.shape == (1, 2, 4) and np.isfinite(cmd).all()
    assert ((0 <= cmd) & (cmd <= 1)).all()


# ---------------------------------------------------------------------------- SBC flying
@needs_daqp
def test_sbc_keeps_two_head_on_drones_apart_where_straight_flight_collides():
    starts = np.array([[-2.0, 0.0, 2.0], [2.0, 0.0, 2.0]])
    goals = starts[::-1].copy()
    runs = {}
    for name, controller in (("sbc", SBCController()), ("straight", LeeController())):
        core = make_core(2)
        place(core, starts, goals)
        runs[name] = fly(core, controller, 500)[0]
    assert min_pair_distance(runs["straight"]) < 2 * cf.COLLISION_RADIUS   # test can fail
    assert min_pair_distance(runs["sbc"]) > 2 * cf.COLLISION_RADIUS + 0.05


@needs_daqp
def test_sbc_drone_aimed_at_a_cylinder_stops_or_goes_around():
    runs = {}
    for name, controller in (("sbc", SBCController()), ("straight", LeeController())):
        core = make_core(1, density=0.02)                # one cylinder
        axis = core.arrays["obstacle_xy"][0, 0]
        radius = core.arrays["obstacle_radius"][0, 0]
        start = np.array([[axis[0] - 1.5, axis[1], 2.0]])
        place(core, start, start + [3.0, 0.0, 0.0])
        traj = fly(core, controller, 400)[0]
        runs[name] = np.linalg.norm(traj[:, 0, :2] - axis, axis=-1).min() - radius
    assert runs["straight"] < cf.COLLISION_RADIUS                           # test can fail
    assert runs["sbc"] > cf.COLLISION_RADIUS + 0.05


@needs_daqp
def test_sbc_base_setting_episode_mostly_succeeds():
    core = SwarmCore(SwarmConfig.from_kwargs(num_drones=8), num_worlds=2)
    core.reset(seed=5)
    _, info = fly(core, SBCController(), 1500)
    m = info["metrics"]
    assert m["success"].mean() >= 0.8 and m["collided"].mean() <= 0.1
