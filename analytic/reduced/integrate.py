"""Fixed-step integration of the reduced model for a batch of vehicles: :func:`simulate`.

The state of each vehicle is integrated in robot-frame velocities nu = (u, v, w), where the
mass matrix is constant (Eq. 2R of :mod:`analytic.reduced.dynamics`), plus the heading as a unit
vector z = (cos theta, sin theta) and integrals::

    nudot = a_F(t) + Q mono(nu)    a_F = M^-1 J^T tau(t),  -M^-1 c(nu) = Q (uu, ..., ww)
    zdot  = w (-z_y, z_x)          xdot = z_x u - z_y v,  ydot = z_y u + z_x v
    thetadot = w,  sdot = (u, v)   phi = phi_0 + J (s_u, s_v, theta - theta_0)

M^-1 is computed once per vehicle, so a step needs no linear solve; every right-hand side is
a polynomial, so it needs no trigonometry either (z is integrated, not renormalised: it stays
unit to RK4 accuracy, and the output qdot = R^T nu uses it). The torques and a_F are
tabulated per block of steps (:mod:`analytic.core.forcing`) and the step is straight-line code for
the coefficient pattern (:mod:`analytic.reduced.rk4`).

Why classic RK4: the smooth dynamics is not stiff (its only time scales are the torque
profile's and the rotation's), order 4 with 4 stages is the cheapest accuracy per right-hand
side at the 1 ms steps the seed uses, and a fixed step is what lets a batch share every
operation, so that each vehicle's result is bit-identical alone or in any batch (all
arithmetic is elementwise in the vehicle index, in one fixed order). A piecewise-linear
profile whose knots fall on step boundaries keeps the full order, where an adaptive method
has to find every kink. Friction, when present, follows each RK4 step as the implicit
Coulomb update of :mod:`analytic.core.friction` (first-order splitting); a vehicle that starts
and ends a step exactly at rest keeps its pose exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_steps
from analytic.core.coefficients import Row, column, nonzero_terms
from analytic.core.errors import (
    ParameterError,
    SimulationError,
    float_array,
    is_integer,
    keywords_checked,
)
from analytic.core.forcing import Forcing, TorqueInput
from analytic.core.friction import FrictionSystem, friction_update
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.dynamics import BodyModel, body_model
from analytic.reduced.forms import ModelForm, get_form
from analytic.reduced.rk4 import make_stepper
from analytic.reduced.trajectory import Trajectory

_MAX_SPEED = 1e6
"""|u|, |v| [m/s] or |w| [rad/s] beyond which a run counts as diverged."""


def _quadratic_coefficients(model: BodyModel) -> np.ndarray:
    """Q (3, 6) with -M^-1 c(nu) = Q (uu, uv, uw, vv, vw, ww) for p = M_rot nu.

    With M_rot = [[a, b, d], [b, e, f], [d, f, g]]: c_u = -b uw - e vw - f ww,
    c_v = a uw + b vw + d ww, c_w = b uu + (e - a) uv + f uw - b vv - d vw.
    """
    (a, b, d), (_, e, f), _ = model.M_rot
    C = np.array([[0.0, 0.0, -b, 0.0, -e, -f],
                  [0.0, 0.0, a, 0.0, b, d],
                  [b, e - a, f, -b, -d, 0.0]])
    return -(model.M_inv @ C)


def _as_list(name: str, value: Any, kind: type, convert: Callable[[Any], Any]) -> list[Any]:
    if isinstance(value, (kind, str)):
        return [convert(value)]
    if isinstance(value, Sequence) and len(value) > 0:
        return [convert(v) for v in value]
    raise ParameterError(name, value, f"must be a {kind.__name__} or a non-empty sequence")


def _params(value: Any) -> VehicleParams:
    if not isinstance(value, VehicleParams):
        raise ParameterError("params", type(value).__name__, "must be a VehicleParams")
    return value


def batch_vectors(name: str, value: npt.ArrayLike | None, width: int) -> np.ndarray:
    """``value`` as finite vectors of ``width``, (width,) or (batch, width); zeros for None.

    Raises:
      ParameterError: another shape, or a non-finite entry (naming ``name``).
    """
    arr = np.zeros(width) if value is None else float_array(name, value)
    if arr.ndim not in (1, 2) or arr.shape[-1] != width:
        raise ParameterError(name, arr.shape, f"must have shape ({width},) or (batch, {width})")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, arr.tolist() if arr.size <= 8 else "non-finite entries",
                             "every entry must be finite")
    return arr


def broadcast_batch(sizes: dict[str, int | None], batch: int | None) -> int:
    """The batch size of inputs with these lengths (None or 1: shared), or ``batch``.

    Raises:
      ParameterError: lengths that disagree, or a bad ``batch``.
    """
    lengths = {k: v for k, v in sizes.items() if v is not None and v != 1}
    if batch is not None:
        if not is_integer(batch) or batch < 1:
            raise ParameterError("batch", batch, "must be an integer >= 1")
        lengths["batch"] = batch
    values = set(lengths.values())
    if len(values) > 1:
        desc = ", ".join(f"{k}: {v}" for k, v in lengths.items())
        raise ParameterError("batch", desc, "all batched inputs must have the same length "
                             "(or length 1)")
    return values.pop() if values else 1


def step_count(t_end: float, dt: float, decimation: int) -> int:
    """Number of steps of ``dt`` in ``t_end``, checked to be whole and a multiple of
    ``decimation`` (the recording interval in steps).

    Raises:
      ParameterError: a step, duration or decimation that does not fit.
    """
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ParameterError("dt", dt, "must be a finite number > 0 [s]")
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ParameterError("t_end", t_end, "must be a finite number > 0 [s]")
    if not is_integer(decimation) or decimation < 1:
        raise ParameterError("decimation", decimation, "must be an integer >= 1")
    check_steps("t_end", t_end, t_end, dt)
    n = round(t_end / dt)
    if n < 1 or abs(n * dt - t_end) > 1e-9 * max(t_end, dt):
        raise ParameterError("t_end", t_end, f"must be a whole number of steps dt = {dt:g} s "
                             f"(e.g. {max(n, 1) * dt:g} s)")
    if n % decimation:
        raise ParameterError("decimation", decimation,
                             f"must divide the number of steps t_end / dt = {n}")
    return n


@keywords_checked
def simulate(
    params: VehicleParams | Sequence[VehicleParams] = VehicleParams(),  # noqa: B008
    form: str | ModelForm | Sequence[str | ModelForm] = "corrected",
    torque: TorqueInput = None,
    *,
    t_end: float,
    dt: float = 1e-3,
    q0: npt.ArrayLike | None = None,
    qdot0: npt.ArrayLike | None = None,
    phi0: npt.ArrayLike | None = None,
    decimation: int = 1,
    batch: int | None = None,
    squeeze: bool = False,
    progress: Callable[[float], None] | None = None,
) -> Trajectory:
    """Integrate the reduced model for a batch of B vehicles with fixed-step RK4.

    Every batched input has length B or 1 (broadcast): B is the common length.

    Args:
      params: One :class:`VehicleParams`, or one per vehicle.
      form: A form name of :data:`~analytic.reduced.forms.FORMS` or a :class:`ModelForm`, or
        one per vehicle.
      torque: Wheel torques: a :class:`TorqueProfile` (shared, or batch B), a callable
        t [s] -> (4,) or (B, 4) [N m], a constant (4,) or (B, 4), or None for none.
      t_end: Duration, a whole number of steps [s].
      dt: Time step [s] (default 1 ms).
      q0: Initial pose (x, y, theta), (3,) or (B, 3) [m, m, rad].
      qdot0: Initial inertial velocity (xdot, ydot, thetadot), (3,) or (B, 3); the wheel
        speeds follow from Eq. (1).
      phi0: Initial wheel angles, (4,) or (B, 4) [rad].
      decimation: Record every ``decimation``-th step (it must divide t_end / dt).
      batch: Force B copies (every batched input must then have length 1 or B).
      squeeze: With B = 1, return arrays without the batch axis.
      progress: Called with the simulated time [s] about every
        :data:`PROGRESS_INTERVAL` of simulated time and at the end.

    Returns:
      A :class:`Trajectory` with T = t_end / (dt decimation) + 1 samples.

    Raises:
      ParameterError: invalid input, naming it, its value and the valid range.
      SimulationError: the state became non-finite or diverged (time and vehicle given).
    """
    n_steps = step_count(t_end, dt, decimation)
    plist = _as_list("params", params, VehicleParams, _params)
    flist = _as_list("form", form, ModelForm, get_form)
    q0a = batch_vectors("q0", q0, 3)
    qd0a = batch_vectors("qdot0", qdot0, 3)
    phi0a = batch_vectors("phi0", phi0, NUM_WHEELS)
    tq = Forcing(torque)
    B = broadcast_batch({"params": len(plist), "form": len(flist),
                          "q0": q0a.shape[0] if q0a.ndim == 2 else None,
                          "qdot0": qd0a.shape[0] if qd0a.ndim == 2 else None,
                          "phi0": phi0a.shape[0] if phi0a.ndim == 2 else None,
                          "torque": tq.batch}, batch)
    if squeeze and B != 1:
        raise ParameterError("squeeze", squeeze, f"needs a single vehicle (batch is {B})")
    plist = plist * B if len(plist) == 1 else plist
    flist = flist * B if len(flist) == 1 else flist
    models = [body_model(p, f) for p, f in zip(plist, flist, strict=True)]
    q0a = np.broadcast_to(q0a, (B, 3))
    qd0a = np.broadcast_to(qd0a, (B, 3))
    phi0a = np.broadcast_to(phi0a, (B, NUM_WHEELS))
    with np.errstate(over="ignore", invalid="ignore"):  # non-finite states are checked
        rec = _integrate(models, tq, q0a, qd0a, n_steps, float(dt), decimation, progress)
    return _trajectory(rec, models, q0a, phi0a, n_steps, float(dt), decimation, squeeze)


_BLOCK_VALUES = 1 << 22
"""Entries of the torque and force tables per block of steps (32 MB of float64)."""


PROGRESS_INTERVAL = 0.1
"""Simulated time between calls of ``simulate``'s ``progress`` callback [s]."""


