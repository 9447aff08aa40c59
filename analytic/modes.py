"""Table 2 of the seed as data: the ten modes of operation, and a batched run of all of them.

The seed's Table 2 gives the sign of each wheel's torque (positive clockwise looking
outward) for ten motions. N, S, E, W and the four diagonals agree with Eq. (1). Its two
rotation rows are swapped (erratum 6 of docs/errata.md): Eq. (1) gives
r phidot = -(a + b) thetadot (1, 1, 1, 1), so counter-clockwise yaw (thetadot > 0, Z up) is
(-, -, -, -), which the table labels CW. :attr:`Mode.signs` holds the corrected pattern,
:attr:`Mode.printed_signs` the printed one. The torque of a mode at magnitude T is
T * signs (0 on undriven wheels).

The sign patterns are the seed's, whatever the vehicle's roller layout; what a pattern does
on a given vehicle follows from Eq. (1) (:func:`mode_effect`): the generalized force
F = J_R^T signs per unit torque gives the translation direction (F_u, F_v) and the rotation
sense sgn(F_w). On the ``x`` layout east and west swap, north and south stay, the diagonals
mirror across Y_R, and the rotation patterns turn the other way with the lever |a - b|
instead of a + b.
"""

from __future__ import annotations

import dataclasses
import math
import types
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.samples import Samples
from analytic.finite_rollers import DEFAULT_DT, simulate_finite_rollers
from analytic.finite_rollers import MODEL_NAME as FINITE_ROLLERS
from analytic.reduced.dynamics import body_model
from analytic.reduced.forms import ModelForm, get_form
from analytic.reduced.integrate import simulate
from analytic.reduced.kinematics import body_jacobian

_S = math.sqrt(0.5)


@dataclasses.dataclass(frozen=True)
class Mode:
    """One row of Table 2.

    Attributes:
      name: Identifier, e.g. ``"north_east"``.
      label: The printed label, e.g. ``"NE"``, ``"CW rotation"``.
      printed_signs: The printed torque signs, wheels 1..4 (+1, -1 or 0).
      signs: The signs that produce the named motion by Eq. (1).
      direction: Expected unit direction of travel in {R} (x right, y forward), (0, 0) for
        rotations.
      yaw: Expected sign of the yaw rate: +1 counter-clockwise, -1 clockwise, 0 none.
    """

    name: str
    label: str
    printed_signs: tuple[int, int, int, int]
    signs: tuple[int, int, int, int]
    direction: tuple[float, float]
    yaw: int

    def __post_init__(self) -> None:
        for field in ("printed_signs", "signs"):
            value = getattr(self, field)
            if len(value) != NUM_WHEELS or any(s not in (-1, 0, 1) for s in value):
                raise ParameterError(field, value, "needs 4 signs, each -1, 0 or +1")
        if self.yaw not in (-1, 0, 1):
            raise ParameterError("yaw", self.yaw, "must be -1, 0 or +1")

    @property
    def swapped(self) -> bool:
        """True where the printed row differs from the corrected one (the rotations)."""
        return self.printed_signs != self.signs

    def torque(self, magnitude: float) -> np.ndarray:
        """Wheel torques T * signs, shape (4,) [N m]."""
        if not (isinstance(magnitude, (int, float)) and math.isfinite(magnitude)):
            raise ParameterError("magnitude", magnitude, "must be a finite number [N m]")
        return float(magnitude) * np.asarray(self.signs, dtype=float)


_TABLE = (
    Mode("north", "N", (-1, 1, 1, -1), (-1, 1, 1, -1), (0.0, 1.0), 0),
    Mode("south", "S", (1, -1, -1, 1), (1, -1, -1, 1), (0.0, -1.0), 0),
    Mode("east", "E", (1, 1, -1, -1), (1, 1, -1, -1), (1.0, 0.0), 0),
    Mode("west", "W", (-1, -1, 1, 1), (-1, -1, 1, 1), (-1.0, 0.0), 0),
    Mode("north_east", "NE", (0, 1, 0, -1), (0, 1, 0, -1), (_S, _S), 0),
    Mode("north_west", "NW", (-1, 0, 1, 0), (-1, 0, 1, 0), (-_S, _S), 0),
    Mode("south_west", "SW", (0, -1, 0, 1), (0, -1, 0, 1), (-_S, -_S), 0),
    Mode("south_east", "SE", (1, 0, -1, 0), (1, 0, -1, 0), (_S, -_S), 0),
    Mode("rotate_cw", "CW rotation", (-1, -1, -1, -1), (1, 1, 1, 1), (0.0, 0.0), -1),
    Mode("rotate_ccw", "CCW rotation", (1, 1, 1, 1), (-1, -1, -1, -1), (0.0, 0.0), 1),
)

