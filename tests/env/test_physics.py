"""Flight physics of SwarmCore: thrust, mixer signs, motor lag, contacts, noise, instability.

Contract checked (crazyflie.py, dynamics.py, FACTS.md): rotor commands in [0, 1] scale a
maximum thrust of 1.9 x weight / 4 per rotor, so HOVER_COMMAND = 1 / 1.9 hovers and a
zero command falls at g; rotor M1..M4 = front-right, back-right, back-left, front-left in
a body frame x forward, y left, z up, M1 and M3 spinning CCW; a first-order motor lag of
time constant MOTOR_TIME_CONSTANT; collisions are physical and never end an episode;
thrust noise is seeded; a diverging world is flagged and does not disturb the others.

Everything runs with noise off and an empty room unless a test says otherwise. The drone
state is read straight from MuJoCo (qpos: position, quaternion wxyz; qvel: world linear
velocity, body angular velocity).
"""
from __future__ import annotations

import numpy as np
import pytest

from mjswarm_env import SwarmCore
from mjswarm_env import crazyflie as cf
from mjswarm_env.config import NoiseConfig, TimingConfig

from .swarm_helpers import make_core, qpos, qvel

G = 9.81                      # m/s^2, the physical expectation (not read from the package)
CONTROL_DT = 0.01             # s, 100 Hz control (FACTS.md)
PHYSICS_DT = 0.005            # s, 200 Hz physics


# ---------------------------------------------------------------------------- helpers






def commands(core: SwarmCore, value) -> np.ndarray:
    """Actions [B, N, 4] with every drone of every world sent ``value`` (scalar or [4])."""
    return np.broadcast_to(np.asarray(value, dtype=float),
                           (core.num_worlds, core.num_drones, 4)).copy()


def fly(core: SwarmCore, value, steps: int, world: int = 0):
    """Step ``steps`` times with a constant command; returns positions [T, N, 3] of
    ``world`` after each step, done [T, B] and the info dicts."""
    actions = commands(core, value)
    positions, dones, infos = [], [], []
    for _ in range(steps):
        _, _, done, info = core.step(actions)
        positions.append(qpos(core, world)[:, :3].copy())
        dones.append(done)
        infos.append(info)
    return np.array(positions), np.array(dones), infos


def place(core: SwarmCore, drone: int, position, velocity=(0.0, 0.0, 0.0),
          world: int = 0) -> None:
    """Put one drone level (yaw 0) at ``position`` with linear ``velocity``, not spinning."""
    qpos(core, world)[drone] = [*position, 1.0, 0.0, 0.0, 0.0]
    qvel(core, world)[drone] = [*velocity, 0.0, 0.0, 0.0]


# ---------------------------------------------------------------------------- thrust
def test_hover_command_holds_every_drone_altitude_for_two_seconds():
    core = make_core(num_drones=4, num_worlds=2, seed=11)
    start = np.stack([qpos(core, b)[:, :3].copy() for b in range(2)])
    drift = np.zeros((2, 4, 3))
    actions = commands(core, cf.HOVER_COMMAND)
    for _ in range(200):
        core.step(actions)
        now = np.stack([qpos(core, b)[:, :3] for b in range(2)])
        drift = np.maximum(drift, np.abs(now - start))
    assert drift[..., 2].max() < 0.02, f"altitude drift {drift[..., 2].max():.4f} m"
    assert drift[..., :2].max() < 0.02, f"horizontal drift {drift[..., :2].max():.4f} m"


def test_zero_thrust_falls_at_g():
    core = make_core(num_drones=3, seed=5)
    core.arrays["motor"][:] = 0.0          # cut the motors, so no thrust is left to decay
    z0 = qpos(core)[:, 2].copy()
    positions, done, _ = fly(core, 0.0, 30)            # 0.3 s: falls ~0.44 m, spawn >= 1 m
    t = CONTROL_DT * np.arange(31)
    z = np.vstack([z0, positions[..., 2]])
    assert z.min() > 0.3, "the drone reached the floor: the fit window is too long"
    for i in range(core.num_drones):
        acceleration = 2.0 * np.polyfit(t, z[:, i], 2)[0]
        assert acceleration == pytest.approx(-G, rel=0.01), f"drone {i}"
    np.testing.assert_allclose(positions[-1, :, :2], positions[0, :, :2], atol=1e-9)
    assert not done.any()


