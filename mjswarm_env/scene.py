"""Everything that touches ``mujoco.MjSpec``: the room, the cylinders, the goals, N drones.

The model is compiled once per configuration. Each cylinder is a mocap body, so a
per-episode layout is a write to ``data.mocap_pos`` (free, and part of MuJoCo's state)
instead of a recompile (milliseconds). Mocap bodies rather than geoms of the world body:
MuJoCo's midphase keeps one bounding-volume tree per body, built at compile time, and a
world-body geom moved through ``model.geom_pos`` afterwards silently stops colliding.
Drones are attached first so that their bodies, free joints and wrench rows are
contiguous: ``qpos.reshape(N, 7)`` etc. are views.

The asset's visual geometry (group 1: PCB, arms, motors, propellers) is taken out of the
physics model and drawn at render time from a ``DroneVisual`` template: MuJoCo computes
the pose of every geom at every step, and those 15 geoms per drone cost 36 % of a physics
step for 8 drones (26 -> 16.6 us measured here).
"""
from __future__ import annotations

import importlib.resources
from dataclasses import dataclass

import mujoco
import numpy as np

from . import arena
from .config import SwarmConfig

_GEOM = mujoco.mjtGeom
ASSET_PACKAGE = "mjswarm_env"
CRAZYFLIE_XML = "crazyflie.xml"
HIDDEN_GROUP = 3            # collision-only geometry; MuJoCo renders groups 0-2 by default
FAR_AWAY = (0.0, 0.0, -100.0)


def crazyflie_spec() -> mujoco.MjSpec:
    """The hand-written Crazyflie 2.1 MJCF, read from the installed package."""
    xml = importlib.resources.files(ASSET_PACKAGE).joinpath("assets", CRAZYFLIE_XML)
    return mujoco.MjSpec.from_string(xml.read_text())


def drone_color(i: int, n: int) -> list[float]:
    """A distinct colour per drone (golden-angle hues), shared by its marker and goal."""
    h = (i * 0.618033988749895) % 1.0
    r, g, b = (np.clip(np.abs(((h * 6 + k) % 6) - 3) - 1, 0, 1) for k in (0, 4, 2))
    return [float(r), float(g), float(b), 1.0]


VISUAL_GROUP = 1


@dataclass(frozen=True)
class DroneVisual:
    """The asset's visual geoms in the drone's body frame, for render-time drawing."""
    type: np.ndarray     # [G] mjtGeom
    size: np.ndarray     # [G, 3]
    pos: np.ndarray      # [G, 3] m, body frame
    mat: np.ndarray      # [G, 3, 3] geom -> body rotation
    rgba: np.ndarray     # [G, 4]


def drone_visual() -> DroneVisual:
    """Read the visual template from the compiled Crazyflie asset."""
    model = crazyflie_spec().compile()
    g = np.flatnonzero(model.geom_group == VISUAL_GROUP)
    mat = np.zeros((len(g), 9))
    for k, q in enumerate(model.geom_quat[g]):
        mujoco.mju_quat2Mat(mat[k], q)
    matid = model.geom_matid[g]
    rgba = np.where(matid[:, None] >= 0, model.mat_rgba[np.maximum(matid, 0)],
                    model.geom_rgba[g])
    return DroneVisual(type=model.geom_type[g].copy(), size=model.geom_size[g].copy(),
                       pos=model.geom_pos[g].copy(), mat=mat.reshape(-1, 3, 3), rgba=rgba)


@dataclass(frozen=True)
class SceneIndex:
    """Index arrays into one compiled model; cached once per model."""
    num_drones: int
    num_obstacles: int
    drone_bodies: slice          # body ids of the drones (contiguous)
    drone_qpos: slice            # qpos range, reshape to [N, 7]: pos (3), quat wxyz (4)
    drone_qvel: slice            # qvel range, reshape to [N, 6]: lin vel world, ang vel body
    obstacle_geoms: np.ndarray   # [M] geom ids of the cylinders
    obstacle_mocap: np.ndarray   # [M] mocap ids of the cylinders' bodies
    goal_mocap: np.ndarray       # [N] mocap ids of the goal markers


def _add_room(spec: mujoco.MjSpec) -> None:
    half, height = arena.ROOM_HALF, arena.ROOM_HEIGHT
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
                     rgb1=[0.32, 0.34, 0.38], rgb2=[0.26, 0.28, 0.31])
    mat = spec.add_material(name="floor", texrepeat=[5, 5])
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    world = spec.worldbody
    world.add_geom(name="floor", type=_GEOM.mjGEOM_PLANE, size=[half, half, 0.1],
                   material="floor")
    # Walls and ceiling: planes whose normals (the rotated z axis) point into the room;
    # collision only, hidden from cameras.
    c = np.sqrt(0.5)
    for name, pos, quat in (
            ("ceiling", [0, 0, height], [0, 1, 0, 0]),          # pi about x: normal -z
            ("wall_px", [half, 0, height / 2], [c, 0, -c, 0]),  # -pi/2 about y: normal -x
            ("wall_nx", [-half, 0, height / 2], [c, 0, c, 0]),  # +pi/2 about y: normal +x
            ("wall_py", [0, half, height / 2], [c, c, 0, 0]),   # +pi/2 about x: normal -y
            ("wall_ny", [0, -half, height / 2], [c, -c, 0, 0])):
        world.add_geom(name=name, type=_GEOM.mjGEOM_PLANE, size=[half, half, 0.1], pos=pos,
                       quat=quat, group=HIDDEN_GROUP, rgba=[0.5, 0.5, 0.5, 0.1])
    world.add_light(name="sun", pos=[0, 0, 12], dir=[0, 0, -1],
                    type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                    diffuse=[0.7, 0.7, 0.7], specular=[0.1, 0.1, 0.1], castshadow=False)
    world.add_camera(name="overview", pos=[0, -6.5, 17.0], xyaxes=[1, 0, 0, 0, 0.934, 0.357],
                     fovy=45)
    world.add_camera(name="top", pos=[0, 0, 16.5], xyaxes=[1, 0, 0, 0, 1, 0], fovy=40)


