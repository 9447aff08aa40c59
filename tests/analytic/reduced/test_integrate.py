"""simulate(): closed forms, RK4 order, batch == loop bit for bit, solve_ivp cross-check."""

import math

import numpy as np
import pytest
from printed_equations import printed_acceleration
from scipy.integrate import solve_ivp

from analytic import FORMS, SimulationError, TorqueProfile, VehicleParams, simulate
from analytic.modes import get_mode
from analytic.reduced.dynamics import body_model, inertial_acceleration

PARAMS = VehicleParams()


@pytest.mark.parametrize("form", [name for name, f in FORMS.items() if not f.memory])
@pytest.mark.parametrize("mode", ["north", "east", "south_west"])
def test_constant_torque_translation_closed_form(form: str, mode: str) -> None:
    tau = get_mode(mode).torque(0.7)
    m = body_model(PARAMS, form)
    a = m.M_inv @ (m.J.T @ tau)  # constant: no yaw, so c(nu) = 0 along the whole run
    # the mode torques cancel in yaw term by term (measured exactly 0); 1e-12 is rounding
    # of J^T tau rows of O(10) with margin
    assert abs(a[2]) < 1e-12
    tr = simulate(PARAMS, form, tau, t_end=1.5, q0=[0.3, -0.2, 0.4], squeeze=True)
    t = tr.t[:, None]
    c, s = math.cos(0.4), math.sin(0.4)
    acc_in = np.array([c * a[0] - s * a[1], s * a[0] + c * a[1]])
    # RK4 integrates a constant acceleration exactly: only rounding of O(10 m/s) values
    # accumulated over 1500 steps (~1500 * 1e-15).
    np.testing.assert_allclose(tr.qdot[:, :2], acc_in * t, rtol=0, atol=1e-11)
    np.testing.assert_allclose(tr.q[:, :2], [0.3, -0.2] + 0.5 * acc_in * t**2, rtol=0,
                               atol=1e-11)
    # zero yaw acceleration keeps theta at 0.4 exactly (measured 0); 1e-14 is ~100 ulp of 0.4
    np.testing.assert_allclose(tr.q[:, 2], 0.4, rtol=0, atol=1e-14)


def _smooth_torque(t: float) -> np.ndarray:
    return np.array([0.6 * math.sin(1.3 * t) + 0.2, -0.4 * math.cos(0.7 * t),
                     0.5 * math.sin(2.1 * t + 0.3), 0.3 - 0.2 * t])


@pytest.mark.parametrize("form", ["lin_shih", "corrected_rollers"])
def test_rk4_converges_at_fourth_order(form: str) -> None:
    p = VehicleParams(com_x=0.02, com_y=0.03)
    kw = dict(t_end=2.0, qdot0=[0.3, -0.5, 1.5])
    ref = simulate(p, form, _smooth_torque, dt=1e-3, squeeze=True, **kw)  # type: ignore[arg-type]
    errs = []
    for dt in (0.04, 0.02, 0.01):
        tr = simulate(p, form, _smooth_torque, dt=dt, squeeze=True, **kw)  # type: ignore[arg-type]
        errs.append(np.abs(np.concatenate([tr.q[-1] - ref.q[-1], tr.qdot[-1] - ref.qdot[-1]]))
                    .max())
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    # Order 4: halving dt divides the error by 2^4 = 16; the asymptotic regime and the
    # reference's own error (~(1e-3/1e-2)^4 = 1e-4 of the finest) allow 13 to 19.
    assert all(13 < r < 19 for r in ratios), (errs, ratios)