def test_cut_throttle_decays_from_hover_through_the_motor_lag():
    """After reset the motors sit at the hover level: a zero command does not drop the
    drone at once, and after ~5 tau it falls at g."""
    core = make_core(num_drones=2, seed=6)
    np.testing.assert_allclose(core.arrays["motor"], cf.HOVER_COMMAND)
    positions, _, _ = fly(core, 0.0, 1)
    assert np.all(np.abs(qvel(core)[:, 2]) < 0.5 * G * CONTROL_DT), \
        "the thrust vanished within one control step: no motor lag"
    more, _, _ = fly(core, 0.0, 29)
    positions = np.concatenate([positions, more])
    t = CONTROL_DT * np.arange(1, 31)
    late = t >= 0.2                                    # > 5 tau: residual thrust < 0.5 %
    for i in range(core.num_drones):
        acceleration = 2.0 * np.polyfit(t[late], positions[late, i, 2], 2)[0]
        assert acceleration == pytest.approx(-G, rel=0.02), f"drone {i}"


def test_full_thrust_accelerates_upwards_at_0_9_g():
    core = make_core(num_drones=3, seed=7)
    core.arrays["motor"][:] = 1.0
    z0 = qpos(core)[:, 2].copy()
    positions, _, _ = fly(core, 1.0, 5)
    expected = (cf.THRUST_TO_WEIGHT - 1.0) * G
    assert cf.THRUST_TO_WEIGHT == pytest.approx(1.9)
    t = CONTROL_DT * np.arange(6)
    z = np.vstack([z0, positions[..., 2]])
    for i in range(core.num_drones):
        assert 2.0 * np.polyfit(t, z[:, i], 2)[0] == pytest.approx(expected, rel=0.02)
    np.testing.assert_allclose(qvel(core)[:, 2], expected * t[-1], rtol=0.02)
    np.testing.assert_allclose(qvel(core)[:, 3:], 0.0, atol=1e-9)  # symmetric: no torque


# ---------------------------------------------------------------------------- mixer
def test_mixer_matches_the_hand_derived_matrix():
    """Rows: collective thrust, tau_x = sum(y_i T_i), tau_y = -sum(x_i T_i), and the yaw
    reaction torque (-k for the CCW rotors M1, M3; +k for M2, M4)."""
    a, k = 0.0325, 0.006
    #               M1 (FR)  M2 (BR)  M3 (BL)  M4 (FL)
    rotor_xy = [[a, -a], [-a, -a], [-a, a], [a, a]]
    expected = np.array([
        [1.0, 1.0, 1.0, 1.0],
        [-a, -a, a, a],
        [-a, a, a, -a],
        [-k, k, -k, k],
    ])
    np.testing.assert_allclose(cf.ROTOR_XY, rotor_xy)
    np.testing.assert_allclose(cf.MIXER, expected)
    assert cf.ARM == pytest.approx(0.046, abs=5e-4)


# pattern: +1 rotors get more thrust, -1 rotors less (collective thrust unchanged).
RIGHT, FRONT, CCW = [1, 1, -1, -1], [1, -1, -1, 1], [1, -1, 1, -1]


@pytest.mark.parametrize("pattern, axis, sign", [
    pytest.param(RIGHT, 0, -1, id="right rotors up -> negative roll rate"),
    pytest.param(np.negative(RIGHT), 0, +1, id="left rotors up -> positive roll rate"),
    pytest.param(FRONT, 1, -1, id="front rotors up -> nose up, negative pitch rate"),
    pytest.param(np.negative(FRONT), 1, +1, id="back rotors up -> positive pitch rate"),
    pytest.param(CCW, 2, -1, id="CCW rotors up -> negative yaw rate (reaction)"),
    pytest.param(np.negative(CCW), 2, +1, id="CW rotors up -> positive yaw rate"),
])
def test_differential_thrust_turns_the_body_the_right_way(pattern, axis, sign):
    core = make_core(num_drones=3, seed=8)            # random yaws: body rates must not care
    command = cf.HOVER_COMMAND + 0.02 * np.asarray(pattern, dtype=float)
    fly(core, command, 5)
    omega = qvel(core)[:, 3:]
    assert np.all(np.sign(omega[:, axis]) == sign), omega
    others = [j for j in range(3) if j != axis]
    assert np.all(np.abs(omega[:, others]) < 1e-6 * np.abs(omega[:, [axis]]) + 1e-12), omega


