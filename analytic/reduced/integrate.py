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
the coefficient pattern (:mod:`analytic.reduced.rk4`), taken by the one step of the reduced
model, :class:`analytic.reduced.stepper.ReducedStepper`.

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

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_steps
from analytic.core.coefficients import column
from analytic.core.errors import ParameterError, check_integer, float_array, keywords_checked
from analytic.core.forcing import Forcing, TorqueInput
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.reduced.dynamics import BodyModel, body_model
from analytic.reduced.forms import ModelForm, get_form
from analytic.reduced.memory_stepper import MemoryBooks, MemoryStepper, memory_books
from analytic.reduced.stepper import RECORD_ROWS, ReducedStepper, records_trajectory
from analytic.reduced.trajectory import Trajectory

__all__ = ["MemoryRun", "batch_inputs", "simulate", "simulate_roller_memory", "vehicle_list"]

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


def vehicle_list(params: VehicleParams | Sequence[VehicleParams]) -> list[VehicleParams]:
    """One vehicle, or a non-empty sequence of them (one per run of a batch), as a list.

    Raises:
      ParameterError: anything else (naming ``params``).
    """
    return _as_list("params", params, VehicleParams, _params)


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
        check_integer("batch", batch, 1)
        lengths["batch"] = batch
    values = set(lengths.values())
    if len(values) > 1:
        desc = ", ".join(f"{k}: {v}" for k, v in lengths.items())
        raise ParameterError("batch", desc, "all batched inputs must have the same length "
                             "(or length 1)")
    return values.pop() if values else 1


