"""Physics checks of the rigid finite-roller model (analytic.finite_rollers)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tool_modules import load_tool

from analytic import (
    MODE_NAMES,
    MODES,
    ParameterError,
    TorqueProfile,
    Trajectory,
    VehicleParams,
    simulate,
)
from analytic.core.forcing import Forcing
from analytic.core.wheel_mass import wheel_mass
from analytic.finite_rollers import (
    FiniteRollerRun,
    RollerSpinStart,
    finite_roller_model,
    simulate_finite_rollers,
)
from analytic.finite_rollers.contact import contact_terms
from analytic.finite_rollers.dynamics import Rollers, State, Torques, kinematics, rhs
from analytic.finite_rollers.integrator import Integrator
from analytic.reduced import energy_balance
from analytic.reduced.dynamics import rigid_mass_matrix
from analytic.reduced.forms import FORMS
from analytic.reduced.roller_terms import (
    AXLE_SIGN,
    contact_constraint_rows,
    finite_roller_factor,
    roller_contact,
    roller_spin_rows,
)

P = VehicleParams()
H = math.pi / P.n_rollers


def _run(torque: object, t_end: float = 0.5, dt: float = 2e-3, **kw: object) -> FiniteRollerRun:
    return simulate_finite_rollers(P if "params" not in kw else kw.pop("params"),  # type: ignore[arg-type]
                                   torque, t_end=t_end, dt=dt, **kw)  # type: ignore[arg-type]


# ------------------------------------------------------------------ geometry


def test_contact_terms_match_the_vector_geometry() -> None:
    psi = np.linspace(-H, H, 9)[:, None] * np.ones(4)
    s = P.handedness
    T = contact_terms(P, psi, s)
    c = roller_contact(P, psi)
    # Same formulas written two ways (closed form vs cross products): rounding only.
    np.testing.assert_allclose(T.x_c, c.point[..., 0] * AXLE_SIGN, atol=1e-15)
    eps, xy = AXLE_SIGN, np.array(P.wheel_positions)
    J = np.stack([-eps * T.lat, -eps * np.ones_like(T.lat),
                  eps * (T.lat * xy[:, 1] - xy[:, 0]) - T.x_c], axis=-1) / P.r
    np.testing.assert_allclose(J, contact_constraint_rows(P, psi), rtol=1e-13, atol=1e-13)
    W = np.stack([T.spin * eps, 0 * T.spin, -T.spin * eps * xy[:, 1]], axis=-1)
    np.testing.assert_allclose(W, roller_spin_rows(P, psi), rtol=1e-13, atol=1e-10)
    # The contact moves +-15.0 mm along the axle at n = 12 (PHYSICS.md, exact profile).
    assert abs(T.x_c.max() - 0.0150) < 5e-5


def test_contact_term_derivatives_match_finite_differences() -> None:
    psi = np.linspace(-1.2 * H, 1.2 * H, 11)[:, None] * np.ones(4)
    s = P.handedness
    T = contact_terms(P, psi, s)
    step = 1e-6
    up, down = contact_terms(P, psi + step, s), contact_terms(P, psi - step, s)
    for name in ("x_c", "lat", "spin", "a_z"):
        fd = (getattr(up, name) - getattr(down, name)) / (2 * step)
        scale = np.abs(fd).max()
        # Central differences: truncation ~step^2 = 1e-12, rounding ~1e-16 / step = 1e-10.
        np.testing.assert_allclose(getattr(T, f"d_{name}"), fd, atol=1e-8 * scale)


def test_wheel_split_keeps_the_totals() -> None:
    wm = wheel_mass(P)
    # The split is exact by construction: hub + armature + ring = I_w, hub + ring = I_wz.
    assert wm.hub_inertia[0] + wm.armature + wm.ring_spin == pytest.approx(P.I_w, rel=1e-14)
    assert wm.hub_inertia[1] + wm.ring_perp == pytest.approx(P.I_wz, rel=1e-14)
    assert wm.hub_mass + P.n_rollers * wm.roller_mass == pytest.approx(P.m_w, rel=1e-14)


def test_wheel_split_matches_the_contact_model() -> None:
    from mecanum_mj.model import geometry
    from mecanum_mj.model.params import ContactParams

    mesh = geometry.wheel_geometry(P, ContactParams()).mass
    exact = wheel_mass(P)
    # The contact model takes A and T from a 32-sided revolved mesh, whose sections are
    # inscribed polygons: its inertia per unit mass is low by about 1 - cos^2(pi/32) ~ 1%.
    assert mesh.roller_axial == pytest.approx(exact.roller_axial, rel=0.015)
    assert mesh.roller_transverse == pytest.approx(exact.roller_transverse, rel=0.015)
    assert mesh.hub_mass == pytest.approx(exact.hub_mass, rel=1e-14)


def _lagrange_reference(P: VehicleParams, phases: np.ndarray, x: np.ndarray, qd: np.ndarray,
                        tau: np.ndarray) -> np.ndarray:
    """qddot of the full multibody by Lagrange's equations with multipliers.

    Coordinates (x, y, theta, phi_1..4, chi_ik), chi the roller angles relative to their
    hubs. T in these coordinates: the assembly locked (M_rb and I_w), plus for each roller
    A chidot (Omega_hub . a) + A chidot^2 / 2. The no-slip constraints at the floor rollers
    come from the vector geometry of analytic.reduced.roller_terms; dM/dt, dT/dq and dC/dt are
    central differences. No part of analytic.finite_rollers is used.
    """
    n = P.n_rollers
    nq = 7 + 4 * n
    A = wheel_mass(P).roller_axial
    Mrb = rigid_mass_matrix(P, FORMS["corrected"])
    s_i = np.array([-1.0, 1.0, -1.0, 1.0])
    g = P.gamma
    pitch = 2 * math.pi / n

    def T(q: np.ndarray, v: np.ndarray) -> float:
        th = q[2]
        c, s = math.cos(th), math.sin(th)
        nu = np.array([c*v[0] + s*v[1], -s*v[0] + c*v[1], v[2]])
        phd = v[3:7]
        chd = v[7:].reshape(4, n)
        psi = q[3:7, None] + phases[:, None] + pitch * np.arange(n)
        hub_a = math.cos(g) * phd[:, None] + (s_i * math.sin(g))[:, None] * np.sin(psi) * nu[2]
        return float(0.5 * nu @ Mrb @ nu + 0.5 * P.I_w * phd @ phd
                     + np.sum(0.5 * A * chd**2 + A * chd * hub_a))

    def mass(q: np.ndarray) -> np.ndarray:
        E = np.eye(nq)
        t = np.array([T(q, E[i]) for i in range(nq)])
        M = np.empty((nq, nq))
        for i in range(nq):
            for j in range(i, nq):
                M[i, j] = M[j, i] = T(q, E[i] + E[j]) - t[i] - t[j] if i != j else 2 * t[i]
        return M

    def contact_index(q: np.ndarray) -> np.ndarray:
        ang = q[3:7] + phases
        return np.mod(np.round(-ang / pitch), n).astype(int)
    kc = contact_index(x)

    def cons(q: np.ndarray) -> np.ndarray:
        th = q[2]
        c, s = math.cos(th), math.sin(th)
        Rm = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
        psi = q[3:7] + phases + pitch * kc
        psi = psi - 2 * math.pi * np.round(psi / (2 * math.pi))
        geo = roller_contact(P, psi)
        C = np.zeros((8, nq))
        for i in range(4):
            xi, yi = P.wheel_positions[i]
            P_i, a, F = geo.point[i], geo.axis[i], geo.foot[i]
            ea = np.array([AXLE_SIGN[i], 0.0, 0.0])
            Z = np.array([0.0, 0.0, 1.0])
            Vc = np.array([[1, 0, -yi], [0, 1, xi], [0, 0, 0.0]]) @ Rm  # d V_C / d qdot_xyth
            col_phi = np.cross(ea, P_i)
            col_w = np.cross(Z, P_i)
            col_chi = np.cross(a, P_i - F)
            block = Vc.copy()
            block[:, 2] += col_w
            C[2*i:2*i+2, 0:3] = block[:2]
            C[2*i:2*i+2, 3 + i] = col_phi[:2]
            C[2*i:2*i+2, 7 + i*n + kc[i]] = col_chi[:2]
        return C

    eps = 1e-6
    M = mass(x)
    Mdot = (mass(x + eps*qd) - mass(x - eps*qd)) / (2*eps)
    dTdq = np.array([(T(x + eps*e, qd) - T(x - eps*e, qd)) / (2*eps) for e in np.eye(nq)])
    C = cons(x)
    Cdot = (cons(x + eps*qd) - cons(x - eps*qd)) / (2*eps)
    Q = np.zeros(nq)
    Q[3:7] = tau
    K = np.block([[M, C.T], [C, np.zeros((8, 8))]])
    rhs = np.concatenate([Q - Mdot @ qd + dTdq, -Cdot @ qd])
    sol = np.linalg.solve(K, rhs)
    assert np.abs(C @ qd).max() < 1e-12  # the state rolls without slip
    assert np.array_equal(kc, contact_index(x))
    result: np.ndarray = sol[:nq]
    return result


def test_equations_match_a_full_lagrangian_reference() -> None:
    """(E) with the free rollers' gyroscopic term against Lagrange in full coordinates."""
    rng = np.random.default_rng(1)
    n = P.n_rollers
    phases = rng.uniform(0, 2 * math.pi / n, 4)
    th, nu, phi = 0.3, np.array([0.4, -0.7, 1.3]), rng.uniform(-1, 1, 4)
    tau = np.array([0.3, -0.2, 0.5, 0.1])
    model = finite_roller_model(P)
    rollers = Rollers(model, phases[None], phi[None])
    # Fast free rollers (3000 rad/s) make their gyroscopic coupling visible: dropping it
    # moves nudot by 0.016.
    rollers.spin[:] = rng.normal(scale=3000.0, size=(1, 4, n))
    kin, _ = kinematics(model, phi[None] + rollers.offset, nu[None])
    rollers.refresh(np.arange(1))
    st = State(nu[None].copy(), np.array([[0.0, 0.0, th]]), phi[None].copy(), np.zeros(1))
    ours = rhs(model, rollers, np.arange(1), st, tau[None]).nu[0]
    c, s = math.cos(th), math.sin(th)
    qd_xy = np.array([c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], nu[2]])
    psi_all = phi[:, None] + phases[:, None] + 2 * math.pi / n * np.arange(n)
    s_i = P.handedness
    omega = rollers.spin[0].copy()
    omega[np.arange(4), rollers.contact[0]] = kin.omega_c[0]
    chid = (omega - math.cos(P.gamma) * kin.phidot[0][:, None]
            - (s_i * math.sin(P.gamma))[:, None] * np.sin(psi_all) * nu[2])
    x = np.concatenate([[0.0, 0.0, th], phi, np.zeros(4 * n)])
    qd = np.concatenate([qd_xy, kin.phidot[0], chid.ravel()])
    qdd = _lagrange_reference(P, phases, x, qd, tau)
    rot = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
    rot_rate = nu[2] * np.array([[-s, c, 0], [-c, -s, 0], [0, 0, 0]])
    reference = rot @ qdd[:3] + rot_rate @ qd_xy
    # Central differences at 1e-6 on energies of ~6 J: ~1e-9 J/m rounding amplified by the
    # constraint solve; measured agreement 1.3e-7 on nudot ~ 1.5, hence 1e-6.
    np.testing.assert_allclose(ours, reference, atol=1e-6)


