"""The runs a comparison is made on: the ten Table 2 modes, the seed's 25 s tour, a coasting
case and user profiles from CSV.

Every scenario is a :class:`Scenario`: wheel torques as a piecewise-linear
:class:`~analytic.core.profiles.TorqueProfile` (the seed's Signal Builder), a duration, the
initial state, and, where the scenario needs it, the wheel friction it is meant to be run with.
"""

from __future__ import annotations

import csv
import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError, check_range
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.profiles import TorqueProfile
from analytic.core.tables import read_time_table
from analytic.modes import MODE_NAMES, Mode, get_mode
from analytic.tracking.paths import TOUR_LEG, TOUR_LEGS, TOUR_STOP
from mecanum_mj.model.params import MAX_TORQUE

KINDS = ("mode", "tour", "coast", "csv")


CSV_COLUMNS = ("t", "tau1", "tau2", "tau3", "tau4")
"""Header of a torque-profile CSV: time [s] and the wheel torques [N m], wheels 1..4."""

TOUR_TORQUE = 0.2
"""Torque per driven wheel on the tour [N m] (the seed's Figure 6 level is not legible;
this moves the vehicle a few tenths of a metre per leg)."""
TOUR_RAMP = 0.15
"""Rise and fall time of each leg's torque [s] (a Signal Builder trapezoid)."""
TOUR_FRICTION = 2.6
"""Wheel Coulomb friction f_i on the tour [N] (axle torque r f_i = 0.172 N m).

The seed's friction values are cut off in the report; it only says that zero-torque pauses
of 0.3 to 0.4 s let the vehicle stop. With torque T per wheel held for about a leg L, a
translation leg ends at a speed proportional to (T / r - f) L and friction stops it in
(T / r - f) L / f, so the pause bounds f from below: f >= T L / (r (L + pause)), about 0.8 T / r.
At 2.6 N the corrected reduced model stops 0.24 s into every 0.4 s pause (peak speed
0.25 m/s, peak yaw rate 0.52 rad/s), leaving margin for the contact model; a test checks
that both models are at rest at the end of every pause.
"""


