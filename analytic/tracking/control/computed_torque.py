"""Computed torque: the design form's inverse dynamics with PD on the body-frame pose error.

With the sampled pose q = (x, y, theta), velocity qdot, nu = R(theta) qdot = (u, v, w) and
the desired q_d, qdot_d, qddot_d at the sample time, the errors in the body frame are::

    e_b = R(theta) (q_d - q)   (heading entry wrapped into [-pi, pi)),
    edot_b = R(theta) (qdot_d - qdot),

the commanded acceleration and torque::

    nudot_c = R(theta) qddot_d + w (v, -u, 0) + K_p e_b + K_d edot_b,
    tau = P (M nudot_c + c(nu)) + r f sgn(J nu_d),   nu_d = R(theta_d) qdot_d,

with M, c, J, P and r f of the design form (:mod:`analytic.tracking.inverse_dynamics`). On a plant
equal to the design, nudot = nudot_c makes qddot = R^T (nudot - w (v, -u, 0)), and with
equal x and y gains R^T K R = K, so each pose error obeys e'' + K_d e' + K_p e = 0
(:class:`~analytic.tracking.control.gains.ComputedTorqueGains`) exactly, between the effects of the
hold and of friction's sign taken from the desired rather than the actual wheel speeds.
"""

from __future__ import annotations

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.reduced.forms import ModelForm
from analytic.tracking.control.base import Controller, wrap_angle
from analytic.tracking.control.gains import ComputedTorqueGains
from analytic.tracking.control.settings import ControllerKind, LoopSettings
from analytic.tracking.inverse_dynamics import body_rates, generalized_force
from analytic.tracking.paths import DesiredPath


def body_pose_error(q: np.ndarray, q_d: np.ndarray) -> np.ndarray:
    """e_b = R(theta) (q_d - q) with the heading entry wrapped, shape (..., 3)."""
    d = np.asarray(q_d, dtype=float) - np.asarray(q, dtype=float)
    th = np.asarray(q, dtype=float)[..., 2]
    c, s = np.cos(th), np.sin(th)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1],
                     wrap_angle(d[..., 2])], axis=-1)


class ComputedTorque(Controller):
    """Feed-forward of the design form plus PD on the body-frame pose error (module doc)."""

    kind = ControllerKind.COMPUTED_TORQUE

    def __init__(self, path: DesiredPath, *, params: VehicleParams = VehicleParams(),  # noqa: B008
                 design_form: str | ModelForm = "corrected_rollers",
                 loop: LoopSettings = LoopSettings(),  # noqa: B008
                 gains: ComputedTorqueGains = ComputedTorqueGains()) -> None:  # noqa: B008
        if not isinstance(gains, ComputedTorqueGains):
            raise ParameterError("gains", type(gains).__name__, "must be ComputedTorqueGains")
        self.gains = gains
        self._kp = np.asarray(gains.kp)
        self._kd = np.asarray(gains.kd)
        super().__init__(path, params=params, design_form=design_form, loop=loop)

    def _law(self, t: float, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        q_d, qdot_d, qddot_d = self.desired(t)
        nu, _ = body_rates(q, qdot, np.zeros(3))
        e = body_pose_error(q, q_d)
        c, s = np.cos(q[2]), np.sin(q[2])
        dv = qdot_d - qdot
        edot = np.array([c * dv[0] + s * dv[1], -s * dv[0] + c * dv[1], dv[2]])
        acc_d = np.array([c * qddot_d[0] + s * qddot_d[1], -s * qddot_d[0] + c * qddot_d[1],
                          qddot_d[2]])
        nudot_c = acc_d + nu[2] * np.array([nu[1], -nu[0], 0.0]) + self._kp * e + self._kd * edot
        nu_d, _ = body_rates(q_d, qdot_d, qddot_d)
        force = generalized_force(self.model, nu, nudot_c)
        return force @ self.model.P.T + self.model.friction_torque(nu_d)
