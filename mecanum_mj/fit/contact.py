"""``mecanum-mj fit --model contact``: calibrate the MuJoCo vehicle (chassis mass and yaw
inertia of :class:`~analytic.core.params.VehicleParams`, roller friction and contact
damping of :class:`~mecanum_mj.model.params.ContactParams`) against logged
runs with ``mujoco.sysid``, MuJoCo's system-identification toolbox (``mujoco[sysid]``): its
:class:`~mujoco.sysid.ParameterDict` holds the parameters and bounds, its
:func:`~mujoco.sysid.optimize` runs the least squares, its
:func:`~mujoco.sysid.calculate_intervals` gives the Gauss-Newton intervals.

The residual is the simulation error of each run, as the reduced fit's (docs/fit.md): the
contact model is run whole from the log's first pose and velocity with the log's torques
(linear between samples), in one ``mujoco.rollout`` batch for all runs
(:func:`~mecanum_mj.sim.rollout.run_contact_batch`), and compared with the measured pose at
every sample, (x - x_m)/s_xy, (y - y_m)/s_xy, (theta - theta_m)/s_theta.
"""

from __future__ import annotations

import dataclasses
import importlib
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from analytic.core.errors import ParameterError, SimulationError
from analytic.core.params import VehicleParams
from analytic.core.profiles import TorqueProfile
from analytic.fit import NoiseModel, RunData
from mecanum_mj.model.params import ContactParams
from mecanum_mj.scenarios import Scenario
from mecanum_mj.sim.rollout import run_contact_batch


@dataclasses.dataclass(frozen=True)
class ContactParameter:
    """One calibrated quantity of the MuJoCo vehicle.

    Attributes:
      name: Its name on the command line (``--params``).
      owner: ``"vehicle"`` (a :class:`VehicleParams` field) or ``"contact"`` (a
        :class:`ContactParams` field).
      field: The field it sets.
      unit: Its unit.
      bounds: Its search range as multiples of the starting value (low, high).
    """

    name: str
    owner: str
    field: str
    unit: str
    bounds: tuple[float, float] = (0.25, 4.0)


CONTACT_PARAMETERS = {p.name: p for p in (
    ContactParameter("m_b", "vehicle", "m_b", "kg"),
    ContactParameter("I_b", "vehicle", "I_b", "kg m^2"),
    ContactParameter("friction", "contact", "friction", ""),
    ContactParameter("damping", "contact", "damping", "1/s"),
)}
"""What ``fit --model contact`` calibrates, by name."""

DIFF_STEP = 1e-2
"""Relative finite-difference step of the Jacobian. Contact is not smooth at the scale of
one step's rounding (the active roller hands over, a contact enters the solver): scipy's
default step (1.5e-8) differentiates that roughness, and the search stalls where it
started (measured: m_b -3.0 %, friction +15 % after 25 runs of each of three 0.5 s runs);
a 1 % step averages over it (m_b +0.24 %, friction -0.02 %)."""


@dataclasses.dataclass(frozen=True)
class ContactEstimate:
    """One calibrated parameter.

    Attributes:
      name, unit: As in :data:`CONTACT_PARAMETERS`.
      start: The starting value.
      value: The calibrated value.
      half_width: Half-width of the 95 % Gauss-Newton interval
        (:func:`mujoco.sysid.calculate_intervals`); it assumes the model is right.
    """

    name: str
    unit: str
    start: float
    value: float
    half_width: float


@dataclasses.dataclass(frozen=True)
class ContactCalibration:
    """What :func:`calibrate_contact` found.

    Attributes:
      estimates: One per calibrated parameter, in the order asked.
      vehicle: The calibrated vehicle.
      contact: The calibrated contact settings.
      rms: Root mean square of the weighted residuals at the optimum (about 1 when the
        model and the noise are right).
      evaluations: Residual evaluations (each one batch of every run).
      seconds: Wall time of the calibration [s].
    """

    estimates: tuple[ContactEstimate, ...]
    vehicle: VehicleParams
    contact: ContactParams
    rms: float
    evaluations: int
    seconds: float


def _scenario(run: RunData) -> Scenario:
    """The contact-model scenario of a log: its torques from its first pose and velocity."""
    return Scenario(name=run.name, kind="csv", torque=TorqueProfile(t=run.t, tau=run.tau),
                    duration=float(run.t[-1]), q0=np.array(run.q[0]),
                    qdot0=np.array(run.qdot0), description=f"log {run.name}")


def _apply(vehicle: VehicleParams, contact: ContactParams, names: Sequence[str],
           x: np.ndarray) -> tuple[VehicleParams, ContactParams]:
    fields: dict[str, dict[str, float]] = {"vehicle": {}, "contact": {}}
    for name, value in zip(names, x, strict=True):
        p = CONTACT_PARAMETERS[name]
        fields[p.owner][p.field] = float(value)
    return vehicle.replace(**fields["vehicle"]), contact.replace(**fields["contact"])


