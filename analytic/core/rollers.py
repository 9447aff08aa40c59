"""The exact mecanum roller profile (Gfrerrer 2008) and a roller's mass properties.

A roller's axis makes the angle gamma with the wheel axle and passes at the distance
e = R - rho_mid from it, R being the wheel (envelope) radius ``params.r``. Its surface is
parametrised by the wheel angle psi at which a profile point touches the floor
(after G. Gfrerrer, "Geometry and kinematics of the Mecanum wheel", CAGD 25
(2008) 784-791)::

    sigma(psi) = R sin(psi) sin(gamma) + e tan(psi) cos^2(gamma) / sin(gamma)
    rho(psi)   = sqrt((R cos(psi) - e)^2 + cos^2(gamma) (R sin(psi) - e tan(psi))^2)

sigma is the axial position of the contact point along the roller axis, measured from the
roller's middle, and rho the roller radius there. With n rollers each covers
psi in [-pi/n, pi/n], which leaves no gap in the rolling envelope. The surface of revolution
of (sigma, rho) lies inside the cylinder of radius R and touches it along the contact curve.

Everything here is pure numpy, so that mesh builders and the contact model can share it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError, check_integer
from analytic.core.params import VehicleParams

_PSI_SLACK = 1e-12
"""Relative slack on the psi range, so that +-pi/n computed elsewhere is accepted."""


def roller_half_angle(params: VehicleParams) -> float:
    """Half the wheel angle a roller covers, pi / n [rad]."""
    return math.pi / params.n_rollers


def roller_offset(params: VehicleParams) -> float:
    """Distance e = R - rho_mid of the roller axis from the wheel axis [m]."""
    return params.r - params.rho_mid


def check_roller_profile(params: VehicleParams) -> None:
    """Raise :class:`ParameterError` unless the exact profile is a real roller.

    The profile needs R cos(pi/n) > e, i.e. rho_mid > R (1 - cos(pi/n)): otherwise the
    ends of the roller would have to reach past the wheel axis side of its own axis.
    """
    h = roller_half_angle(params)
    low = params.r * (1.0 - math.cos(h))
    if not params.rho_mid > low:
        raise ParameterError(
            "rho_mid", params.rho_mid,
            f"must exceed R (1 - cos(pi/n)) = {low:.6g} m for n_rollers = {params.n_rollers} "
            f"and r = {params.r:g} m (else the exact profile has no real roller)",
        )


def _checked_psi(params: VehicleParams, psi: npt.ArrayLike) -> np.ndarray:
    psi_arr = np.asarray(psi, dtype=float)
    h = roller_half_angle(params)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(psi_arr) | (np.abs(psi_arr) > h * (1.0 + _PSI_SLACK))
    if np.any(bad):
        raise ParameterError("psi", float(psi_arr[bad].flat[0]),
                             f"must lie in [-pi/n, pi/n] = [{-h:.6g}, {h:.6g}] rad for "
                             f"n_rollers = {params.n_rollers}")
    return psi_arr


def roller_profile(params: VehicleParams, psi: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The exact roller profile at wheel angles ``psi`` (Gfrerrer 2008).

    Args:
      params: Vehicle parameters; uses ``r`` (envelope radius R), ``gamma``, ``rho_mid``
        and ``n_rollers``.
      psi: Wheel angles at which the profile points touch the floor, any shape, each in
        [-pi/n, pi/n] [rad]; psi = 0 is the roller's middle.

    Returns:
      (sigma, rho), each of the shape of ``psi`` [m]: axial position along the roller axis
      from the roller's middle (odd in psi), and roller radius (even in psi).

    Raises:
      ParameterError: ``psi`` outside [-pi/n, pi/n] or not finite, or a profile that is
        not a real roller (see :func:`check_roller_profile`).
    """
    check_roller_profile(params)
    psi_arr = _checked_psi(params, psi)
    R, g, e = params.r, params.gamma, roller_offset(params)
    sg, cg = math.sin(g), math.cos(g)
    s, c, t = np.sin(psi_arr), np.cos(psi_arr), np.tan(psi_arr)
    sigma = R * s * sg + e * t * cg**2 / sg
    rho = np.sqrt((R * c - e) ** 2 + cg**2 * (R * s - e * t) ** 2)
    return sigma, rho


