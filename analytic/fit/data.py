"""One logged run to fit a reduced form to: wheel torques and the measured pose, optionally
the wheel speeds, on one time grid."""

from __future__ import annotations

import dataclasses

import numpy as np

from analytic.core.errors import ParameterError, float_array
from analytic.core.params import NUM_WHEELS

GAP_FACTOR = 1.5
"""A sample interval longer than this many times the run's median interval is a gap: the
fit compares the model with the log at every sample, so a stretch with no samples would
be weighted as if it were not there, and a CSV with missing rows usually means a logger
dropped data."""

MIN_SAMPLES = 10
"""Fewest samples of a run: below that a run is a handful of points, not a trajectory."""


@dataclasses.dataclass(frozen=True, eq=False)
class RunData:
    """A logged run: the torques that drove it and the pose that was measured.

    Attributes:
      name: The run's name (a file or folder name), for messages and reports.
      t: Sample times, shape (T,) [s], strictly increasing, evenly spaced (no gaps);
        stored shifted to start at 0.
      tau: Wheel torques at the samples, shape (T, 4) [N m], wheels 1..4, positive
        clockwise looking outward (docs/errata.md); linear between samples.
      q: Measured pose (x, y, theta) of G in {I}, shape (T, 3) [m, m, rad]; theta is
        unwrapped on construction (a log may wrap it to (-pi, pi]).
      phidot: Measured wheel speeds, shape (T, 4) [rad/s], or None.
      qdot0: Initial inertial velocity (xdot, ydot, thetadot), shape (3,) [m/s, rad/s];
        zeros (a run from rest) unless given.
      qdot: Measured inertial velocity, shape (T, 3), or None; not fitted, only used to
        score held-out runs.

    Raises:
      ParameterError: a shape, a non-finite entry, times that do not increase, a gap
        (:data:`GAP_FACTOR`) or fewer than :data:`MIN_SAMPLES` samples, naming the run.
    """

    name: str
    t: np.ndarray
    tau: np.ndarray
    q: np.ndarray
    phidot: np.ndarray | None = None
    qdot0: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    qdot: np.ndarray | None = None

    def __post_init__(self) -> None:
        where = f"{self.name}: "
        t = float_array(f"{where}t", self.t, "sample times [s]")
        if t.ndim != 1 or t.size < MIN_SAMPLES:
            raise ParameterError(f"{where}samples", t.size if t.ndim == 1 else t.shape,
                                 f"a run needs at least {MIN_SAMPLES} samples")
        arrays = {"tau": (self.tau, NUM_WHEELS), "q": (self.q, 3),
                  "phidot": (self.phidot, NUM_WHEELS), "qdot0": (self.qdot0, None),
                  "qdot": (self.qdot, 3)}
        checked: dict[str, np.ndarray | None] = {"t": t}
        for field, (value, width) in arrays.items():
            if value is None:
                checked[field] = None
                continue
            arr = float_array(f"{where}{field}", value)
            want = (3,) if width is None else (t.size, width)
            if arr.shape != want:
                raise ParameterError(f"{where}{field}", arr.shape, f"must have shape {want}")
            checked[field] = arr
        for field, value in checked.items():
            if value is not None and not np.all(np.isfinite(value)):
                index = tuple(int(i) for i in np.argwhere(~np.isfinite(value))[0])
                raise ParameterError(f"{where}{field}{list(index)}", float(value[index]),
                                     "every entry must be finite (a missing value?)")
        step = np.diff(t)
        if np.any(step <= 0):
            bad = int(np.flatnonzero(step <= 0)[0]) + 1
            raise ParameterError(f"{where}t[{bad}]", float(t[bad]),
                                 f"sample times must increase strictly (t[{bad - 1}] = "
                                 f"{t[bad - 1]:g} s)")
        median = float(np.median(step))
        if np.any(step > GAP_FACTOR * median):
            bad = int(np.flatnonzero(step > GAP_FACTOR * median)[0])
            raise ParameterError(f"{where}t[{bad + 1}]", float(t[bad + 1]),
                                 f"a gap of {step[bad]:g} s after t = {t[bad]:g} s; samples "
                                 f"must be evenly spaced (median {median:g} s), without "
                                 "missing rows")
        q = checked["q"]
        assert q is not None
        q = q.copy()
        q[:, 2] = np.unwrap(q[:, 2])
        checked["q"] = q
        checked["t"] = t - t[0]
        for field, value in checked.items():
            if value is not None:
                value.setflags(write=False)
            object.__setattr__(self, field, value)

    @property
    def duration(self) -> float:
        """Length of the run [s]."""
        return float(self.t[-1])

    @property
    def samples(self) -> int:
        """Number of samples T."""
        return int(self.t.size)