# ------------------------------------------------------------------ energy and order


@pytest.mark.parametrize("mode", ["north", "east", "rotate_ccw", "north_east"])
def test_work_equals_kinetic_energy_plus_losses(mode: str) -> None:
    run = _run(MODES[mode].torque(0.5), squeeze=True)
    e = run.energy
    # RK4 at 2 ms over 0.5 s: the books close to ~1e-6 of the work (order-4 error of the
    # work quadrature and of the state); the impact losses are booked exactly.
    assert abs(e.residual[-1]) < 1e-6 * e.work[-1]
    assert np.all(np.diff(e.impact) >= -1e-15)
    assert e.impact[-1] > 0  # at least one hand-over on every driven mode


def test_work_energy_with_axle_friction() -> None:
    params = P.replace(f=(1.0, 2.0, 1.5, 0.5))
    run = _run(MODES["east"].torque(0.5), params=params, squeeze=True)
    e = run.energy
    assert e.friction[-1] > 0.01 * e.work[-1]
    # The friction update is first order in dt in the state, but the books record exactly
    # the kinetic energy it removes, so the balance stays at RK4 accuracy (see above).
    assert abs(e.residual[-1]) < 1e-6 * e.work[-1]


def test_fourth_order_in_the_step() -> None:
    tau = np.stack([MODES["east"].torque(0.5), MODES["rotate_ccw"].torque(0.5)])
    final = {}
    for dt in (4e-3, 2e-3, 1e-3, 5e-4):
        run = _run(tau, t_end=0.4, dt=dt, decimation=round(0.4 / dt))
        final[dt] = run.trajectory.nu[:, -1]
    err = {dt: np.abs(final[dt] - final[5e-4]).max() for dt in (4e-3, 2e-3, 1e-3)}
    orders = [math.log2(err[4e-3] / err[2e-3]), math.log2(err[2e-3] / err[1e-3])]
    # Fourth order gives 4: measured 3.96 and 3.75 (final-speed errors 1.2e-7, 7.7e-9,
    # 5.7e-10 m/s). The second ratio is held down by the 1e-9 rad tolerance of the
    # hand-over location, which the step error approaches at 1 ms; hence 3.5.
    assert min(orders) > 3.5, orders