MODES: Mapping[str, Mode] = types.MappingProxyType({m.name: m for m in _TABLE})
"""The ten modes of Table 2 by name, in the table's order."""

MODE_NAMES: tuple[str, ...] = tuple(MODES)
"""The mode names in Table 2's order."""


def get_mode(name: str | Mode) -> Mode:
    """The :class:`Mode` called ``name``; the error lists the valid names."""
    if isinstance(name, Mode):
        return name
    if isinstance(name, str) and name in MODES:
        return MODES[name]
    raise ParameterError("mode", name, f"must be one of {', '.join(MODE_NAMES)}")


_COMPASS = {"N": (0.0, 1.0), "NE": (_S, _S), "E": (1.0, 0.0), "SE": (_S, -_S),
            "S": (0.0, -1.0), "SW": (-_S, -_S), "W": (-1.0, 0.0), "NW": (-_S, _S)}
"""Table 2's eight translation directions in {R} (x right, y forward)."""

_ZERO = 1e-9
"""Relative size below which a generalized-force component counts as 0: the named
layouts give exact zeros, a mixed one rounding residue of about 1e-16."""


@dataclasses.dataclass(frozen=True)
class ModeEffect:
    """What one Table 2 sign pattern does on one vehicle, from Eq. (1).

    Attributes:
      mode: Mode name (the pattern's Table 2 name, e.g. ``"east"``).
      label: Table 2's label for the pattern.
      layout: The vehicle's layout name (``VehicleParams.layout_name``).
      force: Generalized force in {R}, F = J_R^T signs per unit wheel torque, shape (3,)
        [N per N m, N per N m, N m per N m].
      acceleration: Robot-frame acceleration from rest at 1 N m per driven wheel,
        M^-1 F of the ``corrected`` form, shape (3,) [m/s^2, m/s^2, rad/s^2].
      direction: Unit translation direction in {R} (x right, y forward), (0, 0) if none.
      compass: Table 2's name of ``direction`` (``"N"``, ``"NE"``, ...), its angle from
        X_R in degrees if it is none of them, or ``""`` for no translation.
      yaw: Rotation sense: +1 counter-clockwise, -1 clockwise, 0 none.
      as_labelled: Whether the pattern does what Table 2 names it for (direction and
        rotation sense of :class:`Mode`).
    """

    mode: str
    label: str
    layout: str
    force: tuple[float, float, float]
    acceleration: tuple[float, float, float]
    direction: tuple[float, float]
    compass: str
    yaw: int
    as_labelled: bool

    @property
    def motion(self) -> str:
        """A short phrase: ``"E"``, ``"CCW"``, ``"N + CW"`` or ``"none"``."""
        turn = {1: "CCW", -1: "CW", 0: ""}[self.yaw]
        parts = [p for p in (self.compass, turn) if p]
        return " + ".join(parts) if parts else "none"


def _compass(direction: np.ndarray) -> str:
    for name, d in _COMPASS.items():
        if float(np.dot(direction, d)) > 1.0 - 1e-12:
            return name
    return f"{math.degrees(math.atan2(direction[1], direction[0])):.1f} deg"


