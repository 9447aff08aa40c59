"""Desired pose trajectories q_d(t) = (x_d, y_d, theta_d) of G in {I}, with their rates.

Every path is pure data plus closed-form maths: :meth:`DesiredPath.sample` takes times
(T,) and returns the pose, velocity and acceleration there, vectorised. Outside
[0, duration] a path holds its end pose at rest.

- :class:`WaypointPath`: rest-to-rest legs between poses, each a minimum-jerk blend
  q(t) = q_k + (q_{k+1} - q_k) s(tau), s = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = (t - t_k) / T_k
  (Flash & Hogan 1985), then a stop. :func:`tour_path` is the seed's tour this way.
- :class:`CirclePath`: a circle of radius R driven while the body rotates.
- :class:`FigureEightPath`: a lemniscate of Gerono x = A sin phi, y = (A/2) sin 2 phi.
- :class:`SplinePath`: a C2 cubic spline through sampled poses, e.g. from a CSV of
  ``t,x,y,theta`` (:func:`read_path_csv`).

The circle and figure-eight run along a phase phi(t) that starts and ends at rest: its rate
rises from 0 to its cruise value Omega along the minimum-jerk blend s over a ramp time T_r,
cruises, and falls back the same way (:func:`_ramped_phase`).
"""

from __future__ import annotations

import abc
import dataclasses
import math
import os
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from analytic.core.errors import ParameterError, check_positive, check_range
from analytic.core.tables import read_time_table
from analytic.modes import get_mode

PATH_COLUMNS = ("t", "x", "y", "theta")
"""Header of a desired-path CSV: time [s], position of G in {I} [m], heading [rad]."""


@dataclasses.dataclass(frozen=True, eq=False)
class PathSample:
    """A desired trajectory at T times.

    Attributes:
      t: Times, shape (T,) [s].
      q: Pose (x, y, theta), shape (T, 3) [m, m, rad].
      qdot: Inertial velocity, shape (T, 3) [m/s, m/s, rad/s].
      qddot: Inertial acceleration, shape (T, 3) [m/s^2, m/s^2, rad/s^2].
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    qddot: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        for name in ("q", "qdot", "qddot"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (t.size, 3):
                raise ParameterError(name, arr.shape, f"must have shape ({t.size}, 3)")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        t.setflags(write=False)
        object.__setattr__(self, "t", t)


class DesiredPath(abc.ABC):
    """A desired pose trajectory: duration and vectorised sampling."""

    @property
    @abc.abstractmethod
    def duration(self) -> float:
        """Time [s] after which the path rests at its end pose."""

    @abc.abstractmethod
    def _evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose, velocity and acceleration at times t (T,), each (T, 3)."""

    def sample(self, t: npt.ArrayLike) -> PathSample:
        """The desired trajectory at times ``t`` (scalar or (T,)) [s]."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        if times.ndim != 1 or not np.all(np.isfinite(times)):
            raise ParameterError("t", times.shape, "must be a finite scalar or 1-D array [s]")
        q, qd, qdd = self._evaluate(times)
        return PathSample(t=times, q=q, qdot=qd, qddot=qdd)

    @property
    def start(self) -> np.ndarray:
        """Pose at t = 0, shape (3,)."""
        return self.sample(0.0).q[0].copy()


def minimum_jerk(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its first two derivatives in tau.

    tau is clipped to [0, 1], so s holds 0 before and 1 after with zero rates.
    """
    x = np.clip(tau, 0.0, 1.0)
    s = x**3 * (10.0 + x * (-15.0 + 6.0 * x))
    ds = 30.0 * x**2 * (1.0 - x) ** 2
    dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)
    return s, ds, dds