def test_handover_impulse_obeys_carnot() -> None:
    """The inelastic hand-over loses exactly the energy of the velocity jump (Carnot)."""
    model = finite_roller_model(P)
    phases = np.array([[0.0, 0.05, 0.1, 0.15]])
    phi = np.array([[H, 0.2, -0.1, H - 0.05]]) - phases  # wheel 1 on its boundary
    rollers = Rollers(model, phases, np.zeros((1, 4)))
    rollers.offset[:] = phases  # psi = phi + phases: wheel 1 at +pi/n
    rng = np.random.default_rng(3)
    rollers.spin[:] = rng.normal(scale=200.0, size=(1, 4, P.n_rollers))
    rollers.refresh(np.arange(1))
    nu = np.array([[0.6, -0.4, 1.5]])
    state = State(nu.copy(), np.zeros((1, 3)), phi.copy(), np.zeros(1))
    integ = Integrator(Torques(Forcing(None), 1), rollers, state)
    before, _ = kinematics(model, phi + rollers.offset, nu)
    arriving = rollers.spin[0, 0, (rollers.contact[0, 0] - 1) % P.n_rollers]
    integ._handover(np.arange(1))
    assert rollers.handovers[0].tolist() == [1, 0, 0, 0]
    after, _ = kinematics(model, state.phi + rollers.offset, state.nu)
    omega_minus = before.omega_c[0].copy()
    omega_minus[0] = arriving
    jump = np.concatenate([nu[0] - state.nu[0], before.phidot[0] - after.phidot[0],
                           omega_minus - after.omega_c[0]])
    metric = np.concatenate([np.zeros(3), np.full(4, model.kernel.I_s), np.full(4, model.kernel.A)])
    carnot = 0.5 * (jump[:3] @ model.kernel.M_c @ jump[:3] + np.sum(metric[3:] * jump[3:] ** 2))
    assert carnot > 0
    # Both are differences of energies of ~2 J: rounding ~1e-15 relative to that.
    assert integ.impact[0] == pytest.approx(carnot, rel=1e-9, abs=1e-13)


# ------------------------------------------------------------------ kinematics


def test_sweep_averaged_kinematics() -> None:
    """Sweep averages of the contact kinematics (uniform in psi: a steady sweep)."""
    x, wq = np.polynomial.legendre.leggauss(64)
    psi = H * x
    weights = 0.5 * wq
    J = contact_constraint_rows(P, psi[:, None] * np.ones(4))  # (K, 4, 3)
    ratios = {}
    for name, rphidot, axis in (("forward", np.array([-1.0, 1.0, 1.0, -1.0]), 1),
                                ("strafe", np.array([1.0, 1.0, -1.0, -1.0]), 0)):
        # Constant wheel speeds: the body twist that the four constraints allow.
        nu = np.stack([np.linalg.lstsq(Jk, rphidot / P.r, rcond=None)[0] for Jk in J])
        # In-phase rollers make the four constraints consistent at every psi (rounding).
        np.testing.assert_allclose(np.einsum("kij,kj->ki", J, nu),
                                   np.broadcast_to(rphidot / P.r, (psi.size, 4)), atol=1e-9)
        ratios[name] = 1.0 / abs(float(np.sum(weights * nu[:, axis])))
    # Forward motion does not see the rollers at all: exactly 1.
    assert ratios["forward"] == pytest.approx(1.0, abs=1e-13)
    # Strafe: |u| = R tan(g) cos(psi) phidot, whose uniform average is kappa exactly, so the
    # wheel turns 1/kappa = 1.01152 per unit of ideal travel (audit's ellipsoids: 1.0117).
    assert ratios["strafe"] == pytest.approx(1.0 / finite_roller_factor(P.n_rollers), rel=1e-12)
    # Yaw: the wheels' levers differ within a sweep (x_c has the handedness' sign), so a
    # constant yaw rate needs varying wheel speeds; the lever per unit r phidot is the
    # sweep mean of L_i = -R J_i,w = a + b / cos(psi) + s_i x_c(psi) (x_c odd: no share).
    lever = -P.r * np.sum(weights[:, None] * J[:, :, 2], axis=0)
    np.testing.assert_allclose(lever, lever[0], rtol=1e-13)
    closed = P.a + P.b * math.log(1 / math.cos(H) + math.tan(H)) / H
    assert lever[0] == pytest.approx(closed, rel=1e-12)
    # +0.597 % against the ideal a + b: the audit measured 0.4899 m, +0.60 %, on the
    # ellipsoids (whose contact runs +-13.6 mm instead of +-15.0 mm, which does not enter).
    assert lever[0] / (P.a + P.b) - 1.0 == pytest.approx(0.005967, abs=1e-6)