def build_spec(config: SwarmConfig) -> mujoco.MjSpec:
    """The whole scene as an (uncompiled) spec."""
    n, m = config.num_drones, config.obstacles.count
    spec = mujoco.MjSpec()
    spec.modelname = "mjswarm"
    spec.option.timestep = config.timing.physics_dt
    spec.option.density = 0.0
    spec.option.viscosity = 0.0
    # implicitfast: explicit Euler lets the tiny inertia of a tumbling drone diverge
    # (gyroscopic blow-up after wall contacts); implicitfast stayed stable at equal cost.
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.stat.extent = 2 * arena.ROOM_HALF
    spec.stat.center = [0, 0, 2]
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    _add_room(spec)
    drone = crazyflie_spec()
    spec.copy_during_attach = True     # attach copies, so one child spec serves N drones
    for geom in [g for g in drone.geoms if g.group == VISUAL_GROUP]:
        drone.delete(geom)          # drawn at render time (see the module docstring)
    for i in range(n):              # drones first: contiguous body / joint / dof ranges
        frame = spec.worldbody.add_frame(pos=[0, 0, 1 + 0.2 * i])
        spec.attach(drone, prefix=f"drone{i}/", frame=frame)
        marker = spec.body(f"drone{i}/cf").add_geom(
            name=f"drone{i}/marker", type=_GEOM.mjGEOM_SPHERE, size=[0.09, 0, 0],
            contype=0, conaffinity=0, group=2, density=0)
        marker.rgba = drone_color(i, n)[:3] + [0.35]
    for i in range(n):
        goal = spec.worldbody.add_body(name=f"goal{i}", mocap=True, pos=FAR_AWAY)
        goal.add_geom(name=f"goal{i}", type=_GEOM.mjGEOM_SPHERE, size=[0.07, 0, 0],
                      contype=0, conaffinity=0, group=2, rgba=drone_color(i, n)[:3] + [0.8])
    radius, half_h = config.obstacles.radius, arena.ROOM_HEIGHT / 2
    for j in range(m):
        body = spec.worldbody.add_body(name=f"obstacle{j}", mocap=True,
                                       pos=[0, 0, half_h - 100.0])
        body.add_geom(name=f"obstacle{j}", type=_GEOM.mjGEOM_CYLINDER,
                      size=[radius, half_h, 0], rgba=[0.72, 0.62, 0.48, 0.6])
    # Contacts as stiff as the time step allows (MuJoCo: timeconst >= 2 dt); the default
    # 0.02 s lets a drone at full speed sink several centimetres into a wall.
    stiff = [2 * config.timing.physics_dt, 1.0]
    for geom in spec.geoms:
        if geom.contype or geom.conaffinity:
            geom.solref = stiff
    return spec


def build_model(config: SwarmConfig) -> tuple[mujoco.MjModel, SceneIndex]:
    """Compile the scene and cache its index arrays."""
    model = build_spec(config).compile()
    n = config.num_drones
    first = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "drone0/cf")
    bodies = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"drone{i}/cf")
                       for i in range(n)])
    joints = model.body_jntadr[bodies]
    qpos0, qvel0 = model.jnt_qposadr[joints[0]], model.jnt_dofadr[joints[0]]
    if not (np.array_equal(bodies, first + np.arange(n))
            and np.array_equal(model.jnt_qposadr[joints], qpos0 + 7 * np.arange(n))
            and np.array_equal(model.jnt_dofadr[joints], qvel0 + 6 * np.arange(n))):
        raise RuntimeError("drone bodies / joints are not contiguous in the compiled model")
    goal_bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"goal{i}")
                   for i in range(n)]
    obstacles = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"obstacle{j}")
                          for j in range(config.obstacles.count)], dtype=np.int64)
    obstacle_bodies = model.geom_bodyid[obstacles]
    index = SceneIndex(
        num_drones=n, num_obstacles=len(obstacles),
        drone_bodies=slice(first, first + n),
        drone_qpos=slice(qpos0, qpos0 + 7 * n), drone_qvel=slice(qvel0, qvel0 + 6 * n),
        obstacle_geoms=obstacles, obstacle_mocap=model.body_mocapid[obstacle_bodies].copy(),
        goal_mocap=model.body_mocapid[goal_bodies].copy())
    return model, index


PARKED = (1000.0, 1000.0, -100.0)   # m, where unused cylinders wait (no contact, no SDF)


def place_obstacles(data: mujoco.MjData, index: SceneIndex, centers: np.ndarray) -> None:
    """Stand the first len(centers) pre-made cylinders on xy ``centers`` [m, 2] (metres),
    floor to ceiling, and park the others far outside the room."""
    m = len(centers)
    data.mocap_pos[index.obstacle_mocap[:m], :2] = centers
    data.mocap_pos[index.obstacle_mocap[:m], 2] = arena.ROOM_HEIGHT / 2
    data.mocap_pos[index.obstacle_mocap[m:]] = PARKED


def size_obstacles(model: mujoco.MjModel, index: SceneIndex, radius: float) -> None:
    """Give every cylinder of ``model`` the radius ``radius`` (m), bounding volumes too."""
    g, half_h = index.obstacle_geoms, arena.ROOM_HEIGHT / 2
    model.geom_size[g, 0] = radius
    model.geom_rbound[g] = np.hypot(radius, half_h)
    model.geom_aabb[g, 3:5] = radius
