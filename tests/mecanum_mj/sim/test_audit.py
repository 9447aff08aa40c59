"""Energy audit of the contact model: the books close, the split is complete, replay = loop."""

import dataclasses

import mujoco
import numpy as np
import pytest

from analytic import VehicleParams
from analytic.modes import MODES
from mecanum_mj.comparison.energy_summary import contact_energy
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.sim import initial_data, initial_state, model_index
from mecanum_mj.sim.audit import GROUPS, EnergyAudit, body_groups, body_kinetic_energy
from mecanum_mj.sim.rollout import rollout_states

P = VehicleParams()
C = ContactParams.from_fields(settle_time=0.1, timestep=0.001)
T_END = 0.4


def _audited(params: VehicleParams, contact: ContactParams, mode: str, torque: float,
             t_end: float = T_END) -> EnergyAudit:
    m = compiled_model(params, contact)
    idx = model_index(m, params)
    d = initial_data(params, contact, model=m)
    d.ctrl[idx.actuator] = MODES[mode].torque(torque)
    audit = EnergyAudit(m)
    audit.step(d, round(t_end / contact.solver.timestep))
    audit.finish(d)
    return audit


def test_body_groups_cover_the_vehicle() -> None:
    m = compiled_model(P, C)
    group = body_groups(m)
    counts = np.bincount(group[group >= 0], minlength=len(GROUPS))
    assert counts.tolist() == [1, 4, 4 * P.n_rollers, 0]


def test_kinetic_split_sums_to_mj_energy_vel() -> None:
    m = compiled_model(P, C)
    idx = model_index(m, P)
    d = initial_data(P, C, model=m, qdot0=(0.3, 0.4, 1.5))
    d.ctrl[idx.actuator] = MODES["rotate_ccw"].torque(0.5)
    mujoco.mj_step(m, d, 50)
    mujoco.mj_forward(m, d)
    mujoco.mj_energyVel(m, d)
    total = body_kinetic_energy(d).sum() + 0.5 * np.sum(m.dof_armature * d.qvel**2)
    # the same quadratic form summed in another order: round-off only
    assert total == pytest.approx(d.energy[1], rel=1e-12)


@pytest.mark.parametrize("mode", ["north", "east", "rotate_ccw"])
def test_books_close(mode: str) -> None:
    books = _audited(P, C, mode, 0.5).books
    assert books.motor_work > 1.0
    assert books.kinetic_change["total"] > 0.9 * books.motor_work
    assert books.contact_dissipation > 0.0
    assert books.wheel_friction == 0.0  # the default vehicle has no wheel friction
    # measured 1e-6 of the motor work at 1 ms (2 s runs); the residual is the O(h) mismatch
    # of the Coriolis and gravity terms, 100x margin
    assert abs(books.residual) < 1e-4 * books.motor_work
    assert books.contact_normal + books.contact_tangential == pytest.approx(
        books.contact_dissipation)
    split = sum(books.normal_by_geom) + sum(books.tangential_by_geom)
    assert split == pytest.approx(books.contact_dissipation, rel=1e-9, abs=1e-12)


def test_books_close_with_wheel_friction_and_both_cones() -> None:
    params = dataclasses.replace(P, f=(0.5, 0.5, 0.5, 0.5))
    for cone in ("elliptic", "pyramidal"):
        contact = C.replace(cone=cone, timestep=0.0005)
        books = _audited(params, contact, "north", 0.5).books
        # Coulomb torque r f at each wheel times the wheel angle turned: tens of mJ in 0.4 s
        assert books.wheel_friction > 1e-3
        # measured 6e-5 of the motor work (elliptic, 0.5 ms; 1.2e-4 at 1 ms, O(h))
        assert abs(books.residual) < 3e-4 * books.motor_work


def test_lean_books_equal_the_books_by_geom() -> None:
    m = compiled_model(P, C)
    idx = model_index(m, P)
    books = []
    for by_geom in (True, False):
        d = initial_data(P, C, model=m)
        d.ctrl[idx.actuator] = MODES["north_east"].torque(0.5)
        audit = EnergyAudit(m, by_geom=by_geom)
        audit.step(d, 100)
        books.append(audit.finish(d))
    full, lean = books
    assert lean.normal_by_geom.size == 0
    for name in ("motor_work", "contact_normal", "contact_tangential", "residual"):
        assert getattr(lean, name) == pytest.approx(getattr(full, name), rel=1e-9, abs=1e-12)


def test_residual_shrinks_with_the_step() -> None:
    coarse = _audited(P, C.replace(timestep=0.002), "rotate_ccw", 0.5).books
    fine = _audited(P, C.replace(timestep=0.0005), "rotate_ccw", 0.5).books
    # first order in h: a 4x smaller step gives about 4x less; 2x leaves room for noise
    assert abs(fine.residual) < 0.5 * abs(coarse.residual)


def test_replay_of_rollout_states_matches_the_step_loop() -> None:
    m = compiled_model(P, C)
    idx = model_index(m, P)
    steps = 200
    ctrl = np.zeros((steps, m.nu))
    ctrl[:, idx.actuator] = MODES["north_east"].torque(0.5)
    start = initial_state(P, C, (0, 0, 0), (0, 0, 0), model=m)
    states = rollout_states([m], [start], ctrl[None], nthread=0)[0]
    replay = EnergyAudit(m)
    d = mujoco.MjData(m)
    d.qacc_warmstart[:] = start[1]
    replay.replay(d, states, ctrl)
    replay.finish(d)
    loop = EnergyAudit(m)
    d2 = initial_data(P, C, model=m)
    d2.ctrl[idx.actuator] = ctrl[0]
    loop.step(d2, steps)
    loop.finish(d2)
    a, b = replay.books, loop.books
    assert a.steps == b.steps == steps
    # forces solved again from the recorded states: equal to the solver tolerance (1e-10);
    # 1e-6 of the motor work leaves room for its accumulation over 200 steps
    tol = 1e-6 * b.motor_work
    assert a.motor_work == pytest.approx(b.motor_work, abs=tol)
    assert a.contact_normal == pytest.approx(b.contact_normal, abs=tol)
    assert a.contact_tangential == pytest.approx(b.contact_tangential, abs=tol)
    assert a.kinetic_change["total"] == pytest.approx(b.kinetic_change["total"], abs=tol)
    assert a.residual == pytest.approx(b.residual, abs=tol)
    # 0.2 s from rest at 1 ms: the O(h) residual is 6e-4 of the little work done so far
    assert abs(a.residual) < 2e-3 * a.motor_work


def test_summary_entry_has_the_summary_keys() -> None:
    books = _audited(P, C, "north", 0.5, t_end=0.05).books
    out = contact_energy(books)
    for key in ("motor_work_J", "kinetic_energy_change_J", "dissipated_J",
                "dissipated_fraction", "residual_J"):
        assert key in out
    # nothing but the roller-floor contacts dissipates here (no wheel friction, no limits)
    assert out["dissipated_fraction"] == pytest.approx(
        books.contact_dissipation / books.motor_work, rel=1e-12)
    # the entry's residual is the books' own (same terms, other order: rounding only)
    assert out["residual_J"] == pytest.approx(books.residual, abs=1e-12 * books.motor_work)
