"""A recorded run's frames and signals as whole arrays, for the writers that take a run at
once (the ROS 2 bag, the Rerun recording): the chassis pose, the wheel rotations, each
model's state in the fields of ``/<model>/state`` and its errors against the reference.

The same quantities, step by step and serialised for the MCAP file, are those of
:class:`~mecanum_mj.log.frames.ModelFrames` (conventions: ``docs/mcap.md``).
"""

from __future__ import annotations

import numpy as np

from analytic.core.params import AXLE_SIGN, NUM_WHEELS, VehicleParams
from mecanum_mj.log.channels import ERROR_FIELDS, STATE_FIELDS
from mecanum_mj.records import Track


def chassis_pose(track: Track, params: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """The chassis frame {R} at G in ``world`` at every sample.

    A model with a full 3-D pose (the contact model) gives its own; a planar model stands
    at the wheel radius, ``z = r``, turned by its yaw: ``q = (cos theta/2, 0, 0,
    sin theta/2)``.

    Returns:
      pos: Position of G, shape (T, 3) [m].
      quat: Orientation (w, x, y, z), shape (T, 4).
    """
    if track.pos is not None and track.quat is not None:
        return np.asarray(track.pos, dtype=float), np.asarray(track.quat, dtype=float)
    x, y, theta = (np.asarray(track.q[:, k], dtype=float) for k in range(3))
    pos = np.column_stack([x, y, np.full_like(x, params.r)])
    half = 0.5 * theta
    zero = np.zeros_like(half)
    return pos, np.column_stack([np.cos(half), zero, zero, np.sin(half)])


def body_velocity(track: Track) -> np.ndarray:
    """The velocity of G in the yawed chassis frame, ``(u, v) = R(theta) (xdot, ydot)``
    with R of Eq. (1): u along X_R (right), v along Y_R (forward); shape (T, 2) [m/s]."""
    theta, xdot, ydot = track.q[:, 2], track.qdot[:, 0], track.qdot[:, 1]
    c, s = np.cos(theta), np.sin(theta)
    return np.column_stack([c * xdot + s * ydot, -s * xdot + c * ydot])


def wheel_rotations(phi: np.ndarray) -> np.ndarray:
    """Orientation of each wheel frame {W} in {R}, (w, x, y, z), shape (T, 4, 4) for wheel
    angles ``phi`` of shape (T, 4) [rad].

    {W} has x along the outward axle: a right wheel's is ``q_x(phi)``, a left wheel's
    ``q_z(pi) q_x(phi) = (0, 0, sin phi/2, cos phi/2)`` (the wheel bodies of
    :mod:`mecanum_mj.model.spec`).
    """
    phi = np.asarray(phi, dtype=float)
    half = 0.5 * phi
    sh, ch = np.sin(half), np.cos(half)
    zero = np.zeros_like(half)
    right = np.stack([ch, sh, zero, zero], axis=-1)
    left = np.stack([zero, zero, sh, ch], axis=-1)
    is_right = (np.asarray(AXLE_SIGN[:NUM_WHEELS]) > 0)[None, :, None]
    return np.where(is_right, right, left)


def state_columns(track: Track, params: VehicleParams) -> np.ndarray:
    """One model's state in the fields of ``/<model>/state``
    (:data:`~mecanum_mj.log.channels.STATE_FIELDS`, in order), shape (T, 21)."""
    pos, _ = chassis_pose(track, params)
    columns = np.column_stack([track.q, track.qdot, body_velocity(track), pos[:, 2],
                               track.phi, track.phidot, track.tau])
    assert columns.shape[1] == len(STATE_FIELDS)
    return columns


def error_columns(track: Track, reference: Track) -> np.ndarray:
    """A model's pose errors against the reference, sampled at the same times, in the
    fields of :data:`~mecanum_mj.log.channels.ERROR_FIELDS`: dx, dy, dpos, dtheta (not
    wrapped), dthetadot; shape (T, 5) [m, m, m, rad, rad/s]."""
    dx = track.q[:, 0] - reference.q[:, 0]
    dy = track.q[:, 1] - reference.q[:, 1]
    columns = np.column_stack([dx, dy, np.hypot(dx, dy), track.q[:, 2] - reference.q[:, 2],
                               track.qdot[:, 2] - reference.qdot[:, 2]])
    assert columns.shape[1] == len(ERROR_FIELDS)
    return columns


__all__ = ["body_velocity", "chassis_pose", "error_columns", "state_columns",
           "wheel_rotations"]
