"""Energy bookkeeping of the reduced model: kinetic energy, wheel-torque power, friction.

Work-energy balance of Eq. (2R): with T = 1/2 nu^T M nu,

    dT/dt = nu . (J^T tau - c(nu) - J^T tau_f) = tau . phidot - sum_i r f_i |phidot_i|,

since nu . c(nu) = 0 (the rotating-frame and gyroscopic terms do no work) and
tau_f = r f sgn(phidot).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.params import VehicleParams
from analytic.reduced.dynamics import body_model
from analytic.reduced.forms import ModelForm
from analytic.reduced.trajectory import Trajectory


def kinetic_energy(params: VehicleParams, form: str | ModelForm,
                   nu: npt.ArrayLike) -> np.ndarray:
    """T = 1/2 nu^T M nu for robot-frame velocities nu (..., 3): shape (...) [J]."""
    return body_model(params, form).kinetic_energy(nu)


def torque_power(params: VehicleParams, form: str | ModelForm, nu: npt.ArrayLike,
                 tau: npt.ArrayLike) -> np.ndarray:
    """Power of the wheel torques tau . phidot = tau . (J nu), shape (...) [W]."""
    m = body_model(params, form)
    return np.sum(np.asarray(tau, dtype=float) * m.wheel_speeds(nu), axis=-1)


def friction_power(params: VehicleParams, form: str | ModelForm,
                   nu: npt.ArrayLike) -> np.ndarray:
    """Dissipation rate of the axle friction, sum_i r f_i |phidot_i| >= 0, shape (...) [W]."""
    m = body_model(params, form)
    return np.sum(m.friction * np.abs(m.wheel_speeds(nu)), axis=-1)


@dataclasses.dataclass(frozen=True, eq=False)
class EnergyBalance:
    """Cumulative energy terms of a :class:`Trajectory`, each (B, T) (or (T,) squeezed) [J].

    Attributes:
      t: Sample times (T,) [s].
      kinetic: Kinetic energy T(t).
      work: Work of the wheel torques since t[0], int tau . phidot dt.
      dissipated: Friction dissipation since t[0], int sum r f_i |phidot_i| dt.
      residual: kinetic - kinetic[0] - work + dissipated (0 for an exact integration).
    """

    t: np.ndarray
    kinetic: np.ndarray
    work: np.ndarray
    dissipated: np.ndarray
    residual: np.ndarray


def energy_balance(traj: Trajectory, *, rule: str = "simpson") -> EnergyBalance:
    """Work-energy balance of a run, the power integrated over its samples.

    Args:
      traj: A trajectory; record every step (``decimation=1``) for an accurate integral.
      rule: ``"simpson"`` (cumulative Simpson, O(dt^4) for smooth power) or ``"trapezoid"``.
    """
    if not isinstance(traj, Trajectory):
        raise ParameterError("traj", type(traj).__name__,
                             "must be a reduced-form Trajectory (a finite-roller run keeps its "
                             "energy books in FiniteRollerRun.energy)")
    if any(f.memory for f in traj.forms):
        raise ParameterError("traj", "a roller-memory run",
                             "keeps the store's energy and losses in its own books: use "
                             "analytic.reduced.integrate.simulate_roller_memory(...).energy")
    if rule not in ("simpson", "trapezoid"):
        raise ParameterError("rule", rule, "must be one of 'simpson', 'trapezoid'")
    # Imported here, not at the top: scipy.integrate takes about 0.5 s to import, which
    # every process that imports analytic (and every model's first call) would pay for.
    from scipy import integrate

    squeezed = traj.squeezed
    nu = traj.nu[None] if squeezed else traj.nu
    tau = traj.tau[None] if squeezed else traj.tau
    kinetic = np.stack([kinetic_energy(p, f, n) for p, f, n in
                        zip(traj.params, traj.forms, nu, strict=True)])
    p_tau = np.stack([torque_power(p, f, n, t) for p, f, n, t in
                      zip(traj.params, traj.forms, nu, tau, strict=True)])
    p_fric = np.stack([friction_power(p, f, n) for p, f, n in
                       zip(traj.params, traj.forms, nu, strict=True)])
    if traj.t.size < 2:
        work = np.zeros_like(kinetic)
        dissipated = np.zeros_like(kinetic)
    elif rule == "simpson" and traj.t.size >= 3:
        work = integrate.cumulative_simpson(p_tau, x=traj.t, axis=-1, initial=0.0)
        dissipated = integrate.cumulative_simpson(p_fric, x=traj.t, axis=-1, initial=0.0)
    else:
        work = integrate.cumulative_trapezoid(p_tau, x=traj.t, axis=-1, initial=0.0)
        dissipated = integrate.cumulative_trapezoid(p_fric, x=traj.t, axis=-1, initial=0.0)
    residual = kinetic - kinetic[:, :1] - work + dissipated
    if squeezed:
        return EnergyBalance(traj.t, kinetic[0], work[0], dissipated[0], residual[0])
    return EnergyBalance(traj.t, kinetic, work, dissipated, residual)
