"""Mecanum wheel geometry of the contact model: roller poses, meshes, mass properties,
collision shapes and the wheel's rolling envelope, computed once per (vehicle, contact
settings) by :func:`wheel_geometry`.

Wheel frame {W} (every wheel alike): origin at the wheel centre, x along the outward axle
(the hinge axis, so a positive angle is clockwise looking outward), z up, y = z x x.
Roller k sits at wheel angle beta_k = phase + 2 pi k / n: its centre is
Rx(beta_k) (0, 0, -e), e = r - rho_mid, and its axis is Rx(beta_k) u_b with
u_b = (cos gamma, s sin gamma, 0) the axis of the roller at the bottom; the handedness
s = -1 on wheels 1 and 3 and +1 on wheels 2 and 4 gives the ground-contact axes of the
conventions of docs/errata.md ((1,-1)/sqrt2 on wheels 1, 3 and (1,1)/sqrt2 on wheels 2, 4 in
{R}).
The builder takes s from ``VehicleParams.handedness`` (``x`` layout: the opposite signs).

The rollers' surface is the exact profile of :mod:`analytic.core.rollers` (Gfrerrer 2008),
the one the reduced model's roller terms use; each roller covers psi in [-pi/n, pi/n].
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import numpy.typing as npt
import scipy.optimize
import trimesh

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.rollers import roller_offset, roller_profile
from analytic.core.wheel_mass import WheelMass, split_wheel_mass
from mecanum_mj.model.params import ContactParams


def _axis_bottom(params: VehicleParams, s: int) -> np.ndarray:
    return np.array([math.cos(params.gamma), s * math.sin(params.gamma), 0.0])


def _rot_x(angle: npt.ArrayLike) -> np.ndarray:
    """Rotation matrices about x, shape (..., 3, 3)."""
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((*angle.shape, 3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1] = c
    out[..., 1, 2] = -s
    out[..., 2, 1] = s
    out[..., 2, 2] = c
    return out


def roller_alignment(params: VehicleParams, s: int) -> np.ndarray:
    """Rotation (3, 3) from a roller's own frame (axis = local z) to {W} at the bottom."""
    u = _axis_bottom(params, s)
    z = np.array([0.0, 0.0, 1.0])
    return np.column_stack([z, np.cross(u, z), u])


def roller_frames(params: VehicleParams, s: int, phase: float) -> tuple[np.ndarray, np.ndarray]:
    """Poses of a wheel's rollers in {W} at wheel angle 0.

    Args:
      params: Vehicle.
      s: Handedness, -1 or +1 (``VehicleParams.handedness`` of the wheel).
      phase: Wheel angle of roller 0 from the bottom [rad].

    Returns:
      (centres (n, 3) [m], rotations (n, 3, 3)) of the rollers' own frames.
    """
    n = params.n_rollers
    beta = phase + 2.0 * math.pi * np.arange(n) / n
    rx = _rot_x(beta)
    centres = rx @ np.array([0.0, 0.0, -roller_offset(params)])
    return centres, rx @ roller_alignment(params, s)


def roller_phases(params: VehicleParams, contact: ContactParams) -> tuple[float, ...]:
    """Phase of each wheel's roller ring, wheels 1..4 [rad].

    ``in_phase``: 0 on every wheel (a roller at the bottom at phi = 0); ``random``:
    uniform in [0, 2 pi / n) from ``contact.build.seed``.
    """
    if contact.build.roller_phase == "in_phase":
        return (0.0,) * NUM_WHEELS
    rng = np.random.default_rng(contact.build.seed)
    pitch = 2.0 * math.pi / params.n_rollers
    return tuple(float(v) for v in rng.uniform(0.0, pitch, NUM_WHEELS))


# ----------------------------------------------------------------------------- validation


