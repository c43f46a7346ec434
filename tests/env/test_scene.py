"""The compiled MuJoCo scene: the Crazyflie body, the room, the cylinders, the timing.

Contract checked (scene.py, crazyflie.py, assets/crazyflie.xml, FACTS.md): the drone body
carries crazyflie.MASS and INERTIA at its frame origin and collides through one cylinder
of COLLISION_RADIUS, everything else on it being visual; the room is a 10 x 10 x 10 m box
(floor z = 0, walls x, y = +-5, ceiling z = 10) that keeps drones in; the obstacles are
floor-to-ceiling cylinders of the configured radius, moved between episodes by editing
each world's own model (no recompilation); the MJCF is package data; 200 Hz physics with
two substeps per control step.
"""
from __future__ import annotations

import importlib.resources

import mujoco
import numpy as np
import pytest

from mjswarm_env import SwarmConfig, SwarmCore, scene
from mjswarm_env import crazyflie as cf
from mjswarm_env.config import ObstacleConfig, TimingConfig

from .swarm_helpers import qpos, qvel
from .swarm_helpers import make_core as _make_core


def make_core(num_drones: int = 2, **kwargs) -> SwarmCore:
    return _make_core(num_drones, **kwargs)

ROOM_HALF, ROOM_HEIGHT = 5.0, 10.0       # m (FACTS.md)
_OBJ = mujoco.mjtObj


# ---------------------------------------------------------------------------- helpers
def geom_id(model: mujoco.MjModel, name: str) -> int:
    gid = mujoco.mj_name2id(model, _OBJ.mjOBJ_GEOM, name)
    assert gid >= 0, f"no geom {name!r}"
    return gid


def body_id(model: mujoco.MjModel, name: str) -> int:
    bid = mujoco.mj_name2id(model, _OBJ.mjOBJ_BODY, name)
    assert bid >= 0, f"no body {name!r}"
    return bid


def body_geoms(model: mujoco.MjModel, body: int) -> np.ndarray:
    start = model.body_geomadr[body]
    return np.arange(start, start + model.body_geomnum[body])








@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return scene.build_model(SwarmConfig(num_drones=3))[0]


