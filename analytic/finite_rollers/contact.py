"""The floor contact of one exact-profile roller in closed form, with its psi-derivatives.

Wheel frame {W} of wheel i (as in :mod:`analytic.reduced.roller_terms`): X_w = eps_i X_R along the
outward axle, Y_w = eps_i Y_R, Z_w = Z_R. The roller whose middle is at the bottom at
psi = 0 has the unit axis a(psi) = (cos g, s_i sin g cos psi, s_i sin g sin psi), s_i = +-1 its
handedness (``VehicleParams.handedness``); psi is the wheel angle from that roller's middle.
For the exact (Gfrerrer) profile the floor contact is P = (x_c(psi), 0, -R) from the wheel
centre, with, writing a_p = |(a_x, a_y)| = sqrt(cos^2 g + sin^2 g cos^2 psi)::

    x_c    = s cos g (rho sin g sin psi / a_p - sigma_G)        (contact shift along the axle)
    lat    = a_x / a_y = s cos g / (sin g cos psi)               (1 / tan of the effective angle)
    spin   = a_p / (a_y rho) = s a_p / (sin g cos psi rho)       (roller spin per V_X)
    a_z    = s sin g sin psi                                     (vertical part of the axis)

(sigma_G, rho) the profile of :func:`analytic.core.rollers.roller_profile`. No slip at P, in both
floor directions, with (V_X, V_Y) the wheel centre's velocity in {W}, w the yaw rate,
phidot the wheel speed and chi the roller's spin relative to the hub::

    R phidot = -V_Y - w x_c - lat V_X,     chidot = spin V_X.                        (C)

The first is the component along the axis' floor projection (the roller cannot move P
that way), the second the one across it. The derivatives d/dpsi are written out (checked
against finite differences in the tests); they give the rate terms of the constraint.
:func:`contact_scalars` is the compiled form the integrator calls per wheel;
:func:`contact_terms` takes psi of any shape broadcastable with the handedness s. Both
extend analytically past |psi| = pi/n (an integrator's trial step may look a little beyond).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.rollers import roller_offset
from analytic.finite_rollers.jit import compiled, internal


def check_roller_phases(params: VehicleParams, phases: npt.ArrayLike) -> np.ndarray:
    """Validated roller-ring phases, shape (..., 4) [rad].

    The phase of wheel i is the wheel angle of its roller 0 from the bottom at phi_i = 0, as
    in ``mecanum_mj.model.geometry.roller_frames``; any finite value is valid (it acts modulo
    2 pi / n).
    """
    arr = np.asarray(phases, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != NUM_WHEELS:
        raise ParameterError("phases", arr.shape,
                             f"must have shape ({NUM_WHEELS},) or (batch, {NUM_WHEELS}) [rad]")
    if not np.all(np.isfinite(arr)):
        raise ParameterError("phases", arr.tolist() if arr.size <= 8 else "non-finite entries",
                             "every phase must be finite [rad]")
    del params
    return arr


@dataclasses.dataclass(frozen=True, eq=False)
class ContactTerms:
    """The scalars of (C) and their derivatives in psi, each of the shape of psi.

    Attributes:
      x_c, lat, spin, a_z: As in the module doc [m, 1, 1/m, 1].
      d_x_c, d_lat, d_spin, d_a_z: Their derivatives d/dpsi [m/rad, 1/rad, 1/(m rad), 1/rad].
    """

    x_c: np.ndarray
    lat: np.ndarray
    spin: np.ndarray
    a_z: np.ndarray
    d_x_c: np.ndarray
    d_lat: np.ndarray
    d_spin: np.ndarray
    d_a_z: np.ndarray


def contact_terms(params: VehicleParams, psi: npt.ArrayLike,
                  handedness: npt.ArrayLike) -> ContactTerms:
    """x_c, lat, spin, a_z of (C) and their psi-derivatives.

    Args:
      params: Vehicle (``r``, ``gamma``, ``rho_mid``).
      psi: Wheel angle from the contact roller's middle, any shape [rad], |psi| < pi/2.
      handedness: s, broadcastable with ``psi`` (e.g. (4,) for (..., 4) angles).
    """
    p = np.asarray(psi, dtype=float)
    s = np.asarray(handedness, dtype=float)
    p, s = np.broadcast_arrays(p, s)
    g = params.gamma
    table = contact_table(params.r, math.sin(g), math.cos(g), roller_offset(params),
                          np.ascontiguousarray(s.ravel()), np.ascontiguousarray(p.ravel()))
    x_c, lat, spin, a_z, d_x_c, d_lat, d_spin, d_a_z = (row.reshape(p.shape) for row in table)
    return ContactTerms(x_c=x_c, lat=lat, spin=spin, a_z=a_z, d_x_c=d_x_c, d_lat=d_lat,
                        d_spin=d_spin, d_a_z=d_a_z)


@internal
def contact_scalars(R: float, sg: float, cg: float, e: float, s: float, psi: float
                    ) -> tuple[float, float, float, float, float, float, float, float]:
    """(x_c, lat, spin, a_z, d_x_c, d_lat, d_spin, d_a_z) of (C) at one psi
    (:func:`analytic.finite_rollers.contact.contact_terms` has the equations)."""
    sn, c = np.sin(psi), np.cos(psi)
    t = sn / c
    sigma = R * sn * sg + e * t * cg * cg / sg
    d_sigma = R * c * sg + e * cg * cg / (sg * c * c)
    f1 = R * c - e
    f2 = R * sn - e * t
    rho = np.sqrt(f1 * f1 + cg * cg * f2 * f2)
    d_rho = (-f1 * R * sn + cg * cg * f2 * (R * c - e / (c * c))) / rho
    ap = np.sqrt(cg * cg + sg * sg * c * c)
    d_ap = -sg * sg * c * sn / ap
    q = rho * sn / ap
    d_q = (d_rho * sn + rho * c) / ap - q * d_ap / ap
    x_c = s * cg * (sg * q - sigma)
    d_x_c = s * cg * (sg * d_q - d_sigma)
    lat = s * cg / (sg * c)
    d_lat = lat * t
    spin = s * ap / (sg * c * rho)
    d_spin = spin * (d_ap / ap + t - d_rho / rho)
    a_z = s * sg * sn
    d_a_z = s * sg * c
    return x_c, lat, spin, a_z, d_x_c, d_lat, d_spin, d_a_z


@compiled
def contact_table(R: float, sg: float, cg: float, e: float, s: np.ndarray, psi: np.ndarray
                  ) -> np.ndarray:
    """:func:`contact_scalars` of flat arrays s, psi (N,): shape (8, N)."""
    out = np.empty((8, psi.size))
    for j in range(psi.size):
        terms = contact_scalars(R, sg, cg, e, s[j], psi[j])
        for k in range(8):
            out[k, j] = terms[k]
    return out