def mode_effect(params: VehicleParams, mode: str | Mode) -> ModeEffect:
    """What the pattern of ``mode`` does on ``params``' vehicle (see :class:`ModeEffect`).

    From Eq. (1) alone: F = J_R^T signs (virtual work of the wheel torques); a translation
    where (F_u, F_v) is not 0 (relative to |F|), a rotation where F_w is not 0. For a named
    layout and a centred chassis M is diagonal with m11 = m22, so the acceleration from
    rest points the same way; a mixed layout couples M, and ``acceleration`` shows it.
    """
    m = get_mode(mode)
    signs = np.asarray(m.signs, dtype=float)
    F = signs @ body_jacobian(params)
    scale = float(np.max(np.abs(F))) if np.any(F) else 1.0
    planar = F[:2].copy()
    planar[np.abs(planar) <= _ZERO * scale] = 0.0
    norm = float(np.linalg.norm(planar))
    direction = planar / norm if norm > 0.0 else np.zeros(2)
    yaw = 0 if abs(F[2]) <= _ZERO * scale else int(math.copysign(1.0, F[2]))
    compass = _compass(direction) if norm > 0.0 else ""
    if compass in _COMPASS:  # one of Table 2's eight: its unit vector exactly, not re-rounded
        direction = np.array(_COMPASS[compass])
    acc = body_model(params, "corrected").M_inv @ F
    expected = np.asarray(m.direction)
    same_direction = (norm == 0.0 and not np.any(expected)) or (
        norm > 0.0 and float(np.dot(direction, expected)) > 1.0 - 1e-12)
    return ModeEffect(
        mode=m.name, label=m.label, layout=params.layout_name,
        force=(float(F[0]), float(F[1]), float(F[2])),
        acceleration=(float(acc[0]), float(acc[1]), float(acc[2])),
        direction=(float(direction[0]), float(direction[1])), compass=compass, yaw=yaw,
        as_labelled=bool(same_direction and yaw == m.yaw))


def mode_effects(params: VehicleParams, modes: Sequence[str | Mode] = MODE_NAMES,
                 ) -> list[ModeEffect]:
    """:func:`mode_effect` of every mode (default all ten, Table 2's order)."""
    return [mode_effect(params, m) for m in modes]


def format_mode_effects(effects: Sequence[ModeEffect]) -> str:
    """A fixed-width table: pattern, Table 2 label, what it does, accelerations at 1 N m."""
    head = (f"{'pattern':<11} {'signs':<14} {'Table 2':<13} {'layout':<11} {'does':<17} "
            f"{'a [m/s^2]':>10} {'yaw acc [rad/s^2]':>18}  as labelled")
    lines = [head, "-" * len(head)]
    for e in effects:
        signs = "(" + ",".join(f"{s:+d}" if s else "0" for s in MODES[e.mode].signs) + ")"
        acc = math.hypot(e.acceleration[0], e.acceleration[1])
        lines.append(f"{e.mode:<11} {signs:<14} {e.label:<13} {e.layout:<11} {e.motion:<17} "
                     f"{acc:>10.4f} {e.acceleration[2]:>+18.4f}  "
                     f"{'yes' if e.as_labelled else 'NO'}")
    return "\n".join(lines)


