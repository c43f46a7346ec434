"""Downwash (QuadSwarm's model) against hand cases and a brute-force double loop."""
import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore
from mjswarm_env import crazyflie as cf
from mjswarm_env.aero import UNIFORMS, downwash_wrench
from mjswarm_env.config import AeroConfig, NoiseConfig, ObstacleConfig

LEVEL = np.eye(3)


def wrench_of(positions, rotations=None, uniforms=None):
    p = np.asarray(positions, dtype=float)[None]
    r = np.broadcast_to(LEVEL, p.shape[:2] + (3, 3)) if rotations is None else rotations[None]
    u = np.full(p.shape[:2] + (UNIFORMS,), 0.5) if uniforms is None else uniforms[None]
    w, affected = downwash_wrench(p, r, u, 0.7, 0.1)
    return w[0], affected[0]


def test_drone_below_is_pushed_down_with_the_fitted_strength():
    w, affected = wrench_of([[0, 0, 2.0], [0, 0, 1.7], [0.3, 0, 1.7], [0, 0, 2.5]])
    # drone 0 is 0.5 m below drone 3, drone 1 0.3 m below drone 0; drone 2 is off the axis
    np.testing.assert_array_equal(affected, [True, True, False, False])
    # uniforms 0.5 mean zero noise: a = (7 - 10 d) / 17 straight down
    np.testing.assert_allclose(w[0, :3], [0, 0, -cf.MASS * 2.0 / 17], atol=1e-12)
    np.testing.assert_allclose(w[1, :3], [0, 0, -cf.MASS * 4.0 / 17], atol=1e-12)
    assert not w[2:].any()


@pytest.mark.parametrize("below, inside", [(0.05, True), (0.69, True), (0.71, False)])
def test_cylinder_depth(below, inside):
    _, affected = wrench_of([[1, 1, 3.0], [1, 1, 3.0 - below]])
    assert affected[1] == inside


def test_cylinder_follows_the_upper_drones_tilt():
    tilt = np.array([[1, 0, 0], [0, np.cos(0.5), -np.sin(0.5)], [0, np.sin(0.5), np.cos(0.5)]])
    z = tilt[:, 2]
    rot = np.stack([tilt, LEVEL])
    w, affected = wrench_of([[0, 0, 3.0], list(np.array([0, 0, 3.0]) - 0.4 * z)], rot)
    assert affected[1]
    direction = w[1, :3] / np.linalg.norm(w[1, :3])
    np.testing.assert_allclose(direction, -z, atol=1e-12)
    _, straight_below = wrench_of([[0, 0, 3.0], [0, 0, 2.6]], rot)
    assert not straight_below[1]     # 0.4 m below in world z is 0.19 m off the tilted axis


def test_matches_a_brute_force_double_loop():
    rng = np.random.default_rng(0)
    b, n = 3, 12
    pos = rng.uniform(-0.3, 0.3, (b, n, 3)) + [0, 0, 2]
    q = rng.normal(size=(b, n, 4)) * [1, 0.1, 0.1, 1]
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    from mjswarm_env.observations import quat_to_rotmat
    rot = quat_to_rotmat(q)
    u = rng.random((b, n, UNIFORMS))
    w, affected = downwash_wrench(pos, rot, u, 0.7, 0.1)
    assert affected.any()
    for bb in range(b):
        for j in range(n):
            force, torque, hit = np.zeros(3), np.zeros(3), False
            uj = 2 * u[bb, j] - 1
            axis = uj[3:6] / np.linalg.norm(uj[3:6])
            for i in range(n):
                if i == j:
                    continue
                rel = pos[bb, j] - pos[bb, i]
                zi = rot[bb, i][:, 2]
                along = rel @ zi
                across = np.linalg.norm(rel - along * zi)
                if -0.7 < along < 0 and across < 0.1:
                    hit = True
                    d = np.linalg.norm(rel)
                    a = max((7 - 10 * d) / 17 + 0.03 * uj[6], 1e-6)
                    push = -(zi + 0.1 * uj[:3])
                    force += cf.MASS * a * push / np.linalg.norm(push)
                    alpha = max(0.3 * (d - 1) ** 2 + 0.1 * uj[6], 1e-6)
                    torque += rot[bb, j] @ (alpha * axis * np.array(cf.INERTIA))
            assert affected[bb, j] == hit
            np.testing.assert_allclose(w[bb, j, :3], force, atol=1e-12)
            np.testing.assert_allclose(w[bb, j, 3:], torque, atol=1e-15)


def stacked_core(downwash):
    cfg = SwarmConfig(num_drones=2, obstacles=ObstacleConfig(density=0.0),
                      noise=NoiseConfig(thrust=0.0, sensor=0.0), aero=AeroConfig(downwash=downwash))
    core = SwarmCore(cfg, 1)
    core.reset(seed=0)
    q = core.datas[0].qpos[core.index.drone_qpos].reshape(2, 7)
    q[:] = [[0, 0, 3.0, 1, 0, 0, 0], [0, 0, 2.7, 1, 0, 0, 0]]
    import mujoco
    mujoco.mj_forward(core.models[0], core.datas[0])
    return core, q


def test_core_applies_downwash_to_the_lower_drone_only():
    hover = np.full((1, 2, 4), cf.HOVER_COMMAND)
    (on, q_on), (off, q_off) = stacked_core(True), stacked_core(False)
    for _ in range(30):
        _, _, _, info_on = on.step(hover)
        _, _, _, info_off = off.step(hover)
    np.testing.assert_array_equal(info_on["downwash"], [[False, True]])
    assert not info_off["downwash"].any()
    assert q_on[1, 2] < q_off[1, 2] - 0.002          # pushed down
    assert q_on[0, 2] == pytest.approx(q_off[0, 2], abs=1e-9)   # the upper one is not