def test_strafe_travel_is_the_integral_of_the_exact_kinematics() -> None:
    run = _run(MODES["east"].torque(0.5), t_end=0.6, squeeze=True)
    traj = run.trajectory
    # In E with in-phase rollers u = R tan(g) cos(psi) phidot_1 (v = w = 0 by symmetry), so
    # the travel is R tan(g) times the sum of sin(psi) over the sweep pieces, whatever the
    # speed history: 2 sin(pi/n) per hand-over plus the two partial sweeps.
    n_over = int(run.handovers[0])
    psi_end = traj.phi[-1, 0] - traj.phi[0, 0] - (2 * H) * n_over  # psi_0 = 0
    predicted = P.r * math.tan(P.gamma) * (2 * math.sin(H) * n_over + math.sin(psi_end))
    # Integration error of RK4 at 2 ms (the velocity is good to ~1e-8 relative).
    assert traj.q[-1, 0] == pytest.approx(predicted, rel=1e-7)
    assert n_over >= 3


# ------------------------------------------------------------------ motions


def test_table2_directions() -> None:
    tau = np.stack([MODES[m].torque(0.5) for m in MODE_NAMES])
    run = _run(tau, t_end=0.5, decimation=250)
    nu = run.trajectory.nu[:, -1]
    for b, name in enumerate(MODE_NAMES):
        mode = MODES[name]
        if mode.yaw:
            assert np.sign(nu[b, 2]) == mode.yaw
            # Pure rotation: no drift at all with in-phase rollers (symmetry).
            assert np.hypot(nu[b, 0], nu[b, 1]) < 1e-9 * abs(nu[b, 2])
        else:
            d = np.asarray(mode.direction)
            cosang = float(np.dot(nu[b, :2], d) / np.linalg.norm(nu[b, :2]))
            # Diagonals drive the strafe part through the rollers (kappa, roller spin)
            # and the forward part not: about 1.3 degrees off 45; the others exactly on.
            assert math.degrees(math.acos(min(1.0, cosang))) < 2.0, name


def test_coasting_gyroscopic_turn() -> None:
    run = _run(None, t_end=3.0, dt=5e-3, qdot0=[0.0, 1.0, 2.0], decimation=50, squeeze=True)
    qd = run.trajectory.qdot
    turned = math.degrees(math.atan2(qd[-1, 1], qd[-1, 0]) - math.atan2(qd[0, 1], qd[0, 0]))
    reduced = simulate(P, "corrected_rollers", None, t_end=3.0, qdot0=[0.0, 1.0, 2.0],
                       squeeze=True)
    turned_reduced = math.degrees(math.atan2(reduced.qdot[-1, 1], reduced.qdot[-1, 0])
                                  - math.atan2(reduced.qdot[0, 1], reduced.qdot[0, 0]))
    # PHYSICS.md erratum 3: the velocity turns about 32 degrees in ``corrected``; the spin
    # inertia of the rollers adds to the accelerating mass but not to the centripetal term,
    # like the wheels', and turns it further, to 38.1 degrees in ``corrected_rollers``. The
    # rigid rollers agree with that to 0.5 degree (measured; hand-over losses and the stale
    # spins of re-entering rollers make the rest), hence 1.5.
    assert abs(turned - turned_reduced) < 1.5
    assert turned > 32.0
    assert run.energy.kinetic[-1] < run.energy.kinetic[0]


def test_roller_count_limit() -> None:
    """Grow n with the rollers' total mass and spin inertia fixed (module doc of the test)."""
    base = wheel_mass(P)
    total_mass, total_spin = P.n_rollers * P.m_roller, P.n_rollers * base.roller_axial
    out = {}
    for n in (12, 24, 48):
        q = P.replace(n_rollers=n, m_roller=total_mass / n)
        unit = wheel_mass(q).roller_axial / q.m_roller
        q = q.replace(m_roller=total_spin / (n * unit))
        assert n * wheel_mass(q).roller_axial == pytest.approx(total_spin, rel=1e-12)
        x_c = contact_terms(q, math.pi / n, 1.0).x_c
        run = simulate_finite_rollers(q, MODES["rotate_ccw"].torque(0.5), t_end=1.0,
                                      dt=4e-3, decimation=250, squeeze=True)
        reduced = simulate(q, "corrected_rollers", MODES["rotate_ccw"].torque(0.5),
                           t_end=1.0, decimation=1000, squeeze=True)
        out[n] = (float(x_c), run.energy.impact[-1], run.trajectory.nu[-1, 2] / reduced.nu[-1, 2])
    # The axle shift of the contact, hence the lever jump, falls like 1/n.
    assert out[24][0] / out[12][0] == pytest.approx(0.5, rel=0.02)
    assert out[48][0] / out[24][0] == pytest.approx(0.5, rel=0.01)
    # Impact losses of the lever jumps fall like n * (1/n)^2 = 1/n; the re-entry losses
    # of rollers that spun up a revolution earlier do not (about 0.1 J of the 0.39 J here).
    assert out[48][1] < 0.5 * out[12][1]
    # The yaw rate converges to corrected_rollers: after 1 s the gap is -0.62 %, -0.14 %,
    # -0.014 % (measured): the lever-jump losses (~1/n) outweigh the sweep-mean lever's
    # gain (+0.59 % at n = 12, ~1/n^2) and both vanish; each doubling cuts it by > 3.
    gaps = [abs(1.0 - out[n][2]) for n in (12, 24, 48)]
    assert gaps[1] < gaps[0] / 3 and gaps[2] < gaps[1] / 3, gaps