@dataclasses.dataclass(frozen=True)
class ModeRecord:
    """The end state of one mode run from rest with one form.

    Attributes:
      mode: Mode name.
      label: Printed label of the mode.
      form: Form name (:attr:`ModelForm.name`), or ``finite_rollers`` for the rigid model.
      torque: Torque magnitude T [N m].
      t_end: Duration [s].
      q: Final pose (x, y, theta) [m, m, rad].
      qdot: Final inertial velocity [m/s, m/s, rad/s].
      nu: Final robot-frame velocity (u, v, w).
      phidot: Final wheel speeds [rad/s].
      speed: Final planar speed |(xdot, ydot)| [m/s].
      heading_error_deg: Angle between the final velocity in {R} and the mode's expected
        direction [deg] (None for rotations).
    """

    mode: str
    label: str
    form: str
    torque: float
    t_end: float
    q: tuple[float, float, float]
    qdot: tuple[float, float, float]
    nu: tuple[float, float, float]
    phidot: tuple[float, float, float, float]
    speed: float
    heading_error_deg: float | None

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (lists for vectors)."""
        out = dataclasses.asdict(self)
        for key in ("q", "qdot", "nu", "phidot"):
            out[key] = list(out[key])
        return out


def run_modes(
    forms: Sequence[str | ModelForm] = ("lin_shih", "corrected"),
    *,
    params: VehicleParams = VehicleParams(),  # noqa: B008
    torque: float = 0.5,
    duration: float = 2.0,
    dt: float = 1e-3,
    modes: Sequence[str | Mode] = MODE_NAMES,
) -> list[ModeRecord]:
    """Run every mode from rest for every form in one batched :func:`simulate` call.

    Args:
      forms: Form names or :class:`ModelForm` objects.
      params: The vehicle.
      torque: Torque magnitude T per driven wheel [N m].
      duration: Run time, a whole number of steps [s].
      dt: Time step [s].
      modes: Which modes (default all ten, in Table 2's order).

    Returns:
      One :class:`ModeRecord` per (mode, form), modes outer, forms inner.
    """
    if isinstance(forms, (str, ModelForm)):
        forms = [forms]
    form_list = [get_form(f) for f in forms]
    mode_list = [get_mode(m) for m in modes]
    if not form_list or not mode_list:
        raise ParameterError("forms" if not form_list else "modes", [],
                             "needs at least one entry")
    _check_torque(torque)
    pairs = [(m, f) for m in mode_list for f in form_list]
    taus = np.stack([m.torque(torque) for m, _ in pairs])
    traj = simulate(params, [f for _, f in pairs], taus, t_end=duration, dt=dt,
                    decimation=max(1, round(duration / dt)))
    return _end_records([(m, f.name) for m, f in pairs], traj, torque)


def run_finite_roller_modes(
    *,
    params: VehicleParams = VehicleParams(),  # noqa: B008
    torque: float = 0.5,
    duration: float = 2.0,
    modes: Sequence[str | Mode] = MODE_NAMES,
) -> list[ModeRecord]:
    """Run every mode from rest on the rigid finite-roller model
    (:func:`analytic.finite_rollers.simulate_finite_rollers`, its default step, all modes
    as one batch), the reference the reduced forms of :func:`run_modes` are measured
    against.

    Args:
      params: The vehicle.
      torque: Torque magnitude T per driven wheel [N m].
      duration: Run time, a whole number of the model's steps [s].
      modes: Which modes (default all ten, in Table 2's order).

    Returns:
      One :class:`ModeRecord` per mode, its ``form`` the model's name.
    """
    mode_list = [get_mode(m) for m in modes]
    if not mode_list:
        raise ParameterError("modes", [], "needs at least one entry")
    _check_torque(torque)
    run = simulate_finite_rollers(params, np.stack([m.torque(torque) for m in mode_list]),
                                  t_end=duration, decimation=max(1, round(duration / DEFAULT_DT)))
    return _end_records([(m, FINITE_ROLLERS) for m in mode_list], run.trajectory, torque)


def _check_torque(torque: float) -> None:
    if not (isinstance(torque, (int, float)) and math.isfinite(torque)):
        raise ParameterError("torque", torque, "must be a finite number [N m]")


def _end_records(runs: Sequence[tuple[Mode, str]], traj: Samples,
                 torque: float) -> list[ModeRecord]:
    """The last sample of each batch entry of ``traj`` as a :class:`ModeRecord`."""
    records = []
    for b, (mode, model) in enumerate(runs):
        q, qdot, nu = traj.q[b, -1], traj.qdot[b, -1], traj.nu[b, -1]
        err = None
        if mode.yaw == 0:
            d = np.asarray(mode.direction)
            vel = nu[:2]
            cosang = float(np.dot(vel, d) / max(np.linalg.norm(vel), 1e-300))
            err = math.degrees(math.acos(min(1.0, max(-1.0, cosang))))
        records.append(ModeRecord(
            mode=mode.name, label=mode.label, form=model, torque=float(torque),
            t_end=float(traj.t[-1]), q=tuple(map(float, q)),  # type: ignore[arg-type]
            qdot=tuple(map(float, qdot)), nu=tuple(map(float, nu)),  # type: ignore[arg-type]
            phidot=tuple(map(float, traj.phidot[b, -1])),  # type: ignore[arg-type]
            speed=float(math.hypot(qdot[0], qdot[1])), heading_error_deg=err))
    return records
