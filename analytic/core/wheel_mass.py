"""One wheel assembly split into hub, rollers and hinge armature, as the contact model builds it.

The reduced model knows a wheel by its totals m_w, I_w (spin) and I_wz (about a vertical
axis through its centre). The contact model and the rigid finite-roller model
(:mod:`analytic.finite_rollers`) need the parts. Wheel frame {W}: x along the outward axle.
Roller k sits at wheel angle beta_k = 2 pi k / n (the ring's own phase does not change its
inertia) with centre c_k = Rx(beta_k) (0, 0, -e), e = r - rho_mid, and axis
a_k = Rx(beta_k) (cos gamma, sin gamma, 0). Each roller is a solid of revolution of the exact
profile, with own-axis inertia A and transverse inertia T
(:func:`analytic.core.rollers.roller_mass_properties`). The ring of n rollers about the wheel
centre::

    I_ring = sum_k [A a_k a_k^T + T (1 - a_k a_k^T) + m (|c_k|^2 1 - c_k c_k^T)]

is diagonal for n >= 3, with I_ring,xx = n (A cos^2 g + T sin^2 g + 0) and
I_ring,yy = I_ring,zz. The hub takes the remainder: mass m_w - n m, spin I_w - I_ring,xx,
transverse I_wz - I_ring,yy. A disc wheel (I_wz = I_w / 2) is the flat limit of the
triangle inequality and a ring of rollers with length is thicker than flat, so the hub is
made exactly flat (I_hub,xx = 2 I_hub,yy) and the rest of the spin inertia becomes hinge
armature (a rotor inertia that only spins). Totals stay exactly m_w, I_w, I_wz.

The contact model (``mecanum_mj.model.geometry``) splits its wheels here too, with A and T
of its revolved roller mesh; the exact-profile quadrature of :func:`wheel_mass` is what the
mesh approximates.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.core.rollers import roller_mass_properties, roller_offset

ARMATURE_MARGIN = 1e-4
"""Relative margin by which the hub is kept flatter than flat, for 6-digit XML round-off."""


@dataclasses.dataclass(frozen=True)
class WheelMass:
    """Mass properties of one wheel assembly split into hub and rollers, in {W}.

    Attributes:
      roller_mass: Mass of one roller m [kg].
      roller_axial: One roller's inertia about its own axis, A [kg m^2].
      roller_transverse: One roller's inertia about a transverse axis through its centre,
        T [kg m^2].
      ring_spin: All rollers' inertia about the axle (x) [kg m^2].
      ring_perp: All rollers' inertia about a perpendicular axis through the wheel centre
        (y or z; equal for n >= 3) [kg m^2].
      hub_mass: m_w - n m [kg].
      hub_inertia: Hub body inertia (x, y, z) [kg m^2].
      armature: Spin inertia carried as hinge armature [kg m^2].
    """

    roller_mass: float
    roller_axial: float
    roller_transverse: float
    ring_spin: float
    ring_perp: float
    hub_mass: float
    hub_inertia: tuple[float, float, float]
    armature: float


def ring_inertia(params: VehicleParams, axial: float, transverse: float) -> np.ndarray:
    """I_ring of the module doc for rollers of inertia (A, T): shape (3, 3) [kg m^2]."""
    n = params.n_rollers
    beta = 2.0 * math.pi * np.arange(n) / n
    c, s = np.cos(beta), np.sin(beta)
    g, e, m = params.gamma, roller_offset(params), params.m_roller
    axis = np.stack([np.full(n, math.cos(g)), math.sin(g) * c, math.sin(g) * s], axis=-1)
    centre = np.stack([np.zeros(n), e * s, -e * c], axis=-1)
    aa = np.einsum("ki,kj->kij", axis, axis)
    own = axial * aa + transverse * (np.eye(3) - aa)
    shift = m * (np.einsum("ki,ki->k", centre, centre)[:, None, None] * np.eye(3)
                 - np.einsum("ki,kj->kij", centre, centre))
    ring: np.ndarray = np.sum(own + shift, axis=0)
    return ring


def split_wheel_mass(params: VehicleParams, axial: float, transverse: float) -> WheelMass:
    """Split (m_w, I_w, I_wz) into rollers of inertia (A, T), hub and armature.

    Raises:
      ParameterError: the rollers are heavier than the wheel's inertia allows.
    """
    ring = ring_inertia(params, axial, transverse)
    ring_spin = float(ring[0, 0])
    ring_perp = float(0.5 * (ring[1, 1] + ring[2, 2]))
    hub_spin = params.I_w - ring_spin
    hub_perp = params.I_wz - ring_perp
    m = params.m_roller
    if hub_spin <= 0 or hub_perp <= 0:
        limit = m * min(params.I_w / ring_spin, params.I_wz / ring_perp)
        raise ParameterError("m_roller", m, f"rollers too heavy for I_w={params.I_w:g}, "
                             f"I_wz={params.I_wz:g} kg m^2: must be < {limit:.6g} kg")
    hub_x = min(hub_spin, 2.0 * hub_perp * (1.0 - ARMATURE_MARGIN))
    return WheelMass(
        roller_mass=m,
        roller_axial=axial,
        roller_transverse=transverse,
        ring_spin=ring_spin,
        ring_perp=ring_perp,
        hub_mass=params.m_w - params.n_rollers * m,
        hub_inertia=(hub_x, hub_perp, hub_perp),
        armature=hub_spin - hub_x,
    )


def wheel_mass(params: VehicleParams) -> WheelMass:
    """The wheel split with exact-profile rollers (:func:`roller_mass_properties`)."""
    props = roller_mass_properties(params)
    return split_wheel_mass(params, props.I_axial, props.I_transverse)