def test_coasting_spin_and_translate() -> None:
    """The coasting case of erratum 3: 1 m/s with thetadot = 2 rad/s, no torque, 3 s."""
    kw = dict(t_end=3.0, qdot0=[1.0, 0.0, 2.0], dt=1e-3)
    ls = simulate(PARAMS, "lin_shih", None, squeeze=True, **kw)  # type: ignore[arg-type]
    co = simulate(PARAMS, "corrected", None, squeeze=True, **kw)  # type: ignore[arg-type]
    # Without the gyroscopic term the inertial velocity is constant: a straight line.
    # Rounding over 3000 steps of O(1) values.
    np.testing.assert_allclose(ls.qdot[:, :2], np.broadcast_to([1.0, 0.0], (ls.t.size, 2)),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(ls.q[:, 1], 0.0, rtol=0, atol=1e-12)
    # With it: (m0 + 4 I_w/r^2) udot = m0 w v etc., so the inertial velocity turns at
    # Omega = w (4 I_w / r^2) / m with constant speed; the path is a circle arc.
    p = PARAMS
    spin = 4 * p.I_w / p.r**2
    m = p.m_b + 4 * p.m_w + spin
    Omega = 2.0 * spin / m
    t = co.t
    vel = np.stack([np.cos(Omega * t), np.sin(Omega * t)], axis=1)
    pos = np.stack([np.sin(Omega * t), 1 - np.cos(Omega * t)], axis=1) / Omega
    # RK4 at 1 ms on rates of O(2 rad/s): global error ~(2e-3)^4 ~ 1e-11; 1e-9 is generous.
    np.testing.assert_allclose(co.qdot[:, :2], vel, rtol=0, atol=1e-9)
    np.testing.assert_allclose(co.q[:, :2], pos, rtol=0, atol=1e-9)
    np.testing.assert_allclose(co.q[:, 2], 2.0 * t, rtol=0, atol=1e-11)
    turned = math.degrees(math.atan2(co.qdot[-1, 1], co.qdot[-1, 0]))
    # docs/trust.md, coasting: the velocity turns by about 32 degrees.
    assert 31.5 < turned < 32.5


def _random_case(rng: np.random.Generator, friction: bool) -> tuple[
        VehicleParams, str, np.ndarray, np.ndarray, np.ndarray]:
    p = VehicleParams(
        m_b=rng.uniform(5, 15), I_b=rng.uniform(0.4, 2.5), m_w=rng.uniform(0.4, 0.8),
        I_w=rng.uniform(0.0008, 0.002), I_wz=rng.uniform(0.0004, 0.001),
        r=rng.uniform(0.05, 0.08), a=rng.uniform(0.15, 0.3), b=rng.uniform(0.15, 0.3),
        com_x=rng.uniform(-0.05, 0.05), com_y=rng.uniform(-0.05, 0.05),
        f=tuple(rng.uniform(4.0, 12.0, size=4)) if friction else (0.0,) * 4,
        n_rollers=int(rng.choice([8, 10, 12])), m_roller=0.01)
    form = str(rng.choice([name for name, f in FORMS.items() if not f.memory]))
    q0 = rng.normal(size=3)
    qdot0 = rng.normal(size=3) * [0.5, 0.5, 1.0]
    tau = rng.normal(size=(6, 4)) * 0.8
    tau[-2:] = 0.0  # end with no torque, so friction runs stop (stiction path)
    return p, form, q0, qdot0, tau


def test_batch_equals_loop_bit_for_bit() -> None:
    rng = np.random.default_rng(4)
    cases = [_random_case(rng, friction=bool(i % 2)) for i in range(5)]
    times = np.array([0.0, 0.2, 0.4, 0.7, 0.8, 1.2])
    params = [c[0] for c in cases]
    forms = [c[1] for c in cases]
    q0 = np.stack([c[2] for c in cases])
    qdot0 = np.stack([c[3] for c in cases])
    torque = TorqueProfile(times, np.stack([c[4] for c in cases]))
    kw = dict(t_end=2.5, dt=2e-3, decimation=5)
    batch = simulate(params, forms, torque, q0=q0, qdot0=qdot0, **kw)  # type: ignore[arg-type]
    for i, (p, form, q, qd, tau) in enumerate(cases):
        one = simulate(p, form, TorqueProfile(times, tau), q0=q, qdot0=qd,
                       **kw)  # type: ignore[arg-type]
        for name in ("q", "qdot", "nu", "phi", "phidot", "tau"):
            np.testing.assert_array_equal(getattr(batch, name)[i], getattr(one, name)[0],
                                          err_msg=f"vehicle {i}: {name}")
    # The friction cases came to rest: the stiction path ran inside the batch.
    assert np.all(batch.nu[1::2, -1] == 0.0)


def test_decimation_samples_the_same_run() -> None:
    kw = dict(t_end=0.6, qdot0=[0.2, 0.1, 1.0])
    full = simulate(PARAMS, "corrected", _smooth_torque, **kw)  # type: ignore[arg-type]
    dec = simulate(PARAMS, "corrected", _smooth_torque, decimation=20,
                   **kw)  # type: ignore[arg-type]
    np.testing.assert_array_equal(dec.q, full.q[:, ::20])
    np.testing.assert_array_equal(dec.t, full.t[::20])


def test_against_solve_ivp_on_random_vehicles() -> None:
    rng = np.random.default_rng(5)
    for _ in range(3):
        p, form, q0, qdot0, _ = _random_case(rng, friction=False)
        amp, freq, ph = rng.normal(size=4), rng.uniform(0.5, 3, size=4), rng.uniform(0, 6, 4)

        def torque(t: float, amp=amp, freq=freq, ph=ph) -> np.ndarray:
            return amp * np.sin(freq * t + ph)

        model = body_model(p, form)

        def rhs(t: float, y: np.ndarray, model=model, torque=torque) -> np.ndarray:
            return np.concatenate([y[3:], inertial_acceleration(model, y[:3], y[3:],
                                                                torque(t))])

        sol = solve_ivp(rhs, (0.0, 2.0), np.concatenate([q0, qdot0]), method="DOP853",
                        rtol=1e-11, atol=1e-12)
        tr = simulate(p, form, torque, t_end=2.0, q0=q0, qdot0=qdot0, squeeze=True)
        # DOP853 at rtol 1e-11 and RK4 at 1 ms (error ~1e-12 here) agree far below 1e-8.
        np.testing.assert_allclose(tr.q[-1], sol.y[:3, -1], rtol=0, atol=1e-8)
        np.testing.assert_allclose(tr.qdot[-1], sol.y[3:, -1], rtol=0, atol=1e-8)


def test_wheel_angles_integrate_wheel_speeds() -> None:
    tr = simulate(PARAMS, "corrected_rollers", _smooth_torque, t_end=1.0,
                  qdot0=[0.3, 0.2, 1.0], phi0=[0.1, 0.2, 0.3, 0.4], squeeze=True)
    assert np.array_equal(tr.phi[0], [0.1, 0.2, 0.3, 0.4])
    dphi = np.diff(tr.phi, axis=0) / np.diff(tr.t)[:, None]
    mid = 0.5 * (tr.phidot[1:] + tr.phidot[:-1])
    # Midpoint rule vs exact: error dt^2/12 |phidddot| ~ 1e-7 * O(50 rad/s^3).
    np.testing.assert_allclose(dphi, mid, rtol=0, atol=1e-5)


def test_divergence_is_reported_with_time_and_vehicle() -> None:
    def huge(t: float) -> np.ndarray:
        return np.array([[0.0] * 4, [1e306, -1e306, 1e306, 1e306]]) * (t > 0.05)

    with pytest.raises(SimulationError, match=r"t = 0\.0[0-9]+ s in vehicle 1"):
        simulate(PARAMS, "corrected", huge, t_end=0.2)


def test_shapes() -> None:
    tr = simulate([PARAMS, PARAMS.replace(m_b=12.0)], "corrected", None, t_end=0.01,
                  decimation=5)
    assert tr.q.shape == (2, 3, 3) and tr.phi.shape == (2, 3, 4) and tr.t.shape == (3,)
    assert tr.vehicle(1).q.shape == (3, 3) and tr.vehicle(1).params[0].m_b == 12.0


def test_fast_path_coefficients_equal_the_body_model() -> None:
    from analytic.reduced.stepper import quadratic_coefficients

    rng = np.random.default_rng(9)
    p = VehicleParams(com_x=0.04, com_y=-0.02)
    nu = rng.normal(size=(20, 3)) * 2
    tau = rng.normal(size=(20, 4))
    u, v, w = nu.T
    mono = np.stack([u * u, u * v, u * w, v * v, v * w, w * w], axis=1)
    for form in FORMS:
        m = body_model(p, form)
        fast = tau @ m.G.T + mono @ quadratic_coefficients(m).T
        # Same equation, regrouped into monomials: rounding of O(10) accelerations.
        np.testing.assert_allclose(fast, m.acceleration(nu, tau), rtol=0, atol=1e-12)


def test_integrated_lin_shih_is_the_printed_equation() -> None:
    p = VehicleParams(com_x=0.03, com_y=0.05)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[3:], printed_acceleration(p, y[:3], y[3:], _smooth_torque(t))])

    y0 = np.array([0.1, -0.2, 0.3, 0.4, -0.1, 1.2])
    sol = solve_ivp(rhs, (0.0, 2.0), y0, method="DOP853", rtol=1e-11, atol=1e-12)
    tr = simulate(p, "lin_shih", _smooth_torque, t_end=2.0, q0=y0[:3], qdot0=y0[3:],
                  squeeze=True)
    # Eq. (3) with the printed M(q), C(q, qdot) in {I} against the robot-frame fast path:
    # both integrations are accurate far below 1e-8.
    np.testing.assert_allclose(tr.q[-1], sol.y[:3, -1], rtol=0, atol=1e-8)
    np.testing.assert_allclose(tr.qdot[-1], sol.y[3:, -1], rtol=0, atol=1e-8)


def test_blocks_of_the_torque_table_do_not_change_results(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import analytic.reduced.integrate as integrate

    rng = np.random.default_rng(10)
    times = np.linspace(0.0, 1.0, 7)
    torque = TorqueProfile(times, rng.normal(size=(3, 7, 4)))
    kw = dict(t_end=1.0, dt=1e-3, decimation=25, qdot0=[0.2, 0.1, 0.5])
    whole = simulate([PARAMS, PARAMS.replace(com_x=0.02), PARAMS], "corrected", torque,
                     **kw)  # type: ignore[arg-type]
    monkeypatch.setattr(integrate, "_BLOCK_VALUES", 7 * 97)  # blocks of a few steps
    pieces = simulate([PARAMS, PARAMS.replace(com_x=0.02), PARAMS], "corrected", torque,
                      **kw)  # type: ignore[arg-type]
    for name in ("q", "qdot", "phi", "tau"):
        np.testing.assert_array_equal(getattr(whole, name), getattr(pieces, name))
