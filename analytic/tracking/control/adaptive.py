"""A backstepping adaptive tracking law with nonlinear damping and sigma-modification, after
Lin & Shih (2013), on the robot-frame reduced model (derivation: ``docs/tracking.md``,
"The adaptive law")."""

from __future__ import annotations

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.reduced.dynamics import BodyModel, body_model
from analytic.reduced.forms import ModelForm
from analytic.tracking.control.base import Controller, wrap_angle
from analytic.tracking.control.gains import ADAPTED, AdaptiveGains
from analytic.tracking.control.settings import ControllerKind, LoopSettings
from analytic.tracking.paths import DesiredPath

_E1, _E2, _E3 = np.eye(3)
BASIS = (np.diag([1.0, 1.0, 0.0]), np.diag([0.0, 0.0, 1.0]),
         np.outer(_E2, _E3) + np.outer(_E3, _E2), -(np.outer(_E1, _E3) + np.outer(_E3, _E1)))
"""E_m, E_I, E_ex, E_ey: how mass, yaw inertia and eccentricity enter M and M_rot."""


def skew(p: np.ndarray) -> np.ndarray:
    """Lambda(p) with c(nu) = Lambda(M_rot nu) nu, shape (3, 3)."""
    return np.array([[0.0, 0.0, -p[1]], [0.0, 0.0, p[0]], [p[1], -p[0], 0.0]])


def true_parameters(params: VehicleParams, form: str | ModelForm) -> np.ndarray:
    """theta = (m, I, e_x, e_y, tau_c) of a vehicle in a form, shape (5,)
    [kg, kg m^2, kg m, kg m, N m]; tau_c = r mean(f)."""
    M = body_model(params, form).M
    return np.array([params.m_b + 4.0 * params.m_w, M[2, 2], M[1, 2], -M[0, 2],
                     params.r * float(np.mean(params.f))])


def _split(model: BodyModel, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M_0, M_rot,0): the parts of M and M_rot that theta does not carry."""
    mech = sum(t * E for t, E in zip(theta[:4], BASIS, strict=True))
    return model.M - mech, model.M_rot - mech


class Adaptive(Controller):
    """The backstepping adaptive law of the module doc; estimates in :meth:`estimates`."""

    kind = ControllerKind.ADAPTIVE

    def __init__(self, path: DesiredPath, *, params: VehicleParams = VehicleParams(),  # noqa: B008
                 design_form: str | ModelForm = "corrected_rollers",
                 loop: LoopSettings = LoopSettings(),  # noqa: B008
                 gains: AdaptiveGains = AdaptiveGains()) -> None:  # noqa: B008
        if not isinstance(gains, AdaptiveGains):
            raise ParameterError("gains", type(gains).__name__, "must be AdaptiveGains")
        self.gains = gains
        model = body_model(params, design_form)
        self.design = true_parameters(params, design_form)
        self.scale = self.design.copy()
        for k in (2, 3):
            # Eccentricity moments may be 0 by design: scale them as 1 cm of chassis mass.
            self.scale[k] = max(abs(self.scale[k]), 0.01 * params.m_b)
        self.scale[4] = max(abs(self.scale[4]), gains.friction_scale)
        self._M0, self._Mrot0 = _split(model, self.design)
        diag = np.diag(model.M).copy()
        self._K2 = gains.velocity_rate * diag
        self._Ke = gains.coupling * diag
        self._gamma = np.asarray(gains.adaptation)
        self._vartheta0 = self.design / self.scale
        super().__init__(path, params=params, design_form=design_form, loop=loop)

    @property
    def estimate_names(self) -> tuple[str, ...]:
        return ADAPTED

    def reset(self) -> None:
        super().reset()
        self._vartheta = self._vartheta0.copy()

    @property
    def estimates(self) -> np.ndarray:
        """Current theta^ = (m, I, e_x, e_y, tau_c), shape (5,)."""
        return self._vartheta * self.scale

    def _estimates(self) -> np.ndarray:
        return self.estimates

    def _law(self, t: float, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        g = self.gains
        lam = g.position_rate
        q_d, qdot_d, qddot_d = self.desired(t)
        c, s = np.cos(q[2]), np.sin(q[2])
        R = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        e = q - q_d
        e[2] = wrap_angle(e[2])
        edot = qdot - qdot_d
        nu = R @ qdot
        a = qdot_d - lam * e  # qdot of the virtual velocity, in {I}
        nu_r = R @ a
        # d/dt (R a) = R adot + w (nu_r,v, -nu_r,u, 0)
        nudot_r = R @ (qddot_d - lam * edot) + nu[2] * np.array([nu_r[1], -nu_r[0], 0.0])
        z = nu - nu_r
        J = self.model.J
        cols = [E @ nudot_r + skew(E @ nu) @ nu_r for E in BASIS]
        cols.append(J.T @ np.tanh(J @ nu_r / g.friction_speed))
        Y = np.stack(cols, axis=1)  # (3, 5)
        Y0 = self._M0 @ nudot_r + skew(self._Mrot0 @ nu) @ nu_r
        Ybar = Y * self.scale
        theta_hat = self.estimates
        force = (Y @ theta_hat + Y0 - self._K2 * z - R @ (self._Ke * e)
                 - g.damping * Ybar @ (Ybar.T @ z))
        rate = -self._gamma * (Ybar.T @ z + g.sigma * (self._vartheta - self._vartheta0))
        self._vartheta = self._vartheta + self.loop.period * rate
        return force @ self.model.P.T
