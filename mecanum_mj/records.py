"""One model's recorded run on a time grid: the common currency of comparison, logging,
plots and rendering."""

from __future__ import annotations

import dataclasses

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS
from analytic.core.samples import Samples


def yaw_quat(theta: npt.ArrayLike) -> np.ndarray:
    """Quaternion (w, x, y, z) of a turn by ``theta`` [rad] about Z, shape (..., 4)."""
    half = 0.5 * np.asarray(theta, dtype=float)
    zero = np.zeros_like(half)
    return np.stack([np.cos(half), zero, zero, np.sin(half)], axis=-1)


def quat_yaw(quat: npt.ArrayLike) -> np.ndarray:
    """Yaw [rad] in (-pi, pi] of quaternions (w, x, y, z), shape (..., 4) -> (...): the
    heading of the body's X axis projected on the floor."""
    q = np.asarray(quat, dtype=float)
    w, x, y, z = (q[..., i] for i in range(4))
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@dataclasses.dataclass(frozen=True, eq=False)
class Track:
    """A recorded run of one model (the contact model or one reduced-model form).

    Attributes:
      name: Model name, e.g. ``"contact"``, ``"lin_shih"``, ``"corrected"``.
      t: Times, shape (T,) [s], strictly increasing.
      q: Planar pose of the geometric centre G in {I}, (x [m], y [m], theta [rad]),
        shape (T, 3); theta is continuous (not wrapped).
      qdot: Inertial planar velocity (xdot, ydot [m/s], thetadot [rad/s]), shape (T, 3).
      phi: Wheel angles, shape (T, 4) [rad], clockwise looking outward, wheels 1..4.
      phidot: Wheel speeds, shape (T, 4) [rad/s].
      tau: Applied wheel torques, shape (T, 4) [N m].
      pos: Optional full 3-D position of G in {I}, shape (T, 3) [m] (contact model); for a
        planar model it is None and z is taken as the wheel radius.
      quat: Optional full chassis orientation (w, x, y, z), shape (T, 4); None for a planar
        model (yaw only).
    """

    name: str
    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    phi: np.ndarray
    phidot: np.ndarray
    tau: np.ndarray
    pos: np.ndarray | None = None
    quat: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise ParameterError("t", t.shape, "must be a 1-D array of at least one time")
        if t.size > 1 and np.any(np.diff(t) <= 0):
            raise ParameterError("t", "not increasing", "times must increase strictly")
        object.__setattr__(self, "t", t)
        shapes = {"q": 3, "qdot": 3, "phi": NUM_WHEELS, "phidot": NUM_WHEELS,
                  "tau": NUM_WHEELS, "pos": 3, "quat": 4}
        for field, width in shapes.items():
            value = getattr(self, field)
            if value is None:
                continue
            arr = np.asarray(value, dtype=float)
            if arr.shape != (t.size, width):
                raise ParameterError(field, arr.shape, f"must have shape ({t.size}, {width})")
            object.__setattr__(self, field, arr)

    def planar_pose3d(self, z: float) -> tuple[np.ndarray, np.ndarray]:
        """Position (T, 3) and quaternion (T, 4, w first) of the chassis frame at G.

        For a planar model the chassis sits at height ``z`` [m] and turns about Z by theta.
        """
        if self.pos is not None and self.quat is not None:
            return self.pos, self.quat
        pos = np.column_stack([self.q[:, 0], self.q[:, 1], np.full(self.t.size, z)])
        return pos, yaw_quat(self.q[:, 2])


def resample(track: Track, t: np.ndarray) -> Track:
    """The track linearly interpolated onto new times ``t`` (shape (N,), [s]).

    Times outside the recorded span hold the first or last sample. Quaternions are
    interpolated component-wise on a sign-continuous sequence and renormalised (nlerp),
    which is accurate for samples closely spaced against the rotation rate.
    """
    t = np.asarray(t, dtype=float)

    def interp(values: np.ndarray) -> np.ndarray:
        return np.column_stack([np.interp(t, track.t, values[:, j])
                                for j in range(values.shape[1])])

    quat = None
    if track.quat is not None:
        signs = np.ones(track.t.size)
        dots = np.einsum("ij,ij->i", track.quat[1:], track.quat[:-1])
        signs[1:] = np.cumprod(np.where(dots < 0.0, -1.0, 1.0))
        quat = interp(track.quat * signs[:, None])
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    return Track(
        name=track.name, t=t, q=interp(track.q), qdot=interp(track.qdot),
        phi=interp(track.phi), phidot=interp(track.phidot), tau=interp(track.tau),
        pos=None if track.pos is None else interp(track.pos), quat=quat,
    )


def pose_errors(reference: Track, track: Track) -> dict[str, np.ndarray]:
    """Planar pose errors of ``track`` against ``reference`` on the reference's times.

    ``track`` is interpolated onto ``reference.t``. Returns arrays of shape (T,):
    ``dx``, ``dy`` [m] (track minus reference, in {I}), ``dpos`` = hypot(dx, dy) [m],
    ``dtheta`` [rad] (continuous headings subtracted, not wrapped) and ``dthetadot``
    [rad/s].
    """
    other = resample(track, reference.t)
    dx = other.q[:, 0] - reference.q[:, 0]
    dy = other.q[:, 1] - reference.q[:, 1]
    return {
        "dx": dx,
        "dy": dy,
        "dpos": np.hypot(dx, dy),
        "dtheta": other.q[:, 2] - reference.q[:, 2],
        "dthetadot": other.qdot[:, 2] - reference.qdot[:, 2],
    }


def track_of(trajectory: Samples, row: int, name: str) -> Track:
    """Vehicle ``row`` of a batch of sampled runs (:class:`~analytic.core.samples.Samples`:
    a reduced form's trajectory, a finite-roller run's or a plant's samples; row 0 of a
    squeezed one) as a
    :class:`Track` named ``name``, on the trajectory's own times."""
    one = trajectory.vehicle(row)
    return Track(name=name, t=one.t, q=one.q, qdot=one.qdot, phi=one.phi, phidot=one.phidot,
                 tau=one.tau)
