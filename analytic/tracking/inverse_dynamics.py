"""Inverse dynamics of any reduced form: the wheel torques that follow a desired trajectory.

From a desired pose trajectory (q, qdot, qddot) in {I}, the robot-frame velocity and its
rate are::

    nu = R(theta) qdot,   nudot = R(theta) qddot + Rdot(theta) qdot = R qddot + w (v, -u, 0),

and Eq. (2R) of :mod:`analytic.reduced.dynamics` gives the generalized force the form needs,
F = M nudot + c(nu). The four torques are one more than the three coordinates: the
least-norm solution of J^T tau' = F is tau' = P F with P = J (J^T J)^-1 (no torque along
the internal mode n, which J^T maps to zero), and wheel friction adds its torque::

    tau = P (M nudot + c(nu)) + r f sgn(J nu).

With sgn(0) = 0 a wheel at rest in the desired motion gets no friction torque, which is
what static friction needs to hold it.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.reduced.dynamics import BodyModel, body_model
from analytic.reduced.forms import ModelForm
from analytic.tracking.paths import PathSample


def body_rates(q: npt.ArrayLike, qdot: npt.ArrayLike,
               qddot: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(nu, nudot) from (q, qdot, qddot), each shape (..., 3).

    nu = R qdot and nudot = R qddot + w (v, -u, 0) (R = ``analytic.reduced.kinematics.rotation``).
    """
    qa, qd, qdd = (np.asarray(v, dtype=float) for v in (q, qdot, qddot))
    c, s = np.cos(qa[..., 2]), np.sin(qa[..., 2])
    u = c * qd[..., 0] + s * qd[..., 1]
    v = -s * qd[..., 0] + c * qd[..., 1]
    w = qd[..., 2]
    nu = np.stack([u, v, w], axis=-1)
    nudot = np.stack([c * qdd[..., 0] + s * qdd[..., 1] + w * v,
                      -s * qdd[..., 0] + c * qdd[..., 1] - w * u,
                      qdd[..., 2]], axis=-1)
    return nu, nudot


def generalized_force(model: BodyModel, nu: npt.ArrayLike, nudot: npt.ArrayLike) -> np.ndarray:
    """F = M nudot + c(nu), the robot-frame force (F_u, F_v, M_w) of Eq. (2R), (..., 3)
    [N, N, N m]."""
    return np.asarray(nudot, dtype=float) @ model.M.T + model.coriolis(nu)


def wheel_torques(model: BodyModel, nu: npt.ArrayLike, nudot: npt.ArrayLike, *,
                  friction: bool = True) -> np.ndarray:
    """tau = P (M nudot + c(nu)) + r f sgn(J nu), shape (..., 4) [N m]."""
    tau = generalized_force(model, nu, nudot) @ model.P.T
    if friction:
        tau = tau + model.friction_torque(nu)
    return tau


def inverse_dynamics(params: VehicleParams, form: str | ModelForm, desired: PathSample, *,
                     friction: bool = True) -> np.ndarray:
    """Wheel torques that make a reduced form follow ``desired`` exactly.

    Args:
      params: The vehicle (its ``f`` is the wheel friction the torques overcome).
      form: The reduced form (a name of :data:`analytic.FORMS` or a :class:`ModelForm`).
      desired: The trajectory, T samples.
      friction: Include the friction torques r f sgn(phidot).

    Returns:
      Torques, shape (T, 4) [N m].
    """
    if not isinstance(desired, PathSample):
        raise ParameterError("desired", type(desired).__name__, "must be a PathSample")
    model = body_model(params, form)
    nu, nudot = body_rates(desired.q, desired.qdot, desired.qddot)
    return wheel_torques(model, nu, nudot, friction=friction)