def test_batch_equals_loop() -> None:
    tau = np.stack([MODES["east"].torque(0.4), MODES["rotate_cw"].torque(0.3),
                    MODES["north_west"].torque(0.5)])
    phases = np.array([[0.0, 0.1, 0.2, 0.3], [0.05, 0.0, 0.4, 0.1], [0.2, 0.2, 0.0, 0.0]])
    batch = _run(tau, t_end=0.3, phases=phases, decimation=15)
    for b in range(3):
        one = _run(tau[b], t_end=0.3, phases=phases[b], decimation=15, squeeze=True)
        # The compiled step advances each vehicle alone: equal bit for bit in one process.
        np.testing.assert_array_equal(batch.trajectory.q[b], one.trajectory.q)
        np.testing.assert_array_equal(batch.trajectory.nu[b], one.trajectory.nu)
        np.testing.assert_array_equal(batch.handovers[b], one.handovers)


def _assert_same_run(batch: FiniteRollerRun, b: int, one: FiniteRollerRun) -> None:
    """Vehicle b of ``batch`` equals the single run ``one`` bit for bit."""
    for name in ("q", "nu", "phi", "phidot", "tau"):
        np.testing.assert_array_equal(getattr(batch.trajectory, name)[b],
                                      getattr(one.trajectory, name), err_msg=name)
    for name in ("work", "kinetic", "friction", "impact"):
        np.testing.assert_array_equal(getattr(batch.energy, name)[b],
                                      getattr(one.energy, name), err_msg=name)
    np.testing.assert_array_equal(batch.roller_spin[b], one.roller_spin)
    np.testing.assert_array_equal(batch.handovers[b], one.handovers)


@pytest.mark.parametrize("friction", [(0.0, 0.0, 0.0, 0.0), (1.0, 2.0, 1.5, 0.5)],
                         ids=["frictionless", "axle-friction"])
def test_compiled_batch_equals_single_runs_and_closes_its_books(
        friction: tuple[float, float, float, float]) -> None:
    """The compiled step advances each vehicle of a batch alone (a loop over vehicles, no
    batched reduction), so a batch equals its single runs bit for bit in one process; and
    every vehicle's books close as in the single-vehicle tests above."""
    params = P.replace(f=friction)
    tau = np.stack([MODES[m].torque(t) for m, t in (("north_east", 0.5), ("rotate_cw", 0.3),
                                                    ("west", 0.8), ("south", 0.2))])
    phases = np.array([[0.0, 0.1, 0.2, 0.3], [0.05, 0.0, 0.4, 0.1], [0.2, 0.2, 0.0, 0.0],
                       [0.0, 0.0, 0.0, 0.0]])
    qdot0 = np.array([[0.0, 0.0, 0.0], [0.1, -0.2, 0.3], [0.0, 0.3, 0.0], [0.0, 0.0, -0.5]])
    spin = RollerSpinStart.HUB
    batch = _run(tau, 0.4, params=params, phases=phases, qdot0=qdot0, decimation=20,
                 roller_spin=spin)
    for b in range(tau.shape[0]):
        one = _run(tau[b], 0.4, params=params, phases=phases[b], qdot0=qdot0[b],
                   decimation=20, roller_spin=spin, squeeze=True)
        _assert_same_run(batch, b, one)
    e = batch.energy
    assert np.all(e.impact[:, -1] > 0)  # every vehicle hands over
    if any(friction):
        assert np.all(e.friction[:, -1] > 0)
    # As test_work_equals_kinetic_energy_plus_losses (RK4 at 2 ms, here over 0.4 s): the
    # books close to ~1e-6 of the energy put in; the start energy enters the scale for the
    # vehicles started moving.
    assert np.all(np.abs(e.residual[:, -1]) < 1e-6 * (e.work[:, -1] + e.kinetic[:, 0]))


def test_a_batch_of_different_vehicles_equals_each_vehicle_alone() -> None:
    """Vehicles that differ (masses, inertia, roller mass and profile, handedness,
    friction) run in one compiled batch, each with its own constants: every run equals
    the vehicle's single run bit for bit in one process, and its books close."""
    mirrored = tuple(-h for h in P.handedness[:1]) + tuple(P.handedness[1:])
    vehicles = [P, P.replace(m_b=1.3 * P.m_b, I_b=0.8 * P.I_b, f=(1.0, 2.0, 1.5, 0.5)),
                P.replace(m_roller=0.5 * P.m_roller, rho_mid=1.1 * P.rho_mid),
                P.replace(roller_handedness=mirrored, com_x=0.02)]
    tau = np.stack([MODES[m].torque(0.5) for m in ("north_east", "rotate_cw", "west",
                                                   "south")])
    phases = np.array([[0.0, 0.1, 0.2, 0.3], [0.05, 0.0, 0.4, 0.1], [0.2, 0.2, 0.0, 0.0],
                       [0.0, 0.0, 0.0, 0.0]])
    batch = _run(tau, 0.4, params=vehicles, phases=phases, decimation=20,
                 roller_spin=RollerSpinStart.HUB)
    assert batch.trajectory.params == tuple(vehicles)
    for b, vehicle in enumerate(vehicles):
        one = _run(tau[b], 0.4, params=vehicle, phases=phases[b], decimation=20,
                   roller_spin=RollerSpinStart.HUB, squeeze=True)
        _assert_same_run(batch, b, one)
    # The vehicles do differ: no two end in the same state.
    ends = batch.trajectory.nu[:, -1]
    assert len({tuple(row) for row in ends}) == len(vehicles)
    e = batch.energy
    # As test_compiled_batch_equals_single_runs_and_closes_its_books (RK4 at 2 ms).
    assert np.all(np.abs(e.residual[:, -1]) < 1e-6 * e.work[:, -1])


