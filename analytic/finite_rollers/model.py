"""The constants of the rigid finite-roller model for one vehicle (derivation:
``docs/finite_rollers.md``)."""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import NamedTuple

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import AXLE_SIGN, VehicleParams
from analytic.core.rollers import check_roller_profile, roller_half_angle, roller_offset
from analytic.core.wheel_mass import wheel_mass
from analytic.reduced.dynamics import rigid_mass_matrix
from analytic.reduced.forms import FORMS

MODEL_NAME = "finite_rollers"
"""The name of this model where reduced forms are listed."""

TRIAL_REACH = 0.5
"""How far past a roller's end a trial step may look, as a fraction of the way from the end
(psi = pi/n) to psi_0 = acos(e / R), where the analytic continuation of the exact profile
closes (rho -> 0, so the roller spin per unit speed and the right-hand side blow up). At
psi_0 / (pi/n) = 1.07 for n = 6 and 1.43 for n = 8 (default rho_mid) a full step of a fast
wheel reaches it: such a trial is shortened (:meth:`Integrator._within_reach`). Halfway
keeps rho at about half its end value there, so the trial's right-hand side stays smooth."""


class RollerSpinStart(enum.Enum):
    """Initial spin of the rollers off the floor.

    CONTACT_RATE: every roller of a wheel at its contact roller's absolute spin (the state a
      wheel reaches after a revolution at constant speed; the reduced ``roller_spin="all"``).
    REST: rollers off the floor not spinning (absolute spin 0).
    HUB: rollers off the floor turning with their hub, no spin relative to it (the contact
      model's start, :mod:`mecanum_mj.sim.start`): roller k of wheel i at wheel angle psi_ik
      from the bottom spins at Omega_hub . a_ik = cos g phidot_i + s_i sin g sin psi_ik w.
    """

    CONTACT_RATE = "contact_rate"
    REST = "rest"
    HUB = "hub"


class KernelModel(NamedTuple):
    """The constants of (E) for one vehicle, as the compiled functions take them (contiguous
    float64 arrays and floats).

    Attributes:
      handedness: s_i, (4,).
      axle: eps_i, (4,).
      positions: Wheel centres (x_i, y_i) in {R}, (4, 2) [m].
      M_c: Carrier generalized mass, (3, 3).
      M_chassis: The chassis alone (m_b at its centre of mass, I_b), (3, 3).
      I_s: Carrier spin inertia of one wheel, I_w - n A cos^2 g [kg m^2].
      A: One roller's own-axis inertia [kg m^2].
      half: pi / n [rad].
      pitch: 2 pi / n [rad].
      reach: Largest |psi| at which a trial step may evaluate the contact geometry [rad]
        (:data:`TRIAL_REACH`).
      friction: Axle friction torques r f_i, (4,) [N m].
      R: Wheel radius r [m].
      sin_g, cos_g: sin and cos of the roller angle gamma.
      e: Roller offset e of the exact profile [m].
      delta_cos, delta_sin: cos and sin of k 2 pi / n, k = 0..n-1, (n,).
    """

    handedness: np.ndarray
    axle: np.ndarray
    positions: np.ndarray
    M_c: np.ndarray
    M_chassis: np.ndarray
    I_s: float
    A: float
    half: float
    pitch: float
    reach: float
    friction: np.ndarray
    R: float
    sin_g: float
    cos_g: float
    e: float
    delta_cos: np.ndarray
    delta_sin: np.ndarray


@dataclasses.dataclass(frozen=True, eq=False)
class FiniteRollerModel:
    """One vehicle of the finite-roller model.

    Attributes:
      params: The vehicle.
      kernel: The constants of (E) (:class:`KernelModel`).
    """

    params: VehicleParams
    kernel: KernelModel


def trial_reach(params: VehicleParams) -> float:
    """:attr:`KernelModel.reach` of a vehicle whose profile is a real roller [rad]."""
    half = roller_half_angle(params)
    closing = math.acos(roller_offset(params) / params.r)
    return half + TRIAL_REACH * (closing - half)


def finite_roller_model(params: VehicleParams) -> FiniteRollerModel:
    """The :class:`FiniteRollerModel` of a vehicle (validates the rollers).

    Raises:
      ParameterError: a profile that is no real roller, or rollers too heavy for the wheel.
    """
    if not isinstance(params, VehicleParams):
        raise ParameterError("params", type(params).__name__, "must be a VehicleParams")
    check_roller_profile(params)
    wm = wheel_mass(params)
    A = wm.roller_axial
    n, g = params.n_rollers, params.gamma
    I_s = params.I_w - n * A * math.cos(g) ** 2
    M_c = rigid_mass_matrix(params, FORMS["corrected"]).copy()
    M_c[2, 2] -= 4.0 * 0.5 * n * A * math.sin(g) ** 2
    dx, dy = params.com_x, params.com_y
    mb = params.m_b
    M_chassis = np.array([[mb, 0.0, -mb * dy], [0.0, mb, mb * dx],
                          [-mb * dy, mb * dx, params.I_b + mb * (dx * dx + dy * dy)]])
    pitch = 2.0 * math.pi / n
    k = np.arange(n)
    kernel = KernelModel(
        handedness=np.array(params.handedness, dtype=float),
        axle=np.array(AXLE_SIGN, dtype=float),
        positions=np.array(params.wheel_positions, dtype=float), M_c=M_c,
        M_chassis=M_chassis, I_s=float(I_s), A=float(A), half=float(roller_half_angle(params)),
        pitch=pitch, reach=float(trial_reach(params)),
        friction=params.r * np.asarray(params.f, dtype=float), R=float(params.r),
        sin_g=math.sin(g), cos_g=math.cos(g), e=float(roller_offset(params)),
        delta_cos=np.cos(pitch * k), delta_sin=np.sin(pitch * k))
    return FiniteRollerModel(params=params, kernel=kernel)
