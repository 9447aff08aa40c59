"""One contact-model run stepped here, with diagnostics: :func:`simulate_contact`.

It steps the model from its settled start (:mod:`mecanum_mj.sim.start`) under wheel
torques, checks every recording interval for MuJoCo warnings, NaN, divergence and tipping
(:mod:`mecanum_mj.sim.checks`), counts the floor contacts of every wheel at every sample,
audits the energy of every step (:class:`~mecanum_mj.sim.audit.EnergyAudit`, sampled
cumulatively at every recorded sample), and turns the recorded states into a
:class:`~mecanum_mj.sim.record.ContactRun` (:func:`~mecanum_mj.sim.record.contact_runs`, the
conversion rollouts use too).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import mujoco
import numpy as np
import numpy.typing as npt

from analytic.core.bounds import check_samples, check_steps
from analytic.core.errors import ParameterError
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.profiles import TorqueProfile
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.sim.audit import SERIES_FIELDS, EnergyAudit
from mecanum_mj.sim.checks import check_data, check_torque_range, mujoco_warnings
from mecanum_mj.sim.index import STATE, ModelIndex, model_index
from mecanum_mj.sim.record import ContactRun, contact_runs
from mecanum_mj.sim.start import initial_data

TorqueInput = TorqueProfile | Callable[[float], npt.ArrayLike]
"""A :class:`analytic.TorqueProfile` or a callable t [s] -> tau (4,) [N m]."""

PROGRESS_INTERVAL = 0.1
"""Simulated time between calls of ``simulate_contact``'s ``progress`` callback [s]."""

RunSoFar = Callable[[], ContactRun]
"""Builds the :class:`ContactRun` of the samples recorded so far (its cost grows with them)."""
Observer = Callable[[float, RunSoFar], None]
"""Called by :func:`simulate_contact` after each recorded sample with its time [s] and a
:data:`RunSoFar` of the samples up to it (call it only when needed), e.g. to stream the run
as it is computed."""


def _grid_shape(contact: ContactParams, t_end: float, record_dt: float) -> tuple[int, int]:
    """(steps between samples, recording intervals) of a run of ``t_end`` [s]."""
    every = max(1, round(record_dt / contact.solver.timestep))
    return every, max(1, round(t_end / (every * contact.solver.timestep)))


def record_times(contact: ContactParams | None, t_end: float, record_dt: float = 0.01
                 ) -> np.ndarray:
    """The sample times [s] of :func:`simulate_contact`'s run, shape (T,), the very floats
    its :class:`ContactRun` will hold (known before it runs)."""
    contact = contact or ContactParams()
    every, intervals = _grid_shape(contact, t_end, record_dt)
    return np.arange(intervals + 1) * every * contact.solver.timestep


def _torque_steps(torque: TorqueInput, times: np.ndarray) -> np.ndarray | None:
    if isinstance(torque, TorqueProfile):
        if torque.batch is not None:
            raise ParameterError("torque", f"batch of {torque.batch}",
                                 "simulate_contact takes one profile; use rollout_contact")
        return check_torque_range(np.asarray(torque.sample(times)))
    if not callable(torque):
        raise ParameterError("torque", torque, "must be a TorqueProfile or a callable t -> (4,)")
    return None


def _roller_contacts(data: mujoco.MjData, idx: ModelIndex, n: int) -> np.ndarray:
    """Number of floor contacts of every roller, (4, n) (vectorised over ``data.contact``)."""
    geoms = np.asarray(data.contact.geom[: data.ncon], dtype=int).reshape(-1)
    wheel = idx.geom_wheel[geoms]
    keep = wheel >= 0
    flat = wheel[keep] * n + idx.geom_roller[geoms][keep]
    return np.bincount(flat, minlength=NUM_WHEELS * n).reshape(NUM_WHEELS, n)


def _step_profile(audit: EnergyAudit, data: mujoco.MjData, idx: ModelIndex,
                  ctrl: np.ndarray) -> None:
    """Advance ``len(ctrl)`` audited steps, step k under ``ctrl[k]`` (shape (K, 4) [N m]).

    Runs of equal rows go to the audit as one ``step(..., nstep)`` call.
    """
    change = np.flatnonzero(np.any(ctrl[1:] != ctrl[:-1], axis=1)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(ctrl)]])
    for a, b in zip(starts, ends, strict=True):
        data.ctrl[idx.actuator] = ctrl[a]
        audit.step(data, int(b - a))


def _step_callable(audit: EnergyAudit, data: mujoco.MjData, idx: ModelIndex,
                   torque: Callable[[float], npt.ArrayLike], first: np.ndarray,
                   steps: int) -> None:
    """Advance ``steps`` audited steps, the first under ``first``, each later one under
    ``torque(data.time)`` [N m]."""
    data.ctrl[idx.actuator] = first
    audit.step(data)
    for _ in range(steps - 1):
        data.ctrl[idx.actuator] = _checked_torque(torque, float(data.time))
        audit.step(data)


def _checked_torque(torque: Callable[[float], npt.ArrayLike], t: float) -> np.ndarray:
    u = np.asarray(torque(t), dtype=float)
    if u.shape != (NUM_WHEELS,) or not np.all(np.isfinite(u)):
        raise ParameterError("torque", u, f"must give {NUM_WHEELS} finite N m at t={t:g} s")
    return check_torque_range(u, t)


