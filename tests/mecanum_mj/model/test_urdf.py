"""The URDF beside the MJCF (``models/mecanum.urdf``): it parses with a URDF parser, it is
what the generator makes, and its masses, inertias, joints and roller poses are the MJCF's
(read from the compiled ``MjModel``) and the seed's wheel."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import yourdfpy
from tool_modules import load_tool

from analytic.core.layout import RollerLayout
from analytic.core.params import WHEEL_NAMES, VehicleParams
from mecanum_mj.model import ContactParams, names
from mecanum_mj.model.urdf import composite_inertia, rpy, urdf_text

build_models = load_tool("build_models")
URDF_FILE = build_models.MODELS / "mecanum.urdf"
MJCF_FILE = build_models.MODELS / "mecanum.xml"

# Every number is written with 17 significant digits and read back exactly, so the only
# differences are the rounding of sums of a dozen products of numbers of order 1e-3 kg m^2
# (about 1e-19) and of rotations composed from rpy (1e-16): 1e-9 is the bound asked of the
# file, with many orders to spare.
TOL = 1e-9


@pytest.fixture(scope="module")
def urdf() -> yourdfpy.URDF:
    return yourdfpy.URDF.load(str(URDF_FILE), load_meshes=False, build_scene_graph=True)


@pytest.fixture(scope="module")
def mjcf() -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = mujoco.MjModel.from_xml_path(str(MJCF_FILE))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # qpos0: every hinge at 0
    return model, data


def _relative(data: mujoco.MjData, parent: int, child: int) -> tuple[np.ndarray, np.ndarray]:
    """Position (3,) and rotation (3, 3) of body ``child`` in the frame of ``parent``."""
    rp = data.xmat[parent].reshape(3, 3)
    return rp.T @ (data.xpos[child] - data.xpos[parent]), rp.T @ data.xmat[child].reshape(3, 3)


def _inertia_in_body(model: mujoco.MjModel, body: int) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[body])
    r = rot.reshape(3, 3)
    return r @ np.diag(model.body_inertia[body]) @ r.T


def test_the_committed_urdf_is_what_the_generator_makes() -> None:
    files = build_models.urdf_files(VehicleParams(), ContactParams())
    assert set(files) == {"mecanum.urdf", "mecanum_x.urdf"}
    assert build_models.differences(files) == []


def test_it_parses_with_one_root_four_continuous_wheels_and_its_meshes(
        urdf: yourdfpy.URDF) -> None:
    assert urdf.base_link == names.CHASSIS
    assert sorted(urdf.joint_map) == sorted(names.wheel_joint(w) for w in WHEEL_NAMES)
    for wheel in WHEEL_NAMES:
        joint = urdf.joint_map[names.wheel_joint(wheel)]
        assert joint.type == "continuous"
        assert (joint.parent, joint.child) == (names.CHASSIS, names.wheel_body(wheel))
    files = {v.geometry.mesh.filename for link in urdf.robot.links for v in link.visuals
             if v.geometry.mesh is not None}
    assert files == {"assets/hub.stl", "assets/roller.stl"}
    for name in files:  # the MJCF's own mesh files, found relative to the URDF
        assert (URDF_FILE.parent / name).is_file()


def test_total_mass_and_chassis_inertia_are_the_mjcf_bodies(
        urdf: yourdfpy.URDF, mjcf: tuple[mujoco.MjModel, mujoco.MjData]) -> None:
    model, _ = mjcf
    total = sum(link.inertial.mass for link in urdf.robot.links)
    assert total == pytest.approx(float(model.body_mass.sum()), abs=TOL)
    chassis = urdf.link_map[names.CHASSIS].inertial
    body = model.body(names.CHASSIS).id
    assert chassis.mass == pytest.approx(model.body_mass[body], abs=TOL)
    np.testing.assert_allclose(chassis.origin[:3, 3], model.body_ipos[body], atol=TOL)
    inertia = chassis.origin[:3, :3] @ chassis.inertia @ chassis.origin[:3, :3].T
    np.testing.assert_allclose(inertia, _inertia_in_body(model, body), atol=TOL)


def test_each_wheel_link_is_its_hub_and_rollers_as_one_rigid_body(
        urdf: yourdfpy.URDF, mjcf: tuple[mujoco.MjModel, mujoco.MjData]) -> None:
    """Three checks that share no code with the generator: the MJCF subtree's mass, the
    spin inertia MuJoCo's own joint-space inertia matrix puts on the wheel hinge (less its
    armature), and the seed's wheel (m_w, I_w less the armature, I_wz about any axis
    perpendicular to the axle), which the hub is built to complete."""
    model, data = mjcf
    params = VehicleParams()
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    for wheel in WHEEL_NAMES:
        link = urdf.link_map[names.wheel_body(wheel)].inertial
        body = model.body(names.wheel_body(wheel)).id
        subtree = [b for b in range(model.nbody) if b == body or model.body_parentid[b] == body]
        assert link.mass == pytest.approx(float(model.body_mass[subtree].sum()), abs=TOL)
        assert link.mass == pytest.approx(params.m_w, abs=TOL)
        # The centre of mass is on the axle, at the wheel centre (C_n symmetric rollers).
        np.testing.assert_allclose(link.origin[:3, 3], 0.0, atol=TOL)
        joint = model.joint(names.wheel_joint(wheel))
        dof = int(joint.dofadr[0])
        spin = full[dof, dof] - model.dof_armature[dof]
        assert link.inertia[0, 0] == pytest.approx(spin, abs=TOL)
        # The MJCF writes 6 significant digits (hub inertia, roller poses), so the seed's
        # wheel holds to that: 1e-5 relative, with the off-diagonal terms 0 to TOL.
        np.testing.assert_allclose(
            link.inertia, np.diag([params.I_w - model.dof_armature[dof], params.I_wz,
                                   params.I_wz]), rtol=1e-5, atol=TOL)


def test_joint_axes_and_origins_are_the_mjcf_hinges(
        urdf: yourdfpy.URDF, mjcf: tuple[mujoco.MjModel, mujoco.MjData]) -> None:
    model, data = mjcf
    chassis = model.body(names.CHASSIS).id
    rc = data.xmat[chassis].reshape(3, 3)
    for wheel in WHEEL_NAMES:
        joint = urdf.joint_map[names.wheel_joint(wheel)]
        mj = model.joint(names.wheel_joint(wheel))
        # The hinge's axis and anchor in the chassis frame, MuJoCo's and the URDF's.
        axis_mj = rc.T @ data.xaxis[mj.id]
        anchor_mj = rc.T @ (data.xanchor[mj.id] - data.xpos[chassis])
        axis_urdf = joint.origin[:3, :3] @ joint.axis
        np.testing.assert_allclose(axis_urdf, axis_mj, atol=TOL)
        np.testing.assert_allclose(joint.origin[:3, 3], anchor_mj, atol=TOL)
        _, rot = _relative(data, chassis, model.body(names.wheel_body(wheel)).id)
        np.testing.assert_allclose(joint.origin[:3, :3], rot, atol=TOL)


def test_roller_visuals_sit_where_the_mjcf_rollers_are(
        urdf: yourdfpy.URDF, mjcf: tuple[mujoco.MjModel, mujoco.MjData]) -> None:
    model, data = mjcf
    n = VehicleParams().n_rollers
    for wheel in WHEEL_NAMES:
        visuals = [v for v in urdf.link_map[names.wheel_body(wheel)].visuals
                   if v.geometry.mesh.filename.endswith("roller.stl")]
        assert len(visuals) == n
        body = model.body(names.wheel_body(wheel)).id
        for k, visual in enumerate(visuals):
            pos, rot = _relative(data, body, model.body(names.roller_body(wheel, k)).id)
            np.testing.assert_allclose(visual.origin[:3, 3], pos, atol=TOL)
            np.testing.assert_allclose(visual.origin[:3, :3], rot, atol=TOL)


def _rot(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


@pytest.mark.parametrize("angles", [(0.3, -0.7, 2.1), (0.0, np.pi / 2, 0.4),
                                    (1.0, -np.pi / 2, -2.0), (-3.0, 0.2, 3.1)])
def test_rpy_recovers_the_rotation_even_at_gimbal_lock(angles: tuple[float, float, float]
                                                       ) -> None:
    rotation = _rot(*angles)
    # Round trip through sin, cos and atan2 of unit-size numbers: a few ulp.
    np.testing.assert_allclose(_rot(*rpy(rotation)), rotation, atol=1e-12)


def test_composite_inertia_of_two_points_is_the_parallel_axis_rule() -> None:
    # Two 1 kg points at x = +-1 m: I = diag(0, 2, 2) about the middle, exactly.
    mass, com, inertia = composite_inertia([(1.0, np.array([1.0, 0.0, 0.0]), np.zeros((3, 3))),
                                            (1.0, np.array([-1.0, 0.0, 0.0]), np.zeros((3, 3)))])
    assert mass == 2.0
    np.testing.assert_array_equal(com, 0.0)
    np.testing.assert_array_equal(inertia, np.diag([0.0, 2.0, 2.0]))


def test_the_x_layout_urdf_differs_only_in_the_rollers() -> None:
    text = urdf_text(VehicleParams(roller_layout=RollerLayout.X), ContactParams())
    assert text == (URDF_FILE.parent / "mecanum_x.urdf").read_text()
    assert text != URDF_FILE.read_text()


def test_its_meshes_load_and_the_wheels_reach_down_to_the_floor() -> None:
    """With every mesh loaded (the MJCF's STL files, found relative to the URDF), the
    vehicle's lowest point is the bottom roller's middle, on the wheel's envelope: r below
    the axles, where the floor is when the chassis frame stands at height r."""
    urdf = yourdfpy.URDF.load(str(URDF_FILE), load_meshes=True)
    assert urdf.validate()
    n = VehicleParams().n_rollers
    assert len(urdf.scene.geometry) == 1 + len(WHEEL_NAMES) * (1 + n)
    # STL stores float32: 6e-8 relative of a 0.066 m radius, 4e-9 m; 1e-8 m covers it.
    assert urdf.scene.bounds[0, 2] == pytest.approx(-VehicleParams().r, abs=1e-8)
