"""The vehicle in a scene that is not ours: ``models/mecanum.xml`` attached with
``MjSpec.attach`` to a user's scene with a 5 deg ramp and a 1 cm step, and driven over them."""

import math
import warnings

import mujoco
import numpy as np
import pytest
from tool_modules import load_tool

from analytic import VehicleParams
from analytic.modes import MODES
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import ROLLER_PRIORITY, names, rest_height

build_models = load_tool("build_models")

P = VehicleParams()
C = ContactParams()
PREFIX = "vehicle/"
RAMP_ANGLE = math.radians(5.0)
RAMP_START = 0.55
"""y of the ramp's foot [m]: the front wheels (y = 0.25 m, radius 0.066 m) start clear of it."""
RAMP_LENGTH = 2.5
STEP_HEIGHT = 0.01
STEP_START = 0.4
"""x of the step's edge [m]: the right wheels (x = 0.237 m) start clear of it."""
TORQUE = 0.3
"""Torque per driven wheel [N m]: on 5 deg it climbs at 0.6 m/s^2 (1.4 on the flat)."""


def user_scene() -> mujoco.MjSpec:
    """A scene of MuJoCo defaults (2 ms Euler, pyramidal cone, default geoms): ground plane,
    a 5 deg ramp rising to the north (+y) and a 1 cm step to the east (+x)."""
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    half = (0.6, 0.5 * RAMP_LENGTH, 0.05)
    c, s = math.cos(RAMP_ANGLE), math.sin(RAMP_ANGLE)
    # the top face's lower edge on the ground at y = RAMP_START (rotation about x)
    centre = [0.0, RAMP_START + c * half[1] + s * half[2], s * half[1] - c * half[2]]
    spec.worldbody.add_geom(name="ramp", type=mujoco.mjtGeom.mjGEOM_BOX, size=list(half),
                            pos=centre, quat=[math.cos(RAMP_ANGLE / 2), math.sin(RAMP_ANGLE / 2),
                                              0.0, 0.0])
    spec.worldbody.add_geom(name="step", type=mujoco.mjtGeom.mjGEOM_BOX,
                            size=[1.5, 0.5, 0.5 * STEP_HEIGHT],
                            pos=[STEP_START + 1.5, 0.0, 0.5 * STEP_HEIGHT])
    return spec


def ramp_height(y: float) -> float:
    """Height of the ramp's surface at y [m] (0 before its foot)."""
    return max(0.0, (y - RAMP_START) * math.tan(RAMP_ANGLE))


def attached() -> mujoco.MjModel:
    """The committed vehicle file attached to :func:`user_scene` (the scene's options rule)."""
    scene = user_scene()
    vehicle = mujoco.MjSpec.from_file(str(build_models.MODELS / "mecanum.xml"))
    with warnings.catch_warnings():
        # MuJoCo warns that the scene keeps its own <option> over the vehicle's: intended.
        warnings.simplefilter("ignore", UserWarning)
        scene.attach(vehicle, frame=scene.worldbody.add_frame(), prefix=PREFIX)
        return scene.compile()


def drive(model: mujoco.MjModel, mode: str, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Drive ``mode`` at :data:`TORQUE` from the vehicle's home pose.

    Returns:
      (chassis positions (T, 3) [m], chassis orientations (T, 4)), one per 10 ms.
    """
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(PREFIX + names.HOME_KEY).id)
    for i, wheel in enumerate(names.WHEEL_NAMES):
        data.actuator(PREFIX + names.wheel_motor(wheel)).ctrl = MODES[mode].torque(TORQUE)[i]
    chassis = data.body(PREFIX + names.CHASSIS)
    pos, quat = [], []
    per_sample = round(0.01 / model.opt.timestep)
    for _ in range(round(seconds / 0.01)):
        mujoco.mj_step(model, data, per_sample)
        pos.append(np.array(chassis.xpos))
        quat.append(np.array(chassis.xquat))
    assert all(w.number == 0 for w in data.warning)
    return np.array(pos), np.array(quat)


def _tilt(quat: np.ndarray) -> tuple[float, float]:
    """(pitch about x, roll about y) [rad] of a chassis orientation: the angles its Y_R and
    X_R axes rise above the horizontal."""
    flat = np.zeros(9)
    mujoco.mju_quat2Mat(flat, quat)
    mat = flat.reshape(3, 3)
    return math.asin(mat[2, 1]), math.asin(mat[2, 0])


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return attached()


def test_the_attached_vehicle_collides_without_pairs(model: mujoco.MjModel) -> None:
    assert model.npair == 0
    assert model.opt.timestep == 0.002  # the user's scene keeps its own options
    roller = model.geom(PREFIX + names.roller_collision("front_right", 0))
    assert roller.priority[0] == ROLLER_PRIORITY
    ground = model.geom("ground")
    # the filter of MuJoCo's broadphase: contype of one against conaffinity of the other
    assert roller.contype[0] & ground.conaffinity[0] or ground.contype[0] & roller.conaffinity[0]


def test_drives_north_up_the_ramp(model: mujoco.MjModel) -> None:
    pos, quat = drive(model, "north", 2.0)
    rest = rest_height(P, C)
    surface = np.array([ramp_height(y) for y in pos[:, 1]])
    # No fall-through: G never sinks below its rest height over the ground under it, beyond
    # the soft contact's give (0.1 mm settled, a few tenths at the ramp's foot) and the
    # 0.1 mm envelope ripple; 3 mm is far below falling through (z = -4.8 m after 1 s).
    assert np.min(pos[:, 2] - surface) > rest - 3e-3
    # Progress: the rear wheels (0.25 m behind G) are on the ramp at the end.
    assert pos[-1, 1] - 0.25 > RAMP_START + 0.2
    # On the ramp: pitched at its angle, and G at its rest height measured square to the
    # slope (rest / cos 5 deg over the surface below it). 0.3 deg and 2 mm bound the soft
    # contact's give (0.1-0.5 mm) and the roller ripple against a fall-through or a vehicle
    # stuck at the foot (pitch 0, height off by 20 mm and more).
    pitch, roll = _tilt(quat[-1])
    assert pitch == pytest.approx(RAMP_ANGLE, abs=math.radians(0.3))
    assert roll == pytest.approx(0.0, abs=math.radians(0.3))
    assert pos[-1, 2] - surface[-1] == pytest.approx(rest / math.cos(RAMP_ANGLE), abs=2e-3)


def test_drives_east_onto_the_step(model: mujoco.MjModel) -> None:
    pos, quat = drive(model, "east", 2.0)
    rest = rest_height(P, C)
    assert np.min(pos[:, 2]) > rest - 3e-3  # as on the ramp: the soft contact's give only
    # Progress: the left wheels (0.237 m left of G) are up the step at the end.
    assert pos[-1, 0] - 0.237 > STEP_START + 0.1
    # On the step: level, and G its rest height above the step's top (2 mm, 0.3 deg: as
    # on the ramp; a vehicle that did not climb is 10 mm low, one half up rolled 7 deg).
    pitch, roll = _tilt(quat[-1])
    assert pitch == pytest.approx(0.0, abs=math.radians(0.3))
    assert roll == pytest.approx(0.0, abs=math.radians(0.3))
    assert pos[-1, 2] == pytest.approx(STEP_HEIGHT + rest, abs=2e-3)