def simulate_contact(
    params: VehicleParams,
    contact: ContactParams | None,
    torque: TorqueInput,
    t_end: float,
    *,
    record_dt: float = 0.01,
    q0: npt.ArrayLike = (0.0, 0.0, 0.0),
    qdot0: npt.ArrayLike = (0.0, 0.0, 0.0),
    progress: Callable[[float], None] | None = None,
    observe: Observer | None = None,
) -> ContactRun:
    """Simulate the contact model from a settled start under wheel torques.

    Args:
      params: The vehicle.
      contact: Contact-model settings (None: defaults).
      torque: Wheel torques: a ``TorqueProfile`` (sampled at every step) or a callable.
      t_end: Duration [s] > 0, rounded to a whole number of recording intervals (the last
        sample is at ``t[-1]``).
      record_dt: Recording interval [s], a multiple of the timestep (rounded to one).
      q0: Initial planar pose (x, y, theta) of G in {I}.
      qdot0: Initial planar velocity in {I} (wheels and contact rollers set to match).
      progress: Called with the simulated time [s] about every
        :data:`PROGRESS_INTERVAL` simulated and once at the end (e.g. to drive a bar).
      observe: Called after each recorded sample (:data:`Observer`), before the steps
        that follow it; the runs it builds hold the samples so far (times
        :func:`record_times`, energy series included; no energy books).

    Returns:
      The recorded :class:`ContactRun`, T = round(t_end / record_dt) + 1 samples, with its
      energy books (``energy``) and their cumulative values at every sample
      (``energy_series``, columns :data:`~mecanum_mj.sim.audit.SERIES_FIELDS`).

    Raises:
      ParameterError: bad arguments.
      SimulationError: a MuJoCo warning, NaN, divergence or tip-over (time and joint).
    """
    contact = contact or ContactParams()
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ParameterError("t_end", t_end, "must be a finite number > 0 s")
    dt = contact.solver.timestep
    if not (isinstance(record_dt, (int, float)) and math.isfinite(record_dt) and record_dt > 0):
        raise ParameterError("record_dt", record_dt, "must be a finite number > 0 s")
    every = _grid_shape(contact, t_end, record_dt)[0]
    if t_end < 0.5 * every * dt:
        raise ParameterError("t_end", t_end, f"must be at least one recording interval "
                             f"({every * dt:g} s)")
    check_steps("t_end", t_end, t_end, dt)
    check_samples("t_end", t_end, t_end, 1.0 / (every * dt))
    intervals = _grid_shape(contact, t_end, record_dt)[1]
    nstep = intervals * every
    m = compiled_model(params, contact)
    idx = model_index(m, params)
    d = initial_data(params, contact, q0, qdot0, model=m)
    ctrl = _torque_steps(torque, np.arange(nstep) * dt)
    nrec = intervals + 1
    states = np.zeros((nrec, mujoco.mj_stateSize(m, STATE)))
    tau = np.zeros((nrec, NUM_WHEELS))
    contacts = np.zeros((nrec, NUM_WHEELS), dtype=int)
    max_roller = np.zeros(nrec, dtype=int)
    series = np.zeros((nrec, len(SERIES_FIELDS)))
    audit = EnergyAudit(m, by_geom=False)
    report_every = max(1, round(PROGRESS_INTERVAL / (every * dt)))

    def record(j: int, u: np.ndarray) -> None:
        mujoco.mj_getState(m, d, states[j], STATE)
        tau[j] = u
        per = _roller_contacts(d, idx, params.n_rollers)
        contacts[j] = per.sum(axis=1)
        max_roller[j] = per.max()
        series[j] = audit.sample(d)
        if observe is not None:
            observe(j * every * dt, lambda: so_far(j + 1))

    def so_far(n: int) -> ContactRun:
        run = contact_runs(idx, states[None, :n], tau[None, :n], timestep=dt, every=every,
                           contacts=contacts[None, :n],
                           max_roller_contacts=max_roller[None, :n])[0]
        return dataclasses.replace(run, energy_series=series[:n])

    with mujoco_warnings():
        for j in range(intervals):
            k0, k1 = j * every, (j + 1) * every
            if ctrl is not None:
                u = ctrl[k0]
                record(j, u)
                _step_profile(audit, d, idx, ctrl[k0:k1])
            else:
                u = _checked_torque(torque, float(d.time))
                record(j, u)
                _step_callable(audit, d, idx, torque, u, every)
            check_data(m, d, f"in the steps from t={k0 * dt:.6g} to {k1 * dt:.6g} s")
            if progress is not None and (j + 1) % report_every == 0:
                progress(float(d.time))
        u_end = ctrl[-1] if ctrl is not None else _checked_torque(
            torque, float(d.time))
        record(nrec - 1, u_end)
    if progress is not None:
        progress(float(d.time))
    books = audit.finish(d)
    run = contact_runs(idx, states[None], tau[None], timestep=dt, every=every,
                       contacts=contacts[None], max_roller_contacts=max_roller[None])[0]
    return dataclasses.replace(run, energy=books, energy_series=series)
