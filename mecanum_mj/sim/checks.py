"""What makes a contact-model run fail: MuJoCo warnings, NaN, divergence, tipping over, a
reset clock; each becomes a :class:`~analytic.core.errors.SimulationError` that says when and
where.

MuJoCo's warning texts go to the ``mecanum_mj.mujoco`` logger while one of our runs steps
(:func:`mujoco_warnings`), not to stderr and ``MUJOCO_LOG.TXT``; outside our runs MuJoCo's
own (or the application's) handler is in place.
"""

from __future__ import annotations

import contextlib
import logging
import math
from collections.abc import Callable, Iterator

import mujoco
import numpy as np

from analytic.core.errors import ParameterError, SimulationError
from mecanum_mj.model.params import MAX_TORQUE

MAX_SPEED = 100.0
"""Any chassis speed above this [m/s or rad/s] is divergence."""
MAX_TILT = math.radians(60.0)
"""A chassis tilted further than this from upright has tipped over."""

LOG = logging.getLogger("mecanum_mj.mujoco")
"""MuJoCo's warning texts during our runs go to this logger (level WARNING); a warning also
becomes a :class:`SimulationError` (from ``data.warning``)."""
LOG.addHandler(logging.NullHandler())  # silent unless the application configures logging


def _log_warning(text: str) -> None:
    LOG.warning("MuJoCo: %s", text)


@contextlib.contextmanager
def mujoco_warnings() -> Iterator[None]:
    """Route MuJoCo's warning texts to :data:`LOG` for the length of the block, then put
    the previous handler back (MuJoCo keeps one process-wide handler). Nested blocks keep
    the outer routing."""
    previous: Callable[[str], None] | None = mujoco.get_mju_user_warning()
    if previous is _log_warning:
        yield
        return
    mujoco.set_mju_user_warning(_log_warning)
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(previous)


def check_data(model: mujoco.MjModel, data: mujoco.MjData, when: str) -> None:
    """Raise :class:`SimulationError` on MuJoCo warnings, NaN, divergence or tipping.

    Args:
      model, data: The stepped run.
      when: The interval just stepped, for the message.
    """
    for w, stat in enumerate(data.warning):
        if stat.number:
            name = mujoco.mjtWarning(w).name
            raise SimulationError(f"MuJoCo warning {name} ({when}), index {stat.lastinfo}: "
                                  "MuJoCo resets the state when it warns, so the run stops")
    if not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
        bad = np.flatnonzero(~np.isfinite(np.concatenate([data.qvel])))
        joint = _dof_joint(model, int(bad[0])) if bad.size else "qpos"
        raise SimulationError(f"NaN at t={data.time:.6g} s ({when}) in joint {joint!r}")
    speed = float(np.max(np.abs(data.qvel[:6])))
    if speed > MAX_SPEED:
        raise SimulationError(f"chassis diverged at t={data.time:.6g} s ({when}): speed "
                              f"{speed:.3g} > {MAX_SPEED:g}")
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, data.qpos[3:7])
    if mat[8] < math.cos(MAX_TILT):
        raise SimulationError(f"chassis tipped over at t={data.time:.6g} s ({when}): tilt "
                              f"{math.degrees(math.acos(min(1.0, mat[8]))):.1f} deg")


def check_states(t: np.ndarray, qpos: np.ndarray, qvel: np.ndarray, dt: float,
                 where: str = "the contact model") -> None:
    """Raise :class:`SimulationError` at the first bad sample of one recorded run.

    The checks of :func:`check_data` for a run that MuJoCo stepped on its own
    (``mujoco.rollout``, which reports no warnings): NaN, a clock that jumped back (MuJoCo
    resets a run whose accelerations blow up), chassis speed over :data:`MAX_SPEED`, tilt
    over :data:`MAX_TILT`.

    Args:
      t: Recorded times (T,) [s], one per step of ``dt``.
      qpos: Recorded positions (T, nq), the free joint first.
      qvel: Recorded velocities (T, nv).
      dt: Timestep [s].
      where: Which run, for the message.
    """
    finite = np.all(np.isfinite(qpos), axis=1) & np.all(np.isfinite(qvel), axis=1)
    if not np.all(finite):
        k = int(np.flatnonzero(~finite)[0])
        raise SimulationError(f"NaN at t={k * dt:.6g} s in {where}")
    expected = np.arange(t.size) * dt
    jumped = np.abs(t - expected) > 0.5 * dt
    if np.any(jumped):
        k = int(np.flatnonzero(jumped)[0])
        raise SimulationError(f"MuJoCo reset the run ({where}, bad accelerations) at "
                              f"t={k * dt:.6g} s")
    speed = np.max(np.abs(qvel[:, :6]), axis=1)
    if np.any(speed > MAX_SPEED):
        k = int(np.flatnonzero(speed > MAX_SPEED)[0])
        raise SimulationError(f"chassis diverged at t={k * dt:.6g} s in {where}: speed "
                              f"{speed[k]:.3g} > {MAX_SPEED:g}")
    w, x, y = qpos[:, 3], qpos[:, 4], qpos[:, 5]
    up = 1.0 - 2.0 * (x * x + y * y)
    tipped = up < math.cos(MAX_TILT)
    if np.any(tipped):
        k = int(np.flatnonzero(tipped)[0])
        raise SimulationError(f"chassis tipped over at t={k * dt:.6g} s in {where} (z-axis "
                              f"{math.degrees(math.acos(max(-1.0, min(1.0, up[k])))):.0f} deg "
                              f"from vertical, w={w[k]:.3g})")


def _dof_joint(model: mujoco.MjModel, dof: int) -> str:
    return str(model.joint(int(model.dof_jntid[dof])).name)


def check_torque_range(tau: np.ndarray, t: float | None = None) -> np.ndarray:
    """``tau`` [N m] if every value lies within the motors' ``ctrlrange``
    (+-:data:`~mecanum_mj.model.params.MAX_TORQUE`), which MuJoCo would otherwise clip
    silently.

    Raises:
      ParameterError: a torque beyond the range (names the largest and the range).
    """
    if tau.size and float(np.max(np.abs(tau))) > MAX_TORQUE:
        when = f" at t={t:g} s" if t is not None else ""
        raise ParameterError("torque", float(np.max(np.abs(tau))),
                             f"wheel torques must lie in [-{MAX_TORQUE:g}, {MAX_TORQUE:g}] N m "
                             f"(the motors' ctrlrange){when}")
    return tau