def test_a_batch_of_vehicles_shares_its_roller_count() -> None:
    with pytest.raises(ParameterError, match=r"params.*\[8, 12\].*share n_rollers"):
        _run(np.zeros((2, 4)), 0.1, params=[P, P.replace(n_rollers=8)])
    with pytest.raises(ParameterError, match="params"):
        _run(np.zeros((3, 4)), 0.1, params=[P, P])


def test_torque_inputs_as_simulate_takes_them() -> None:
    tau = MODES["north_east"].torque(0.4)
    ramp = TorqueProfile(np.array([0.0, 0.1, 1.0]), np.stack([0 * tau, tau, tau]))
    runs = [_run(ramp, t_end=0.2, decimation=100, squeeze=True),
            _run(lambda t: ramp(t), t_end=0.2, decimation=100, squeeze=True)]
    # The same torques, interpolated by the profile's own call or by the forcing table:
    # the two interpolations differ in the last bit, hence a few ulps.
    np.testing.assert_allclose(runs[0].trajectory.nu, runs[1].trajectory.nu, rtol=1e-13,
                               atol=1e-15)
    np.testing.assert_array_equal(runs[0].trajectory.tau[-1], tau)


def test_random_phases_and_spin_start() -> None:
    rng = np.random.default_rng(0)
    phases = rng.uniform(0, 2 * H, 4)
    run = _run(MODES["north"].torque(0.5), phases=phases, qdot0=[0.0, 0.5, 0.0],
               roller_spin=RollerSpinStart.REST, squeeze=True)
    # Out-of-phase rollers make the chassis yaw a little (PHYSICS.md: degrees over 2 s).
    assert 0 < abs(run.trajectory.q[-1, 2]) < math.radians(5)
    assert abs(run.energy.residual[-1]) < 1e-6 * run.energy.work[-1]


def test_hub_spin_start() -> None:
    # Driving straight ahead the contact rollers do not turn on their hubs (the floor point
    # moves along the wheel's rolling direction), so a start with every roller turning with
    # its hub is the contact-rate start: the same runs to rounding.
    hub, rate = (simulate_finite_rollers(P, None, t_end=0.2, qdot0=[0.0, 0.5, 0.0],
                                         roller_spin=start, squeeze=True)
                 for start in (RollerSpinStart.HUB, RollerSpinStart.CONTACT_RATE))
    np.testing.assert_allclose(hub.roller_spin, rate.roller_spin, rtol=0, atol=1e-12)
    # Spinning in place from phi = 0 (roller 0 at the bottom of every wheel), the free
    # roller k turns with its hub: cos g phidot + s sin g sin(psi_k) w, psi_k = 2 pi k / n.
    # One 4 ms step turns the wheels by about 0.08 rad, short of a hand-over (pi / n =
    # 0.26 rad), so the free rollers still hold their start spins at the end.
    w = 2.0
    spin = simulate_finite_rollers(P, None, t_end=4e-3, dt=4e-3, qdot0=[0.0, 0.0, w],
                                   roller_spin=RollerSpinStart.HUB, squeeze=True)
    assert np.all(spin.handovers == 0) and np.all(spin.contact_roller == 0)
    n = P.n_rollers
    psi_k = 2.0 * math.pi * np.arange(1, n) / n
    expected = (math.cos(P.gamma) * spin.trajectory.phidot[0][:, None]
                + P.handedness[:, None] * math.sin(P.gamma) * np.sin(psi_k)[None, :] * w)
    # Rounding of a few products only.
    np.testing.assert_allclose(spin.roller_spin[:, 1:], expected, rtol=1e-12, atol=1e-12)


# ------------------------------------------------------------------ bad input


def test_bad_roller_count() -> None:
    with pytest.raises(ParameterError) as info:
        simulate_finite_rollers(P.replace(n_rollers=2), None, t_end=0.01)
    assert info.value.name == "n_rollers"


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"dt": 0.0}, "dt"),
    ({"dt": 0.05}, "dt"),
    ({"t_end": 0.0011}, "t_end"),
    ({"phases": [0.0, 0.0, 0.0]}, "phases"),
    ({"phases": [0.0, math.nan, 0.0, 0.0]}, "phases"),
    ({"roller_spin": "rest"}, "roller_spin"),
    ({"params": P.replace(m_roller=0.045)}, "m_roller"),
    ({"params": P.replace(n_rollers=4, rho_mid=0.01)}, "rho_mid"),
    ({"qdot0": np.zeros((2, 3)), "phases": np.zeros((3, 4))}, "batch"),
])
def test_bad_input(kwargs: dict[str, object], name: str) -> None:
    kw: dict[str, object] = {"t_end": 0.01, "dt": 1e-3} | kwargs
    params = kw.pop("params", P)
    with pytest.raises(ParameterError) as info:
        simulate_finite_rollers(params, None, **kw)  # type: ignore[arg-type]
    assert info.value.name == name


def test_stepped_plant_equals_the_batch_integrator() -> None:
    from analytic.finite_rollers import FiniteRollerPlant

    tau = np.array([0.4, -0.1, 0.3, -0.5])
    run = simulate_finite_rollers(P, TorqueProfile.constant(tau), t_end=0.4, dt=4e-3,
                                  roller_spin=RollerSpinStart.HUB, squeeze=True)
    plant = FiniteRollerPlant(P, dt=4e-3)
    plant.reset(np.zeros(3), np.zeros(3))
    for _ in range(10):  # ten held periods of ten steps: the same steps as one call
        plant.advance(tau, 10)
    # the same integrator from the same start under the same torques: equal bit for bit
    np.testing.assert_array_equal(plant.state[:3], run.trajectory.q[-1])
    np.testing.assert_array_equal(plant.state[3:], run.trajectory.qdot[-1])
    assert plant.t == pytest.approx(0.4, abs=1e-12)
    with pytest.raises(ParameterError, match="dt"):
        FiniteRollerPlant(P, dt=0.1)
    with pytest.raises(ParameterError, match="tau"):
        plant.advance(np.array([np.nan, 0.0, 0.0, 0.0]), 1)


