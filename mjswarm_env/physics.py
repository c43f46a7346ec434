"""B MuJoCo worlds of one compiled scene, stepped with NumPy wrenches (the only MjData I/O).

Each world owns an MjModel copy and an MjData; per-world NumPy views into MjData memory
are cached once, so a physics step is, per world, one slice write and two MuJoCo calls.

Invariant: the position- and velocity-dependent stages (``mj_step1``: kinematics,
collision detection) are always current for the stored state. A step is therefore
``mj_step2`` (forces, integration) followed by ``mj_step1`` for the new state, which is
bit-identical to ``mj_step`` and leaves ``xmat`` fresh for the next wrench and for the
observation: no quaternion-to-matrix work in NumPy.
"""
from __future__ import annotations

import copy

import mujoco
import numpy as np

from .scene import SceneIndex, place_obstacles, size_obstacles

_INSTABILITY = [int(w) for w in (mujoco.mjtWarning.mjWARN_BADQACC,
                                 mujoco.mjtWarning.mjWARN_BADQPOS,
                                 mujoco.mjtWarning.mjWARN_BADQVEL)]
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


def _stack(views: list[np.ndarray]) -> np.ndarray:
    """Copies of B same-shaped views stacked [B, ...] (one copy, no stack, when B = 1)."""
    return views[0][None].copy() if len(views) == 1 else np.stack(views)


class BatchedPhysics:
    def __init__(self, model: mujoco.MjModel, index: SceneIndex, num_worlds: int) -> None:
        self.index = index
        self.models = [copy.copy(model) for _ in range(num_worlds)]
        self.datas = [mujoco.MjData(m) for m in self.models]
        n = index.num_drones
        # Views into MjData memory: writing them writes MuJoCo's arrays.
        self._qpos = [d.qpos[index.drone_qpos].reshape(n, 7) for d in self.datas]
        self._qvel = [d.qvel[index.drone_qvel].reshape(n, 6) for d in self.datas]
        self._xmat = [d.xmat[index.drone_bodies].reshape(n, 3, 3) for d in self.datas]
        self._xfrc = [d.xfrc_applied[index.drone_bodies] for d in self.datas]
        self._worlds = list(zip(self.models, self.datas, self._xfrc))
        self._dt = model.opt.timestep
        self._time = np.zeros(num_worlds)   # MuJoCo time each world should have reached

    @property
    def num_worlds(self) -> int:
        return len(self.datas)

    # ------------------------------------------------------------------ stepping
    def rotations(self) -> np.ndarray:
        """Body->world rotation matrices [B, N, 3, 3] of the current state."""
        return _stack(self._xmat)

    def step(self, wrench: np.ndarray) -> None:
        """One physics step of every world under world-frame wrenches [B, N, 6] (N, N m)
        applied at each drone's centre of mass."""
        for (model, data, xfrc), w in zip(self._worlds, wrench):
            xfrc[:] = w
            mujoco.mj_step2(model, data)
            mujoco.mj_step1(model, data)
        self._time += self._dt

    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Copies of position [B, N, 3] (m, world), velocity [B, N, 3] (m/s, world),
        angular velocity [B, N, 3] (rad/s, body) and rotation [B, N, 3, 3] (body->world)."""
        qpos, qvel = _stack(self._qpos), _stack(self._qvel)
        return qpos[..., :3], qvel[..., :3], qvel[..., 3:], self.rotations()

    def unstable(self) -> np.ndarray:
        """[B] worlds whose state diverged since the last call.

        MuJoCo resets the data of a diverged world, time included, and counts a warning;
        reading each world's time is ten times cheaper than reading its warning counters,
        so a world is flagged when its time fell behind the steps it was given.
        """
        time = np.array([d.time for d in self.datas])
        flagged = np.abs(time - self._time) > 0.5 * self._dt
        for b in np.flatnonzero(flagged):
            self._clear_warnings(b)
            self._time[b] = time[b]
        return flagged | ~np.isfinite(_stack(self._qpos)).all(axis=(1, 2))

    def _clear_warnings(self, b: int) -> None:
        # MuJoCo's automatic reset sets the count to 1 again, so counts are cleared after
        # every reading: a second blow-up in one episode is seen too.
        for w in _INSTABILITY:
            self.datas[b].warning[w].number = 0

    # ------------------------------------------------------------------ episodes
    def reset_world(self, b: int, position: np.ndarray, quat: np.ndarray,
                    goals: np.ndarray, obstacle_xy: np.ndarray, radius: float) -> None:
        """Start world b: drones at rest at ``position`` [N, 3] with attitude ``quat``
        [N, 4] (w, x, y, z), goal markers at ``goals`` [N, 3], cylinders of ``radius`` (m)
        on ``obstacle_xy`` [m, 2] (the rest parked)."""
        model, data = self.models[b], self.datas[b]
        mujoco.mj_resetData(model, data)
        size_obstacles(model, self.index, radius)
        place_obstacles(data, self.index, obstacle_xy)
        self._qpos[b][:, :3] = position
        self._qpos[b][:, 3:] = quat
        data.mocap_pos[self.index.goal_mocap] = goals
        mujoco.mj_forward(model, data)
        self._clear_warnings(b)
        self._time[b] = data.time

    def set_goals(self, b: int, goals: np.ndarray) -> None:
        """Move world b's goal markers to ``goals`` [N, 3] (rendering only)."""
        self.datas[b].mocap_pos[self.index.goal_mocap] = goals

    def get_state(self, b: int) -> np.ndarray:
        """World b's full MuJoCo integration state (``mj_getState``, mjSTATE_INTEGRATION)."""
        model, data = self.models[b], self.datas[b]
        state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
        mujoco.mj_getState(model, data, state, STATE_SPEC)
        return state

    def set_state(self, b: int, state: np.ndarray, radius: float) -> None:
        """Restore world b's ``get_state`` (cylinder positions included) and the cylinders'
        radius (m), which lives in the world's model."""
        model, data = self.models[b], self.datas[b]
        size_obstacles(model, self.index, radius)
        mujoco.mj_setState(model, data, state, STATE_SPEC)
        mujoco.mj_forward(model, data)
        self._clear_warnings(b)
        self._time[b] = data.time