# ---------------------------------------------------------------------------- the drone
@pytest.mark.parametrize("drone", [0, 2])
def test_drone_body_carries_the_crazyflie_mass_and_inertia(model, drone):
    body = body_id(model, f"drone{drone}/cf")
    assert model.body_mass[body] == pytest.approx(cf.MASS, rel=1e-12)
    np.testing.assert_allclose(model.body_inertia[body], cf.INERTIA, rtol=1e-12)
    # principal axes = body axes, centre of mass at the frame origin (where the wrench acts)
    np.testing.assert_allclose(model.body_iquat[body], [1, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(model.body_ipos[body], 0.0, atol=1e-12)


def test_crazyflie_constants_are_the_documented_ones():
    assert cf.MASS == pytest.approx(0.028)
    np.testing.assert_allclose(cf.INERTIA, (1.367e-5, 1.436e-5, 2.656e-5))
    assert cf.MAX_ROTOR_THRUST == pytest.approx(1.9 * 0.028 * 9.81 / 4)
    assert cf.HOVER_COMMAND == pytest.approx(1 / 1.9)


def test_the_only_colliding_drone_geom_is_a_cylinder_of_the_collision_radius(model):
    for i in range(3):
        collision = geom_id(model, f"drone{i}/collision")
        assert model.geom_type[collision] == mujoco.mjtGeom.mjGEOM_CYLINDER
        np.testing.assert_allclose(model.geom_size[collision, :2],
                                   [cf.COLLISION_RADIUS, cf.COLLISION_HALF_HEIGHT])
        np.testing.assert_allclose(model.geom_pos[collision], 0.0, atol=1e-12)
        assert model.geom_contype[collision] != 0 and model.geom_conaffinity[collision] != 0
        geoms = body_geoms(model, body_id(model, f"drone{i}/cf"))
        others = geoms[geoms != collision]
        # The physics model keeps only the (non-colliding) marker: visuals are render-time.
        assert np.all(model.geom_contype[others] == 0)
        assert np.all(model.geom_conaffinity[others] == 0)
        assert not np.any(model.geom_group[others] == scene.VISUAL_GROUP)


def test_asset_visual_geometry_is_massless_and_never_collides():
    drone = scene.crazyflie_spec().compile()
    visual = np.flatnonzero(drone.geom_group == scene.VISUAL_GROUP)
    assert len(visual) >= 4, "expected visual geometry in the asset"
    assert np.all(drone.geom_contype[visual] == 0) and np.all(drone.geom_conaffinity[visual] == 0)
    assert drone.body_mass[body_id(drone, "cf")] == pytest.approx(cf.MASS)


def test_visual_motors_sit_on_the_rotor_positions_in_motor_order():
    """The asset's motor cylinders (M1..M4 in file order) match crazyflie.ROTOR_XY."""
    vis = scene.drone_visual()
    motors = [g for g in range(len(vis.type)) if vis.type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
              and vis.size[g, 0] == pytest.approx(0.004)]
    assert len(motors) == 4
    np.testing.assert_allclose(vis.pos[motors, :2], cf.ROTOR_XY, atol=1e-9)


def test_crazyflie_asset_is_package_data_found_from_any_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    asset = importlib.resources.files("mjswarm_env").joinpath("assets", "crazyflie.xml")
    assert asset.is_file()
    drone = scene.crazyflie_spec().compile()
    body = body_id(drone, "cf")
    assert drone.body_mass[body] == pytest.approx(cf.MASS)
    core = make_core(num_drones=1)              # the whole scene builds from here too
    assert core.models[0].nbody > 1


# ---------------------------------------------------------------------------- the room
# name, a point on the plane, the normal pointing into the room
PLANES = [
    ("floor", [0, 0, 0], [0, 0, 1]),
    ("ceiling", [0, 0, ROOM_HEIGHT], [0, 0, -1]),
    ("wall_px", [ROOM_HALF, 0, ROOM_HEIGHT / 2], [-1, 0, 0]),
    ("wall_nx", [-ROOM_HALF, 0, ROOM_HEIGHT / 2], [1, 0, 0]),
    ("wall_py", [0, ROOM_HALF, ROOM_HEIGHT / 2], [0, -1, 0]),
    ("wall_ny", [0, -ROOM_HALF, ROOM_HEIGHT / 2], [0, 1, 0]),
]


@pytest.mark.parametrize("name, point, normal", PLANES, ids=[p[0] for p in PLANES])
def test_room_planes_bound_the_10_m_box_facing_inwards(model, name, point, normal):
    g = geom_id(model, name)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE
    assert model.geom_contype[g] != 0 or model.geom_conaffinity[g] != 0
    np.testing.assert_allclose(data.geom_xpos[g], point, atol=1e-12)
    np.testing.assert_allclose(data.geom_xmat[g].reshape(3, 3)[:, 2], normal, atol=1e-12)


def test_full_thrust_for_five_seconds_ends_pressed_under_the_ceiling():
    core = make_core(num_drones=4, seed=0)
    actions = np.ones((1, 4, 4))
    for _ in range(500):
        _, _, done, _ = core.step(actions)
        assert not done.any()
    p = qpos(core)[:, :3]
    assert np.all(p[:, 2] < ROOM_HEIGHT)
    np.testing.assert_allclose(p[:, 2], ROOM_HEIGHT - cf.COLLISION_HALF_HEIGHT, atol=2e-3)
    assert np.all(np.abs(p[:, :2]) < ROOM_HALF)


def test_full_thrust_impact_on_the_ceiling_stays_within_one_collision_radius():
    """At full thrust a drone meets the ceiling at ~12 m/s (the model has no drag) and
    moves 6 cm per physics step; the soft contact may let its centre pass the plane for a
    few steps, but by less than the collision radius (measured: 3 cm with solref 2 dt)."""
    core = make_core(num_drones=4, seed=0)
    highest = np.zeros(4)
    actions = np.ones((1, 4, 4))
    for _ in range(500):
        core.step(actions)
        highest = np.maximum(highest, qpos(core)[:, 2])
    assert np.all(highest < ROOM_HEIGHT + cf.COLLISION_RADIUS), f"highest z {highest.max():.3f}"
    assert np.all(highest > ROOM_HEIGHT - 2 * cf.COLLISION_RADIUS), "never reached the ceiling"


def test_walls_stop_drones_flying_at_them():
    """One drone 0.5 m from each wall flying at it at 3 m/s, hover thrust."""
    core = make_core(num_drones=4, seed=2)
    for i, direction in enumerate([(1, 0), (-1, 0), (0, 1), (0, -1)]):
        u = np.array(direction, dtype=float)
        qpos(core)[i] = [*((ROOM_HALF - 0.5) * u + 0.6 * i * u[::-1]), 2.0 + 0.3 * i,
                         1, 0, 0, 0]
        qvel(core)[i] = [*(3.0 * u), 0, 0, 0, 0]
    farthest = np.zeros(4)
    actions = np.full((1, 4, 4), cf.HOVER_COMMAND)
    for _ in range(100):
        core.step(actions)
        farthest = np.maximum(farthest, np.abs(qpos(core)[:, :2]).max(axis=1))
    assert np.all(farthest < ROOM_HALF), farthest
    assert np.all(farthest > ROOM_HALF - 2 * cf.COLLISION_RADIUS), "never reached a wall"


# ---------------------------------------------------------------------------- obstacles
@pytest.mark.parametrize("size", [0.6, 0.4])
def test_obstacles_are_floor_to_ceiling_cylinders_of_the_configured_radius(size):
    config = SwarmConfig(num_drones=1, obstacles=ObstacleConfig(density=0.2, size=size))
    model, index = scene.build_model(config)
    data = mujoco.MjData(model)
    scene.place_obstacles(data, index, np.zeros((len(index.obstacle_geoms), 2)))
    mujoco.mj_kinematics(model, data)
    assert len(index.obstacle_geoms) == int(64 * 0.2)
    for g in index.obstacle_geoms:
        assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
        assert model.geom_contype[g] != 0 or model.geom_conaffinity[g] != 0
        radius, half_height = model.geom_size[g, :2]
        assert radius == pytest.approx(size / 2)
        assert data.geom_xpos[g, 2] - half_height == pytest.approx(0.0, abs=1e-12)
        assert data.geom_xpos[g, 2] + half_height == pytest.approx(ROOM_HEIGHT, abs=1e-12)
        np.testing.assert_allclose(data.geom_xmat[g], np.eye(3).ravel())  # vertical axis


def obstacle_xy(core: SwarmCore, world: int = 0) -> np.ndarray:
    """Where the physics has the cylinders of ``world`` (after MuJoCo's kinematics)."""
    model, data = core.models[world], core.datas[world]
    mujoco.mj_kinematics(model, data)
    return data.geom_xpos[core.index.obstacle_geoms, :2].copy()


def test_obstacles_move_between_episodes_without_recompiling():
    core = make_core(num_drones=2, density=0.2, seed=1)
    model = core.models[0]
    first = obstacle_xy(core)
    np.testing.assert_array_equal(first, core.arrays["obstacle_xy"][0])
    core.reset(seed=2)
    assert core.models[0] is model
    second = obstacle_xy(core)
    np.testing.assert_array_equal(second, core.arrays["obstacle_xy"][0])
    assert not np.array_equal(np.sort(first, axis=0), np.sort(second, axis=0))


def test_each_world_owns_its_obstacle_layout():
    core = make_core(num_drones=2, num_worlds=3, density=0.2, seed=3)
    assert len({id(m) for m in core.models}) == 3
    layouts = [obstacle_xy(core, b) for b in range(3)]
    for b in range(3):
        np.testing.assert_array_equal(layouts[b], core.arrays["obstacle_xy"][b])
    assert not np.array_equal(layouts[0], layouts[1])
    core.reset(seed=4, worlds=[1])                 # only world 1 moves its cylinders
    np.testing.assert_array_equal(obstacle_xy(core, 0), layouts[0])
    np.testing.assert_array_equal(obstacle_xy(core, 2), layouts[2])
    np.testing.assert_array_equal(obstacle_xy(core, 1), core.arrays["obstacle_xy"][1])
    assert not np.array_equal(obstacle_xy(core, 1), layouts[1])


def test_restoring_a_snapshot_puts_its_cylinders_back():
    core = make_core(num_drones=2, density=0.2, seed=5)
    snap, layout = core.snapshot(0), obstacle_xy(core)
    core.reset(seed=6)
    assert not np.array_equal(obstacle_xy(core), layout)
    core.restore(snap, 0)
    np.testing.assert_array_equal(obstacle_xy(core), layout)


# ---------------------------------------------------------------------------- timing
@pytest.mark.parametrize("substeps", [2, 3])
def test_physics_runs_at_200_hz_with_the_configured_substeps(substeps):
    core = make_core(num_worlds=2, timing=TimingConfig(substeps=substeps))
    for m in core.models:
        assert m.opt.timestep == pytest.approx(0.005)
    actions = np.full((2, 2, 4), cf.HOVER_COMMAND)
    for k in range(1, 6):
        core.step(actions)
        for data in core.datas:
            assert data.time == pytest.approx(k * substeps * 0.005, abs=1e-12)


def test_default_timing_is_100_hz_control():
    timing = SwarmConfig().timing
    assert timing.physics_dt == pytest.approx(0.005)
    assert timing.substeps == 2
    assert timing.control_dt == pytest.approx(0.01)
