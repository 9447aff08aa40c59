"""The compiled MuJoCo vehicle: names, masses, kinetic energy, collisions, regeneration."""

import math

import mujoco
import numpy as np
import pytest
from scipy.stats import qmc
from tool_modules import load_tool

from analytic import TorqueProfile, VehicleParams
from analytic.modes import MODES
from analytic.reduced.kinematics import inverse_kinematics
from mecanum_mj.model.params import COLLISION_OPTIONS, MAX_TORQUE, ContactParams
from mecanum_mj.model.spec import build_model, build_spec, compiled_model, geometry, names
from mecanum_mj.render.scene import add_ghost
from mecanum_mj.sim import run as sim

build_models = load_tool("build_models")

P = VehicleParams()
C = ContactParams()
STIFF = C.replace(solimp=(0.99, 0.99, 0.001, 0.5, 2.0))
"""A constant impedance: the settled wheel sinks 0.11 mm, not the default's deeper rising
impedance (d = 0.5 at first touch), so the contact point, and with it the rollers' spin,
sits where the kinetic-energy tests below account for it."""


@pytest.mark.parametrize("n", [8, 10, 12])
@pytest.mark.parametrize("collision", COLLISION_OPTIONS)
def test_steps_two_seconds_under_quasi_random_torques(n: int, collision: str) -> None:
    params = P.replace(n_rollers=n)
    m = build_model(params, C.replace(collision=collision))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(names.HOME_KEY).id)
    torques = 2.0 * qmc.Halton(d=4, seed=n).random(20) - 1.0  # +-1 N m, 0.1 s each
    for k in range(int(2.0 / m.opt.timestep)):
        d.ctrl[:] = torques[int(k * m.opt.timestep / 0.1) % 20]
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning)
    assert np.all(np.isfinite(d.qpos))


def test_masses_and_wheel_spin_inertia() -> None:
    m = build_model(P, C)
    total = P.m_b + 4 * P.m_w
    # masses are copied from parameters: exact up to summation round-off
    assert m.body(names.CHASSIS).subtreemass[0] == pytest.approx(total, rel=1e-12)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    for w in names.WHEEL_NAMES:
        # hub plus n rollers, split from m_w: summation round-off only
        assert m.body(names.wheel_body(w)).subtreemass[0] == pytest.approx(P.m_w, rel=1e-12)
        dof = m.joint(names.wheel_joint(w)).dofadr[0]
        # spin inertia of the whole assembly (hub + rollers + armature); the XML-free
        # spec keeps full precision, so only round-off remains
        assert full[dof, dof] == pytest.approx(P.I_w, rel=1e-9)


def _reduced_kinetic_energy(params: VehicleParams, contact: ContactParams,
                            qdot: np.ndarray) -> tuple[float, float]:
    """Rigid and contact-roller parts of the corrected model's kinetic energy [J].

    Rigid part: 1/2 qdot^T (M + I_w J^T J) qdot, M = diag(m_b + 4 m_w, same,
    I_b + 4 m_w l^2 + 4 I_wz) (erratum 2 of docs/errata.md, no CoM offset), J from Eq. 1 at
    theta = 0. Roller part: each contact roller (at the bottom, psi = 0) spins at
    omega = v_h . (u x z) / rho_mid so its contact point does not slip; its extra energy
    is A omega (u . Omega_wheel) + A omega^2 / 2.

    Returns:
      (rigid, roller): the two parts; the reduced model's energy is their sum.
    """
    J = np.stack([inverse_kinematics(params, 0.0, e) for e in np.eye(3)], axis=1)
    m11 = params.m_b + 4 * params.m_w
    m33 = params.I_b + 4 * params.m_w * params.l**2 + 4 * params.I_wz
    M = np.diag([m11, m11, m33]) + params.I_w * J.T @ J
    rigid = 0.5 * qdot @ M @ qdot
    A = geometry.wheel_geometry(params, contact).mass.roller_axial
    phidot = J @ qdot
    z = np.array([0.0, 0.0, 1.0])
    roller = 0.0
    for i, (x, y) in enumerate(params.wheel_positions):
        side = 1.0 if i in (0, 3) else -1.0
        rot = np.diag([side, side, 1.0])  # wheel frame -> {R}
        s = params.handedness[i]
        u = rot @ np.array([math.cos(params.gamma), s * math.sin(params.gamma), 0.0])
        axle = rot @ np.array([1.0, 0.0, 0.0])
        vc = np.array([qdot[0] - qdot[2] * y, qdot[1] + qdot[2] * x, 0.0])
        vh = vc + phidot[i] * np.cross(axle, -params.r * z)
        omega = vh @ np.cross(u, z) / params.rho_mid
        wheel_omega = phidot[i] * axle + qdot[2] * z
        roller += A * omega * (u @ wheel_omega) + 0.5 * A * omega**2
    return float(rigid), float(roller)