def _integrate(models: list[BodyModel], tq: Forcing, q0: np.ndarray, qdot0: np.ndarray,
               n_steps: int, h: float, decimation: int,
               progress: Callable[[float], None] | None = None) -> np.ndarray:
    """Run RK4 (+ friction); returns the records (14, T, B): u, v, w, z_x, z_y, x, y,
    theta, s_u, s_v, tau_1..4."""
    B = len(models)
    G = np.stack([m.G for m in models])
    Q = np.stack([_quadratic_coefficients(m) for m in models])
    quad_terms = nonzero_terms(Q)

    step = make_stepper(h, quad_terms)

    limits = np.stack([m.friction for m in models])
    fric = None
    if np.any(limits > 0):
        fric = FrictionSystem(J=np.stack([m.J for m in models]),
                              M=np.stack([m.M for m in models]), G=G,
                              A=np.stack([m.A for m in models]),
                              P=np.stack([m.P for m in models]),
                              null=np.stack([m.null for m in models]), limit=limits)

    th0 = q0[:, 2]
    nu0 = np.empty((B, 3))
    z0 = np.empty((B, 2))
    for b in range(B):
        c, s = math.cos(th0[b]), math.sin(th0[b])
        z0[b] = (c, s)
        nu0[b] = (c * qdot0[b, 0] + s * qdot0[b, 1], -s * qdot0[b, 0] + c * qdot0[b, 1],
                  qdot0[b, 2])

    def row(values: np.ndarray) -> Row:
        return float(values[0]) if B == 1 else np.array(values, dtype=float)

    state = (row(nu0[:, 0]), row(nu0[:, 1]), row(nu0[:, 2]), row(z0[:, 0]), row(z0[:, 1]),
             row(q0[:, 0]), row(q0[:, 1]), row(th0), row(np.zeros(B)), row(np.zeros(B)))
    rec = np.empty((14, n_steps // decimation + 1, B))
    t_batch = 1 if tq.batch is None else B
    f_batch = B if t_batch > 1 or any(not isinstance(column(G[:, j, i]), float)
                                      for j in range(3) for i in range(NUM_WHEELS)) else 1
    block = max(1, _BLOCK_VALUES // (2 * (NUM_WHEELS * t_batch + 3 * f_batch)))
    report = max(1, round(PROGRESS_INTERVAL / h))
    for start in range(0, n_steps, block):
        ns = min(block, n_steps - start)
        times = np.empty(2 * ns + 1)
        times[0::2] = (start + np.arange(ns + 1)) * h
        times[1::2] = (start + np.arange(ns) + 0.5) * h
        first = (-start) % decimation
        record = np.arange(2 * first, 2 * ns + 1, 2 * decimation)
        table, tau = tq.tabulate(times, G, record)  # (2 ns + 1, 3, .), (R, 4, Bt)
        forces: Any = table[:, :, 0].tolist() if table.shape[2] == 1 else table
        for s in range(ns):
            n = start + s
            if n % decimation == 0:
                _record(rec, n // decimation, state, tau[(s - first) // decimation], models,
                        n * h)
            new = step(state, forces[2 * s], forces[2 * s + 1], forces[2 * s + 2])
            if fric is not None:
                new = _apply_friction(fric, new, state, h, (n + 1) * h, B)
            if not _finite(new[0], new[1], new[2]):
                _raise_nonfinite(models, new[:3], (n + 1) * h, B)
            state = new
            if progress is not None and (n + 1) % report == 0:
                progress((n + 1) * h)
    # The last block always records its end, t_end (decimation divides n_steps).
    _record(rec, n_steps // decimation, state, tau[-1], models, n_steps * h)
    if progress is not None:
        progress(n_steps * h)
    return rec


def _finite(u: Row, v: Row, w: Row) -> bool:
    """True when every u, v, w is finite (a sum of squares is inf or nan otherwise)."""
    if isinstance(u, float) and isinstance(v, float) and isinstance(w, float):
        return math.isfinite(u + v + w)
    return math.isfinite(float(np.dot(u, u) + np.dot(v, v) + np.dot(w, w)))


def _record(rec: np.ndarray, k: int, state: tuple[Row, ...], tau: np.ndarray,
            models: list[BodyModel], time: float) -> None:
    """Store sample k (and check for divergence)."""
    for idx, val in enumerate(state):
        rec[idx, k] = val
    rec[10:14, k] = tau
    nu = rec[0:3, k]
    if not np.all(np.abs(nu) <= _MAX_SPEED):
        bad = int(np.flatnonzero(~np.all(np.abs(nu) <= _MAX_SPEED, axis=0))[0])
        raise SimulationError(
            f"reduced model diverged at t = {time:.6g} s in vehicle {bad} "
            f"({models[bad].form.name}): nu = {nu[:, bad].tolist()}")


def _apply_friction(fric: FrictionSystem, state: tuple[Row, ...], before: tuple[Row, ...],
                    h: float, time: float, B: int) -> tuple[Row, ...]:
    """Friction update of the velocities of ``state`` (after a smooth step from
    ``before``); the pose of a vehicle at rest before and after stays that of ``before``."""
    nu_free = np.empty((B, 3))
    old = np.empty((B, 3))
    for j in range(3):
        nu_free[:, j] = state[j]
        old[:, j] = before[j]
    new, _ = friction_update(fric, nu_free, h, time=time)
    rest = np.all(old == 0.0, axis=1) & np.all(new == 0.0, axis=1)
    nu_rows: tuple[Row, ...]
    if B == 1:
        nu_rows = tuple(float(new[0, j]) for j in range(3))
        pose = before[3:] if rest[0] else state[3:]
    else:
        nu_rows = tuple(np.ascontiguousarray(new[:, j]) for j in range(3))
        pose = (tuple(np.where(rest, po, p) for p, po in zip(state[3:], before[3:],
                                                              strict=True))
                if np.any(rest) else state[3:])
    return (*nu_rows, *pose)


def _raise_nonfinite(models: list[BodyModel], nu: tuple[Row, ...], time: float,
                     B: int) -> None:
    arr = np.empty((B, 3))
    for j in range(3):
        arr[:, j] = nu[j]
    with np.errstate(invalid="ignore"):
        bad_rows = ~np.all(np.abs(arr) <= _MAX_SPEED, axis=1)
    bad = int(np.flatnonzero(bad_rows)[0]) if np.any(bad_rows) else 0
    raise SimulationError(
        f"reduced model state became non-finite at t = {time:.6g} s in vehicle {bad} "
        f"({models[bad].form.name}): nu = {arr[bad].tolist()}")


def _trajectory(rec: np.ndarray, models: list[BodyModel], q0: np.ndarray, phi0: np.ndarray,
                n_steps: int, h: float, decimation: int, squeeze: bool) -> Trajectory:
    u, v, w, zx, zy, x, y, th, su, sv = (rec[i].T for i in range(10))  # each (B, T)
    tau = np.moveaxis(rec[10:14], 0, -1).transpose(1, 0, 2)  # (B, T, 4)
    J = np.stack([m.J for m in models])  # (B, 4, 3)
    sw = th - q0[:, 2:3]
    phi = np.empty((*u.shape, NUM_WHEELS))
    phidot = np.empty((*u.shape, NUM_WHEELS))
    for i in range(NUM_WHEELS):
        j0, j1, j2 = (J[:, i, k][:, None] for k in range(3))
        phi[..., i] = phi0[:, i:i + 1] + (j0 * su + j1 * sv + j2 * sw)
        phidot[..., i] = j0 * u + j1 * v + j2 * w
    q = np.stack([x, y, th], axis=-1)
    nu = np.stack([u, v, w], axis=-1)
    qdot = np.stack([zx * u - zy * v, zy * u + zx * v, w], axis=-1)
    t = (np.arange(n_steps // decimation + 1) * decimation) * h
    arrays = {"q": q, "qdot": qdot, "nu": nu, "phi": phi, "phidot": phidot, "tau": tau}
    if squeeze:
        arrays = {k: a[0] for k, a in arrays.items()}
    return Trajectory(t=t, **arrays, forms=tuple(m.form for m in models),
                      params=tuple(m.params for m in models), dt=h)