def roller_profile_slope(params: VehicleParams, psi: npt.ArrayLike) -> np.ndarray:
    """d sigma / d psi = R cos(psi) sin(gamma) + e cos^2(gamma) / (sin(gamma) cos^2(psi)) [m].

    Positive everywhere, so sigma is a valid axial coordinate over the whole roller.
    """
    psi_arr = _checked_psi(params, psi)
    R, g, e = params.r, params.gamma, roller_offset(params)
    sg, cg = math.sin(g), math.cos(g)
    return R * np.cos(psi_arr) * sg + e * cg**2 / (sg * np.cos(psi_arr) ** 2)


def roller_half_length(params: VehicleParams) -> float:
    """Half the axial length of one roller, sigma(pi/n) [m]: each roller covers
    psi in [-pi/n, pi/n]."""
    sigma, _ = roller_profile(params, roller_half_angle(params))
    return float(sigma)


@dataclasses.dataclass(frozen=True)
class RollerMassProperties:
    """Mass properties of one solid, uniform roller of revolution with the exact profile.

    Attributes:
      mass: Roller mass m_roller [kg].
      length: Axial length 2 sigma(pi/n) [m].
      volume: Volume pi int rho^2 dsigma [m^3].
      density: mass / volume [kg/m^3].
      radius_mid: Radius at the middle, rho(0) = rho_mid [m].
      radius_end: Radius at the flat end faces, rho(pi/n) [m].
      I_axial: Moment of inertia about the roller's own axis,
        (pi/2) density int rho^4 dsigma [kg m^2].
      I_transverse: Moment of inertia about a transverse axis through the roller's centre,
        pi density int rho^2 (rho^2/4 + sigma^2) dsigma [kg m^2].
    """

    mass: float
    length: float
    volume: float
    density: float
    radius_mid: float
    radius_end: float
    I_axial: float
    I_transverse: float

    def __post_init__(self) -> None:
        for name in ("mass", "length", "volume", "density", "radius_mid", "radius_end",
                     "I_axial", "I_transverse"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(name, value, "must be a finite number > 0")


def roller_mass_properties(params: VehicleParams, *, nodes: int = 64) -> RollerMassProperties:
    """Mass properties of one roller by Gauss-Legendre quadrature in psi.

    Substituting sigma = sigma(psi), dsigma = sigma'(psi) dpsi, over psi in [-pi/n, pi/n]:
    V = pi int rho^2 sigma' dpsi, I_axial = (pi/2) (m/V) int rho^4 sigma' dpsi,
    I_transverse = pi (m/V) int rho^2 (rho^2/4 + sigma^2) sigma' dpsi (a stack of thin discs,
    each with its own transverse inertia rho^2/4 per unit mass plus the parallel-axis
    sigma^2). The integrands are analytic on the interval, so 64 nodes give the values to
    rounding.

    Args:
      params: Vehicle parameters (``r``, ``gamma``, ``rho_mid``, ``n_rollers``,
        ``m_roller``).
      nodes: Number of Gauss-Legendre nodes (>= 2).
    """
    check_integer("nodes", nodes, 2)
    h = roller_half_angle(params)
    x, wq = np.polynomial.legendre.leggauss(nodes)
    psi = h * x
    wq = h * wq
    sigma, rho = roller_profile(params, psi)
    ds = roller_profile_slope(params, psi)
    volume = math.pi * float(np.sum(wq * rho**2 * ds))
    density = params.m_roller / volume
    I_axial = 0.5 * math.pi * density * float(np.sum(wq * rho**4 * ds))
    I_transverse = math.pi * density * float(np.sum(wq * rho**2 * (rho**2 / 4 + sigma**2) * ds))
    sigma_end, rho_end = roller_profile(params, h)
    return RollerMassProperties(
        mass=params.m_roller,
        length=2.0 * float(sigma_end),
        volume=volume,
        density=density,
        radius_mid=params.rho_mid,
        radius_end=float(rho_end),
        I_axial=I_axial,
        I_transverse=I_transverse,
    )
