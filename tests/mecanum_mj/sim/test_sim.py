"""Running the contact model: Table 2 modes, determinism, rollout, errors."""

import math

import mujoco
import numpy as np
import pytest
from contact_presets import FAST

from analytic import ParameterError, SimulationError, VehicleParams
from analytic.core.profiles import TorqueProfile
from analytic.reduced.kinematics import inverse_kinematics
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.sim import initial_data, model_index, rollout_contact, simulate_contact

P = VehicleParams()
C = FAST.replace(settle_time=0.1)

# Table 2 with the rotation rows as Eq. 1 has them (erratum 6 of docs/errata.md): direction in {R}
MODES = {
    "N": ((-1, 1, 1, -1), (0, 1, 0)), "S": ((1, -1, -1, 1), (0, -1, 0)),
    "E": ((1, 1, -1, -1), (1, 0, 0)), "W": ((-1, -1, 1, 1), (-1, 0, 0)),
    "NE": ((0, 1, 0, -1), (1, 1, 0)), "NW": ((-1, 0, 1, 0), (-1, 1, 0)),
    "SW": ((0, -1, 0, 1), (-1, -1, 0)), "SE": ((1, 0, -1, 0), (1, -1, 0)),
    "CCW": ((-1, -1, -1, -1), (0, 0, 1)), "CW": ((1, 1, 1, 1), (0, 0, -1)),
}


def test_eq1_signs_match_table_2() -> None:
    for signs, direction in MODES.values():
        phidot = inverse_kinematics(P, 0.0, np.array(direction, float))
        # entries are 0 up to round-off or at least 7.4 rad/s (pure yaw): 1e-9 splits them
        nz = np.abs(phidot) > 1e-9
        assert np.array_equal(np.sign(phidot[nz]), np.array(signs, float)[nz])


@pytest.mark.parametrize("phase", ["in_phase", "random"])
@pytest.mark.parametrize("mode", list(MODES))
def test_modes_move_the_right_way(mode: str, phase: str) -> None:
    signs, direction = MODES[mode]
    run = simulate_contact(P, C.replace(roller_phase=phase, seed=3),
                           TorqueProfile.constant(0.5 * np.array(signs, float)), 0.3)
    move = run.q[-1] - run.q[0]
    d = np.array(direction, float)
    if d[2] != 0:
        # yaw of the right sign, translation negligible against the wheel-circle travel:
        # measured 1e-15 of it in phase, at most 0.7% with random phases (roller-gap bumps
        # unbalanced between wheels); 10% leaves room for other phase draws
        assert np.sign(move[2]) == d[2]
        assert np.hypot(move[0], move[1]) < 0.1 * abs(move[2]) * P.l
    else:
        u = d[:2] / np.linalg.norm(d[:2])
        along = move[:2] @ u
        assert along > 0
        # off-axis drift under 5% of the travel: measured 0.08% in phase (diagonals), at
        # most 1.7% with random phases (unbalanced roller-gap bumps); 5% is about 3x that
        assert abs(move[0] * u[1] - move[1] * u[0]) < 0.05 * along
    # one contact per touching roller, every sample
    assert run.max_roller_contacts is not None and run.max_roller_contacts.max() == 1


def test_same_inputs_give_bit_identical_runs() -> None:
    tau = TorqueProfile(t=np.array([0.0, 0.2, 0.4]),
                        tau=np.array([[0.3, -0.2, 0.5, 0.1], [-0.4, 0.4, 0.2, -0.1],
                                      [0.0, 0.3, -0.3, 0.2]]))
    c = C.replace(roller_phase="random", seed=7)
    a = simulate_contact(P, c, tau, 0.4, qdot0=(0.1, 0.2, 0.3))
    b = simulate_contact(P, c, tau, 0.4, qdot0=(0.1, 0.2, 0.3))
    for field in ("q", "qdot", "phi", "phidot", "pos", "quat", "roller_angle", "contacts"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


def test_rollout_matches_simulate_contact_bit_for_bit() -> None:
    tau = np.array([0.4, -0.1, 0.3, -0.5])
    run = simulate_contact(P, C, TorqueProfile.constant(tau), 0.2, record_dt=C.solver.timestep,
                           q0=(0.1, -0.2, 0.3))
    steps = len(run.t) - 1
    q0 = np.array([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0]])
    runs = rollout_contact(P, C, q0, np.zeros(3), np.tile(tau, (steps, 1)), nthread=2)
    assert len(runs) == 2 and runs[1].q.shape == (steps + 1, 3)
    # one conversion from recorded states serves both paths, so every field is equal
    for field in ("t", "q", "qdot", "phi", "phidot", "tau", "pos", "quat", "roller_angle"):
        np.testing.assert_array_equal(getattr(runs[0], field), getattr(run, field))


