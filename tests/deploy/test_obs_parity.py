"""The C observation builder against mjswarm_env's observation (host gcc -O2)."""
from __future__ import annotations

import ctypes

import numpy as np

from cf_deploy.reference import env_observation, random_scene
from mjswarm_env.config import ObservationConfig

from .conftest import fptr, own_vector

N_SCENES = 1500


def c_build(lib, config: ObservationConfig, scene: dict) -> np.ndarray:
    k = config.num_neighbors
    obs = np.full(19 + 6 * k + 9, np.nan, np.float32)
    nb = np.ascontiguousarray(scene["neighbors"], np.float32).reshape(-1, 6)
    cyl = np.ascontiguousarray(scene["cylinders"], np.float32).reshape(-1, 3)
    own = own_vector(scene)
    f = ctypes.c_float
    lib.shim_build(ctypes.c_int(k), f(config.rel_pos_clip), f(config.rel_vel_clip),
                   f(config.sdf_spacing), f(config.sdf_clip), fptr(own),
                   fptr(nb if nb.size else np.zeros((1, 6), np.float32)), ctypes.c_int(len(nb)),
                   fptr(cyl if cyl.size else np.zeros((1, 3), np.float32)),
                   ctypes.c_int(len(cyl)), fptr(obs))
    return obs


def test_generated_layout_constants_are_the_envs(deploy_policy, runtime_lib):
    ints, floats = (ctypes.c_int * 4)(), (ctypes.c_float * 4)()
    runtime_lib.shim_layout(ints, floats)
    lay, oc = deploy_policy.layout, deploy_policy.obs_config
    assert list(ints) == [lay.num_neighbors, lay.own.start, lay.neighbors.start,
                          lay.obstacles.start]
    np.testing.assert_array_equal(np.array(floats, np.float32), np.float32(
        [oc.rel_pos_clip, oc.rel_vel_clip, oc.sdf_spacing, oc.sdf_clip]))


def test_builder_matches_env_on_random_scenes(runtime_lib):
    rng = np.random.default_rng(11)
    configs = [ObservationConfig(num_neighbors=k) for k in (2, 0, 1, 5)]
    configs.append(ObservationConfig(num_neighbors=2, rel_pos_clip=1.5, rel_vel_clip=0.5,
                                     sdf_spacing=0.25, sdf_clip=0.8))
    worst = 0.0
    for i in range(N_SCENES):
        config = configs[i % len(configs)]
        scene = random_scene(rng, int(rng.integers(0, 11)), int(rng.integers(0, 17)))
        ref = env_observation(config, **scene)
        got = c_build(runtime_lib, config, scene)
        err = float(np.abs(got - ref).max())
        assert err <= 1e-5, (i, config, np.abs(got - ref).argmax(), got, ref)
        worst = max(worst, err)
    print(f"C builder vs mjswarm_env, {N_SCENES} random scenes: max abs error {worst:.3g}")


def test_builder_ranks_ties_and_pads_like_env(runtime_lib):
    config = ObservationConfig(num_neighbors=3)
    scene = random_scene(np.random.default_rng(0), 0, 0)
    p = scene["position"]
    # two neighbours at the same distance (+x and -x): the env keeps list order
    nb = np.array([[*(p + [1, 0, 0]), 1, 1, 1], [*(p - [1, 0, 0]), 2, 2, 2],
                   [*(p + [0, 0, 20]), 0, 0, 9]], np.float32)
    for order in ([0, 1, 2], [1, 0, 2], [2]):
        s = {**scene, "neighbors": nb[order]}
        np.testing.assert_allclose(c_build(runtime_lib, config, s),
                                   env_observation(config, **s), atol=1e-6)


def _rot_to_quat_xyzw(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix [3, 3] (Shepperd's method)."""
    tr = np.trace(r)
    cands = np.array([tr, r[0, 0], r[1, 1], r[2, 2]])
    k = int(cands.argmax())
    if k == 0:
        w = 0.5 * np.sqrt(1 + tr)
        x, y, z = (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)
    elif k == 1:
        x = 0.5 * np.sqrt(1 + 2 * r[0, 0] - tr)
        w, y, z = (r[2, 1] - r[1, 2]) / (4 * x), (r[0, 1] + r[1, 0]) / (4 * x), (r[0, 2] + r[2, 0]) / (4 * x)
    elif k == 2:
        y = 0.5 * np.sqrt(1 + 2 * r[1, 1] - tr)
        w, x, z = (r[0, 2] - r[2, 0]) / (4 * y), (r[0, 1] + r[1, 0]) / (4 * y), (r[1, 2] + r[2, 1]) / (4 * y)
    else:
        z = 0.5 * np.sqrt(1 + 2 * r[2, 2] - tr)
        w, x, y = (r[1, 0] - r[0, 1]) / (4 * z), (r[0, 2] + r[2, 0]) / (4 * z), (r[1, 2] + r[2, 1]) / (4 * z)
    return np.array([x, y, z, w])


def test_builder_matches_swarm_core(runtime_lib):
    """World states from SwarmCore resets and steps (noise off): the C builder fed with
    what a drone would have (its quaternion, gyro in deg/s, the others' states, the
    cylinder list) reproduces the core's observation."""
    from mjswarm_env import SwarmConfig, SwarmCore
    config = SwarmConfig.from_kwargs(num_drones=6, num_neighbors=2, obstacle_density=0.3,
                                     thrust_noise=0.0, sensor_noise=0.0)
    core = SwarmCore(config, 4)
    rng = np.random.default_rng(4)
    obs, checked, worst = core.reset(seed=21), 0, 0.0
    for step in range(12):
        st = core.world_state()
        for b in range(core.num_worlds):
            for i in range(core.num_drones):
                others = [j for j in range(core.num_drones) if j != i]
                scene = {
                    "position": st.position[b, i], "velocity": st.velocity[b, i],
                    "quat_xyzw": _rot_to_quat_xyzw(st.rotation[b, i]),
                    "gyro_dps": np.degrees(st.angular_velocity[b, i]), "goal": st.goal[b, i],
                    "neighbors": np.column_stack([st.position[b, others],
                                                  st.velocity[b, others]]),
                    "cylinders": np.column_stack([st.obstacle_xy[b], st.obstacle_radius[b]]),
                }
                scene = {k: np.asarray(v, np.float32) for k, v in scene.items()}
                got = c_build(runtime_lib, config.observation, scene)
                err = float(np.abs(got - obs[b, i]).max())
                assert err <= 1e-5, (step, b, i, np.abs(got - obs[b, i]).argmax())
                worst, checked = max(worst, err), checked + 1
        obs, *_ = core.step(rng.uniform(0.3, 0.8, (core.num_worlds, core.num_drones, 4)))
    print(f"C builder vs SwarmCore: {checked} drone states, max abs error {worst:.3g}")
    assert checked >= 250
