"""The observation of one drone computed by ``mjswarm_env.observations`` (the env's own
pure functions, composed as ``SwarmCore._observe`` does with noise off), from the inputs
the drone has on board. It is the reference the C builder is tested against and the
source of the golden observation.

Inputs (world frame, SI units, float arrays): ``position`` [3], ``velocity`` [3],
``quat_xyzw`` [4] (the firmware's order), ``gyro_dps`` [3] (body rates in deg/s, as the
firmware's gyro), ``goal`` [3], ``neighbors`` [n, 6] (position, velocity of each other
drone), ``cylinders`` [m, 3] (axis x, axis y, radius).
"""
from __future__ import annotations

import numpy as np

from mjswarm_env import observations as ob
from mjswarm_env.config import ObservationConfig


def env_observation(config: ObservationConfig, position, velocity, quat_xyzw, gyro_dps, goal,
                    neighbors, cylinders) -> np.ndarray:
    """The env's observation [D] (float32) for these inputs (computed in float64)."""
    f64 = lambda a: np.asarray(a, dtype=np.float64)  # noqa: E731
    position, velocity, goal = f64(position), f64(velocity), f64(goal)
    quat = f64(quat_xyzw)
    neighbors = f64(neighbors).reshape(-1, 6)
    cylinders = f64(cylinders).reshape(-1, 3)
    pos = np.concatenate([position[None], neighbors[:, :3]])[None]        # [1, N, 3]
    vel = np.concatenate([velocity[None], neighbors[:, 3:]])[None]
    rot = ob.quat_to_rotmat(quat[[3, 0, 1, 2]])                          # env takes w, x, y, z
    omega = np.radians(f64(gyro_dps))
    own = ob.own_state((position - goal)[None, None], velocity[None, None], rot[None, None],
                       omega[None, None], position[None, None, 2])
    index, _, valid = ob.nearest_neighbors(ob.pairwise_distance(pos), config.num_neighbors)
    nb = ob.neighbor_block(pos, vel, index, valid, config.rel_pos_clip, config.rel_vel_clip)
    grid = ob.grid_obstacle_distance(pos[..., :2], cylinders[None, :, :2],
                                     cylinders[None, :, 2], config.sdf_spacing)
    sdf = ob.obstacle_sdf(grid, config.sdf_clip)
    return np.concatenate([own[0, 0], nb[0, 0], sdf[0, 0]]).astype(np.float32)


def random_scene(rng: np.random.Generator, num_neighbors: int, num_cylinders: int) -> dict:
    """A random on-board input set (float32 values), roughly as a flight sees them: the
    drone in the room, neighbours within a few metres (some beyond the clip), cylinders
    of radius 0.2-0.45 m on the room's cells."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    position = np.array([rng.uniform(-4.5, 4.5), rng.uniform(-4.5, 4.5), rng.uniform(0, 4)])
    near = position + rng.normal(scale=2.5, size=(num_neighbors, 3))
    scene = {
        "position": position,
        "velocity": rng.normal(scale=1.5, size=3),
        "quat_xyzw": q,
        "gyro_dps": np.degrees(rng.normal(scale=2.0, size=3)),
        "goal": np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0.5, 3)]),
        "neighbors": np.column_stack([near, rng.normal(scale=3.0, size=(num_neighbors, 3))]),
        "cylinders": np.column_stack([rng.integers(-4, 4, size=(num_cylinders, 2)) + 0.5
                                      + rng.normal(scale=0.05, size=(num_cylinders, 2)),
                                      rng.uniform(0.2, 0.45, size=num_cylinders)]),
    }
    return {k: np.asarray(v, dtype=np.float32) for k, v in scene.items()}
