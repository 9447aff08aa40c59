"""A finite-roller run over a time grid: :func:`simulate_finite_rollers`, its energy books
and the :class:`FiniteRollerRun` it returns."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from analytic.core.errors import ParameterError
from analytic.core.forcing import Forcing, TorqueInput
from analytic.core.params import NUM_WHEELS, VehicleParams
from analytic.core.samples import Samples
from analytic.finite_rollers.contact import check_roller_phases
from analytic.finite_rollers.dynamics import Rollers, State, Torques
from analytic.finite_rollers.integrator import Integrator, record_batch, samples
from analytic.finite_rollers.model import (
    MODEL_NAME,
    FiniteRollerModel,
    RollerSpinStart,
    finite_roller_model,
)
from analytic.reduced.integrate import batch_inputs, step_count, vehicle_list


@dataclasses.dataclass(frozen=True, eq=False)
class EnergyBooks:
    """Cumulative energy terms of a run at its sample times, each (B, T) (or (T,)) [J].

    Attributes:
      work: Motor work int tau . phidot dt since the start.
      kinetic_chassis: 1/2 nu^T M_chassis nu.
      kinetic_wheels: The rest of the carrier's energy (hub and roller masses, transverse
        inertias, wheel spin I_s): 1/2 nu^T (M_c - M_chassis) nu + 1/2 I_s |phidot|^2.
      kinetic_rollers: Every roller's own-axis spin energy 1/2 A sum omega^2.
      friction: Axle friction dissipation since the start (>= 0).
      impact: Hand-over impact losses since the start (>= 0).
      residual: work - (kinetic - kinetic[0]) - friction - impact (0 for exact integration).
    """

    work: np.ndarray
    kinetic_chassis: np.ndarray
    kinetic_wheels: np.ndarray
    kinetic_rollers: np.ndarray
    friction: np.ndarray
    impact: np.ndarray

    @property
    def kinetic(self) -> np.ndarray:
        """Total kinetic energy."""
        return self.kinetic_chassis + self.kinetic_wheels + self.kinetic_rollers

    @property
    def residual(self) -> np.ndarray:
        """Work-energy residual (see the class doc)."""
        k = self.kinetic
        return self.work - (k - k[..., :1]) - self.friction - self.impact


@dataclasses.dataclass(frozen=True, eq=False)
class FiniteRollerRun:
    """A finite-roller run: the trajectory, its energy books and the roller state.

    Attributes:
      trajectory: The sampled run (no reduced form: this model's energy is in ``energy``).
      energy: The energy books.
      roller_spin: Absolute roller spins at the end, (B, 4, n) (or (4, n)) [rad/s].
      contact_roller: Index of each wheel's floor roller at the end, (B, 4) (or (4,)).
      handovers: Number of hand-overs per wheel over the run, (B, 4) (or (4,)).
      boundary_impulses: Number of boundary impulses over the run (wheels that reached a
        roller boundary whose hand-over would have driven them back), (B,) (or ()).
      models: Each vehicle's model constants, B of them (one when squeezed).
    """

    trajectory: Samples
    energy: EnergyBooks
    roller_spin: np.ndarray
    contact_roller: np.ndarray
    handovers: np.ndarray
    boundary_impulses: np.ndarray
    models: tuple[FiniteRollerModel, ...]

    name = MODEL_NAME

def step_count_checked(t_end: float, dt: float, decimation: int) -> int:
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= MAX_DT):
        raise ParameterError("dt", dt, f"must lie in (0, {MAX_DT:g}] s")
    return step_count(t_end, dt, decimation)


DEFAULT_DT = 4e-3
"""Default grid step [s]: final speeds of 2 s Table 2 runs at 0.5 N m agree with 0.5 ms to
about 2e-6 relative (the scheme is fourth order; hand-overs cut steps exactly), far below the
0.3 % the comparisons resolve; most of a run's cost is then its hand-overs."""

MAX_DT = 0.01
"""Largest accepted step [s]: a roller passage at 1 m/s takes about 35 ms at n = 12."""

class Recorder:
    """Samples of the run at every ``decimation``-th grid time (filled by the compiled
    :func:`analytic.finite_rollers.integrator.record_vehicle`)."""

    def __init__(self, B: int, T: int) -> None:
        self.t = np.empty(T)
        self.samples = samples(B, T)

    def record_start(self, integ: Integrator, tau: np.ndarray) -> None:
        """Sample 0 at t = 0 under torques tau (Bt, 4)."""
        self.t[0] = 0.0
        record_batch(integ.rollers.kernels, integ.rollers.which, integ.arrays, 0,
                     np.ascontiguousarray(tau, dtype=float), self.samples)

def simulate_finite_rollers(
    params: VehicleParams | Sequence[VehicleParams] = VehicleParams(),  # noqa: B008
    torque: TorqueInput = None,
    *,
    t_end: float,
    dt: float = DEFAULT_DT,
    q0: npt.ArrayLike | None = None,
    qdot0: npt.ArrayLike | None = None,
    phi0: npt.ArrayLike | None = None,
    phases: npt.ArrayLike | None = None,
    roller_spin: RollerSpinStart = RollerSpinStart.CONTACT_RATE,
    decimation: int = 1,
    batch: int | None = None,
    squeeze: bool = False,
) -> FiniteRollerRun:
    """Integrate the rigid finite-roller model (module doc) for a batch of B vehicles.

    Vehicles, torques, initial states and roller phases may differ (length B or 1,
    broadcast); vehicles that differ run in the same compiled batch, each with its own
    constants, and must share their roller count (the length of the spin arrays).

    Args:
      params: The vehicle, or one per run: roller count ``n_rollers``, roller mass
        ``m_roller`` and profile (``gamma``, ``rho_mid``), masses and friction.
      torque: Wheel torques, any input :func:`analytic.simulate` takes: a
        :class:`TorqueProfile`, a callable t -> (4,) or (B, 4), a constant (4,) or (B, 4)
        [N m], or None.
      t_end: Duration, a whole number of steps [s].
      dt: Grid step [s], in (0, :data:`MAX_DT`]; hand-overs cut steps exactly.
      q0: Initial pose (x, y, theta), (3,) or (B, 3).
      qdot0: Initial inertial velocity (xdot, ydot, thetadot), (3,) or (B, 3); the wheel
        and contact-roller speeds follow from the rolling constraints.
      phi0: Initial wheel angles, (4,) or (B, 4) [rad].
      phases: Roller-ring phases per wheel (the wheel angle of roller 0 from the bottom at
        phi = 0, as ``mecanum_mj.model.geometry.roller_phases``), (4,) or (B, 4) [rad]; default 0
        (in phase, a roller middle at the bottom at phi = 0).
      roller_spin: Initial spin of the rollers off the floor (:class:`RollerSpinStart`).
      decimation: Record every ``decimation``-th step.
      batch: Force B copies.
      squeeze: With B = 1, return arrays without the batch axis.

    Returns:
      A :class:`FiniteRollerRun` with T = t_end / (dt decimation) + 1 samples.

    Raises:
      ParameterError: invalid input, naming it, its value and the valid range.
      SimulationError: the state diverged, or hand-overs chattered.
    """
    n_steps = step_count_checked(t_end, dt, decimation)  # the step bound before any work
    plist = vehicle_list(params)
    distinct = {id(p): finite_roller_model(p) for p in plist}
    models = [distinct[id(p)] for p in plist]
    if not isinstance(roller_spin, RollerSpinStart):
        raise ParameterError("roller_spin", roller_spin,
                             f"must be one of {', '.join(str(m) for m in RollerSpinStart)}")
    ph = check_roller_phases(plist[0], np.zeros(NUM_WHEELS) if phases is None else phases)
    forcing = Forcing(torque)
    B, vec = batch_inputs({"q0": (q0, 3), "qdot0": (qdot0, 3), "phi0": (phi0, NUM_WHEELS)},
                          {"params": len(plist), "phases": ph.shape[0] if ph.ndim == 2 else None,
                           "torque": forcing.batch}, batch=batch, squeeze=squeeze)
    q0a, qd0a, phi0a = np.array(vec["q0"]), vec["qdot0"], np.array(vec["phi0"])
    ph = np.broadcast_to(ph, (B, NUM_WHEELS))
    integ = start_integrator(models, q0a, qd0a, phi0a, ph, roller_spin, forcing)
    times = np.empty(2 * n_steps + 1)
    times[0::2] = np.arange(n_steps + 1) * dt
    times[1::2] = (np.arange(n_steps) + 0.5) * dt
    table = forcing.torques(times)  # (2 N + 1, 4, Bt)
    integ.torques.seed(times, table)
    grid = np.ascontiguousarray(table.transpose(0, 2, 1))  # (2 N + 1, Bt, 4)
    rec = Recorder(B, n_steps // decimation + 1)
    rec.t[:] = (np.arange(rec.t.size) * decimation) * dt
    rec.record_start(integ, grid[0])
    integ.advance(0, n_steps, dt, grid, decimation, rec.samples)
    return finish_run(rec, integ, float(dt), squeeze)


def start_integrator(models: FiniteRollerModel | Sequence[FiniteRollerModel], q0: np.ndarray,
                     qdot0: np.ndarray, phi0: np.ndarray, phases: np.ndarray,
                     roller_spin: RollerSpinStart, forcing: Forcing) -> Integrator:
    """The integrator of B vehicles (``models``: one, or one per vehicle) at poses q0 (B, 3),
    inertial velocities qdot0 (B, 3),
    wheel angles phi0 (B, 4) and roller phases (B, 4), the rollers off the floor spinning as
    ``roller_spin`` says, under ``forcing``."""
    B = q0.shape[0]
    c, s = np.cos(q0[:, 2]), np.sin(q0[:, 2])
    nu0 = np.stack([c * qdot0[:, 0] + s * qdot0[:, 1], -s * qdot0[:, 0] + c * qdot0[:, 1],
                    qdot0[:, 2]], axis=-1)
    rollers = Rollers(models, phases, phi0)
    if roller_spin is RollerSpinStart.CONTACT_RATE:
        kin = rollers.kinematics(phi0 + rollers.offset, nu0)
        rollers.spin[:] = kin.omega_c[:, :, None]
    elif roller_spin is RollerSpinStart.HUB:
        psi0 = phi0 + rollers.offset
        kin = rollers.kinematics(psi0, nu0)
        rel = np.mod(np.arange(rollers.n)[None, None, :] - rollers.contact[:, :, None],
                     rollers.n)
        pitch = rollers.models[0].kernel.pitch  # 2 pi / n, the same for every vehicle
        psi_k = psi0[:, :, None] + pitch * rel  # as the free sums of Rollers count
        cos_g = np.array([math.cos(m.params.gamma) for m in rollers.models])[:, None, None]
        sin_g = np.array([math.sin(m.params.gamma) for m in rollers.models])[:, None, None]
        hand = np.array([m.kernel.handedness for m in rollers.models])[:, :, None]
        rollers.spin[:] = (cos_g * kin.phidot[:, :, None]
                           + hand * sin_g * np.sin(psi_k) * nu0[:, 2, None, None])
    rollers.refresh(np.arange(B))
    state = State(nu0.copy(), q0.copy(), phi0.copy(), np.zeros(B))
    return Integrator(Torques(forcing, B), rollers, state)

def finish_run(rec: Recorder, integ: Integrator, dt: float, squeeze: bool) -> FiniteRollerRun:
    smp = rec.samples
    th = smp.q[..., 2]
    c, s = np.cos(th), np.sin(th)
    u, v = smp.nu[..., 0], smp.nu[..., 1]
    qdot = np.stack([c * u - s * v, s * u + c * v, smp.nu[..., 2]], axis=-1)
    arrays: dict[str, Any] = {"q": smp.q, "qdot": qdot, "nu": smp.nu, "phi": smp.phi,
                              "phidot": smp.phidot, "tau": smp.tau}
    books = {name: getattr(smp, name) for name in (
        "work", "kinetic_chassis", "kinetic_wheels", "kinetic_rollers", "friction", "impact")}
    rollers = integ.rollers
    B = len(rollers.models)
    final = rollers.kinematics(integ.state.phi + rollers.offset, integ.state.nu)
    spin = rollers.spin.copy()
    b_idx = np.arange(B)[:, None]
    spin[b_idx, np.arange(NUM_WHEELS)[None, :], rollers.contact] = final.omega_c
    contact, handovers = rollers.contact.copy(), rollers.handovers.copy()
    boundary = integ.boundary_events.copy()
    if squeeze:
        arrays = {k: a[0] for k, a in arrays.items()}
        books = {k: a[0] for k, a in books.items()}
        spin, contact, handovers, boundary = spin[0], contact[0], handovers[0], boundary[0]
    traj = Samples(t=rec.t, **arrays, params=tuple(m.params for m in rollers.models), dt=dt)
    return FiniteRollerRun(trajectory=traj, energy=EnergyBooks(**books), roller_spin=spin,
                           contact_roller=contact, handovers=handovers,
                           boundary_impulses=boundary, models=rollers.models)
