"""The roller-memory form: its rows against the finite-roller model's, its energy books,
its limit n -> infinity, batching, and its plant (docs/roller_memory.md)."""

import dataclasses
import math

import numpy as np
import pytest

from analytic import FORMS, MODES, VehicleParams, simulate
from analytic.core.errors import ParameterError
from analytic.core.wheel_mass import wheel_mass
from analytic.finite_rollers.contact import contact_terms
from analytic.reduced import ReducedPlant, energy_balance
from analytic.reduced.dynamics import body_model
from analytic.reduced.forms import ModelForm
from analytic.reduced.integrate import simulate_roller_memory
from analytic.reduced.roller_terms import absolute_spin_rows, contact_constraint_rows

P = VehicleParams()
OFFSET = VehicleParams(com_x=0.03, com_y=-0.04)


def _torque(t: float) -> np.ndarray:
    return np.array([0.5 * math.sin(2 * t), 0.4 * math.cos(3 * t) - 0.1, 0.3 + 0.2 * t,
                     -0.6 * math.sin(t + 1)])


@pytest.mark.parametrize("psi_of_half", [-1.0, 0.0, 1.0])
def test_rows_are_the_finite_roller_models(psi_of_half: float) -> None:
    """K and J at psi = 0, +-pi/n from the reduced package's contact geometry equal the
    finite-roller model's closed forms (contact.py, (C))."""
    psi = psi_of_half * math.pi / P.n_rollers
    ct = contact_terms(P, np.full(4, psi), np.array(P.handedness, dtype=float))
    eps = np.array([1.0, -1.0, -1.0, 1.0])
    xw = np.array([x for x, _ in P.wheel_positions])
    yw = np.array([y for _, y in P.wheel_positions])
    cg = math.cos(P.gamma)
    J = np.stack([-eps * ct.lat / P.r, -eps / P.r, (eps * (ct.lat * yw - xw) - ct.x_c) / P.r],
                 axis=-1)
    K = cg * J
    K[:, 0] += ct.spin * eps
    K[:, 2] += ct.a_z - ct.spin * eps * yw
    # Two independent evaluations of the same closed forms: rounding only.
    np.testing.assert_allclose(contact_constraint_rows(P, psi), J, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(absolute_spin_rows(P, psi), K, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("friction", [(0.0,) * 4, (0.8, 1.2, 0.6, 1.0)],
                         ids=["frictionless", "axle-friction"])
def test_work_equals_kinetic_energy_plus_losses(friction: tuple[float, ...]) -> None:
    params = OFFSET.replace(f=friction)
    run = simulate_roller_memory(params, "roller_memory", _torque, t_end=2.0, dt=5e-4,
                                 qdot0=[0.4, -0.3, 2.0], squeeze=True)
    e = run.energy
    # The books are integrated by the same RK4 as the state and the friction update's
    # energy drop is booked as it happens, so the residual is RK4's own O(h^4) error:
    # measured 2.5e-9 J at 1 ms and 1.6e-10 J at 0.5 ms (order 4) against a work of
    # 2.2 to 3.9 J, hence 1e-9 of the work at 0.5 ms.
    assert abs(e.residual[-1]) < 1e-9 * abs(e.work[-1])
    assert np.abs(e.residual).max() < 1e-9 * (np.abs(e.work).max() + e.kinetic.max())
    for name in ("reentry", "lever", "mixing"):
        book = getattr(e, name)
        assert book[-1] > 0.0, name
        assert np.all(np.diff(book) >= -1e-15), name  # a loss only grows
    if any(friction):
        assert e.friction[-1] > 0.0
    assert e.store[-1] > 0.0


def test_the_losses_have_their_causes() -> None:
    """A forward run turns every wheel alike and moves no centre along its axle: the
    rollers barely spin, so no loss; a rotation loses in the lever jump, a strafe in the
    re-entry of rollers spun up a revolution earlier."""
    taus = np.stack([MODES[m].torque(0.5) for m in ("north", "east", "rotate_ccw")])
    run = simulate_roller_memory(P, "roller_memory", taus, t_end=1.0, decimation=100)
    e = run.energy
    work = e.work[:, -1]
    north, east, rotate = 0, 1, 2
    # Measured: north 3e-5, east 6.6e-3, rotation 2.4e-2 of the work in all losses.
    assert (e.reentry[north, -1] + e.mixing[north, -1]) < 1e-4 * work[north]
    # No lever jump without yaw (east: 7e-40 J, the rounding of w = 0).
    assert e.lever[north, -1] < 1e-12 * work[north] and e.lever[east, -1] < 1e-12 * work[east]
    assert e.reentry[east, -1] > 1e-3 * work[east]
    assert e.lever[rotate, -1] > e.reentry[rotate, -1] > 0.0


def _limit_vehicle(n: int) -> VehicleParams:
    """The default vehicle with n rollers a wheel, their total mass and own-axis inertia
    held (as the finite-roller model's limit test)."""
    base = wheel_mass(P)
    total_mass, total_spin = P.n_rollers * P.m_roller, P.n_rollers * base.roller_axial
    q = P.replace(n_rollers=n, m_roller=total_mass / n)
    unit = wheel_mass(q).roller_axial / q.m_roller
    return q.replace(m_roller=total_spin / (n * unit))


def test_roller_count_limit() -> None:
    """As n -> infinity the geometric terms vanish and the yaw rate tends to
    ``corrected_rollers``, as ``finite_rollers`` does."""
    out = {}
    tau = MODES["rotate_ccw"].torque(0.5)
    for n in (12, 24, 48, 96):
        q = _limit_vehicle(n)
        assert n * wheel_mass(q).roller_axial == pytest.approx(
            P.n_rollers * wheel_mass(P).roller_axial, rel=1e-12)
        run = simulate_roller_memory(q, "roller_memory", tau, t_end=1.0, decimation=1000,
                                     squeeze=True)
        reduced = simulate(q, "corrected_rollers", tau, t_end=1.0, decimation=1000,
                           squeeze=True)
        mem = body_model(q, "roller_memory").memory
        assert mem is not None
        out[n] = (float(np.abs(mem.K_plus - mem.K_minus).max()), run.energy.lever[-1],
                  run.energy.reentry[-1], run.trajectory.nu[-1, 2] / reduced.nu[-1, 2])
    # The end rows' difference (axle shift, tilt) and the lever-jump losses fall like 1/n
    # (n events a revolution of size 1/n^2): each doubling halves them (lever-loss ratios
    # measured 0.485 and 0.496: the next order's share, 3 % at n = 12, hence 5 %).
    for a, b in ((12, 24), (24, 48)):
        assert out[b][0] / out[a][0] == pytest.approx(0.5, rel=0.05)
        assert out[b][1] / out[a][1] == pytest.approx(0.5, rel=0.05)
    # The re-entry loss of rollers spun a revolution earlier does not vanish (0.160, 0.111,
    # 0.104 J measured; the finite-roller model's about 0.1 J).
    assert out[48][2] > 0.5 * out[12][2]
    # The yaw rate gap to corrected_rollers: -0.50 %, -0.11 %, +0.005 % measured (cut by
    # 4.7, then by 22 as it crosses zero towards the store's lag floor, +0.06 % at n = 96);
    # each doubling cuts it by more than 3, as for finite_rollers (-0.62, -0.14, -0.014 %).
    gaps = [abs(1.0 - out[n][3]) for n in (12, 24, 48, 96)]
    assert gaps[1] < gaps[0] / 3 and gaps[2] < gaps[1] / 3, gaps
    # Beyond, the store's one-revolution lag is left: +0.058 % at n = 96 (measured), as
    # finite_rollers' +0.02 / +0.08 % strafing at n = 48 / 96; under 0.1 %.
    assert gaps[3] < 1e-3


def test_batch_equals_single_runs_and_mixes_with_other_forms() -> None:
    taus = np.stack([MODES[m].torque(0.4) for m in ("east", "rotate_cw", "north_west")])
    forms = ["roller_memory", "corrected", "roller_memory"]
    batch = simulate(P, forms, taus, t_end=0.3, qdot0=[0.1, -0.2, 0.3], decimation=10)
    for b in range(3):
        one = simulate(P, forms[b], taus[b], t_end=0.3, qdot0=[0.1, -0.2, 0.3],
                       decimation=10, squeeze=True)
        # Every operation is elementwise in the vehicle: equal bit for bit in one process.
        np.testing.assert_array_equal(batch.q[b], one.q)
        np.testing.assert_array_equal(batch.nu[b], one.nu)
        np.testing.assert_array_equal(batch.phi[b], one.phi)


def test_plant_equals_simulate() -> None:
    plant = ReducedPlant(P, "roller_memory", dt=1e-3, qdot0=(0.0, 0.5, 0.2))
    tau = MODES["north_east"].torque(0.5)
    plant.advance(tau, 200)
    run = simulate(P, "roller_memory", tau, t_end=0.2, qdot0=[0.0, 0.5, 0.2], squeeze=True)
    # The same step on the same torques, in one process: bit for bit.
    np.testing.assert_array_equal(plant.q, run.q[-1])
    np.testing.assert_array_equal(plant.nu, run.nu[-1])


def test_store_switches_need_the_store() -> None:
    with pytest.raises(ParameterError, match="sweep_ends"):
        ModelForm(sweep_ends=True)
    with pytest.raises(ParameterError, match="lever_loss"):
        ModelForm(lever_loss=True)
    with pytest.raises(ParameterError, match="store_compartments"):
        ModelForm(store_compartments=4)
    with pytest.raises(ParameterError, match="gyroscopic"):
        dataclasses.replace(FORMS["roller_memory"], gyroscopic=False)
    run = simulate(P, "roller_memory", None, t_end=0.01, squeeze=True)
    with pytest.raises(ParameterError, match="simulate_roller_memory"):
        energy_balance(run)


def test_store_compartments() -> None:
    mem = body_model(P, "roller_memory").memory
    assert mem is not None
    assert mem.compartments == 5 and mem.per_compartment == pytest.approx(11 / 5)
    each = body_model(P, dataclasses.replace(FORMS["roller_memory"], store_compartments=0))
    assert each.memory is not None
    assert each.memory.compartments == P.n_rollers - 1 and each.memory.per_compartment == 1.0
    # The vehicle's inertia does not depend on how the store is cut.
    np.testing.assert_array_equal(each.M, body_model(P, "roller_memory").M)
    assert "store-0" not in each.form.name


def test_vehicles_of_their_own_in_one_batch() -> None:
    """Per-vehicle constants (two roller counts, one store size) take the batched path
    with one row of constants per vehicle: each equals its single run bit for bit."""
    vehicles = [P, P.replace(n_rollers=10), OFFSET]
    taus = np.stack([MODES[m].torque(0.5) for m in ("east", "rotate_ccw", "north_east")])
    batch = simulate_roller_memory(vehicles, "roller_memory", taus, t_end=0.2, decimation=20)
    for b, params in enumerate(vehicles):
        one = simulate_roller_memory(params, "roller_memory", taus[b], t_end=0.2,
                                     decimation=20, squeeze=True)
        np.testing.assert_array_equal(batch.trajectory.nu[b], one.trajectory.nu)
        np.testing.assert_array_equal(batch.energy.reentry[b], one.energy.reentry)
