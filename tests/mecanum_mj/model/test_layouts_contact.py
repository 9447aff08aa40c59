"""The contact model follows the vehicle's roller layout: roller axes from Table 1's gamma_i,
and motion as Eq. (1) predicts for every Table 2 pattern."""

import math
import pathlib

import mujoco
import numpy as np
import pytest
from contact_presets import FAST, FAST_FLAGS
from tool_modules import load_tool

from analytic import MODE_NAMES, RollerLayout, VehicleParams
from analytic.core.params import WHEEL_NAMES
from analytic.modes import mode_effect
from analytic.reduced import wheel_angles
from mecanum_mj import scenarios
from mecanum_mj.comparison import compare
from mecanum_mj.model import names
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import compiled_model
from mecanum_mj.sweep.space import build_vehicle, param_specs

VEHICLES = {
    "diamond": VehicleParams(),
    "x": VehicleParams(roller_layout=RollerLayout.X),
    "one_swapped": VehicleParams(roller_handedness=(-1, 1, 1, 1)),
    "two_swapped": VehicleParams(roller_handedness=(1, 1, -1, 1)),
}


def _check_floor_axes(model: mujoco.MjModel, params: VehicleParams, tol: float = 1e-12) -> None:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    ang = wheel_angles(params)
    for i, wheel in enumerate(WHEEL_NAMES):
        bodies = [model.body(names.roller_body(wheel, k)).id for k in range(params.n_rollers)]
        lowest = min(range(params.n_rollers), key=lambda k: data.xpos[bodies[k], 2])
        axis = data.xaxis[model.joint(names.roller_joint(wheel, lowest)).id]
        # Lin & Shih's no-slip direction of Table 1, (sin, -cos)(alpha_i + beta_i + gamma_i),
        # is the floor roller's axis (as a line: either sign).
        t = ang.alpha[i] + ang.beta[i] + ang.gamma[i]
        expected = np.array([math.sin(t), -math.cos(t), 0.0])
        # The bottom roller of an in-phase ring is exactly horizontal and the axis comes from
        # a few rotations of unit vectors: rounding only (1e-12 is far below 1 degree).
        assert abs(axis[2]) < tol
        assert abs(np.cross(axis, expected)[2]) < tol, (wheel, axis, expected)


@pytest.mark.parametrize("name", list(VEHICLES))
def test_floor_roller_axes_match_table1_gamma(name: str) -> None:
    params = VEHICLES[name]
    contact = ContactParams()  # in phase: a roller of every wheel at the bottom
    _check_floor_axes(compiled_model(params, contact), params)


def test_committed_x_scene_has_the_x_layout() -> None:
    root = pathlib.Path(__file__).resolve().parents[3] / "models"
    model = mujoco.MjModel.from_xml_path(str(root / "scene_x.xml"))
    # The XML stores body quaternions to about 7 significant digits: 1e-6 of a unit axis.
    _check_floor_axes(model, VEHICLES["x"], tol=1e-6)


def test_layouts_tool_runs(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture) -> None:
    tool = load_tool("layouts")
    out = tmp_path / "yaw.png"
    assert tool.main(["--t-end", "0.3", "--fit", "0.3", "--no-sensitivity",
                      "--out", str(out), *FAST_FLAGS]) == 0
    text = capsys.readouterr().out
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # a PNG
    assert "| x | east (E) | W |" in text and "lever ratio" in text


@pytest.mark.parametrize("layout", ["diamond", "x"])
@pytest.mark.parametrize("mode", MODE_NAMES)
def test_contact_model_moves_as_eq1_predicts(layout: str, mode: str) -> None:
    params = VEHICLES[layout]
    # 0.5 s at 0.5 N m: every pattern moves > 1 cm or turns > 1 mrad even on the x layout
    # (yaw 0.3 rad/s^2 -> 0.04 rad), enough for the direction check, and keeps CI short.
    c = compare(params, FAST, scenarios.mode_scenario(mode, torque=0.5, duration=0.5),
                budget=False)
    effect = mode_effect(params, mode)
    # A mode scenario checks every model's direction: the contact model and each form.
    assert set(c.directions) == set(c.tracks) and len(c.tracks) > 1
    for track, check in c.directions.items():
        assert check.expected == effect.direction and check.expected_yaw == effect.yaw
        assert check.passed, (layout, mode, track, check)


def test_sweep_key_and_cli_flag() -> None:
    spec = param_specs()["vehicle.roller_layout"]
    assert spec.choices == ("diamond", "x")
    assert build_vehicle({"roller_layout": "x"}).roller_layout is RollerLayout.X
    from mecanum_mj.cli import _vehicle, build_parser

    args = build_parser().parse_args(["modes", "--roller-layout", "x", "--reduced-only"])
    assert _vehicle(args).layout_name == "x"
