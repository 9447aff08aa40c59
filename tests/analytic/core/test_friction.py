"""Coulomb wheel friction with stiction: exact rest, the threshold, stopping, the QP."""

import numpy as np
import pytest
from scipy.optimize import minimize

from analytic import VehicleParams, simulate
from analytic.core.friction import FrictionSystem, friction_update
from analytic.modes import get_mode
from analytic.reduced import energy_balance
from analytic.reduced.dynamics import body_model
from analytic.reduced.kinematics import internal_mode

F = 10.0  # N per wheel: axle friction r f = 0.66 N m
STICKY = VehicleParams(f=(F, F, F, F), com_x=0.02, com_y=-0.03)


def test_below_friction_stays_exactly_at_rest() -> None:
    rng = np.random.default_rng(6)
    limit = STICKY.r * F
    tau = rng.uniform(-0.95, 0.95, size=(6, 4)) * limit
    tau[0] = get_mode("north").torque(0.99 * limit)
    q0 = rng.normal(size=(6, 3))
    tr = simulate(STICKY, ["corrected", "lin_shih", "corrected_rollers"] * 2, tau,
                  t_end=1.0, q0=q0, decimation=50)
    np.testing.assert_array_equal(tr.q, np.broadcast_to(q0[:, None], tr.q.shape))
    np.testing.assert_array_equal(tr.qdot, 0.0)
    np.testing.assert_array_equal(tr.phi, 0.0)


def test_internal_fighting_does_not_move_the_vehicle() -> None:
    # Torques far above friction, but along (1, -1, 1, -1): no generalized force.
    p = STICKY.replace(f=(0.5,) * 4)
    tau = 3.0 * internal_mode()
    tr = simulate(p, "corrected", tau, t_end=0.5, squeeze=True)
    np.testing.assert_array_equal(tr.qdot, 0.0)


@pytest.mark.parametrize("form", ["corrected", "lin_shih"])
def test_threshold_and_constant_slip_acceleration(form: str) -> None:
    p = VehicleParams(f=(F,) * 4)
    limit = p.r * F
    mode = get_mode("north")
    dt, t_end = 1e-3, 1.0
    tr = simulate(p, form, np.stack([mode.torque(0.999 * limit), mode.torque(1.5 * limit)]),
                  t_end=t_end, dt=dt)
    np.testing.assert_array_equal(tr.qdot[0], 0.0)
    # Above the threshold every wheel slips one way from the first step: constant
    # acceleration (torque minus friction), which the split scheme gives to rounding.
    m = body_model(p, form)
    a_tau = m.M_inv @ (m.J.T @ mode.torque(1.5 * limit))
    a_fric = m.M_inv @ (m.J.T @ (np.sign(m.J @ a_tau) * limit))
    t = tr.t[:, None]
    # velocities of O(1) m/s, rad/s summed over the steps: measured 4.2e-15; 1e-12 is margin
    np.testing.assert_allclose(tr.nu[1], (a_tau - a_fric) * t, rtol=0, atol=1e-12)
    # Positions: the first-order splitting applies friction after each RK4 step, so the
    # displacement exceeds the exact one by at most h/2 |a_fric| t.
    err = np.abs(tr.q[1, :, 1] - 0.5 * (a_tau - a_fric)[1] * tr.t**2)
    assert np.all(err <= 0.5 * dt * np.abs(a_fric[1]) * tr.t * (1 + 1e-9) + 1e-13)