@pytest.mark.parametrize("qdot", [(0.3, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 0.0, 1.0),
                                  (0.2, -0.3, 0.7)])
def test_kinetic_energy_matches_the_corrected_reduced_model(qdot: tuple) -> None:
    contact = STIFF  # settled: a roller of each wheel is at the bottom (in phase)
    d = sim.initial_data(P, contact, (0, 0, 0), qdot)
    m = compiled_model(P, contact)
    mujoco.mj_energyVel(m, d)
    rigid, roller = _reduced_kinetic_energy(P, contact, np.array(qdot))
    # The roller part is 0.1-0.35% of the total (0 in pure forward motion, v_y), and MuJoCo
    # gets it 1.6% high (below), i.e. 6e-5 of the total at most: 0.1% bounds the total
    # with margin, the rigid part (masses and inertias copied from P) being exact.
    assert d.energy[1] == pytest.approx(rigid + roller, rel=1e-3)
    # The total alone cannot see a missing roller term of that size, so its part is checked
    # by itself. MuJoCo's contact point lies 0.73% nearer the roller axis than rho_mid (the
    # fitted semi-axis is 0.25% short, plus half the 0.11 mm settled penetration): its
    # rollers spin 0.73% faster and their energy is 1.6% above the analytic term (measured
    # 1.60-1.64%); 3% bounds that, while a missing or doubled term is off by 100%.
    # In pure forward motion the analytic term is 0; MuJoCo's settled wheel rolls on a
    # radius 0.1 mm short of r, its contact rollers spin at 0.04 rad/s and add 6e-7 J
    # (4e-7 of the total): 1e-5 of the rigid part bounds that absolute part.
    assert d.energy[1] - rigid == pytest.approx(roller, rel=0.03, abs=1e-5 * rigid)


def test_contact_roller_axes_in_the_robot_frame() -> None:
    m = build_model(P, C)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(names.HOME_KEY).id)
    mujoco.mj_forward(m, d)
    s = math.sqrt(0.5)
    expected = {"front_right": (s, -s), "front_left": (s, s), "rear_left": (s, -s),
                "rear_right": (s, s)}
    for w, (ex, ey) in expected.items():
        axis = d.body(names.roller_body(w, 0)).xmat.reshape(3, 3)[:, 2]  # in phase: bottom
        # parallel up to sign; 1e-12 is round-off of the composed rotations
        assert abs(abs(axis[0] * ex + axis[1] * ey) - 1.0) < 1e-12
        assert abs(axis[2]) < 1e-12


def test_only_rollers_collide_and_they_carry_their_own_contact() -> None:
    m = add_ghost(build_spec(P, C), P, C).compile()
    assert m.npair == 0  # no explicit pair: every contact comes from the broadphase
    floor = m.geom(names.FLOOR).id
    rollers = {m.geom(names.roller_collision(w, k)).id for w in names.WHEEL_NAMES
               for k in range(P.n_rollers)}
    # MuJoCo's filter (contype of one against conaffinity of the other) passes exactly the
    # floor-roller pairs: no roller touches a roller, no other vehicle or ghost geom collides
    for g1 in range(m.ngeom):
        for g2 in range(g1 + 1, m.ngeom):
            passes = bool(m.geom_contype[g1] & m.geom_conaffinity[g2]
                          or m.geom_contype[g2] & m.geom_conaffinity[g1])
            assert passes == ({g1, g2} - rollers == {floor} and len({g1, g2} & rollers) == 1)
    # Every contact has the rollers' parameters (their priority beats the floor's, which has
    # a stiffer contact of its own for user bodies), exactly as given; MuJoCo raises the
    # zero torsional and rolling coefficients to its floor mjMINMU.
    d = sim.initial_data(P, C)
    soft = C.softness
    assert d.ncon >= 4
    for con in d.contact:
        assert con.dim == 3
        np.testing.assert_array_equal(con.friction, [soft.friction] * 2 + [mujoco.mjMINMU] * 3)
        np.testing.assert_array_equal(con.solref, soft.solref)
        np.testing.assert_array_equal(con.solimp, soft.solimp)