def calibrate_contact(runs: Sequence[RunData], *, names: Sequence[str],
                      vehicle: VehicleParams | None = None,
                      contact: ContactParams | None = None,
                      noise: NoiseModel | None = None,
                      diff_step: float = DIFF_STEP) -> ContactCalibration:
    """Calibrate the parameters ``names`` (:data:`CONTACT_PARAMETERS`) of the MuJoCo
    vehicle built from ``vehicle`` and ``contact`` against the logs ``runs``.

    Args:
      runs: The logs (each simulated from its first pose and :attr:`RunData.qdot0`).
      names: Parameters to calibrate, each once.
      vehicle: Starting vehicle (default the seed's).
      contact: Starting contact settings (default the ``fast`` preset).
      noise: Pose noise of the logs, the residuals' weights (default 1 mm, 0.5 deg).
      diff_step: Relative finite-difference step (:data:`DIFF_STEP`).

    Raises:
      ParameterError: an unknown or repeated name, no runs, or a start the contact model
        refuses.
    """
    vehicle = vehicle or VehicleParams()
    contact = contact or ContactParams.preset("fast")
    noise = noise or NoiseModel()
    if not runs:
        raise ParameterError("DATA", "none", "give at least one log")
    for name in names:
        if name not in CONTACT_PARAMETERS:
            raise ParameterError("--params", name, "--model contact calibrates "
                                 f"{', '.join(CONTACT_PARAMETERS)}")
    if not names or len(set(names)) != len(names):
        raise ParameterError("--params", " ".join(names), "name each parameter once")
    scenarios = [_scenario(r) for r in runs]
    values = {"vehicle": dataclasses.asdict(vehicle), "contact": contact.flat()}
    start = np.array([float(values[CONTACT_PARAMETERS[n].owner][CONTACT_PARAMETERS[n].field])
                      for n in names])
    if np.any(start <= 0):
        bad = names[int(np.flatnonzero(start <= 0)[0])]
        raise ParameterError("--params", bad, "starts at 0; give it a positive start")
    # The mujoco[sysid] extra, needed here only. Imported by name: mujoco.sysid ships
    # py.typed, and a static import makes mypy read the untyped mujoco package as typed
    # source (every binding of the compiled modules then "missing").
    sysid: Any = importlib.import_module("mujoco.sysid")
    if not hasattr(sysid, "optimize"):  # its __init__ hides a missing dependency
        raise ParameterError("--model", "contact", "needs the dependencies of mujoco.sysid: "
                             "pip install 'mujoco[sysid]'")

    params = sysid.ParameterDict()
    for name, x0 in zip(names, start, strict=True):
        low, high = CONTACT_PARAMETERS[name].bounds
        params.add(sysid.Parameter(name, x0, low * x0, high * x0))
    evaluations = 0

    def residual_fn(x: np.ndarray, _: Any) -> tuple[list[np.ndarray], None, None]:
        nonlocal evaluations
        evaluations += 1
        v, c = _apply(vehicle, contact, names, x)
        results = run_contact_batch([(v, c, s) for s in scenarios])
        out = []
        for run, result in zip(runs, results, strict=True):
            if result.run is None:
                raise SimulationError(f"the contact model failed on {run.name} at "
                                      f"{dict(zip(names, x.tolist(), strict=True))}: "
                                      f"{result.error}")
            pred = result.run
            q = np.column_stack([np.interp(run.t, pred.t, pred.q[:, j]) for j in range(3)])
            out.append(np.concatenate([(q[:, :2] - run.q[:, :2]).ravel() / noise.position,
                                       (q[:, 2] - run.q[:, 2]) / noise.heading]))
        return out, None, None

    began = time.perf_counter()
    opt, result = sysid.optimize(params, residual_fn, optimizer="scipy", verbose=False,
                                 diff_step=diff_step)
    x = opt.as_vector()
    residuals, _, _ = residual_fn(x, opt)
    _, half = sysid.calculate_intervals(residuals, result.jac)
    seconds = time.perf_counter() - began
    r = np.concatenate(residuals)
    v, c = _apply(vehicle, contact, names, x)
    estimates = tuple(ContactEstimate(name=n, unit=CONTACT_PARAMETERS[n].unit,
                                      start=float(s), value=float(val),
                                      half_width=float(h))
                      for n, s, val, h in zip(names, start, x, half, strict=True))
    return ContactCalibration(estimates=estimates, vehicle=v, contact=c,
                              rms=float(np.sqrt(np.mean(r**2))), evaluations=evaluations,
                              seconds=seconds)


__all__ = ["CONTACT_PARAMETERS", "DIFF_STEP", "ContactCalibration", "ContactEstimate",
           "ContactParameter", "calibrate_contact"]