def test_coasting_vehicle_stops_exactly_and_dissipates_its_energy() -> None:
    p = VehicleParams(f=(2.0,) * 4)
    dt = 1e-3
    tr = simulate(p, "corrected", None, t_end=3.0, dt=dt, qdot0=[0.0, 1.0, 0.0],
                  squeeze=True)
    m = body_model(p, "corrected")
    a_f = 4 * p.f[0] / m.M[1, 1]  # deceleration of pure forward motion
    stop = np.flatnonzero(np.all(tr.nu == 0.0, axis=1))[0]
    assert np.all(tr.nu[stop:] == 0.0) and np.all(tr.q[stop:] == tr.q[stop])
    # The stop time is v0 / a_f to within one step.
    assert abs(tr.t[stop] - 1.0 / a_f) <= dt
    bal = energy_balance(tr, rule="trapezoid")
    ke0 = bal.kinetic[0]
    # All the kinetic energy went into friction; the step in which the vehicle stops
    # (and the trapezoid across it) is off by at most one step's dissipation a_f v0 h m.
    assert abs(bal.dissipated[-1] - ke0) <= 2 * a_f * dt * ke0


def _systems(rng: np.random.Generator, n: int) -> tuple[FrictionSystem, list]:
    models = []
    for _ in range(n):
        p = VehicleParams(com_x=rng.uniform(-0.1, 0.1), com_y=rng.uniform(-0.1, 0.1),
                          f=tuple(rng.uniform(0.0, 5.0, size=4) * (rng.uniform(size=4) > 0.2)))
        models.append(body_model(p, str(rng.choice(["corrected", "corrected_rollers"]))))
    stack = {k: np.stack([getattr(m, k) for m in models]) for k in ("J", "M", "G", "A", "P",
                                                                     "null")}
    return FrictionSystem(**stack, limit=np.stack([m.friction for m in models])), models


def test_friction_update_solves_the_convex_problem() -> None:
    rng = np.random.default_rng(7)
    n = 60
    system, models = _systems(rng, n)
    h = 0.01
    # Velocities from "far above" to "well below" what one step of friction can stop.
    nu_free = rng.normal(size=(n, 3)) * np.logspace(-4, 0, n)[:, None]
    nu, lam = friction_update(system, nu_free, h)
    c = h * system.limit
    for k, m in enumerate(models):
        om, om_f = m.J @ nu[k], m.J @ nu_free[k]
        # Box, and friction opposing every slipping wheel (rounding of O(c) and O(|om|)).
        assert np.all(np.abs(lam[k]) <= c[k] * (1 + 1e-12) + 1e-15)
        slip = np.abs(om) > 1e-10 * (np.abs(om_f).max() + 1e-12)
        np.testing.assert_allclose(lam[k][slip], -c[k][slip] * np.sign(om[slip]), rtol=1e-12,
                                   atol=1e-15)
        # Exact dissipation: KE change = lambda . (phidot_f + phidot+) / 2 <= 0.
        dke = m.kinetic_energy(nu[k]) - m.kinetic_energy(nu_free[k])
        # dke is a difference of energies up to 15 J, so rounding is relative to those:
        # measured 7.8e-14 of dke at worst; rel=1e-9 is margin, abs=1e-18 covers stuck
        # vehicles where both sides are 0
        assert dke == pytest.approx(0.5 * lam[k] @ (om_f + om), rel=1e-9, abs=1e-18)
        assert dke <= 1e-18

        def objective(x: np.ndarray, k: int = k, m=m) -> float:
            d = x - nu_free[k]
            return 0.5 * d @ m.M @ d + float(np.sum(c[k] * np.abs(m.J @ x)))

        best = minimize(objective, nu_free[k], method="Nelder-Mead",
                        options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 4000}).fun
        # nu+ is the unique minimiser: no derivative-free search finds a lower value
        # (beyond the search's own 1e-12 relative resolution).
        assert objective(nu[k]) <= best * (1 + 1e-9) + 1e-16


def test_vehicles_held_by_friction_are_exactly_at_rest() -> None:
    rng = np.random.default_rng(8)
    system, _ = _systems(rng, 20)
    system = FrictionSystem(**{**{k: getattr(system, k) for k in ("J", "M", "G", "A", "P",
                                                                    "null")},
                               "limit": np.full((20, 4), 1.0)})
    nu_free = rng.normal(size=(20, 3)) * 1e-4  # far less than 1 s of friction can stop
    nu, _ = friction_update(system, nu_free, 1.0)
    np.testing.assert_array_equal(nu, 0.0)