def _ramped_phase(t: np.ndarray, rate: float, duration: float,
                  ramp: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """phi, phidot, phiddot of a phase whose rate is Omega b(t), b rising from 0 to 1 over
    [0, T_r] along s and falling back over [D - T_r, D]; phi(0) = 0.

    With S(x) = int_0^x s = 5/2 x^4 - 3 x^5 + x^6, phi(t) = Omega (T_r S(t/T_r)) in the rise,
    Omega (T_r S(1) + t - T_r) in the cruise, and symmetric in the fall.
    """
    def integral(x: np.ndarray) -> np.ndarray:
        xc = np.clip(x, 0.0, 1.0)
        return xc**4 * (2.5 + xc * (-3.0 + xc))

    rise, drise, _ = minimum_jerk(t / ramp)
    fall, dfall, _ = minimum_jerk((duration - t) / ramp)
    b = np.minimum(rise, fall)
    db = np.where(t < 0.5 * duration, drise / ramp, -dfall / ramp)
    db = np.where((t <= 0.0) | (t >= duration), 0.0, db)
    total = duration - ramp  # each ramp loses T_r (1 - S(1)) = T_r / 2 of phase
    phi = np.where(t < ramp, ramp * integral(t / ramp),
                   np.where(t > duration - ramp, total - ramp * integral((duration - t) / ramp),
                            t - 0.5 * ramp))
    phi = np.where(t <= 0.0, 0.0, np.where(t >= duration, total, phi))
    return rate * phi, rate * b, rate * db


@dataclasses.dataclass(frozen=True, eq=False)
class WaypointPath(DesiredPath):
    """Rest-to-rest minimum-jerk legs through poses, each followed by a stop.

    Leg k moves from ``poses[k]`` to ``poses[k + 1]`` in ``move_times[k]`` seconds, then rests
    ``pauses[k]`` seconds. All three coordinates share the blend, so a leg that changes
    heading and position does both along the same s(tau).

    Attributes:
      poses: Waypoint poses (x, y, theta), shape (K + 1, 3) [m, m, rad].
      move_times: Duration of each leg's motion, shape (K,) [s], > 0.
      pauses: Rest after each leg, shape (K,) [s], >= 0.
    """

    poses: np.ndarray
    move_times: np.ndarray
    pauses: np.ndarray

    def __post_init__(self) -> None:
        poses = np.asarray(self.poses, dtype=float)
        if poses.ndim != 2 or poses.shape[1] != 3 or poses.shape[0] < 2:
            raise ParameterError("poses", poses.shape, "must have shape (K + 1, 3) with K >= 1")
        legs = poses.shape[0] - 1
        moves = np.broadcast_to(np.asarray(self.move_times, dtype=float), (legs,)).copy()
        pauses = np.broadcast_to(np.asarray(self.pauses, dtype=float), (legs,)).copy()
        if not np.all(np.isfinite(poses)):
            raise ParameterError("poses", "non-finite entries", "every pose must be finite")
        for k in range(legs):
            check_positive(f"move_times[{k}]", float(moves[k]), "s")
            check_range(f"pauses[{k}]", float(pauses[k]), 0.0, math.inf, high_open=True,
                        unit="s")
        for name, arr in (("poses", poses), ("move_times", moves), ("pauses", pauses)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def starts(self) -> np.ndarray:
        """Start time of each leg, shape (K,) [s]."""
        return np.concatenate([[0.0], np.cumsum(self.move_times + self.pauses)[:-1]])

    @property
    def duration(self) -> float:
        return float(np.sum(self.move_times + self.pauses))

    def _evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        starts = self.starts
        leg = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
        T = self.move_times[leg]
        s, ds, dds = minimum_jerk((t - starts[leg]) / T)
        delta = self.poses[leg + 1] - self.poses[leg]
        q = self.poses[leg] + s[:, None] * delta
        qd = (ds / T)[:, None] * delta
        qdd = (dds / T**2)[:, None] * delta
        return q, qd, qdd


TOUR_LEGS = ("north", "east", "rotate_ccw", "south", "west", "north_east", "rotate_cw",
             "south_west", "north_west", "south_east")
"""The seed's tour, leg by leg (the names of :data:`analytic.modes.MODES`): the main
directions, the diagonals and rotation in place both ways. The open-loop tour of
``mecanum_mj.scenarios`` drives these legs with torque trapezoids; :func:`tour_path` is the
same tour as a desired pose trajectory."""
TOUR_LEG = 2.5
"""Length of one leg [s]: 10 legs make the seed's 25 s."""
TOUR_STOP = 0.4
"""Rest at the end of each leg [s]; the seed found 0.3 to 0.4 s of zero torque enough to
stop."""
TOUR_MOVE = TOUR_LEG - TOUR_STOP
"""Motion time of each leg of :func:`tour_path` [s]."""
TOUR_DISTANCE = {"forward": 0.2821, "strafe": 0.2705, "diagonal": 0.1953, "yaw": 0.5872}
"""Displacement per tour leg [m, or rad for rotations]: what ``corrected_rollers`` does on
the tour's torques (0.2 N m per driven wheel, wheel friction 2.6 N, ``mecanum_mj.scenarios``):
0.2821 m forward or back, 0.2705 m sideways, 0.1381 m along each axis on a diagonal
(0.1953 m), 0.5872 rad per rotation."""


def tour_path(*, move_time: float = TOUR_MOVE, stop: float = TOUR_STOP,
              legs: Sequence[str] = TOUR_LEGS) -> WaypointPath:
    """The seed's tour as a desired path: ten rest-to-rest legs with stops.

    Each leg moves along its mode's direction in the robot frame at the leg's start
    (:attr:`analytic.modes.Mode.direction`, turned by the heading then) by
    :data:`TOUR_DISTANCE`, or rotates in place by the yaw distance.
    """
    poses = [np.zeros(3)]
    for name in legs:
        mode = get_mode(name)
        pose = poses[-1].copy()
        dx, dy = mode.direction
        if mode.yaw:
            pose[2] += mode.yaw * TOUR_DISTANCE["yaw"]
        else:
            kind = "diagonal" if dx and dy else ("strafe" if dx else "forward")
            dist = TOUR_DISTANCE[kind]
            c, s = math.cos(pose[2]), math.sin(pose[2])
            pose[0] += dist * (c * dx - s * dy)
            pose[1] += dist * (s * dx + c * dy)
        poses.append(pose)
    return WaypointPath(poses=np.array(poses), move_times=np.full(len(legs), move_time),
                        pauses=np.full(len(legs), stop))


def _laps_duration(period: float, laps: float, ramp: float) -> float:
    """Duration of ``laps`` laps of a ramped phase [s]: the two ramps lose T_r Omega / 2 of
    phase each, so adding T_r keeps the full laps."""
    return laps * period + ramp


def _check_laps(period: float, laps: float, ramp: float) -> None:
    """Validate the timing of a lapped path (period, laps, ramp)."""
    check_positive("period", period, "s")
    check_positive("laps", laps)
    check_positive("ramp", ramp, "s")
    duration = _laps_duration(period, laps, ramp)
    if 2.0 * ramp > duration:
        raise ParameterError("ramp", ramp, f"must be at most half the duration "
                             f"{duration:g} s (laps x period + ramp)")


@dataclasses.dataclass(frozen=True)
class CirclePath(DesiredPath):
    """A circle driven while the body rotates, from rest to rest.

    x = R sin phi, y = R (1 - cos phi) (counter-clockwise from the origin, tangent along
    X at phi = 0), theta = k phi with k = ``spin`` (k = 1 keeps the body's heading along
    the tangent's turn; k = 0.5 turns half a revolution per lap), phi the ramped phase.

    Attributes:
      radius: R [m].
      period: Time of one lap at cruise rate, 2 pi / Omega [s].
      laps: Number of laps (cruise plus ramps) [-].
      spin: Body yaw per unit phase, k [rad/rad].
      ramp: Rise and fall time of the phase rate, T_r [s].
    """

    radius: float = 0.3
    period: float = 8.0
    laps: float = 1.0
    spin: float = 0.5
    ramp: float = 1.5

    def __post_init__(self) -> None:
        check_positive("radius", self.radius, "m")
        check_range("spin", self.spin, -10.0, 10.0)
        _check_laps(self.period, self.laps, self.ramp)

    @property
    def duration(self) -> float:
        return _laps_duration(self.period, self.laps, self.ramp)

    def _evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        phi, dphi, ddphi = _ramped_phase(t, 2.0 * math.pi / self.period, self.duration,
                                         self.ramp)
        R, k = self.radius, self.spin
        c, s = np.cos(phi), np.sin(phi)
        q = np.stack([R * s, R * (1.0 - c), k * phi], axis=-1)
        qd = np.stack([R * c * dphi, R * s * dphi, k * dphi], axis=-1)
        qdd = np.stack([R * (c * ddphi - s * dphi**2), R * (s * ddphi + c * dphi**2),
                        k * ddphi], axis=-1)
        return q, qd, qdd


@dataclasses.dataclass(frozen=True)
class FigureEightPath(DesiredPath):
    """A figure-eight (lemniscate of Gerono) with a swinging heading, rest to rest.

    x = A sin phi, y = (A / 2) sin 2 phi, theta = Theta sin phi, phi the ramped phase.

    Attributes:
      amplitude: A, half the eight's length [m].
      period: Time of one eight at cruise rate [s].
      laps: Number of eights [-].
      heading_amplitude: Theta [rad].
      ramp: Rise and fall time of the phase rate [s].
    """

    amplitude: float = 0.5
    period: float = 10.0
    laps: float = 1.0
    heading_amplitude: float = 0.5
    ramp: float = 1.5

    def __post_init__(self) -> None:
        check_positive("amplitude", self.amplitude, "m")
        check_range("heading_amplitude", self.heading_amplitude, -math.pi, math.pi,
                    unit="rad")
        _check_laps(self.period, self.laps, self.ramp)

    @property
    def duration(self) -> float:
        return _laps_duration(self.period, self.laps, self.ramp)

    def _evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        phi, dp, ddp = _ramped_phase(t, 2.0 * math.pi / self.period, self.duration,
                                     self.ramp)
        A, H = self.amplitude, self.heading_amplitude
        s1, c1 = np.sin(phi), np.cos(phi)
        s2, c2 = np.sin(2 * phi), np.cos(2 * phi)
        q = np.stack([A * s1, 0.5 * A * s2, H * s1], axis=-1)
        qd = np.stack([A * c1 * dp, A * c2 * dp, H * c1 * dp], axis=-1)
        qdd = np.stack([A * (c1 * ddp - s1 * dp**2), A * (c2 * ddp - 2.0 * s2 * dp**2),
                        H * (c1 * ddp - s1 * dp**2)], axis=-1)
        return q, qd, qdd


@dataclasses.dataclass(frozen=True, eq=False)
class SplinePath(DesiredPath):
    """A C2 cubic spline through sampled poses, at rest at both ends.

    The spline is clamped (zero velocity at the first and last sample), so the vehicle
    starts and ends at rest (its acceleration may step there: a clamped cubic cannot also
    fix the end accelerations); before the first time it holds the first pose, after the last
    the last. Times are shifted so the path starts at t = 0.

    Attributes:
      t: Sample times, shape (K,), strictly increasing, K >= 2 [s].
      q: Poses at the samples (x, y, theta), shape (K, 3); theta continuous [rad].
    """

    t: np.ndarray
    q: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        q = np.asarray(self.q, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ParameterError("t", t.shape, "must be 1-D with at least 2 samples")
        if q.shape != (t.size, 3):
            raise ParameterError("q", q.shape, f"must have shape ({t.size}, 3)")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
            raise ParameterError("q", "non-finite entries", "every sample must be finite")
        if np.any(np.diff(t) <= 0):
            k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise ParameterError(f"t[{k}]", float(t[k]), "times must increase strictly")
        t = t - t[0]
        for name, arr in (("t", t), ("q", q)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "_spline", CubicSpline(t, q, axis=0, bc_type="clamped"))

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def _evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        spline: CubicSpline = self._spline  # type: ignore[attr-defined]
        tc = np.clip(t, 0.0, self.duration)
        inside = ((t >= 0.0) & (t <= self.duration))[:, None]
        return (spline(tc), np.where(inside, spline(tc, 1), 0.0),
                np.where(inside, spline(tc, 2), 0.0))


def read_path_csv(path: str | os.PathLike[str]) -> SplinePath:
    """A :class:`SplinePath` from a CSV with the header ``t,x,y,theta``, read under the
    rules of :func:`analytic.core.tables.read_time_table` (at least 2 rows).

    Raises:
      ParameterError: a missing file, a wrong header, or a bad row; the message names the
        file, the line and the column (1-based) and says what is valid.
    """
    table = read_time_table(path, PATH_COLUMNS, what="path", min_rows=2)
    return SplinePath(t=table.values[:, 0], q=table.values[:, 1:])