def test_models_directory_is_reproduced_byte_for_byte() -> None:
    files = build_models.generate()
    assert build_models.differences(files) == []
    m = mujoco.MjModel.from_xml_path(str(build_models.MODELS / "scene.xml"))
    built = build_spec(P, C).compile()
    assert (m.nbody, m.ngeom, m.npair) == (built.nbody, built.ngeom, 0)
    np.testing.assert_array_equal(m.geom_priority, built.geom_priority)
    np.testing.assert_array_equal(m.geom_contype, built.geom_contype)
    np.testing.assert_array_equal(m.geom_conaffinity, built.geom_conaffinity)
    assert m.nmocap == 0  # the ghost is added only for rendering
    # the README's picture: its pixels depend on the GL driver, so its size is checked
    shot = (build_models.MODELS / build_models.PICTURE).read_bytes()
    assert build_models.picture_size(shot) == build_models.PICTURE_SIZE
    np.testing.assert_array_equal(m.key(names.HOME_KEY).qpos, built.qpos0)  # the same
    # doubles, written with 17 significant digits
    assert "<key name=\"home\" qpos=" in (build_models.MODELS / "mecanum.xml").read_text()


@pytest.mark.parametrize("preset", ["reference", "fast"])
def test_the_floor_is_an_ordinary_floor_for_a_dropped_box(preset: str) -> None:
    """scene.xml plus a user's box (default geom, no <inertial>, a free joint) dropped from
    0.25 m: it compiles (inertia from its geom), sinks less than 5 mm into the floor and rests
    within 0.5 s; the vehicle's motors have a torque range."""
    spec = mujoco.MjSpec.from_file(str(build_models.MODELS / "scene.xml"))
    spec.option.timestep = ContactParams.preset(preset).solver.timestep
    half, drop = 0.05, 0.25
    box = spec.worldbody.add_body(name="user_box", pos=[1.0, 0.0, half + drop])
    box.add_freejoint()
    box.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[half] * 3)
    m = spec.compile()
    # From the geom's default density, MuJoCo's 1000 kg/m^3 (the vehicle's own defaults
    # are classes the user's geom does not take); rel 1e-12: float rounding of (2 h)^3.
    assert math.isclose(m.body("user_box").mass[0], 1000.0 * (2 * half) ** 3, rel_tol=1e-12)
    assert np.all(m.actuator_ctrllimited == 1)
    np.testing.assert_array_equal(m.actuator_ctrlrange, [[-MAX_TORQUE, MAX_TORQUE]] * 4)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(names.HOME_KEY).id)
    body = d.body("user_box")
    heights, speeds = [], []
    for _ in range(int(1.5 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        heights.append(float(body.xpos[2]))
        speeds.append(float(np.linalg.norm(body.cvel)))
    z, speed = np.array(heights), np.array(speeds)
    t = np.arange(1, z.size + 1) * m.opt.timestep
    impact = t[np.argmax(z < half)]
    assert math.isclose(impact, math.sqrt(2 * drop / 9.81), abs_tol=2 * m.opt.timestep)
    # The floor's own contact (solref 5 ms, priority above the box's default): measured 3.8
    # mm deep at 0.25 ms and 3.0 mm at 2 ms (MuJoCo's default 20 ms would let it sink 15.6 mm,
    # and the rollers' soft contact 37 mm with a bounce to 54 % of the drop).
    assert half - z.min() < 5e-3
    # At rest 0.5 s after impact, for the remaining second: within 0.1 mm of where it ends,
    # and still (measured at rest 0.07 s after impact; the rollers' contact took 2.2 s).
    late = t > impact + 0.5
    assert np.max(np.abs(z[late] - z[-1])) < 1e-4
    assert np.max(speed[late]) < 1e-2
    assert z[-1] == pytest.approx(half, abs=1e-4)  # settled 0.01 mm deep


@pytest.mark.parametrize("qdot", [(0.3, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 0.0, 1.0),
                                  (0.2, -0.3, 0.7)])
def test_kinetic_energy_with_every_roller_spinning_matches_corrected_rollers(qdot: tuple) -> None:
    """Free rollers keep their spin after leaving the floor: with every roller of a wheel at
    its contact roller's rate, the contact model's kinetic energy is the reduced model's
    ``corrected_rollers`` form, whose roller term counts all n rollers."""
    from analytic.reduced.dynamics import body_model
    from analytic.reduced.kinematics import body_velocity

    contact = STIFF
    m = compiled_model(P, contact)
    d = sim.initial_data(P, contact, (0, 0, 0), qdot)
    idx = sim.model_index(m, P)
    for i in range(4):
        dofs = idx.roller_dof[i]
        spins = d.qvel[dofs]
        contact_spin = spins[np.argmax(np.abs(spins))]
        d.qvel[dofs] = contact_spin
    mujoco.mj_forward(m, d)
    mujoco.mj_energyVel(m, d)
    nu = body_velocity(0.0, np.array(qdot))
    expected = float(body_model(P, "corrected_rollers").kinetic_energy(nu))
    rigid = float(body_model(P, "corrected").kinetic_energy(nu))
    # The all-roller term is 1.0-4.1% of the total (0 in pure forward motion) and MuJoCo
    # gets it 0.9% high (below): at most 3.7e-4 of the total (measured), within 0.1%.
    assert d.energy[1] == pytest.approx(expected, rel=1e-3)
    # The roller part by itself, so that a missing or miscounted roller term fails: every
    # roller spins at the contact roller's rate, which is 0.73% above the analytic one
    # (contact point nearer the roller axis than rho_mid, see the contact-roller test);
    # measured 0.90-0.94% above the analytic term, bounded by 3%. In pure forward motion
    # the analytic term is 0 and MuJoCo's rollers, all at the 0.04 rad/s of the settled
    # wheel's slightly short rolling radius, add 7.2e-6 J: 1e-5 of the rigid part bounds it.
    assert d.energy[1] - rigid == pytest.approx(expected - rigid, rel=0.03, abs=1e-5 * rigid)


def test_impratio_reaches_the_compiled_model() -> None:
    m = build_model(P, C, scene=False)
    assert m.opt.impratio == 100.0 and m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    m = build_model(P, C.replace(cone="pyramidal", impratio=1.0), scene=False)
    assert m.opt.impratio == 1.0  # MuJoCo's default
    assert m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    with pytest.raises(Exception, match="impratio"):
        C.replace(impratio=0.0)


def test_presets_differ_only_in_timestep_and_keep_one_contact_per_roller() -> None:
    ref, fast = ContactParams.preset("reference"), ContactParams.preset("fast")
    assert ContactParams() == ref  # the defaults are the reference preset
    assert fast == ref.replace(timestep=0.002)
    assert ContactParams.preset("fast", timestep=0.001).solver.timestep == 0.001
    assert ref.solver.timestep == 0.00025
    assert ContactParams.preset("fast", friction=0.8).softness.friction == 0.8
    with pytest.raises(Exception, match="preset"):
        ContactParams.preset("slow")
    m = build_model(P, fast)
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and m.opt.impratio == 100.0
    idx = sim.model_index(m, P)
    d = sim.initial_data(P, fast, model=m)
    d.ctrl[idx.actuator] = (-0.5, 0.5, 0.5, -0.5)  # north
    for _ in range(100):
        mujoco.mj_step(m, d, 2)
        geoms = np.asarray(d.contact.geom[: d.ncon, 1], dtype=int)
        assert np.all(idx.geom_wheel[geoms] >= 0)  # only roller-floor contacts
        assert np.bincount(geoms).max() == 1  # one contact per roller


@pytest.mark.parametrize("signs", [(-1, 1, 1, -1), (1, 1, -1, -1), (-1, -1, -1, -1)])
def test_fast_preset_tracks_the_reference(signs: tuple) -> None:
    speeds = []
    for name in ("reference", "fast"):
        contact = ContactParams.preset(name, settle_time=0.1)
        m = build_model(P, contact)
        idx = sim.model_index(m, P)
        d = sim.initial_data(P, contact, model=m)
        d.ctrl[idx.actuator] = 0.5 * np.asarray(signs, float)
        mujoco.mj_step(m, d, round(0.5 / contact.solver.timestep))
        speeds.append(np.linalg.norm(d.qvel[:2]) + abs(d.qvel[5]))
    # measured within 0.1 % over 2 s in every Table 2 mode; 0.5 % is the preset's promise
    assert speeds[1] == pytest.approx(speeds[0], rel=5e-3)


@pytest.mark.parametrize("mode", ["north_east", "rotate_ccw"])
def test_reference_timestep_is_converged(mode: str) -> None:
    """Halving the reference step moves the final speed by < 0.05 % (the preset's claim;
    measured at most 0.039 % over 2 s in the Table 2 modes, ``tools/fidelity.py``)."""
    speeds = []
    ref = ContactParams.preset("reference", settle_time=0.1)
    for contact in (ref, ref.replace(timestep=0.5 * ref.solver.timestep)):
        run = sim.simulate_contact(P, contact, TorqueProfile.constant(MODES[mode].torque(0.5)),
                                   0.5)
        speeds.append(np.linalg.norm(run.qdot[-1, :2]) + abs(run.qdot[-1, 2]))
    assert speeds[1] == pytest.approx(speeds[0], rel=5e-4)
