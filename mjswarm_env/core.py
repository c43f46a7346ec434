"""The batched simulator: B independent worlds x N drones, arrays in and arrays out.

``SwarmCore.step(actions[B, N, 4]) -> (obs[B, N, D] float32, reward[B, N], done[B], info)``.
Each world has its own MjModel copy, MjData (its obstacle layout is in ``mocap_pos``) and
``numpy.random.Generator``; world ``b`` reset with seed ``s`` draws from
``SeedSequence(s, spawn_key=(b,))``, so its numbers do not depend on B. The only Python
loops on the step path run over worlds (MuJoCo calls), never over drones.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any, Iterable

import mujoco
import numpy as np

from . import arena, dynamics, metrics, observations, rewards, scenarios
from . import crazyflie as cf
from .config import SwarmConfig
from .controller import WorldState
from .layout import ObservationLayout
from .scene import SceneIndex, build_model, place_obstacles

_INSTABILITY = [int(w) for w in (mujoco.mjtWarning.mjWARN_BADQACC,
                                 mujoco.mjtWarning.mjWARN_BADQPOS,
                                 mujoco.mjtWarning.mjWARN_BADQVEL)]
_STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
SENSOR_SIGMA = np.array([cf.SENSOR_NOISE_POS] * 3 + [cf.SENSOR_NOISE_VEL] * 3
                        + [cf.SENSOR_NOISE_GYRO] * 3)


@dataclass(frozen=True)
class WorldSnapshot:
    """Everything that defines one world; ``SwarmCore.restore`` makes it current again."""
    physics: np.ndarray               # mj_getState(mjSTATE_INTEGRATION)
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
        self.layout = ObservationLayout(self.config.observation.num_neighbors)
        base, self.index = build_model(self.config)
        self.models = [copy.copy(base) for _ in range(num_worlds)]
        self.datas = [mujoco.MjData(m) for m in self.models]
        ix = self.index
        n, m = ix.num_drones, ix.num_obstacles
        # Views into MjData memory: writing them writes MuJoCo's arrays.
        self._qpos = [d.qpos[ix.drone_qpos].reshape(n, 7) for d in self.datas]
        self._qvel = [d.qvel[ix.drone_qvel].reshape(n, 6) for d in self.datas]
        self._xfrc = [d.xfrc_applied[ix.drone_bodies] for d in self.datas]
        self._rngs = [np.random.default_rng(np.random.SeedSequence(None, spawn_key=(b,)))
                      for b in range(num_worlds)]
        self._scenario = [""] * num_worlds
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

    def world_state(self) -> WorldState:
        """The true state of every world now (copies), for classical controllers."""
        qpos, qvel = np.stack(self._qpos), np.stack(self._qvel)
        a = self.arrays
        return WorldState(
            position=qpos[..., :3], velocity=qvel[..., :3],
            rotation=observations.quat_to_rotmat(qpos[..., 3:]),
            angular_velocity=qvel[..., 3:], goal=a["goal"].copy(),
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
        obs = self._observe(normals)
        kept = np.ones(self.num_worlds, dtype=bool)
        kept[list(selected)] = False
        obs[kept] = self.arrays["obs"][kept]
        self.arrays["obs"] = obs
        return obs.copy()

    def _reset_world(self, b: int) -> None:
        cfg, rng, a = self.config, self._rngs[b], self.arrays
        model, data, n = self.models[b], self.datas[b], self.num_drones
        name = scenarios.draw(cfg.scenario.name, rng)
        occupied = arena.sample_obstacle_cells(rng, self.index.num_obstacles)
        centers = arena.CELL_CENTERS[occupied]
        spawn = arena.sample_points(rng, arena.free_cells(occupied), n, cfg.scenario.spawn_z,
                                    cfg.scenario.spawn_jitter)
        goals, radius = scenarios.SCENARIOS[name](rng, occupied, cfg.obstacles.radius, n,
                                                 cfg.scenario)
        yaw = rng.uniform(-np.pi, np.pi, n)
        mujoco.mj_resetData(model, data)
        place_obstacles(data, self.index, centers)
        self._qpos[b][:, :3] = spawn
        self._qpos[b][:, 3:] = np.column_stack([np.cos(yaw / 2), np.zeros((n, 2)),
                                                np.sin(yaw / 2)])
        data.mocap_pos[self.index.goal_mocap] = goals
        mujoco.mj_forward(model, data)
        self._scenario[b] = name
        self._clear_warnings(b)
        fresh = metrics.metric_arrays(1, n, cfg.metrics.goal_window)
        for key, value in fresh.items():
            a[key][b] = value[0]
        # Motors start at the hover level so an episode does not begin in free fall.
        a["motor"][b] = cf.HOVER_COMMAND
        a["noise"][b] = 0.0
        a["goal"][b], a["goal_radius"][b] = goals, radius
        a["obstacle_xy"][b] = centers
        a["step"][b] = 0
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
        ``unstable`` [B], ``time_limit`` [B] and, where ``done``, ``metrics`` [B, N].
        """
        command = self._check_actions(actions)
        substeps = self.config.timing.substeps
        normals = self._rngs_normals(4 * substeps + 9)
        thrust_sigma = cf.THRUST_NOISE_SIGMA * self.config.noise.thrust
        a = self.arrays
        for k in range(substeps):
            a["motor"] = dynamics.motor_lag(a["motor"], command, self._decay)
            a["noise"] = dynamics.ou_step(a["noise"], normals[..., 4 * k:4 * k + 4],
                                          cf.THRUST_NOISE_THETA, thrust_sigma)
            quat = np.stack([q[:, 3:] for q in self._qpos])
            wrench = dynamics.world_wrench(dynamics.rotor_thrust(a["motor"], a["noise"]),
                                           observations.quat_to_rotmat(quat))
            for b in range(self.num_worlds):
                self._xfrc[b][:] = wrench[b]
                mujoco.mj_step(self.models[b], self.datas[b])
        a["step"] += 1
        unstable = self._check_stability()
        obs = self._observe(normals[..., 4 * substeps:])
        a["obs"] = obs
        reward, terms = self._reward(command)
        time_limit = a["step"] >= self.config.timing.episode_steps
        done = time_limit | unstable
        info: dict[str, Any] = {"terms": terms, "unstable": unstable, "time_limit": time_limit}
        if done.any():
            info["metrics"] = metrics.summary(a, self._distance)
        return obs.copy(), reward, done, info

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

    def _rngs_normals(self, width: int) -> np.ndarray:
        """One draw per world: [B, N, width] standard normals."""
        return np.stack([rng.standard_normal((self.num_drones, width)) for rng in self._rngs])

    def _check_stability(self) -> np.ndarray:
        """Worlds whose MuJoCo state diverged this step (MuJoCo reset their data)."""
        unstable = np.array([any(d.warning[w].number for w in _INSTABILITY)
                             for d in self.datas])
        for b in np.flatnonzero(unstable):
            self._clear_warnings(b)
        return unstable | ~np.isfinite(np.stack(self._qpos)).all(axis=(1, 2))

    def _clear_warnings(self, b: int) -> None:
        # MuJoCo's automatic reset sets the count to 1 again, so counts are cleared after
        # every reading: a second blow-up in one episode is seen too.
        for w in _INSTABILITY:
            self.datas[b].warning[w].number = 0

    # ------------------------------------------------------------------ observation
    def _observe(self, sensor_normals: np.ndarray) -> np.ndarray:
        """Observations of all worlds from the current MuJoCo state [B, N, D] (float32).

        Also caches the true-state quantities the reward needs.
        """
        cfg, a = self.config.observation, self.arrays
        qpos, qvel = np.stack(self._qpos), np.stack(self._qvel)
        pos, vel, omega = qpos[..., :3], qvel[..., :3], qvel[..., 3:]
        rot = observations.quat_to_rotmat(qpos[..., 3:])
        noise = sensor_normals * (SENSOR_SIGMA * self.config.noise.sensor)
        noisy_pos = pos + noise[..., 0:3]
        own = observations.own_state(noisy_pos - a["goal"], vel + noise[..., 3:6], rot,
                                     omega + noise[..., 6:9], noisy_pos[..., 2])
        index, dist, valid = observations.nearest_neighbors(pos, cfg.num_neighbors)
        neigh = observations.neighbor_block(pos, vel, index, valid, cfg.rel_pos_clip,
                                            cfg.rel_vel_clip)
        sdf = observations.obstacle_sdf(pos[..., :2], a["obstacle_xy"], a["obstacle_radius"],
                                        cfg.sdf_spacing, cfg.sdf_clip)
        obs = np.concatenate([own, neigh, sdf], axis=-1).astype(np.float32)
        self._pos, self._vel, self._omega, self._rot = pos, vel, omega, rot
        self._neighbor_distance, self._neighbor_valid = dist, valid
        self._distance = np.linalg.norm(pos - a["goal"], axis=-1)
        return obs

    # ------------------------------------------------------------------ reward
    def _reward(self, command: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        a, pos = self.arrays, self._pos
        drone_contact = rewards.drone_contacts(pos)
        obstacle_contact = rewards.obstacle_contacts(pos[..., :2], a["obstacle_xy"],
                                                     a["obstacle_radius"])
        new_drone = rewards.new_contacts(drone_contact, a["drone_contact"])
        new_obstacle = rewards.new_contacts(obstacle_contact, a["obstacle_contact"])
        a["drone_contact"], a["obstacle_contact"] = drone_contact, obstacle_contact
        raw = {
            "distance": rewards.distance(pos - a["goal"]),
            "effort": rewards.effort(command),
            "floor": rewards.floor(pos[..., 2] <= rewards.FLOOR_HEIGHT),
            "orientation": rewards.orientation(self._rot),
            "spin": rewards.spin(self._omega),
            "proximity": rewards.proximity(self._neighbor_distance, self._neighbor_valid,
                                           self.config.reward.proximity_range),
            "drone_collision": -new_drone.astype(np.float64),
            "obstacle_collision": -new_obstacle.astype(np.float64),
        }
        terms = rewards.combine(raw, self.config.reward.weights,
                                self.config.reward.shaping_scale, self._collision_scale)
        metrics.update(a, step=a["step"], distance=self._distance,
                       moved=np.linalg.norm(pos - a["last_pos"], axis=-1),
                       goal_radius=a["goal_radius"], new_drone=new_drone,
                       new_obstacle=new_obstacle, grace_steps=self._grace_steps,
                       final_start=self._final_start)
        a["last_pos"] = pos.copy()
        return sum(terms.values()), terms

    # ------------------------------------------------------------------ state
    def snapshot(self, world: int = 0) -> WorldSnapshot:
        """A deep copy of everything that defines ``world`` now."""
        model, data = self.models[world], self.datas[world]
        physics = np.empty(mujoco.mj_stateSize(model, _STATE_SPEC))
        mujoco.mj_getState(model, data, physics, _STATE_SPEC)
        return WorldSnapshot(
            physics=physics,
            arrays={k: v[world].copy() for k, v in self.arrays.items()},
            rng_state=copy.deepcopy(self._rngs[world].bit_generator.state),
            scenario=self._scenario[world])

    def restore(self, snap: WorldSnapshot, world: int = 0) -> np.ndarray:
        """Make ``snap`` the current state of ``world``; returns the observation [N, D] it
        had then. The next ``step`` continues exactly as it did after the snapshot."""
        model, data = self.models[world], self.datas[world]
        mujoco.mj_setState(model, data, snap.physics, _STATE_SPEC)
        for key, value in snap.arrays.items():
            self.arrays[key][world] = value
        self._rngs[world].bit_generator.state = copy.deepcopy(snap.rng_state)
        self._scenario[world] = snap.scenario
        mujoco.mj_forward(model, data)
        self._clear_warnings(world)
        return snap.arrays["obs"].copy()
