"""The batched simulator: B independent worlds x N drones, arrays in and arrays out.

``SwarmCore.step(actions[B, N, 4]) -> (obs[B, N, D] float32, reward[B, N], done[B], info)``.
MuJoCo I/O lives in ``physics.BatchedPhysics`` (one MjModel copy and MjData per world;
the obstacle layout is in ``mocap_pos``); the math lives in pure modules. Each world has
its own ``numpy.random.Generator``: world ``b`` reset with seed ``s`` draws from
``SeedSequence(s, spawn_key=(b,))``, so its numbers do not depend on B. The only Python
loops on the step path run over worlds (MuJoCo calls), never over drones.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from . import aero, arena, dynamics, metrics, observations, rewards, scenarios
from . import crazyflie as cf
from .config import SwarmConfig
from .controller import WorldState
from .physics import BatchedPhysics
from .scene import PARKED, build_model

SENSOR_SIGMA = np.array([cf.SENSOR_NOISE_POS] * 3 + [cf.SENSOR_NOISE_VEL] * 3
                        + [cf.SENSOR_NOISE_GYRO] * 3)


@dataclass(frozen=True)
class WorldSnapshot:
    """Everything that defines one world; ``SwarmCore.restore`` makes it current again."""
    physics: np.ndarray               # mj_getState(mjSTATE_INTEGRATION): incl. obstacles
    arrays: dict[str, np.ndarray]     # motor, noise, goals, obstacles, clock, memories, metrics
    rng_state: dict[str, Any]
    scenario: str


class SwarmCore:
    """B worlds of the configured swarm; see the module docstring for the interface."""

    def __init__(self, config: SwarmConfig | None = None, num_worlds: int = 1) -> None:
        self.config = config if config is not None else SwarmConfig()
        if isinstance(num_worlds, bool) or not isinstance(num_worlds, int) or num_worlds < 1:
            raise ValueError(f"num_worlds = {num_worlds!r} is invalid; allowed: an integer >= 1")
        self.num_worlds = num_worlds
        self.layout = self.config.observation.layout
        model, self.index = build_model(self.config)
        self.physics = BatchedPhysics(model, self.index, num_worlds)
        self.models, self.datas = self.physics.models, self.physics.datas
        n, m = self.index.num_drones, self.index.num_obstacles
        self._rngs = [np.random.default_rng(np.random.SeedSequence(None, spawn_key=(b,)))
                      for b in range(num_worlds)]
        self._scenario = [""] * num_worlds
        self._normal_buffer = np.empty((num_worlds, n, 0))
        timing = self.config.timing
        self._decay = math.exp(-timing.physics_dt / cf.MOTOR_TIME_CONSTANT)
        self._grace_steps = round(self.config.metrics.collision_grace / timing.control_dt)
        self._final_start = timing.episode_steps - max(
            1, round(self.config.metrics.final_window / timing.control_dt))
        self.collision_scale = self.config.reward.collision_scale
        b = num_worlds
        self.arrays: dict[str, np.ndarray] = {
            "motor": np.zeros((b, n, 4)), "noise": np.zeros((b, n, 4)),
            "goal": np.zeros((b, n, 3)), "goal_radius": np.zeros(b),
            "obstacle_xy": np.zeros((b, m, 2)),
            "obstacle_cells": np.zeros((b, m), dtype=np.int64),    # -1: parked
            "obstacle_count": np.zeros(b, dtype=np.int64),
            "scenario_state": np.zeros((b, scenarios.STATE_SIZE)),
            "obstacle_radius": np.full((b, m), self.config.obstacles.radius),
            "step": np.zeros(b, dtype=np.int64), "last_pos": np.zeros((b, n, 3)),
            "drone_contact": np.zeros((b, n, n), dtype=bool),
            "obstacle_contact": np.zeros((b, n, m), dtype=bool),
            "obs": np.zeros((b, n, self.layout.size), dtype=np.float32),
            **metrics.metric_arrays(b, n, self.config.metrics.goal_window),
        }

    # ------------------------------------------------------------------ properties
    @property
    def num_drones(self) -> int:
        return self.index.num_drones

    @property
    def obs_size(self) -> int:
        return self.layout.size

    @property
    def collision_scale(self) -> float:
        """Runtime scale of the collision penalties (the trainer's curriculum sets it)."""
        return self._collision_scale

    @collision_scale.setter
    def collision_scale(self, value: float) -> None:
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not 0.0 <= value <= 1e3:
            raise ValueError(f"collision_scale = {value!r} is invalid; allowed: a number "
                             f"in [0, 1000]")
        self._collision_scale = float(value)
        rc = self.config.reward
        self._factors = rewards.term_factors(rc.weights, rc.shaping_scale, self._collision_scale)

    def world_state(self) -> WorldState:
        """The true state of every world now (copies), for classical controllers."""
        pos, vel, omega, rot = self.physics.state()
        a = self.arrays
        return WorldState(
            position=pos, velocity=vel, rotation=rot, angular_velocity=omega,
            goal=a["goal"].copy(),
            obstacle_xy=a["obstacle_xy"].copy(), obstacle_radius=a["obstacle_radius"].copy(),
            control_dt=self.config.timing.control_dt)

    def scenario(self, world: int) -> str:
        """The training scenario drawn for ``world``'s current episode."""
        return self._scenario[world]

    # ------------------------------------------------------------------ reset
    def reset(self, seed: int | None = None,
              worlds: Iterable[int] | None = None) -> np.ndarray:
        """Start new episodes in ``worlds`` (all by default); returns obs [B, N, D].

        With ``seed``, world b's generator restarts from ``SeedSequence(seed, (b,))``;
        without, each world continues its own stream.
        """
        selected = range(self.num_worlds) if worlds is None else sorted(set(worlds))
        wrong = [b for b in selected if not 0 <= b < self.num_worlds]
        if wrong:
            raise ValueError(f"worlds {wrong} do not exist; allowed: 0..{self.num_worlds - 1}")
        normals = np.zeros((self.num_worlds, self.num_drones, 9))
        for b in selected:
            if seed is not None:
                self._rngs[b] = np.random.default_rng(
                    np.random.SeedSequence(seed, spawn_key=(b,)))
            self._reset_world(b)
            normals[b] = self._rngs[b].standard_normal((self.num_drones, 9))
        obs, _ = self._observe(normals)
        kept = np.ones(self.num_worlds, dtype=bool)
        kept[list(selected)] = False
        obs[kept] = self.arrays["obs"][kept]
        self.arrays["obs"] = obs
        return obs.copy()

    def _reset_world(self, b: int) -> None:
        cfg, rng, a, n = self.config, self._rngs[b], self.arrays, self.num_drones
        name = scenarios.draw(cfg.scenario.name, rng)
        count, obstacle_radius = cfg.obstacles.draw(rng)
        occupied = arena.sample_obstacle_cells(rng, count)
        centers = arena.CELL_CENTERS[occupied]
        spawn = arena.sample_points(rng, arena.free_cells(occupied), n, cfg.scenario.spawn_z,
                                    cfg.scenario.spawn_jitter)
        a["obstacle_count"][b] = count
        a["obstacle_cells"][b] = -1
        a["obstacle_cells"][b, :count] = occupied
        a["obstacle_xy"][b] = PARKED[:2]
        a["obstacle_xy"][b, :count] = centers
        a["obstacle_radius"][b] = obstacle_radius
        a["step"][b] = 0
        goals, radius = scenarios.SCENARIOS[name].start(self._world_view(b))
        yaw = rng.uniform(-np.pi, np.pi, n)
        quat = np.column_stack([np.cos(yaw / 2), np.zeros((n, 2)), np.sin(yaw / 2)])
        self.physics.reset_world(b, spawn, quat, goals, centers, obstacle_radius)
        self._scenario[b] = name
        for key, value in metrics.metric_arrays(1, n, cfg.metrics.goal_window).items():
            a[key][b] = value[0]
        # Motors start at the hover level so an episode does not begin in free fall.
        a["motor"][b] = cf.HOVER_COMMAND
        a["noise"][b] = 0.0
        a["goal"][b], a["goal_radius"][b] = goals, radius
        a["last_pos"][b] = spawn
        a["drone_contact"][b] = False
        a["obstacle_contact"][b] = False

    # ------------------------------------------------------------------ step
    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Advance every world one control step (``substeps`` physics steps).

        actions: [B, N, 4] normalised rotor commands; values outside [0, 1] are clipped,
        NaN/inf or a wrong shape raise ``ValueError``. Returns obs [B, N, D] (float32),
        reward [B, N], done [B] (episode truncated: time limit or instability) and info
        with ``terms`` (weighted reward terms [B, N]; their sum is the reward),
        ``unstable`` [B], ``time_limit`` [B], ``downwash`` [B, N] (pushed by a drone above
        this step), ``new_drone_collisions`` / ``new_obstacle_collisions`` [B, N] (pairs
        that started touching this step, whatever the collision scale) and, where ``done``,
        ``metrics`` [B, N].
        """
        command = self._check_actions(actions)
        substeps = self.config.timing.substeps
        normals = self._normals(4 * substeps + 9)
        thrust_sigma = cf.THRUST_NOISE_SIGMA * self.config.noise.thrust
        a = self.arrays
        disturbance = self._downwash()
        for k in range(substeps):
            a["motor"] = dynamics.motor_lag(a["motor"], command, self._decay)
            a["noise"] = dynamics.ou_step(a["noise"], normals[..., 4 * k:4 * k + 4],
                                          cf.THRUST_NOISE_THETA, thrust_sigma)
            thrust = dynamics.rotor_thrust(a["motor"], a["noise"])
            wrench = dynamics.world_wrench(thrust, self.physics.rotations())
            self.physics.step(wrench if disturbance is None else wrench + disturbance)
        a["step"] += 1
        self._advance_goals()
        unstable = self.physics.unstable()
        obs, geometry = self._observe(normals[..., 4 * substeps:])
        a["obs"] = obs
        reward, terms = self._reward(command, geometry)
        time_limit = a["step"] >= self.config.timing.episode_steps
        done = time_limit | unstable
        info: dict[str, Any] = {"terms": terms, "unstable": unstable, "time_limit": time_limit,
                                "downwash": self._in_downwash, **self._new_collisions}
        if done.any():
            info["metrics"] = metrics.summary(a, geometry["goal_distance"])
        return obs.copy(), reward, done, info

    def _world_view(self, b: int) -> scenarios.WorldView:
        a = self.arrays
        return scenarios.WorldView(
            rng=self._rngs[b], occupied=a["obstacle_cells"][b, :a["obstacle_count"][b]],
            obstacle_radius=float(a["obstacle_radius"][b, 0]) if len(a["obstacle_radius"][b])
            else self.config.obstacles.radius, num_drones=self.num_drones,
            config=self.config.scenario, control_dt=self.config.timing.control_dt,
            step=int(a["step"][b]), state=a["scenario_state"][b])

    def _advance_goals(self) -> None:
        """Move the goals of worlds whose scenario has moving goals (test scenarios)."""
        for b, name in enumerate(self._scenario):
            scenario = scenarios.SCENARIOS[name]
            if scenario.dynamic:
                goals = scenario.advance(self._world_view(b), self.arrays["goal"][b])
                if goals is not None:
                    self.arrays["goal"][b] = goals
                    self.physics.set_goals(b, goals)

    def _downwash(self) -> np.ndarray | None:
        """Downwash wrench [B, N, 6] for this control step (held over its substeps), or
        None when switched off. Its noise comes from each world's generator."""
        cfg = self.config.aero
        if not cfg.downwash or self.num_drones < 2:
            self._in_downwash = np.zeros((self.num_worlds, self.num_drones), dtype=bool)
            return None
        pos, _, _, rot = self.physics.state()
        uniforms = np.stack([rng.random((self.num_drones, aero.UNIFORMS)) for rng in self._rngs])
        wrench, affected = aero.downwash_wrench(pos, rot, uniforms, cfg.downwash_length,
                                                cfg.downwash_radius)
        self._in_downwash = affected
        return wrench

    def _check_actions(self, actions: Any) -> np.ndarray:
        shape = (self.num_worlds, self.num_drones, 4)
        arr = np.asarray(actions, dtype=np.float64)
        if arr.shape != shape:
            raise ValueError(f"actions have shape {arr.shape}; expected {shape} "
                             f"(worlds, drones, rotors)")
        if not np.isfinite(arr).all():
            raise ValueError("actions contain NaN or inf; expected finite rotor commands "
                             "in [0, 1]")
        return np.clip(arr, 0.0, 1.0)

    def _normals(self, width: int) -> np.ndarray:
        """One draw per world: [B, N, width] standard normals (a reused buffer)."""
        if self._normal_buffer.shape[-1] != width:
            self._normal_buffer = np.empty((self.num_worlds, self.num_drones, width))
        for rng, out in zip(self._rngs, self._normal_buffer):
            rng.standard_normal(out=out)
        return self._normal_buffer

    # ------------------------------------------------------------------ observation
    def _observe(self, sensor_normals: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        """Observations [B, N, D] (float32) of the current state, and the true-state
        geometry the reward reuses (so no distance is computed twice)."""
        cfg, a = self.config.observation, self.arrays
        pos, vel, omega, rot = self.physics.state()
        noise = sensor_normals * (SENSOR_SIGMA * self.config.noise.sensor)
        noisy_pos = pos + noise[..., 0:3]
        own = observations.own_state(noisy_pos - a["goal"], vel + noise[..., 3:6], rot,
                                     omega + noise[..., 6:9], noisy_pos[..., 2])
        pair = observations.pairwise_distance(pos)
        index, near, valid = observations.nearest_neighbors(pair, cfg.num_neighbors)
        if cfg.neighbor_obs == "in_range":
            valid = valid & (near <= cfg.neighbor_range)
        blocks = [own, observations.neighbor_block(pos, vel, index, valid, cfg.rel_pos_clip,
                                                   cfg.rel_vel_clip)]
        if cfg.neighbor_obs == "in_range":
            blocks.append(valid)
        xy, centers, radius = pos[..., :2], a["obstacle_xy"], a["obstacle_radius"]
        if cfg.obstacle_obs == "sdf":
            grid = observations.grid_obstacle_distance(xy, centers, radius, cfg.sdf_spacing)
            centre = grid[..., observations.SDF_CENTER, :]
            blocks.append(observations.obstacle_sdf(grid, cfg.sdf_clip))
        else:
            centre = observations.surface_distance(xy[:, :, None], centers, radius)[..., 0, :]
            present = np.arange(centers.shape[1]) < a["obstacle_count"][:, None]
            blocks.append(observations.nearest_obstacles(xy, centers, radius, centre,
                                                         cfg.num_obstacles, present))
        obs = np.concatenate(blocks, axis=-1).astype(np.float32)
        rel_goal = pos - a["goal"]
        geometry = {"position": pos, "rel_goal": rel_goal, "omega": omega, "rotation": rot,
                    "pair_distance": pair, "neighbor_distance": near, "neighbor_valid": valid,
                    "obstacle_distance": centre,
                    "goal_distance": np.sqrt(np.einsum("...i,...i", rel_goal, rel_goal))}
        return obs, geometry

    # ------------------------------------------------------------------ reward
    def _reward(self, command: np.ndarray,
                g: dict[str, Any]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        a, pos = self.arrays, g["position"]
        drone_contact = rewards.drone_contacts(g["pair_distance"])
        obstacle_contact = rewards.obstacle_contacts(g["obstacle_distance"])
        new_drone = rewards.new_contacts(drone_contact, a["drone_contact"])
        new_obstacle = rewards.new_contacts(obstacle_contact, a["obstacle_contact"])
        a["drone_contact"], a["obstacle_contact"] = drone_contact, obstacle_contact
        self._new_collisions = {"new_drone_collisions": new_drone,
                                "new_obstacle_collisions": new_obstacle}
        raw = np.stack([
            -g["goal_distance"],
            rewards.effort(command),
            rewards.floor(pos[..., 2] <= rewards.FLOOR_HEIGHT),
            rewards.orientation(g["rotation"]),
            rewards.spin(g["omega"]),
            rewards.proximity(g["neighbor_distance"], g["neighbor_valid"],
                              self.config.reward.proximity_range),
            -new_drone,
            -new_obstacle,
        ])
        weighted = raw * self._factors[:, None, None]
        moved = pos - a["last_pos"]
        metrics.update(a, step=a["step"], distance=g["goal_distance"],
                       moved=np.sqrt(np.einsum("...i,...i", moved, moved)),
                       goal_radius=a["goal_radius"], new_drone=new_drone,
                       new_obstacle=new_obstacle, grace_steps=self._grace_steps,
                       final_start=self._final_start)
        a["last_pos"] = pos
        return weighted.sum(axis=0), dict(zip(rewards.TERMS, weighted))

    # ------------------------------------------------------------------ state
    def snapshot(self, world: int = 0) -> WorldSnapshot:
        """A deep copy of everything that defines ``world`` now."""
        return WorldSnapshot(
            physics=self.physics.get_state(world),
            arrays={k: v[world].copy() for k, v in self.arrays.items()},
            rng_state=copy.deepcopy(self._rngs[world].bit_generator.state),
            scenario=self._scenario[world])

    def __getstate__(self) -> dict[str, Any]:
        # MjData and the NumPy views into it do not survive pickling; snapshots do.
        return {"config": self.config, "num_worlds": self.num_worlds,
                "collision_scale": self._collision_scale,
                "worlds": [self.snapshot(b) for b in range(self.num_worlds)]}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["config"], state["num_worlds"])
        self.collision_scale = state["collision_scale"]
        for b, snap in enumerate(state["worlds"]):
            self.restore(snap, b)

    def restore(self, snap: WorldSnapshot, world: int = 0) -> np.ndarray:
        """Make ``snap`` the current state of ``world``; returns the observation [N, D] it
        had then. The next ``step`` continues exactly as it did after the snapshot."""
        radius = snap.arrays["obstacle_radius"]
        self.physics.set_state(world, snap.physics,
                               float(radius[0]) if len(radius) else self.config.obstacles.radius)
        for key, value in snap.arrays.items():
            self.arrays[key][world] = value
        self._rngs[world].bit_generator.state = copy.deepcopy(snap.rng_state)
        self._scenario[world] = snap.scenario
        return snap.arrays["obs"].copy()