def batch_inputs(vectors: Mapping[str, tuple[npt.ArrayLike | None, int]],
                 lengths: Mapping[str, int | None], *, batch: int | None,
                 squeeze: bool) -> tuple[int, dict[str, np.ndarray]]:
    """The batch size B of a batched run and its per-vehicle vectors broadcast to B.

    Args:
      vectors: name -> (value, width): each checked by :func:`batch_vectors` ((width,) or
        (batch, width), finite; None for zeros).
      lengths: name -> the batch length of the other batched inputs (None or 1: shared).
      batch: Force B copies (:func:`broadcast_batch`).
      squeeze: Whether the caller drops the batch axis (then B must be 1).

    Returns:
      (B, name -> the vector as a read-only view of shape (B, width)).

    Raises:
      ParameterError: a bad vector, lengths that disagree, or ``squeeze`` with B != 1.
    """
    checked = {name: batch_vectors(name, value, width)
               for name, (value, width) in vectors.items()}
    B = broadcast_batch({**lengths, **{name: arr.shape[0] if arr.ndim == 2 else None
                                       for name, arr in checked.items()}}, batch)
    if squeeze and B != 1:
        raise ParameterError("squeeze", squeeze, f"needs a single vehicle (batch is {B})")
    return B, {name: np.broadcast_to(arr, (B, arr.shape[-1])) for name, arr in checked.items()}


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
    check_integer("decimation", decimation, 1)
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
    plist = vehicle_list(params)
    flist = _as_list("form", form, ModelForm, get_form)
    tq = Forcing(torque)
    B, vec = batch_inputs({"q0": (q0, 3), "qdot0": (qdot0, 3), "phi0": (phi0, NUM_WHEELS)},
                          {"params": len(plist), "form": len(flist), "torque": tq.batch},
                          batch=batch, squeeze=squeeze)
    q0a, qd0a, phi0a = vec["q0"], vec["qdot0"], vec["phi0"]
    plist = plist * B if len(plist) == 1 else plist
    flist = flist * B if len(flist) == 1 else flist
    models = [body_model(p, f) for p, f in zip(plist, flist, strict=True)]
    with np.errstate(over="ignore", invalid="ignore"):  # non-finite states are checked
        rec, _ = _integrate(models, float(dt), tq, q0a, qd0a, n_steps, decimation, progress)
    t = (np.arange(n_steps // decimation + 1) * decimation) * float(dt)
    return records_trajectory(models, float(dt), rec, q0a, phi0a, t, squeeze=squeeze)


@dataclasses.dataclass(frozen=True, eq=False)
class MemoryRun:
    """A run of roller-memory forms (:func:`simulate_roller_memory`).

    Attributes:
      trajectory: The sampled run, as :func:`simulate` returns it.
      energy: The energy books on the same samples (:class:`MemoryBooks`; (T,) squeezed).
    """

    trajectory: Trajectory
    energy: MemoryBooks


@keywords_checked
def simulate_roller_memory(
    params: VehicleParams | Sequence[VehicleParams] = VehicleParams(),  # noqa: B008
    form: str | ModelForm | Sequence[str | ModelForm] = "roller_memory",
    torque: TorqueInput = None,
    *,
    t_end: float,
    dt: float = 1e-3,
    q0: npt.ArrayLike | None = None,
    qdot0: npt.ArrayLike | None = None,
    decimation: int = 1,
    squeeze: bool = False,
) -> MemoryRun:
    """:func:`simulate` for memory forms only (``ModelForm.memory``), with the energy books
    of the store (:class:`MemoryBooks`). Arguments as :func:`simulate` (wheel angles from 0).

    Raises:
      ParameterError: invalid input, or a form without the store.
    """
    n_steps = step_count(t_end, dt, decimation)
    plist = vehicle_list(params)
    flist = _as_list("form", form, ModelForm, get_form)
    for f in flist:
        if not f.memory:
            raise ParameterError("form", f.name, "must carry the roller store "
                                 "(roller_inertia=True, roller_spin='memory')")
    tq = Forcing(torque)
    B, vec = batch_inputs({"q0": (q0, 3), "qdot0": (qdot0, 3)},
                          {"params": len(plist), "form": len(flist), "torque": tq.batch},
                          batch=None, squeeze=squeeze)
    plist = plist * B if len(plist) == 1 else plist
    flist = flist * B if len(flist) == 1 else flist
    models = [body_model(p, f) for p, f in zip(plist, flist, strict=True)]
    with np.errstate(over="ignore", invalid="ignore"):
        rec, books = _integrate(models, float(dt), tq, vec["q0"], vec["qdot0"], n_steps,
                                decimation, None)
    t = (np.arange(n_steps // decimation + 1) * decimation) * float(dt)
    traj = records_trajectory(models, float(dt), rec, vec["q0"], np.zeros((B, NUM_WHEELS)), t,
                              squeeze=squeeze)
    energy = memory_books(books)
    if squeeze:
        energy = MemoryBooks(**{k.name: getattr(energy, k.name)[0]
                                for k in dataclasses.fields(MemoryBooks)})
    return MemoryRun(trajectory=traj, energy=energy)


_BLOCK_VALUES = 1 << 22
"""Entries of the torque and force tables per block of steps (32 MB of float64)."""


PROGRESS_INTERVAL = 0.1
"""Simulated time between calls of ``simulate``'s ``progress`` callback [s]."""


Stepping = ReducedStepper | MemoryStepper


def _steppers(models: Sequence[BodyModel], h: float) -> list[tuple[Stepping, np.ndarray]]:
    """The steppers of a batch and the vehicles each takes: one :class:`ReducedStepper` for
    the forms without the roller store, one :class:`MemoryStepper` per store size."""
    plain = np.array([b for b, m in enumerate(models) if m.memory is None], dtype=int)
    groups: list[tuple[Stepping, np.ndarray]] = []
    if plain.size:
        groups.append((ReducedStepper([models[b] for b in plain], h), plain))
    sizes = sorted({m.memory.compartments for m in models if m.memory is not None})
    for size in sizes:
        idx = np.array([b for b, m in enumerate(models)
                        if m.memory is not None and m.memory.compartments == size], dtype=int)
        groups.append((MemoryStepper([models[b] for b in idx], h), idx))
    return groups


def _forces_of(table: np.ndarray, idx: np.ndarray, whole: bool) -> Any:
    """The a_F rows of vehicles ``idx`` from a table (2 ns + 1, 3, 1 or B): Python floats
    for a shared table or a single vehicle, as :class:`ReducedStepper` takes them."""
    if table.shape[2] == 1:
        return table[:, :, 0].tolist()
    if idx.size == 1:
        return table[:, :, int(idx[0])].tolist()
    return table if whole else table[:, :, idx]


def _integrate(models: Sequence[BodyModel], h: float, tq: Forcing, q0: np.ndarray,
               qdot0: np.ndarray, n_steps: int, decimation: int,
               progress: Callable[[float], None] | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Run the vehicles ``models`` from q0, qdot0 (B, 3); returns the records
    (:meth:`ReducedStepper.record`, shape (14, T, B)) and the memory books
    (:meth:`MemoryStepper.book_rows`, (7, T, B), zero for the vehicles without a store)."""
    B = len(models)
    groups = _steppers(models, h)
    G = np.stack([m.G for m in models])
    states: list[Any] = [st.start(q0[idx], qdot0[idx]) for st, idx in groups]
    n_rec = n_steps // decimation + 1
    rec = np.empty((RECORD_ROWS, n_rec, B))
    books = np.zeros((7, n_rec, B))
    t_batch = 1 if tq.batch is None else B
    f_batch = B if t_batch > 1 or any(not isinstance(column(G[:, j, i]), float)
                                      for j in range(3) for i in range(NUM_WHEELS)) else 1
    block = max(1, _BLOCK_VALUES // (2 * (NUM_WHEELS * t_batch + 3 * f_batch)))
    report = max(1, round(PROGRESS_INTERVAL / h))
    whole = len(groups) == 1

    def store(k: int, tau_k: np.ndarray) -> None:
        for (st, idx), state in zip(groups, states, strict=True):
            tau_g = tau_k if tau_k.shape[1] == 1 else tau_k[:, idx]
            if whole:
                st.record(rec, k, state, tau_g)
            else:
                part = np.empty((RECORD_ROWS, 1, idx.size))
                st.record(part, 0, state, tau_g)
                rec[:, k, idx] = part[:, 0]
            if isinstance(st, MemoryStepper):
                books[:, k, idx] = st.book_rows(state)

    tau = np.zeros((1, NUM_WHEELS, 1))
    for start in range(0, n_steps, block):
        ns = min(block, n_steps - start)
        times = np.empty(2 * ns + 1)
        times[0::2] = (start + np.arange(ns + 1)) * h
        times[1::2] = (start + np.arange(ns) + 0.5) * h
        first = (-start) % decimation
        record = np.arange(2 * first, 2 * ns + 1, 2 * decimation)
        table, tau = tq.tabulate(times, G, record)  # (2 ns + 1, 3, .), (R, 4, Bt)
        forces = [_forces_of(table, idx, whole) for _, idx in groups]
        for s in range(ns):
            n = start + s
            if n % decimation == 0:
                store(n // decimation, tau[(s - first) // decimation])
            for g, (st, _) in enumerate(groups):
                fg = forces[g]
                states[g] = st.step(states[g], fg[2 * s], fg[2 * s + 1], fg[2 * s + 2],
                                    (n + 1) * h)
            if progress is not None and (n + 1) % report == 0:
                progress((n + 1) * h)
    # The last block always records its end, t_end (decimation divides n_steps).
    store(n_steps // decimation, tau[-1])
    if progress is not None:
        progress(n_steps * h)
    return rec, books