# ------------------------------------------------------------------ roller boundaries


def _boundary_case() -> tuple[Integrator, np.ndarray]:
    """An integrator of one vehicle whose wheel 1 sits on its +pi/n boundary, turning
    outward slowly while the vehicle yaws: the hand-over's lever jump x_c -> -x_c then
    reverses the wheel (the compressive boundary of docs/finite_rollers.md)."""
    model = finite_roller_model(P)
    phases = np.array([[0.0, 0.05, 0.1, 0.15]])
    phi = np.array([[H, 0.2, -0.1, 0.1]]) - phases
    rollers = Rollers(model, phases, np.zeros((1, 4)))
    rollers.offset[:] = phases
    rng = np.random.default_rng(5)
    rollers.spin[:] = rng.normal(scale=50.0, size=(1, 4, P.n_rollers))
    rollers.refresh(np.arange(1))
    # u, w given; v such that wheel 1 turns outward at 0.2 rad/s on its old roller.
    u, w = -0.7, -1.08
    J = contact_constraint_rows(P, np.array([[H, 0.0, 0.0, 0.0]]))[0, 0]
    v = (0.2 - J[0] * u - J[2] * w) / J[1]
    nu = np.array([[u, v, w]])
    state = State(nu.copy(), np.zeros((1, 3)), phi.copy(), np.zeros(1))
    return Integrator(Torques(Forcing(None), 1), rollers, state), nu[0]


def test_boundary_impulse_is_the_projection_onto_both_contacts() -> None:
    integ, nu = _boundary_case()
    rollers = integ.rollers
    model = rollers.models[0]
    before, _ = kinematics(model, integ.state.phi + rollers.offset, nu[None])
    J_new = contact_constraint_rows(P, np.array([[-H, 0.0, 0.0, 0.0]]))[0, 0]
    assert before.phidot[0, 0] > 0 > J_new @ nu  # compressive: pushed back from both sides
    old_roller = rollers.contact[0, 0]
    new_roller = (old_roller - 1) % P.n_rollers
    spins_minus = rollers.spin[0].copy()
    spins_minus[np.arange(4), rollers.contact[0]] = before.omega_c[0]
    integ._handover(np.arange(1))
    assert integ.boundary_events[0] == 1
    nu_plus = integ.state.nu[0]
    # With the contact at +x_c and -x_c along a non-slipping axle both conditions agree
    # only without yaw: w+ = 0 exactly (it is set, not solved).
    assert nu_plus[2] == 0.0
    psi = integ.state.phi[0] + rollers.offset[0]
    after, _ = kinematics(model, psi[None], nu_plus[None])
    spins_plus = rollers.spin[0].copy()
    spins_plus[np.arange(4), rollers.contact[0]] = after.omega_c[0]
    # Both rollers of wheel 1 roll without slip: the spins are those of the rows at +-pi/n.
    K = {side: kinematics(model, np.array([[side * H, *psi[1:]]]), nu_plus[None])[0]
         for side in (1.0, -1.0)}
    assert spins_plus[0, old_roller] == pytest.approx(K[1.0].omega_c[0, 0], rel=1e-12)
    assert spins_plus[0, new_roller] == pytest.approx(K[-1.0].omega_c[0, 0], rel=1e-12)
    # The wheel leaves the boundary inward, on one roller or the other.
    assert after.phidot[0, 0] * psi[0] < 0
    # Projection: the jump of s = (nu, phidot, every roller spin) is metric-orthogonal to
    # both admissible directions (u and v with w = 0), and loses its own energy (Carnot).
    jump_nu = nu_plus - nu
    jump_phi = after.phidot[0] - before.phidot[0]
    jump_spin = spins_plus - spins_minus
    for direction in np.eye(3)[:2]:
        J_d = contact_constraint_rows(P, psi[None])[0] @ direction
        omega_d = np.zeros((4, P.n_rollers))
        kin_d, _ = kinematics(model, psi[None], direction[None])
        omega_d[np.arange(4), rollers.contact[0]] = kin_d.omega_c[0]
        other = new_roller if rollers.contact[0, 0] == old_roller else old_roller
        side = -1.0 if other == new_roller else 1.0
        omega_d[0, other] = kinematics(model, np.array([[side * H, *psi[1:]]]),
                                           direction[None])[0].omega_c[0, 0]
        inner = (direction @ model.kernel.M_c @ jump_nu + model.kernel.I_s * J_d @ jump_phi
                 + model.kernel.A * np.sum(omega_d * jump_spin))
        # Rounding of sums of terms ~1e-3 (momenta of ~1 kg m/s times ~1e-3 directions).
        assert abs(inner) < 1e-12
    carnot = 0.5 * (jump_nu @ model.kernel.M_c @ jump_nu + model.kernel.I_s * jump_phi @ jump_phi
                    + model.kernel.A * np.sum(jump_spin ** 2))
    # Differences of energies of ~2 J: rounding ~1e-15 relative to that.
    assert integ.impact[0] == pytest.approx(carnot, rel=1e-9, abs=1e-13)