@dataclasses.dataclass(frozen=True, eq=False)
class Scenario:
    """One run's inputs, for both models.

    Attributes:
      name: Short name, used in file names and tables (letters, digits, ``_``, ``-``).
      kind: One of :data:`KINDS`.
      torque: Wheel torques [N m], wheels 1..4, positive clockwise looking outward.
      duration: Length of the run [s].
      q0: Initial pose (x, y, theta) of G in {I} [m, m, rad], shape (3,).
      qdot0: Initial inertial velocity (xdot, ydot, thetadot), shape (3,).
      friction: Wheel Coulomb friction f_i [N] the scenario is meant for, or None to keep
        the vehicle's own.
      mode: The Table 2 mode of a ``"mode"`` scenario, else None.
      description: One line for tables and the MCAP metadata.
      phases: Named phases as (start time [s], name), starts increasing from 0 (the
        tour's legs); empty: one phase named after the scenario (:meth:`phase_starts`).
    """

    name: str
    kind: str
    torque: TorqueProfile
    duration: float
    q0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    qdot0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    friction: tuple[float, ...] | None = None
    mode: Mode | None = None
    description: str = ""
    phases: tuple[tuple[float, str], ...] = ()

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "_-" for c in self.name):
            raise ParameterError("name", self.name, "must be letters, digits, '_' or '-'")
        if self.kind not in KINDS:
            raise ParameterError("kind", self.kind, f"must be one of {', '.join(KINDS)}")
        if not isinstance(self.torque, TorqueProfile) or self.torque.batch is not None:
            raise ParameterError("torque", type(self.torque).__name__,
                                 "must be one (unbatched) TorqueProfile")
        check_range("duration", self.duration, 0.0, 3600.0, low_open=True, unit="s")
        for field in ("q0", "qdot0"):
            value = np.asarray(getattr(self, field), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise ParameterError(field, getattr(self, field), "must be 3 finite numbers")
            value.setflags(write=False)
            object.__setattr__(self, field, value)
        if self.friction is not None:
            f = tuple(float(v) for v in self.friction)
            if len(f) != NUM_WHEELS:
                raise ParameterError("friction", self.friction, "needs 4 wheel forces [N]")
            object.__setattr__(self, "friction", f)

    def phase_starts(self) -> tuple[tuple[float, str], ...]:
        """The phases as (start time [s], name): :attr:`phases`, or the whole run as one
        phase named after the mode or the scenario."""
        if self.phases:
            return self.phases
        return ((0.0, self.mode.name if self.mode is not None else self.name),)

    def vehicle(self, params: VehicleParams) -> VehicleParams:
        """The vehicle this scenario runs: ``params`` with the scenario's friction, if any."""
        return params if self.friction is None else params.replace(f=self.friction)

    def as_dict(self) -> dict[str, Any]:
        """The scenario as JSON-ready values (numbers and lists), for ``summary.json``."""
        out: dict[str, Any] = {"name": self.name, "kind": self.kind,
                               "duration_s": float(self.duration),
                               "q0": [float(v) for v in self.q0],
                               "qdot0": [float(v) for v in self.qdot0],
                               "description": self.description}
        if self.friction is not None:
            out["friction_N"] = [float(v) for v in self.friction]
        if self.mode is not None:
            out["mode"] = self.mode.name
        return out

    def metadata(self) -> dict[str, str]:
        """The scenario as str -> str, for the MCAP metadata and summaries."""
        out = {"name": self.name, "kind": self.kind, "duration_s": f"{self.duration:g}",
               "q0": " ".join(f"{v:g}" for v in self.q0),
               "qdot0": " ".join(f"{v:g}" for v in self.qdot0),
               "description": self.description}
        if self.friction is not None:
            out["friction_N"] = " ".join(f"{v:g}" for v in self.friction)
        if self.mode is not None:
            out["mode"] = self.mode.name
        return out


def mode_scenario(mode: str | Mode, *, torque: float = 0.5, duration: float = 2.0) -> Scenario:
    """One Table 2 mode from rest: constant ``torque`` [N m] per driven wheel, with the
    mode's Eq. 1 sign pattern (the rotation rows corrected, erratum 6 of docs/errata.md)."""
    m = get_mode(mode) if isinstance(mode, str) else mode
    check_range("torque", torque, 0.0, MAX_TORQUE, low_open=True, unit="N m")
    check_range("duration", duration, 0.0, 3600.0, low_open=True, unit="s")
    return Scenario(
        name=f"mode_{m.name}", kind="mode", mode=m, duration=float(duration),
        torque=TorqueProfile.constant(m.torque(torque)),
        description=f"Table 2 mode {m.label}, {torque:g} N m per driven "
                    f"wheel, {duration:g} s from rest",
    )


def tour(*, torque: float = TOUR_TORQUE, friction: float = TOUR_FRICTION) -> Scenario:
    """The seed's 25 s "Animation 2" tour, reconstructed.

    Ten legs (:data:`TOUR_LEGS`) of :data:`TOUR_LEG` s each: the torque rises linearly to
    ``torque`` per driven wheel in :data:`TOUR_RAMP` s, holds, falls back to zero in the same
    time, and stays zero for :data:`TOUR_STOP` s, in which wheel friction ``friction`` [N]
    (on every wheel) stops the vehicle before the next leg begins.
    """
    check_range("torque", torque, 0.0, MAX_TORQUE, low_open=True, unit="N m")
    check_range("friction", friction, 0.0, 1000.0, unit="N")
    knots_t: list[float] = [0.0]
    knots_tau: list[np.ndarray] = [np.zeros(NUM_WHEELS)]
    hold = TOUR_LEG - TOUR_STOP - TOUR_RAMP
    for i, name in enumerate(TOUR_LEGS):
        start = i * TOUR_LEG
        tau = get_mode(name).torque(torque)
        for dt, value in ((TOUR_RAMP, tau), (hold, tau), (hold + TOUR_RAMP, 0 * tau),
                          (TOUR_LEG, 0 * tau)):
            knots_t.append(start + dt)
            knots_tau.append(np.asarray(value, dtype=float))
    t, idx = np.unique(np.round(knots_t, 12), return_index=True)
    return Scenario(
        name="tour", kind="tour", duration=len(TOUR_LEGS) * TOUR_LEG,
        torque=TorqueProfile(t=t, tau=np.asarray(knots_tau)[idx]),
        friction=(float(friction),) * NUM_WHEELS,
        phases=tuple((i * TOUR_LEG, name) for i, name in enumerate(TOUR_LEGS)),
        description=f"the seed's 25 s tour, {torque:g} N m per driven wheel, "
                    f"wheel friction {friction:g} N",
    )


def tour_pauses() -> list[tuple[float, float]]:
    """(start, end) times [s] of the tour's zero-torque pauses."""
    return [((i + 1) * TOUR_LEG - TOUR_STOP, (i + 1) * TOUR_LEG) for i in range(len(TOUR_LEGS))]


def coast(*, speed: float = 1.0, spin: float = 2.0, duration: float = 3.0) -> Scenario:
    """Spin and translate with zero torque and no friction (erratum 3 of docs/errata.md).

    Starts at ``speed`` [m/s] forward (+Y) with yaw rate ``spin`` [rad/s]. Without the
    gyroscopic term the reduced model's path is a straight line; with it the velocity turns
    (about 32 degrees for the defaults); the contact model shows which is right.
    """
    check_range("speed", speed, -10.0, 10.0, unit="m/s")
    check_range("spin", spin, -20.0, 20.0, unit="rad/s")
    check_range("duration", duration, 0.0, 600.0, low_open=True, unit="s")
    return Scenario(
        name="coast", kind="coast", duration=float(duration),
        torque=TorqueProfile.constant(np.zeros(NUM_WHEELS)),
        qdot0=np.array([0.0, speed, spin]), friction=(0.0,) * NUM_WHEELS,
        description=f"coast from {speed:g} m/s forward spinning at {spin:g} rad/s, "
                    f"no torque, no friction, {duration:g} s",
    )


def read_torque_csv(path: str | Path) -> TorqueProfile:
    """A torque profile from a CSV file with header ``t,tau1,tau2,tau3,tau4``, read under
    the rules of :func:`analytic.core.tables.read_time_table` (a byte-order mark accepted, blank
    and ``#`` lines skipped, times increasing).

    Times in seconds; torques in N m, at most :data:`MAX_TORQUE` in magnitude, in the
    wheel numbering of docs/errata.md, positive clockwise looking outward; linear between samples,
    held after the last.

    Raises:
      ParameterError: a missing file or column, a value that is not a finite number or out
        of range, or a time that does not increase; the message names the file, the line
        and the column.
    """
    table = read_time_table(path, CSV_COLUMNS, what="csv")
    beyond = np.argwhere(np.abs(table.values[:, 1:]) > MAX_TORQUE)
    if beyond.size:
        row, wheel = (int(i) for i in beyond[0])
        raise ParameterError(table.where(row, CSV_COLUMNS[1 + wheel]),
                             float(table.values[row, 1 + wheel]),
                             f"must lie in [-{MAX_TORQUE:g}, {MAX_TORQUE:g}] N m")
    return TorqueProfile(t=table.values[:, 0], tau=table.values[:, 1:])


def csv_scenario(path: str | Path, *, duration: float | None = None) -> Scenario:
    """A user profile from CSV (:func:`read_torque_csv`), run to its last sample or for
    ``duration`` [s]."""
    profile = read_torque_csv(path)
    end = float(profile.t[-1]) if duration is None else float(duration)
    if end <= 0:
        raise ParameterError("duration", end, "must be > 0 s (the CSV's last time, or "
                             "--duration)")
    stem = "".join(c if c.isalnum() or c in "_-" else "_" for c in Path(path).stem) or "csv"
    return Scenario(name=stem, kind="csv", torque=profile, duration=end,
                    description=f"torque profile {Path(path).name}, {end:g} s")


def write_torque_csv(path: str | Path, t: npt.ArrayLike, tau: npt.ArrayLike) -> None:
    """Write a profile in the format :func:`read_torque_csv` reads."""
    t = np.asarray(t, dtype=float)
    tau = np.asarray(tau, dtype=float)
    with open(path, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for ti, row in zip(t, tau, strict=True):
            w.writerow([repr(float(ti)), *(repr(float(v)) for v in row)])


def scenario_names() -> Sequence[str]:
    """Names accepted by :func:`named`."""
    return ("tour", "coast", *(f"mode_{m}" for m in MODE_NAMES))


def named(name: str) -> Scenario:
    """A built-in scenario by name (see :func:`scenario_names`), with its defaults."""
    if name == "tour":
        return tour()
    if name == "coast":
        return coast()
    if name.startswith("mode_"):
        return mode_scenario(name[5:])
    raise ParameterError("scenario", name, f"must be one of {', '.join(scenario_names())}")
