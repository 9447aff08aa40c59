"""The settled start of every contact-model run.

The ``home`` keyframe puts every wheel's lowest collision point on the floor; the vehicle
then settles for ``BuildParams.settle_time`` with zero torque (wheels and rollers free). Its
planar pose is then set to q0 (height, roll and pitch kept from the settled state), the clock
reset to t = 0, and the velocity set kinematically consistently: chassis (xdot, ydot,
thetadot), wheel speeds phidot = J(theta) qdot (Eq. 1), and each roller in floor contact
spun so that its contact point does not slip.
"""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.reduced.kinematics import inverse_kinematics
from mecanum_mj.model import names
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.records import yaw_quat
from mecanum_mj.sim.checks import check_data, mujoco_warnings
from mecanum_mj.sim.index import STATE, ModelIndex, model_index


def _spin_contact_rollers(model: mujoco.MjModel, data: mujoco.MjData, idx: ModelIndex) -> None:
    """Set the spin of each roller in floor contact so its contact point does not slip."""
    mujoco.mj_forward(model, data)
    jacp = np.zeros((3, model.nv))
    for c in data.contact[: data.ncon]:
        for gid in (c.geom1, c.geom2):
            i = idx.geom_wheel[gid]
            if i < 0:
                continue
            k = idx.geom_roller[gid]
            body = int(idx.roller_body[i, k])
            dof = int(idx.roller_dof[i, k])
            mujoco.mj_jac(model, data, jacp, None, c.pos, body)
            data.qvel[dof] = 0.0
            v = jacp @ data.qvel
            col = jacp[:2, dof]
            data.qvel[dof] = -float(col @ v[:2]) / float(col @ col)
    mujoco.mj_forward(model, data)


def _vec3(name: str, value: npt.ArrayLike) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "must be 3 finite numbers (x, y, theta)")
    return arr


def initial_data(params: VehicleParams, contact: ContactParams, q0: npt.ArrayLike = (0, 0, 0),
                 qdot0: npt.ArrayLike = (0, 0, 0), *, model: mujoco.MjModel | None = None
                 ) -> mujoco.MjData:
    """A settled ``MjData`` at planar pose q0 with planar velocity qdot0 (module docstring).

    Args:
      params, contact: The vehicle and the contact-model settings.
      q0: (x [m], y [m], theta [rad]) of G in {I}.
      qdot0: (xdot, ydot [m/s], thetadot [rad/s]) in {I}.
      model: The compiled model (default: :func:`~mecanum_mj.model.spec.compiled_model`).
    """
    q0 = _vec3("q0", q0)
    qdot0 = _vec3("qdot0", qdot0)
    m = model if model is not None else compiled_model(params, contact)
    idx = model_index(m, params)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(names.HOME_KEY).id)
    d.ctrl[:] = 0.0
    with mujoco_warnings():
        for _ in range(round(contact.build.settle_time / m.opt.timestep)):
            mujoco.mj_step(m, d)
    check_data(m, d, "while settling on the floor before t = 0")
    settled = np.array(d.qpos[3:7])
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, yaw_quat(float(q0[2])), settled)
    d.qpos[0:2] = q0[:2]
    d.qpos[3:7] = quat
    d.qvel[:] = 0.0
    d.qvel[0:2] = qdot0[:2]
    d.qvel[2] = 0.0
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, quat)
    d.qvel[3:6] = mat.reshape(3, 3).T @ np.array([0.0, 0.0, qdot0[2]])
    d.qvel[idx.wheel_dof] = inverse_kinematics(params, float(q0[2]), qdot0)
    d.time = 0.0
    _spin_contact_rollers(m, d, idx)
    return d


def initial_state(params: VehicleParams, contact: ContactParams, q0: npt.ArrayLike,
                  qdot0: npt.ArrayLike, *, model: mujoco.MjModel
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(:data:`~mecanum_mj.sim.index.STATE` vector, qacc warm start) of
    :func:`initial_data`, the start of a rollout."""
    d = initial_data(params, contact, q0, qdot0, model=model)
    state = np.zeros(mujoco.mj_stateSize(model, STATE))
    mujoco.mj_getState(model, d, state, STATE)
    return state, np.array(d.qacc_warmstart)
