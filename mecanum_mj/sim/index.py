"""Named access to one compiled vehicle model: joint, body, geom and actuator addresses, and
the layout of the state vectors that ``mujoco.rollout`` records."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj.model import names

STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
"""The state every run starts from and records (``mj_getState``): time, qpos, qvel, ..."""


@dataclasses.dataclass(frozen=True)
class ModelIndex:
    """Addresses of the named elements in one compiled model.

    Attributes:
      wheel_qpos, wheel_dof: qpos / qvel address of each wheel hinge, (4,).
      roller_qpos, roller_dof: qpos / qvel address of each roller hinge, (4, n).
      roller_body: Body id of each roller, (4, n).
      geom_wheel: For every geom, the wheel (0..3) whose roller it belongs to, else -1.
      geom_roller: For every geom, the roller index within its wheel, else -1.
      actuator: Actuator id of each wheel motor, (4,).
      state_qpos: Offset of qpos in a :data:`STATE` vector.
      state_qvel: Offset of qvel in a :data:`STATE` vector.
      nq, nv: Sizes of qpos and qvel.
    """

    wheel_qpos: np.ndarray
    wheel_dof: np.ndarray
    roller_qpos: np.ndarray
    roller_dof: np.ndarray
    roller_body: np.ndarray
    geom_wheel: np.ndarray
    geom_roller: np.ndarray
    actuator: np.ndarray
    state_qpos: int
    state_qvel: int
    nq: int
    nv: int

    def qpos(self, states: np.ndarray) -> np.ndarray:
        """The qpos part of :data:`STATE` vectors (..., nstate) -> (..., nq)."""
        return states[..., self.state_qpos:self.state_qpos + self.nq]

    def qvel(self, states: np.ndarray) -> np.ndarray:
        """The qvel part of :data:`STATE` vectors (..., nstate) -> (..., nv)."""
        return states[..., self.state_qvel:self.state_qvel + self.nv]


def model_index(model: mujoco.MjModel, params: VehicleParams) -> ModelIndex:
    """Look up the vehicle's joints, bodies, geoms and actuators by name."""
    n = params.n_rollers
    wheel_qpos = np.array([model.joint(names.wheel_joint(w)).qposadr[0] for w in WHEEL_NAMES])
    wheel_dof = np.array([model.joint(names.wheel_joint(w)).dofadr[0] for w in WHEEL_NAMES])
    rq = np.array([[model.joint(names.roller_joint(w, k)).qposadr[0] for k in range(n)]
                   for w in WHEEL_NAMES])
    rd = np.array([[model.joint(names.roller_joint(w, k)).dofadr[0] for k in range(n)]
                   for w in WHEEL_NAMES])
    rb = np.array([[model.body(names.roller_body(w, k)).id for k in range(n)]
                   for w in WHEEL_NAMES])
    geom_wheel = np.full(model.ngeom, -1)
    geom_roller = np.full(model.ngeom, -1)
    for i, w in enumerate(WHEEL_NAMES):
        for k in range(n):
            for gname in (names.roller_collision(w, k), names.roller_visual(w, k)):
                gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, gname)
                if gid >= 0:  # a lean model (``visuals=False``) has no visual geoms
                    geom_wheel[gid] = i
                    geom_roller[gid] = k
    act = np.array([model.actuator(names.wheel_motor(w)).id for w in WHEEL_NAMES])
    state_qpos = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_TIME)
    state_qvel = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_TIME
                                     | mujoco.mjtState.mjSTATE_QPOS)
    return ModelIndex(wheel_qpos, wheel_dof, rq, rd, rb, geom_wheel, geom_roller, act,
                      state_qpos, state_qvel, model.nq, model.nv)