# ---------------------------------------------------------------------------- motor lag
@pytest.mark.parametrize("start, target", [(0.0, 1.0), (1.0, 0.0)], ids=["rise", "fall"])
def test_motor_levels_follow_a_first_order_lag(start, target):
    core = make_core(num_drones=2, seed=9, timing=TimingConfig(substeps=1))
    core.arrays["motor"][:] = start
    levels = []
    for _ in range(40):                               # one physics step per call
        core.step(commands(core, target))
        levels.append(core.arrays["motor"].copy())
    levels = np.array(levels)                          # [T, B, N, 4]
    assert np.all(levels == levels[..., :1, :1, :1]), "rotors responded differently"
    t = PHYSICS_DT * np.arange(1, 41)
    remaining = np.abs(levels[:, 0, 0, 0] - target)    # |level - target| = e^(-t / tau)
    tau = -np.sum(t * t) / np.sum(t * np.log(remaining))
    assert tau == pytest.approx(cf.MOTOR_TIME_CONSTANT, rel=0.02)
    assert cf.MOTOR_TIME_CONSTANT == pytest.approx(0.0375)
    t63 = t[np.argmax(remaining <= np.exp(-1.0))]      # first sample past 63 % of the step
    assert abs(t63 - cf.MOTOR_TIME_CONSTANT) <= PHYSICS_DT
    assert remaining[t >= 0.15].max() < 0.02           # settled in ~0.15 s (FACTS.md)


# ---------------------------------------------------------------------------- contacts
def test_dropped_drone_rests_on_the_floor_and_takes_off_again():
    core = make_core(num_drones=3, seed=1)
    core.arrays["motor"][:] = 0.0
    positions, done, infos = fly(core, 0.0, 150)      # from <= 3 m: lands within 0.8 s
    z = positions[..., 2]
    assert z.min() > -cf.COLLISION_RADIUS, f"sank {-z.min():.3f} m into the floor"
    resting = z[-1]
    assert np.all(resting >= 0.0)
    np.testing.assert_allclose(resting, cf.COLLISION_HALF_HEIGHT, atol=1e-3)
    assert np.abs(qvel(core)).max() < 1e-3, "the drone did not come to rest"
    assert np.all(infos[-1]["terms"]["floor"] < 0.0), "no floor penalty while on the floor"
    assert not done.any(), "a floor crash ended the episode"
    positions, done, infos = fly(core, 1.0, 100)      # full thrust for 1 s
    assert np.all(positions[-1, :, 2] > 1.0), "could not take off after landing"
    assert np.all(infos[-1]["terms"]["floor"] == 0.0)
    assert not done.any()


def test_drone_pushed_into_a_cylinder_does_not_pass_through_it():
    core = make_core(num_drones=1, density=0.2, seed=0)
    axis = core.arrays["obstacle_xy"][0, 0]
    radius = core.arrays["obstacle_radius"][0, 0]
    inward = -axis / np.linalg.norm(axis)             # approach from the room's centre side
    place(core, 0, [*(axis + 0.5 * inward), 2.0], velocity=[*(-2.0 * inward), 0.0])
    closest, dones = np.inf, []
    actions = commands(core, cf.HOVER_COMMAND)
    for _ in range(100):
        _, _, done, _ = core.step(actions)
        closest = min(closest, np.linalg.norm(qpos(core)[0, :2] - axis))
        dones.append(done[0])
    assert closest >= radius, f"centre {radius - closest:.3f} m inside the cylinder"
    assert closest < radius + 2 * cf.COLLISION_RADIUS, "never reached the cylinder"
    assert not any(dones), "an obstacle crash ended the episode"


