r"""A backstepping adaptive tracking law with nonlinear damping and sigma-modification.

The structure is Lin & Shih's (2013): backstepping on the pose error through a
virtual velocity, a parameter update from a Lyapunov function, a nonlinear damping term
against what the parameters cannot express, and sigma-modification to keep the estimates
bounded. It is derived here on the robot-frame reduced model of :mod:`analytic.reduced.dynamics`,
which covers every form of :data:`analytic.FORMS`.

**Model, linear in the parameters.** Eq. (2R) reads M nudot + Lambda(M_rot nu) nu =
J^T (tau - tau_f) with the skew matrix Lambda(p) = [[0, 0, -p_v], [0, 0, p_u],
[p_v, -p_u, 0]] (so c(nu) = Lambda(M_rot nu) nu and z^T Lambda(p) z = 0 for every z). The
unknowns are theta = (m, I, e_x, e_y, tau_c): the rigid mass m = m_b + 4 m_w, the yaw
entry I = M_33, the eccentricity moments e_x = M_23 = m_b d_x, e_y = -M_13 = m_b d_y, and a
common axle friction torque tau_c = r f. Then M = M_0 + sum_k theta_k E_k and
M_rot = M_rot,0 + sum_k theta_k E_k with E_m = diag(1, 1, 0), E_I = diag(0, 0, 1),
E_ex = e_2 e_3^T + e_3 e_2^T, E_ey = -(e_1 e_3^T + e_3 e_1^T); M_0 and M_rot,0 (the wheel
and roller spin inertias, known from the design form) are what is left. (M_rot,33 never
enters Lambda.) The friction torque is tau_f = tau_c sgn(J nu); the regressor uses the
smooth s = tanh(J nu_r / phidot_eps) of the virtual wheel speeds J nu_r (step 1) instead:
starting from rest, the measured wheel speeds are 0 and would compensate no friction until
the error has grown, and near tracking nu_r = nu - z; the difference is part of d below.

**Step 1 (kinematics).** With the pose error e = q - q_d (heading wrapped) and
qdot = R^T nu, choose the virtual velocity nu_r = R (qdot_d - Lambda_1 e); with
z = nu - nu_r this gives edot = -Lambda_1 e + R^T z.

**Step 2 (dynamics).** M zdot = J^T tau - Lambda(p) z - (Y theta + Y_0) - d with
p = M_rot nu, the regressor Y = [E_k nudot_r + Lambda(E_k nu) nu_r | J^T s] (3 x 5),
Y_0 = M_0 nudot_r + Lambda(M_rot,0 nu) nu_r, nudot_r = R (qddot_d - Lambda_1 edot)
+ w (nu_r,v, -nu_r,u, 0) (the rate of R), and d what the model
misses (the sign smoothing, another form's terms, the hold). The law is::

    J^T tau = F = Y theta^ + Y_0 - K_2 z - R K_e e - kappa Ybar Ybar^T z,   tau = P F,
    theta^_k = s_k vartheta^_k,   vartheta^dot = -Gamma (Ybar^T z + sigma (vartheta^ - vartheta_0)),

in the relative parameters vartheta = theta / s (s_k the design values; for friction
``friction_scale`` when the design has none), with Ybar = Y diag(s) (generalized force per
unit relative error) and vartheta_0 = theta_0 / s the design.

**Lyapunov argument.** V = 1/2 e^T K_e e + 1/2 z^T M z + 1/2 vtilde^T Gamma^-1 vtilde,
vtilde = vartheta^ - vartheta. M is constant and z^T Lambda z = 0, so along solutions

    Vdot = -e^T K_e Lambda_1 e + e^T K_e R^T z - z^T R K_e e - z^T K_2 z + z^T Ybar vtilde
           - kappa |Ybar^T z|^2 + z^T d - vtilde^T (Ybar^T z + sigma (vartheta^ - vartheta_0))
         = -e^T K_e Lambda_1 e - z^T K_2 z - kappa |Ybar^T z|^2 + z^T d
           - sigma vtilde^T (vtilde + vartheta - vartheta_0).

The cross terms cancel (the role of R K_e e in F), and the update cancels z^T Ybar vtilde.
With d = Ybar delta + d_1 (a parameter-shaped mismatch plus a bounded rest), Young's
inequality gives z^T Ybar delta - kappa |Ybar^T z|^2 <= |delta|^2 / (4 kappa) (the nonlinear
damping's job), -z^T K_2 z / 2 + z^T d_1 <= |d_1|^2 / (2 k_min) with k_min the smallest
entry of K_2, and -sigma vtilde^T (vtilde + vartheta - vartheta_0) <= -sigma/2 |vtilde|^2
+ sigma/2 |vartheta - vartheta_0|^2 (sigma-modification's), so Vdot <= -c V + beta: e, z and vtilde
are uniformly ultimately bounded, for any bounded model error. With d = 0 and sigma = 0,
Vdot <= -e^T K_e Lambda_1 e - z^T K_2 z <= 0: e, z -> 0 (Barbalat), and where Ybar is
persistently exciting vtilde -> 0, the estimates converge to the plant's parameters; a
small sigma biases them towards the design by about sigma / (Gamma-weighted excitation).

**Discrete form.** At each sample the law uses the current estimates, which are then
advanced by one forward-Euler step of the update over the control period.
"""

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