@pytest.mark.parametrize("n", range(3, 13))
@pytest.mark.parametrize("heavy", [False, True])
def test_no_run_chatters(n: int, heavy: bool) -> None:
    """Every Table 2 mode at four torques, in-phase and random rollers, from rest and from
    a random motion: short runs through many boundaries end without error, the books
    closed (tools/stress_finite_rollers.py runs the full 2 s set)."""
    tool = load_tool("stress_finite_rollers")
    q = tool.stress_vehicle(n, heavy, mirrored=n % 3)
    rng = np.random.default_rng(n)
    torques = np.array([MODES[m].torque(t) for t in tool.TORQUES for m in MODE_NAMES])
    B = torques.shape[0]
    phases = np.where(np.arange(B)[:, None] % 2 == 0, 0.0,
                      rng.uniform(0.0, 2.0 * math.pi / n, (B, 4)))
    qdot0 = np.where(np.arange(B)[:, None] % 4 == 3, rng.normal(0.0, 0.5, (B, 3)), 0.0)
    run = simulate_finite_rollers(q, torques, t_end=0.2, dt=1e-3, phases=phases,
                                  qdot0=qdot0, roller_spin=RollerSpinStart.HUB,
                                  decimation=200)
    e = run.energy
    assert np.all(np.isfinite(run.trajectory.nu))
    assert np.all(np.diff(e.impact, axis=1) >= -1e-15)
    scale = e.work[:, -1] + e.kinetic[:, 0]
    # RK4 at 1 ms over 0.2 s, up to 2 N m: the residual is the step's truncation error,
    # largest for few, heavy rollers whose nearly pointed ends make the roller spin per unit
    # speed vary steeply (spin(pi/n) / spin(0) = 8.7 at n = 6); measured worst 4.3e-5 of
    # the energy (n = 6, 58 g), under 1e-7 for n >= 9; hence 1e-4.
    assert np.all(np.abs(e.residual[:, -1]) <= 1e-4 * scale)


def test_boundary_phase_books_close() -> None:
    """A random motion whose wheel 1 reaches a compressive boundary (the yaw is stopped
    there): the boundary impulse is booked, and the books close as in the other runs."""
    tau = np.array([0.0, 0.27668311, 0.0, 0.4172977])
    qd = np.array([-0.68425733, 0.07828445, -0.32973572])
    ph = np.array([0.3281324, 0.42039007, 0.46507595, 0.47429365])
    run = simulate_finite_rollers(P, tau, t_end=0.5, dt=2e-3, phases=ph, qdot0=qd,
                                  roller_spin=RollerSpinStart.HUB, squeeze=True)
    e = run.energy
    assert run.boundary_impulses >= 1
    # About 1.7 J of yaw energy goes in the boundary impulse (measured).
    assert e.impact[-1] > 1.0
    # As test_work_equals_kinetic_energy_plus_losses.
    assert abs(e.residual[-1]) < 1e-6 * (e.work[-1] + e.kinetic[0])


def test_step_bound_before_any_work() -> None:
    with pytest.raises(ParameterError) as info:
        simulate_finite_rollers(P.replace(m_roller=0.045), None, t_end=1e5, dt=1e-3)
    assert info.value.name == "t_end"  # not m_roller: the bound is checked first


@pytest.mark.parametrize(("n", "heavy", "case"), [(3, False, 24), (12, True, 31)],
                         ids=["n3-turns-back-over-its-end", "n12-newton-leaves-the-bracket"])
def test_the_locator_cases_of_the_stress_set_run_to_the_end(n: int, heavy: bool,
                                                            case: int) -> None:
    """The two 2 s stress runs that stalled in the event locator (docs/finite_rollers.md,
    "Measured after the fix"): n = 3, north-east at 0.5 N m, a wheel that turns back over
    the end it just reached; n = 12 at 31 g, south at 2 N m, where the locator's Newton
    step points away from the crossing. Both end, through a boundary impulse."""
    tool = load_tool("stress_finite_rollers")
    q = tool.stress_vehicle(n, heavy, mirrored=1)
    phases = np.random.default_rng(n).uniform(0.0, 2.0 * math.pi / n, (40, 4))[case]
    mode, torque = MODE_NAMES[case % 10], tool.TORQUES[case // 10]
    run = simulate_finite_rollers(q, MODES[mode].torque(torque), t_end=2.0, dt=4e-3,
                                  phases=phases, roller_spin=RollerSpinStart.HUB, squeeze=True)
    e = run.energy
    assert run.boundary_impulses >= 1
    # The fixed 4 ms step's truncation error at few or heavy rollers and high torque
    # (measured 4.9e-4 and 1.1e-3 of the energy): the books still close to that order.
    assert abs(e.residual[-1]) < 3e-3 * (e.work[-1] + e.kinetic[0])


def test_a_finite_roller_run_is_not_a_reduced_form_trajectory() -> None:
    """The run's samples name no reduced form, so the reduced energy balance, whose kinetic
    energy is a form's mass matrix, refuses them; one vehicle of a batch keeps its rows."""
    tau = np.stack([MODES["east"].torque(0.5), MODES["rotate_ccw"].torque(0.5)])
    run = simulate_finite_rollers(P, tau, t_end=0.04)
    assert not isinstance(run.trajectory, Trajectory)
    with pytest.raises(ParameterError, match=r"FiniteRollerRun\.energy"):
        energy_balance(run.trajectory)  # type: ignore[arg-type]
    second = run.trajectory.vehicle(1)
    assert type(second) is type(run.trajectory) and second.squeezed
    np.testing.assert_array_equal(second.q, run.trajectory.q[1])
    np.testing.assert_array_equal(second.tau, run.trajectory.tau[1])


def test_both_integrators_broadcast_a_batch_alike() -> None:
    # One broadcast (batch_inputs) checks both integrators' batched inputs: the same
    # refusal, naming the lengths that disagree, before any work.
    q0, qdot0 = np.zeros((2, 3)), np.zeros((3, 3))
    with pytest.raises(ParameterError) as reduced:
        simulate(P, "corrected", None, t_end=0.01, dt=1e-3, q0=q0, qdot0=qdot0)
    with pytest.raises(ParameterError) as finite:
        simulate_finite_rollers(P, None, t_end=0.01, dt=1e-3, q0=q0, qdot0=qdot0)
    assert str(reduced.value) == str(finite.value)
    assert "q0: 2, qdot0: 3" in str(finite.value)
    one = simulate_finite_rollers(P, None, t_end=0.004, dt=4e-3, q0=np.zeros((2, 3)))
    assert one.trajectory.q.shape == (2, 2, 3)  # (3,) inputs broadcast to the batch of 2
