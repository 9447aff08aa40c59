"""The constants of the roller-memory form: a spin store of the rollers off the floor, their
re-entry impulses and the lever-jump loss (derivation: docs/roller_memory.md).

Per wheel i the vehicle carries its contact roller in the generalized mass and its n - 1
rollers off the floor as a store of m compartments of c = (n - 1) / m rollers each, in ring
order from the side where rollers leave when the wheel turns the positive way. With
r_i^+- = n max(+-phidot_i, 0) / (2 pi) the hand-over rates, K_+-, J_+- the finite-roller
rows at psi = +-pi/n (:func:`analytic.reduced.roller_terms.absolute_spin_rows`,
:func:`~analytic.reduced.roller_terms.contact_constraint_rows`), K_m = (K_+ + K_-)/2 and
dJ = J_+ - J_-, the store spins S_ij and the velocity nu obey::

    c dS_ij/dt = r^+ (S_i,j-1 - S_ij) + r^- (S_i,j+1 - S_ij),  S_i,-1 = K_+ nu, S_i,m = K_- nu
    M nudot + c(nu) = J^T (tau - tau_f) + sum_i Q_i,
    Q_i = A [r^+ K_-^T (S_i,m-1 - K_- nu) + r^- K_+^T (S_i,0 - K_+ nu)
             - (r^+ - r^-) K_m^T (K_+ - K_-) nu] - (r^+ + r^-) (I_s / 2) dJ^T (dJ nu)

(re-entry impulse, the sweep's spin-up of the contact roller from K_- nu to K_+ nu, and the
lever jump), with M = M_c + I_s J^T J + A sum_i K_i^T K_i of the sweep-mean rows J, K and
the carrier M_c, I_s = I_w - n A cos^2 g of the finite-roller model. The work-energy balance
is exact: d/dt (1/2 nu^T M nu + 1/2 A c sum S^2) = tau . phidot - friction - re-entry
- lever - mixing, each loss >= 0 (:class:`MemoryModel` says which).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.rollers import roller_half_angle
from analytic.core.wheel_mass import wheel_mass
from analytic.reduced.forms import ModelForm
from analytic.reduced.kinematics import body_jacobian
from analytic.reduced.roller_terms import (
    absolute_spin_rows,
    contact_constraint_rows,
    lateral_scale,
    sweep_average,
)


@dataclasses.dataclass(frozen=True, eq=False)
class MemoryModel:
    """The constant rows and inertias of the roller-memory terms of one vehicle and form.

    Attributes:
      J: Sweep-mean wheel Jacobian phidot = J nu, (4, 3) (ideal Eq. 1 without
        ``roller_kinematics``, else the 1/kappa one).
      K: Sweep-mean absolute contact-roller spin rows omega = K nu, (4, 3) (the rows at
        psi = 0 without ``roller_kinematics``).
      K_plus, K_minus: The contact-roller spin rows at psi = +pi/n and -pi/n, (4, 3); both
        ``K`` without ``sweep_ends``.
      K_mid: (K_plus + K_minus) / 2, (4, 3).
      dJ: J(+pi/n) - J(-pi/n), (4, 3): the lever jump of the wheel speed (0 without
        ``lever_loss``).
      M_c: The carrier generalized mass (chassis, hubs, rollers without their own-axis
        spin), (3, 3); the momentum the rotating frame carries.
      M: M_c + I_s J^T J + A sum_i K_i^T K_i, (3, 3).
      A: One roller's own-axis inertia [kg m^2].
      I_s: A wheel's carrier spin inertia I_w - n A cos^2 g [kg m^2].
      rate: n / (2 pi): hand-overs per radian of wheel turn [1/rad].
      compartments: m, compartments per wheel.
      per_compartment: c = (n - 1) / m, rollers per compartment.
      start_sin: Mean of sin(psi) over the ring arc of each compartment, (m,): a roller
        turning with its hub spins at cos g phidot + s_i sin g sin(psi) w.
    """

    J: np.ndarray
    K: np.ndarray
    K_plus: np.ndarray
    K_minus: np.ndarray
    K_mid: np.ndarray
    dJ: np.ndarray
    M_c: np.ndarray
    M: np.ndarray
    A: float
    I_s: float
    rate: float
    compartments: int
    per_compartment: float
    start_sin: np.ndarray

    def __post_init__(self) -> None:
        for name in ("J", "K", "K_plus", "K_minus", "K_mid", "dJ", "M_c", "M", "start_sin"):
            getattr(self, name).setflags(write=False)

    def store_start(self, params: VehicleParams, nu: np.ndarray) -> np.ndarray:
        """The store of rollers turning with their hubs at velocity nu (3,): (4, m) [rad/s]
        (the start of :attr:`analytic.finite_rollers.RollerSpinStart.HUB`)."""
        g = params.gamma
        phidot = self.J @ nu
        tilt = np.asarray(params.handedness, dtype=float) * math.sin(g) * nu[2]
        return math.cos(g) * phidot[:, None] + tilt[:, None] * self.start_sin[None, :]


def carrier_mass(params: VehicleParams, M_rb: np.ndarray) -> np.ndarray:
    """M_c: the rigid mass matrix M_rb less the rollers' own-axis part of the yaw inertia,
    4 n A sin^2(g) / 2 (as ``analytic.finite_rollers``), shape (3, 3)."""
    A = wheel_mass(params).roller_axial
    M_c = M_rb.copy()
    M_c[2, 2] -= 2.0 * params.n_rollers * A * math.sin(params.gamma) ** 2
    return M_c


def _arc_sines(n: int, m: int) -> np.ndarray:
    """Mean of sin over the ring arc of each of m compartments holding n - 1 rollers, the
    first next to psi = +pi/n: arc j spans 2 pi/n (1/2 + j c) .. 2 pi/n (1/2 + (j + 1) c)."""
    c = (n - 1) / m
    pitch = 2.0 * math.pi / n
    lo = pitch * (0.5 + c * np.arange(m))
    hi = lo + pitch * c
    return (np.cos(lo) - np.cos(hi)) / (hi - lo)


def memory_model(params: VehicleParams, form: ModelForm, M_rb: np.ndarray) -> MemoryModel:
    """The :class:`MemoryModel` of a vehicle in a memory form, given the form's rigid mass
    matrix M_rb (:func:`analytic.reduced.dynamics.rigid_mass_matrix`, which caches the
    result in its :class:`~analytic.reduced.dynamics.BodyModel`)."""
    n = params.n_rollers
    h = roller_half_angle(params)
    A = wheel_mass(params).roller_axial
    I_s = params.I_w - n * A * math.cos(params.gamma) ** 2
    if form.roller_kinematics:
        J = body_jacobian(params, lateral_scale=lateral_scale(params))
        K = sweep_average(params, absolute_spin_rows)
    else:
        J = body_jacobian(params)
        K = absolute_spin_rows(params, 0.0)
    if form.sweep_ends:
        K_plus, K_minus = absolute_spin_rows(params, h), absolute_spin_rows(params, -h)
    else:
        K_plus, K_minus = K.copy(), K.copy()
    dJ = (contact_constraint_rows(params, h) - contact_constraint_rows(params, -h)
          if form.lever_loss else np.zeros((NUM_WHEELS, 3)))
    M_c = carrier_mass(params, M_rb)
    M = M_c + I_s * (J.T @ J) + A * (K.T @ K)
    M = 0.5 * (M + M.T)
    M[np.abs(M) < 1e-12 * np.abs(M).max()] = 0.0  # entries that cancel between wheels
    m = form.store_compartments or n - 1
    return MemoryModel(J=J, K=K, K_plus=K_plus, K_minus=K_minus,
                       K_mid=0.5 * (K_plus + K_minus), dJ=dJ, M_c=M_c, M=M, A=float(A),
                       I_s=float(I_s), rate=n / (2.0 * math.pi), compartments=m,
                       per_compartment=(n - 1) / m, start_sin=_arc_sines(n, m))