def _overlap_depth(params: VehicleParams, samples: int = 24) -> float:
    """How deep neighbouring exact-profile rollers interpenetrate (> 0: overlap) [m]."""
    sig, rho = _profile_polyline(params, samples)
    ang = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
    # surface points of roller 1 in its own frame
    pts = np.stack([np.outer(rho, np.cos(ang)), np.outer(rho, np.sin(ang)),
                    np.repeat(sig[:, None], ang.size, axis=1)], axis=-1).reshape(-1, 3)
    centres, rots = roller_frames(params, 1, 0.0)
    world = pts @ rots[1].T + centres[1]
    local = (world - centres[0]) @ rots[0]
    half = sig[-1]
    radial = np.hypot(local[:, 0], local[:, 1])
    inside = np.abs(local[:, 2]) < half
    if not np.any(inside):
        return -math.inf
    allowed = np.interp(np.abs(local[inside, 2]), sig[sig >= 0], rho[sig >= 0])
    return float(np.max(allowed - radial[inside]))


def _profile_polyline(params: VehicleParams, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Profile from -L to L, (2 samples + 1,) each: axial position and radius [m]."""
    psi = np.linspace(-math.pi / params.n_rollers, math.pi / params.n_rollers, 2 * samples + 1)
    return roller_profile(params, psi)


def check_roller_fit(params: VehicleParams) -> None:
    """Raise :class:`ParameterError` unless the rollers fit the wheel without overlapping.

    Checks that the profile is a proper solid over psi in [-pi/n, pi/n] (tan(psi) finite,
    radius positive and largest in the middle) and that neighbouring rollers do not
    interpenetrate; the message gives the largest mid radius that fits.
    """
    n = params.n_rollers
    if math.pi / n >= math.pi / 2 - 1e-6:
        raise ParameterError("n_rollers", n, "must be >= 3 (each roller covers psi in "
                                             "[-pi/n, pi/n] with |psi| < pi/2)")
    psi = np.linspace(0.0, math.pi / n, 64)
    sigma, rho = roller_profile(params, psi)
    if np.any(np.diff(sigma) <= 0) or np.any(rho <= 0) or np.any(np.diff(rho) > 1e-12):
        raise ParameterError("rho_mid", params.rho_mid,
                             f"must be small enough for a convex roller (radius > 0 and "
                             f"largest in the middle) at n_rollers={n}, gamma="
                             f"{params.gamma:g}; use a smaller rho_mid or more rollers")
    if _overlap_depth(params) > 0.0:
        raise ParameterError("rho_mid", params.rho_mid,
                             f"neighbouring rollers overlap for n_rollers={n}: must be "
                             f"<= {_max_rho_mid(params):.6g} m (or use fewer rollers)")


def _max_rho_mid(params: VehicleParams) -> float:
    """Largest rho_mid (for the other parameters fixed) whose rollers do not overlap [m]."""
    lo, hi = 1e-4 * params.r, params.rho_mid
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if _overlap_depth(params.replace(rho_mid=mid)) > 0.0:
            hi = mid
        else:
            lo = mid
    return lo


# ----------------------------------------------------------------------------- meshes


def _roller_mesh(params: VehicleParams, contact: ContactParams) -> trimesh.Trimesh:
    """Watertight exact-profile roller, axis along local z, centred at the origin [m]."""
    check_roller_fit(params)
    sig, rho = _profile_polyline(params, contact.build.profile_samples)
    line = np.column_stack([np.concatenate([[0.0], rho, [0.0]]),
                            np.concatenate([[sig[0]], sig, [sig[-1]]])])
    mesh = trimesh.creation.revolve(line, sections=contact.build.roller_sections)
    mesh.merge_vertices()
    mesh.fix_normals()
    if not mesh.is_watertight or not mesh.is_volume:
        raise ParameterError("profile_samples", contact.build.profile_samples,
                             "gave a roller mesh that is not a closed volume")
    return mesh


def _hub_mesh(params: VehicleParams, contact: ContactParams) -> trimesh.Trimesh:
    """Visual hub disc, axis along local x, centred at the origin [m]."""
    clearance = roller_offset(params) - params.rho_mid
    if contact.build.hub_radius >= clearance:
        raise ParameterError("hub_radius", contact.build.hub_radius,
                             f"must be < {clearance:.6g} m (r - 2 rho_mid) to clear the rollers")
    build = contact.build
    mesh = trimesh.creation.cylinder(radius=build.hub_radius, height=build.hub_width,
                                     sections=build.roller_sections)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [0, 1, 0]))
    return mesh


# ----------------------------------------------------------------------------- mass properties


def _roller_inertia(params: VehicleParams, mesh: trimesh.Trimesh) -> tuple[float, float]:
    """(A, T): one roller's axial and transverse inertia from its mesh at mass m_roller."""
    inertia = mesh.moment_inertia * (params.m_roller / mesh.mass)
    return float(inertia[2, 2]), float(0.5 * (inertia[0, 0] + inertia[1, 1]))


def _wheel_mass(params: VehicleParams, roller: trimesh.Trimesh) -> WheelMass:
    """Split the reduced model's wheel (m_w, I_w, I_wz) into rollers and hub
    (:func:`analytic.core.wheel_mass.split_wheel_mass`), the rollers with their mesh inertia at
    mass m_roller."""
    return split_wheel_mass(params, *_roller_inertia(params, roller))


# ----------------------------------------------------------------------------- collision


@dataclasses.dataclass(frozen=True)
class CollisionShape:
    """A roller's collision geom in the roller's own frame (axis = local z).

    Attributes:
      kind: MuJoCo geom type name: ``"ellipsoid"``, ``"mesh"`` or ``"sphere"``.
      size: MuJoCo size: ellipsoid semi-axes (a, a, c), sphere (radius, 0, 0), mesh zeros [m].
    """

    kind: str
    size: tuple[float, float, float]


def curvature_ellipsoid(params: VehicleParams) -> tuple[float, float]:
    """Ellipsoid semi-axes (a, c) matching the exact profile at the roller's middle.

    The wheel envelope of an ellipsoid roller (radial semi-axis a, axial c) is
    rho_env(psi) = e cos(psi) + sqrt(a^2 + (c^2 - a^2) sin^2(gamma) sin^2(psi));
    a = rho_mid and c^2 = a^2 + a e / sin^2(gamma) make it r to second order in psi.
    """
    a = params.rho_mid
    e = roller_offset(params)
    return a, math.sqrt(a * a + a * e / math.sin(params.gamma) ** 2)


def ellipsoid_envelope(params: VehicleParams, a: float, c: float, psi: npt.ArrayLike
                       ) -> np.ndarray:
    """Depth of one ellipsoid roller's lowest point below the axle at roller angle psi [m]."""
    psi = np.asarray(psi, dtype=float)
    e = roller_offset(params)
    w3 = math.sin(params.gamma) * np.sin(psi)
    return e * np.cos(psi) + np.sqrt(a * a + (c * c - a * a) * w3 * w3)


@functools.lru_cache(maxsize=64)
def fitted_ellipsoid(params: VehicleParams) -> tuple[float, float]:
    """Ellipsoid semi-axes (a, c) minimising max |rho_env(psi) - r| over |psi| <= pi/n.

    Minimax (Chebyshev) fit of :func:`ellipsoid_envelope` to the wheel radius, started
    from :func:`curvature_ellipsoid`; the error of the curvature match grows like psi^4,
    and the minimax fit spreads it evenly over the roller, about a quarter the ripple.
    """
    psi = np.linspace(0.0, math.pi / params.n_rollers, 401)

    def worst(x: np.ndarray) -> float:
        return float(np.max(np.abs(ellipsoid_envelope(params, x[0], x[1], psi) - params.r)))

    a0, c0 = curvature_ellipsoid(params)
    res = scipy.optimize.minimize(worst, np.array([a0, c0]), method="Nelder-Mead",
                                  options={"xatol": 1e-12, "fatol": 1e-13, "maxiter": 4000})
    return float(res.x[0]), float(res.x[1])


def _collision_shape(params: VehicleParams, contact: ContactParams) -> CollisionShape:
    """The roller collision geom selected by ``contact.softness.collision``."""
    if contact.softness.collision == "ellipsoid_fit":
        a, c = fitted_ellipsoid(params)
        return CollisionShape("ellipsoid", (a, a, c))
    if contact.softness.collision == "ellipsoid":
        a, c = curvature_ellipsoid(params)
        return CollisionShape("ellipsoid", (a, a, c))
    if contact.softness.collision == "sphere":
        return CollisionShape("sphere", (params.rho_mid, 0.0, 0.0))
    return CollisionShape("mesh", (0.0, 0.0, 0.0))


def envelope(params: VehicleParams, contact: ContactParams, wheel_angle: npt.ArrayLike,
             *, s: int = 1, phase: float = 0.0) -> np.ndarray:
    """Lowest point of a wheel's collision shape below its axle, vs wheel angle.

    Args:
      params: Vehicle.
      contact: Contact numerics (collision option).
      wheel_angle: Wheel angles phi, shape (T,) [rad].
      s: Roller handedness (the envelope does not depend on it).
      phase: Roller ring phase [rad].

    Returns:
      Depth below the axle, shape (T,) [m]; r for a perfect wheel. The radius ripple is
      its max minus min.
    """
    phi = np.atleast_1d(np.asarray(wheel_angle, dtype=float))
    centres, rots = roller_frames(params, s, phase)
    geo = wheel_geometry(params, contact)
    shape = geo.collision
    rx = _rot_x(phi)  # (T, 3, 3)
    cz = np.einsum("tj,kj->tk", rx[:, 2, :], centres)  # z of roller centres (T, n)
    axis_z = np.einsum("tj,kj->tk", rx[:, 2, :], rots[:, :, 2])
    if shape.kind == "ellipsoid":
        a, _, c = shape.size
        depth = -cz + np.sqrt(a * a + (c * c - a * a) * axis_z**2)
    elif shape.kind == "sphere":
        depth = -cz + shape.size[0]
    else:
        hull = geo.roller_mesh.convex_hull.vertices  # (V, 3)
        local = np.einsum("kij,vj->kvi", rots, hull)  # (n, V, 3) roller verts in {W}
        z = np.einsum("tj,kvj->tkv", rx[:, 2, :], local)
        depth = -cz - np.min(z, axis=-1)
    return np.asarray(np.max(depth, axis=-1))


def ripple(params: VehicleParams, contact: ContactParams, samples: int = 2001) -> float:
    """Radius ripple of the wheel envelope, max minus min over one roller pitch [m]."""
    phi = np.linspace(0.0, 2.0 * math.pi / params.n_rollers, samples)
    env = envelope(params, contact, phi)
    return float(np.max(env) - np.min(env))


# ----------------------------------------------------------------------------- the whole wheel


@dataclasses.dataclass(frozen=True, eq=False)
class WheelGeometry:
    """Everything the builder, the logs and the tools need of one wheel, computed once.

    The meshes are shared by every caller: copy one before changing it.

    Attributes:
      roller_mesh: Watertight exact-profile roller, axis along local z, centred [m].
      hub_mesh: Visual hub disc, axis along local x, centred [m].
      mass: Mass properties split into hub and rollers (:class:`WheelMass`).
      collision: The roller collision geom (:class:`CollisionShape`).
      phases: Phase of each wheel's roller ring, wheels 1..4 [rad].
    """

    roller_mesh: trimesh.Trimesh
    hub_mesh: trimesh.Trimesh
    mass: WheelMass
    collision: CollisionShape
    phases: tuple[float, ...]


@functools.lru_cache(maxsize=16)
def wheel_geometry(params: VehicleParams, contact: ContactParams) -> WheelGeometry:
    """The wheel of ``params`` as the contact model builds it, cached per parameter pair.

    Raises:
      ParameterError: rollers that do not fit, rollers too heavy for the wheel, a hub
        that hits the rollers, a roller mesh that is not a closed volume.
    """
    roller = _roller_mesh(params, contact)
    return WheelGeometry(roller_mesh=roller, hub_mesh=_hub_mesh(params, contact),
                         mass=_wheel_mass(params, roller),
                         collision=_collision_shape(params, contact),
                         phases=roller_phases(params, contact))