def test_drones_flown_into_each_other_bounce_without_ending_the_episode():
    core = make_core(num_drones=2, seed=0)
    place(core, 0, [0.0, 0.0, 2.0], velocity=[1.5, 0.0, 0.0])
    place(core, 1, [0.4, 0.0, 2.0], velocity=[-1.5, 0.0, 0.0])
    closest, penalties, dones = np.inf, np.zeros(2), []
    actions = commands(core, cf.HOVER_COMMAND)
    for _ in range(100):
        _, _, done, info = core.step(actions)
        p = qpos(core)[:, :3]
        closest = min(closest, np.linalg.norm(p[0] - p[1]))
        penalties += info["terms"]["drone_collision"][0]
        dones.append(done[0])
    assert cf.COLLISION_RADIUS <= closest < 2 * cf.COLLISION_RADIUS
    assert np.all(penalties < 0.0), "the collision was not penalised"
    p = qpos(core)[:, :3]
    assert np.linalg.norm(p[0] - p[1]) > 2 * cf.COLLISION_RADIUS, "they did not separate"
    assert not any(dones)


# ---------------------------------------------------------------------------- noise
def displacement(seed: int, thrust_noise: float, steps: int = 50) -> np.ndarray:
    """Positions relative to the spawn [T, N, 3] while sending the hover command."""
    core = make_core(num_drones=2, seed=seed, noise=NoiseConfig(thrust=thrust_noise,
                                                                sensor=0.0))
    spawn = qpos(core)[:, :3].copy()
    positions, _, _ = fly(core, cf.HOVER_COMMAND, steps)
    return positions - spawn


def test_thrust_noise_is_seeded():
    first, again, other = displacement(1, 1.0), displacement(1, 1.0), displacement(2, 1.0)
    np.testing.assert_array_equal(first, again)
    assert np.abs(first - other).max() > 1e-5, "different seeds gave the same noise"
    # the difference comes from the noise: without it, both seeds hover in place
    np.testing.assert_allclose(displacement(1, 0.0), displacement(2, 0.0), atol=1e-9)
    assert np.abs(first - displacement(1, 0.0)).max() > 1e-5


# ---------------------------------------------------------------------------- instability
def blow_up(core: SwarmCore, world: int) -> None:
    """A velocity beyond MuJoCo's limit (1e10) in drone 0 of ``world``."""
    qvel(core, world)[0] = 1e12


@pytest.fixture
def log_dir(tmp_path, monkeypatch):
    """MuJoCo appends its warnings to MUJOCO_LOG.TXT in the cwd: keep it out of the repo."""
    monkeypatch.chdir(tmp_path)


def test_an_unstable_world_is_flagged_alone_and_the_others_continue(log_dir):
    core = make_core(num_drones=3, num_worlds=2, density=0.2, seed=4)
    reference = make_core(num_drones=3, num_worlds=2, density=0.2, seed=4)
    actions = commands(core, cf.HOVER_COMMAND)
    core.step(actions)
    reference.step(actions)
    blow_up(core, world=1)
    obs, reward, done, info = core.step(actions)
    ref_obs, ref_reward, _, _ = reference.step(actions)
    np.testing.assert_array_equal(done, [False, True])
    np.testing.assert_array_equal(info["unstable"], [False, True])
    assert np.isfinite(obs).all() and np.isfinite(reward).all()
    np.testing.assert_array_equal(obs[0], ref_obs[0])
    np.testing.assert_array_equal(reward[0], ref_reward[0])
    obs, _, done, info = core.step(actions)
    ref_obs, _, _, _ = reference.step(actions)
    np.testing.assert_array_equal(done, [False, False])
    np.testing.assert_array_equal(obs[0], ref_obs[0])
    assert np.isfinite(obs).all()


def test_a_second_instability_before_reset_is_flagged_too(log_dir):
    core = make_core(num_drones=2, num_worlds=2, seed=4)
    actions = commands(core, cf.HOVER_COMMAND)
    flagged = []
    for _ in range(2):
        blow_up(core, world=1)
        _, _, done, info = core.step(actions)
        flagged.append(bool(info["unstable"][1] and done[1]))
        core.step(actions)
    assert flagged == [True, True]