def test_initial_velocity_is_kinematically_consistent() -> None:
    qdot0 = np.array([0.2, -0.1, 0.4])
    run = simulate_contact(P, C, TorqueProfile.constant(np.zeros(4)), 0.02, q0=(0, 0, 0.5),
                           qdot0=qdot0)
    # set exactly; 1e-9 allows the yaw's round trip through the free joint's quaternion
    # (measured error 0)
    np.testing.assert_allclose(run.q[0], (0, 0, 0.5), atol=1e-9)
    # run.qdot[0] is the state initial_data set, before any step: only the rounding of the
    # quaternion / world-frame conversion remains (measured 1.1e-16 on 0.4 rad/s)
    np.testing.assert_allclose(run.qdot[0], qdot0, rtol=0, atol=1e-12)
    # wheel rates set from Eq. 1 itself: round-off only (measured error 0)
    np.testing.assert_allclose(run.phidot[0], inverse_kinematics(P, 0.5, qdot0), rtol=1e-12)


def test_bad_run_inputs() -> None:
    with pytest.raises(ParameterError) as err:
        simulate_contact(P, C, TorqueProfile.constant(np.zeros(4)), -1.0)
    assert err.value.name == "t_end"
    with pytest.raises(ParameterError) as err:
        simulate_contact(P, C, lambda t: np.full(4, math.nan), 0.1)
    assert err.value.name == "torque"
    with pytest.raises(ParameterError) as err:
        simulate_contact(P, C, TorqueProfile.constant(np.zeros(4)), 0.1, q0=(0, 0))
    assert err.value.name == "q0"


def test_divergence_becomes_a_simulation_error() -> None:
    with pytest.raises(SimulationError, match=r"t="):  # a spin of 1000 rad/s
        simulate_contact(P, C, TorqueProfile.constant(np.zeros(4)), 0.5, qdot0=(0, 0, 1e3))


def test_torques_beyond_the_ctrlrange_are_refused_not_clipped() -> None:
    with pytest.raises(ParameterError, match="ctrlrange"):
        simulate_contact(P, C, TorqueProfile.constant(np.full(4, 1e6)), 0.5)
    with pytest.raises(ParameterError, match="ctrlrange"):
        simulate_contact(P, C, lambda t: np.full(4, 25.0 if t > 0.01 else 0.0), 0.05)


def test_batched_stepping_matches_a_plain_step_loop_bit_for_bit() -> None:
    # a hold, a ramp (torque changes every step) and a hold: both paths of the stepper
    prof = TorqueProfile(t=np.array([0.0, 0.05, 0.09, 0.2]),
                         tau=np.array([[0.3, -0.2, 0.5, 0.1], [0.3, -0.2, 0.5, 0.1],
                                       [-0.4, 0.4, 0.2, -0.1], [-0.4, 0.4, 0.2, -0.1]]))
    run = simulate_contact(P, C, prof, 0.2, record_dt=0.01)
    m = compiled_model(P, C)
    idx = model_index(m, P)
    d = initial_data(P, C, model=m)
    every = round(0.01 / C.solver.timestep)
    ctrl = np.asarray(prof.sample(np.arange(len(run.t) * every) * C.solver.timestep))
    ref = [np.array(d.qpos[:7])]
    for k in range((len(run.t) - 1) * every):
        d.ctrl[idx.actuator] = ctrl[k]
        mujoco.mj_step(m, d)
        if (k + 1) % every == 0:
            ref.append(np.array(d.qpos[:7]))
    np.testing.assert_array_equal(run.pos, np.array(ref)[:, :3])
    np.testing.assert_array_equal(run.quat, np.array(ref)[:, 3:7])


def test_progress_reports_simulated_time_every_tenth_of_a_second() -> None:
    seen: list[float] = []
    run = simulate_contact(VehicleParams(), FAST, TorqueProfile.constant([0.1] * 4), 0.5,
                           progress=seen.append)
    # 0.1 s, 0.2 s, ... 0.5 s, then the final call at t_end: the calls are step times,
    # exact multiples of the timestep, so 1e-9 s is rounding of their sum only.
    np.testing.assert_allclose(seen, [0.1, 0.2, 0.3, 0.4, 0.5, 0.5], atol=1e-9)
    assert seen[-1] == pytest.approx(run.t[-1], abs=1e-9)  # same rounding as above


def test_direct_solref_form_reaches_the_model() -> None:
    contact = ContactParams.from_fields(stiffness=4000.0, damping=30.0)
    assert contact.softness.solref == (-4000.0, -30.0)
    from mecanum_mj.model import names
    from mecanum_mj.model.spec import build_model
    model = build_model(VehicleParams(), contact)
    rollers = [model.geom(names.roller_collision(w, k)).id for w in names.WHEEL_NAMES
               for k in range(VehicleParams().n_rollers)]
    # the rollers carry the contact (their priority makes it every roller contact's)
    np.testing.assert_array_equal(model.geom_solref[rollers],
                                  np.tile([-4000.0, -30.0], (4 * VehicleParams().n_rollers, 1)))
    assert ContactParams.from_fields(solref_form="timeconst").softness.solref == (0.02, 1.0)
    with pytest.raises(ParameterError, match="damping"):
        ContactParams.from_fields(damping=0.0)
