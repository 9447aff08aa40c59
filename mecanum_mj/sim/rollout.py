"""Many contact-model runs in one ``mujoco.rollout`` call, over threads.

:func:`rollout_contact` runs one vehicle from several starts under several torque
schedules. :func:`run_contact_batch` runs several (vehicle, contact, scenario) triples whose
compiled models share one structure (roller count, collision shape, timestep and the other
solver and mesh settings, and the same number of steps: :func:`structure_key`): one
``MjModel`` per run (each with its own masses, friction, damping, roller phases). Every run
starts from :func:`~mecanum_mj.sim.start.initial_data` (the settled start of
:func:`~mecanum_mj.sim.simulate_contact`, which a single run matches bit for bit) and its
states become a :class:`~mecanum_mj.sim.record.ContactRun` through
:func:`~mecanum_mj.sim.record.contact_runs`.

Divergence is detected per run from the recorded states (:func:`~mecanum_mj.sim.checks.
check_states`): NaN, a chassis speed above ``MAX_SPEED``, a tilt beyond ``MAX_TILT``, or
the clock jumping back (MuJoCo resets a run whose accelerations go bad).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Sequence

import mujoco
import mujoco.rollout
import numpy as np
import numpy.typing as npt

from analytic.core.errors import MecanumError, ParameterError, SimulationError
from analytic.core.params import NUM_WHEELS, VehicleParams
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.scenarios import Scenario
from mecanum_mj.sim.checks import check_states, check_torque_range, mujoco_warnings
from mecanum_mj.sim.index import ModelIndex, model_index
from mecanum_mj.sim.record import ContactRun, contact_runs
from mecanum_mj.sim.start import initial_state


def rollout_states(models: Sequence[mujoco.MjModel],
                   starts: Sequence[tuple[np.ndarray, np.ndarray]], control: np.ndarray, *,
                   nthread: int) -> np.ndarray:
    """Run B models (one per run; they share a structure) from their
    :func:`~mecanum_mj.sim.start.initial_state` under per-step controls (B, N, nu) with
    ``mujoco.rollout`` on ``nthread`` threads (0: the calling thread).

    Returns:
      The states (B, N + 1, nstate), the start included.
    """
    init = np.array([s for s, _ in starts])
    warm = np.array([w for _, w in starts])
    datas = [mujoco.MjData(models[0]) for _ in range(max(1, nthread))]
    with mujoco_warnings(), mujoco.rollout.Rollout(nthread=nthread) as pool:
        state, _ = pool.rollout(list(models), datas, init, control, initial_warmstart=warm)
    return np.concatenate([init[:, None], state], axis=1)


def _runs(idx: ModelIndex, states: np.ndarray, controls: np.ndarray, timestep: float,
          every: int) -> list[ContactRun]:
    """Check each run's states, then keep every ``every``-th sample as a ContactRun; the
    torque of a sample is the one applied from it on (the last step's at the end)."""
    for b in range(states.shape[0]):
        check_states(states[b, :, 0], idx.qpos(states[b]), idx.qvel(states[b]), timestep,
                     where=f"rollout run {b}")
    sel = np.arange(0, states.shape[1], every)
    tau_steps = controls[:, :, idx.actuator]
    tau = tau_steps[:, np.minimum(sel, tau_steps.shape[1] - 1)]
    return contact_runs(idx, states[:, sel], tau, timestep=timestep, every=every)


def rollout_contact(
    params: VehicleParams,
    contact: ContactParams | None,
    q0: npt.ArrayLike,
    qdot0: npt.ArrayLike,
    tau: npt.ArrayLike,
    *,
    nthread: int = 2,
    record_every: int = 1,
) -> list[ContactRun]:
    """Many contact-model runs of one vehicle.

    Each run starts from :func:`~mecanum_mj.sim.start.initial_data` at its own (q0, qdot0)
    and applies its own per-step torques. A single run matches
    :func:`~mecanum_mj.sim.simulate_contact` bit for bit.

    Args:
      params, contact: The vehicle and the contact-model settings (shared by the batch).
      q0: Initial planar poses, (B, 3) or (3,).
      qdot0: Initial planar velocities in {I}, (B, 3) or (3,).
      tau: Wheel torques per step, (B, N, 4) or (N, 4) [N m]; step k runs from k dt.
      nthread: Worker threads (0: run on the calling thread).
      record_every: Keep every this many steps.

    Returns:
      B runs of N // record_every + 1 samples from t = 0 (the start included).

    Raises:
      ParameterError: shapes that do not match.
      SimulationError: NaN, divergence, tip-over or a MuJoCo reset in any run (which run
        and when).
    """
    contact = contact or ContactParams()
    q0a = np.atleast_2d(np.asarray(q0, dtype=float))
    qd0a = np.atleast_2d(np.asarray(qdot0, dtype=float))
    taua = np.asarray(tau, dtype=float)
    if taua.ndim == 2:
        taua = taua[None]
    batch = max(q0a.shape[0], qd0a.shape[0], taua.shape[0])
    for name, arr, tail in (("q0", q0a, (3,)), ("qdot0", qd0a, (3,)),
                            ("tau", taua, (taua.shape[1], NUM_WHEELS))):
        if arr.shape[1:] != tail or arr.shape[0] not in (1, batch):
            raise ParameterError(name, arr.shape, f"must be (1 or {batch}, "
                                 f"{', '.join(map(str, tail))})")
    if not isinstance(nthread, int) or nthread < 0:
        raise ParameterError("nthread", nthread, "must be an integer >= 0")
    if not isinstance(record_every, int) or record_every < 1:
        raise ParameterError("record_every", record_every, "must be an integer >= 1")
    m = compiled_model(params, contact)
    idx = model_index(m, params)
    starts = [initial_state(params, contact, q0a[min(b, q0a.shape[0] - 1)],
                            qd0a[min(b, qd0a.shape[0] - 1)], model=m) for b in range(batch)]
    control = np.zeros((batch, taua.shape[1], m.nu))
    control[:, :, idx.actuator] = np.broadcast_to(taua, (batch, *taua.shape[1:]))
    states = rollout_states([m] * batch, starts, control, nthread=nthread)
    return _runs(idx, states, control, m.opt.timestep, record_every)


STRUCTURE_FIELDS = ("collision", "timestep", "integrator", "solver", "jacobian", "cone",
                    "iterations", "tolerance", "roller_sections", "profile_samples")
"""Contact-model fields (:meth:`ContactParams.flat` names) that change the compiled model's
sizes or its solver options (kept equal within a rollout to be safe). Runs that agree on
these, on the roller count and on the number of steps share a batch; masses, friction,
damping and roller phases may differ."""


def structure_key(vehicle: VehicleParams, contact: ContactParams, scenario: Scenario
                  ) -> tuple[object, ...]:
    """The key under which runs may share one rollout call."""
    flat = contact.flat()
    nstep = round(float(scenario.duration) / contact.solver.timestep)
    return (vehicle.n_rollers, nstep, *(flat[name] for name in STRUCTURE_FIELDS))


class RunStatus(enum.StrEnum):
    """How a batched run ended: ``ok``; ``invalid`` (a ``ParameterError``: the combination
    cannot be built); ``failed`` (a ``SimulationError`` or another project error)."""

    OK = "ok"
    INVALID = "invalid"
    FAILED = "failed"


@dataclasses.dataclass(frozen=True, eq=False)
class ContactResult:
    """One batched run, or why it has none (plain data: it crosses processes).

    Attributes:
      run: The recorded run, or None when it failed.
      status: :class:`RunStatus`.
      error: ``"<exception type>: <message>"`` when not ok, else ``""``.
    """

    run: ContactRun | None
    status: RunStatus = RunStatus.OK
    error: str = ""

    @classmethod
    def failure(cls, exc: BaseException) -> ContactResult:
        """The result of a run that raised ``exc``."""
        status = RunStatus.INVALID if isinstance(exc, ParameterError) else RunStatus.FAILED
        return cls(None, status, f"{type(exc).__name__}: {exc}")


def run_contact_batch(runs: Sequence[tuple[VehicleParams, ContactParams, Scenario]], *,
                      nthread: int = 1, record_dt: float = 0.01) -> list[ContactResult]:
    """Run (vehicle, contact, scenario) triples that share a structure
    (:func:`structure_key`) in one rollout.

    Args:
      runs: B triples, all with the same structure key; each scenario's torque profile is
        sampled at every step from t = 0 for its duration.
      nthread: Rollout threads (1 runs on the calling thread).
      record_dt: Recording interval of the returned runs [s], rounded to a multiple of
        the timestep.

    Returns:
      One :class:`ContactResult` per triple, in order; a run whose start or rollout fails
      carries its error and does not affect the others.
    """
    keys = {structure_key(*r) for r in runs}
    if len(keys) > 1:
        raise ParameterError("runs", f"{len(keys)} structures",
                             "one batch takes runs of one structure (structure_key)")
    results: list[ContactResult | None] = [None] * len(runs)
    models, starts, controls, live = [], [], [], []
    for b, (vehicle, contact, scen) in enumerate(runs):
        try:
            m = compiled_model(vehicle, contact)
            idx = model_index(m, vehicle)
            start = initial_state(vehicle, contact, scen.q0, scen.qdot0, model=m)
            nstep = round(float(scen.duration) / m.opt.timestep)
            ctrl = np.zeros((nstep, m.nu))
            ctrl[:, idx.actuator] = check_torque_range(
                np.asarray(scen.torque.sample(np.arange(nstep) * m.opt.timestep)))
        except MecanumError as exc:
            results[b] = ContactResult.failure(exc)
            continue
        models.append(m)
        starts.append(start)
        controls.append(ctrl)
        live.append((b, idx))
    if live:
        states = rollout_states(models, starts, np.array(controls),
                                nthread=nthread if nthread > 1 else 0)
        for j, (b, idx) in enumerate(live):
            dt = models[j].opt.timestep
            every = max(1, round(record_dt / dt))
            try:
                run = _runs(idx, states[j:j + 1], controls[j][None], dt, every)[0]
            except SimulationError as exc:
                results[b] = ContactResult.failure(exc)
                continue
            results[b] = ContactResult(run)
    return [r if r is not None else ContactResult(None, RunStatus.FAILED, "not run")
            for r in results]
