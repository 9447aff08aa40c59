"""Desired paths: rates by finite differences, the tour's legs, rest at the ends, CSV errors."""

import math
from pathlib import Path

import numpy as np
import pytest

from analytic import ParameterError, VehicleParams, simulate
from analytic.modes import get_mode
from analytic.tracking.paths import (
    TOUR_DISTANCE,
    TOUR_LEGS,
    TOUR_MOVE,
    TOUR_STOP,
    CirclePath,
    DesiredPath,
    FigureEightPath,
    SplinePath,
    WaypointPath,
    minimum_jerk,
    read_path_csv,
    tour_path,
)

PATHS = {
    "tour": tour_path(),
    "circle": CirclePath(),
    "figure_eight": FigureEightPath(),
    "spline": SplinePath(t=np.array([0.0, 1.0, 2.5, 4.0]),
                         q=np.array([[0, 0, 0], [0.2, 0.1, 0.3], [0.1, 0.4, -0.2],
                                     [0.0, 0.3, 0.1]])),
}


@pytest.mark.parametrize("name", list(PATHS))
def test_rates_match_finite_differences(name: str) -> None:
    path = PATHS[name]
    t = np.linspace(0.01, path.duration - 0.01, 997)
    h = 1e-5
    mid, lo, hi = path.sample(t), path.sample(t - h), path.sample(t + h)
    # Central differences have error h^2 q'''/6 ~ 1e-10 times a jerk of O(10) plus rounding
    # eps |q| / h ~ 1e-11 (velocity) and eps |q| / h^2 ~ 1e-6 (acceleration), so 1e-6 and
    # 1e-4 leave margin while a wrong factor in any rate fails by orders of magnitude.
    # The spline's acceleration is only piecewise linear (C2): its jerk jumps at knots,
    # which costs nothing in the second difference but is why the spline needs C2 only.
    np.testing.assert_allclose((hi.q - lo.q) / (2 * h), mid.qdot, atol=1e-6)
    np.testing.assert_allclose((hi.qdot - lo.qdot) / (2 * h), mid.qddot, atol=1e-4)


@pytest.mark.parametrize("name", list(PATHS))
def test_starts_and_ends_at_rest(name: str) -> None:
    path = PATHS[name]
    ends = path.sample([-1.0, 0.0, path.duration, path.duration + 1.0])
    # Exact: every blend's rate is a polynomial with a double root at both ends; 1e-12 is
    # rounding of the trigonometric paths' R cos(phi) dphi with dphi = 0 exactly.
    np.testing.assert_allclose(ends.qdot, 0.0, atol=1e-12)
    if name != "spline":  # a clamped cubic fixes only the end velocities
        np.testing.assert_allclose(ends.qddot, 0.0, atol=1e-12)
    np.testing.assert_array_equal(ends.q[0], ends.q[1])
    np.testing.assert_array_equal(ends.q[2], ends.q[3])


def test_minimum_jerk_blend() -> None:
    s, ds, dds = minimum_jerk(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(s, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(ds, [0.0, 1.875, 0.0])  # peak rate 15/8 at the middle
    np.testing.assert_allclose(dds, [0.0, 0.0, 0.0])


def test_tour_legs_follow_the_modes() -> None:
    path = tour_path()
    assert path.duration == pytest.approx(len(TOUR_LEGS) * 2.5)
    poses = path.poses
    for k, name in enumerate(TOUR_LEGS):
        mode = get_mode(name)
        d = poses[k + 1] - poses[k]
        th = poses[k, 2]
        body = (math.cos(th) * d[0] + math.sin(th) * d[1],
                -math.sin(th) * d[0] + math.cos(th) * d[1])
        if mode.yaw:
            assert d[2] == pytest.approx(mode.yaw * TOUR_DISTANCE["yaw"])
            assert np.hypot(*body) == 0.0
        else:
            assert d[2] == 0.0
            unit = np.asarray(mode.direction)
            assert np.dot(body, unit) == pytest.approx(np.hypot(*body))  # along the mode
        start = k * (TOUR_MOVE + TOUR_STOP)
        stop = path.sample(np.linspace(start + TOUR_MOVE, start + TOUR_MOVE + TOUR_STOP, 7))
        np.testing.assert_allclose(stop.qdot, 0.0, atol=1e-15)  # (tau - 1) rounding at the end
        np.testing.assert_allclose(stop.q, np.broadcast_to(poses[k + 1], (7, 3)), atol=1e-15)


def test_circle_geometry() -> None:
    path = CirclePath(radius=0.4, period=5.0, spin=0.5)
    t = np.linspace(2.0, 4.0, 50)  # cruise: past the 1.5 s ramp
    s = path.sample(t)
    r = np.hypot(s.q[:, 0], s.q[:, 1] - 0.4)
    np.testing.assert_allclose(r, 0.4, rtol=1e-12)
    np.testing.assert_allclose(np.hypot(s.qdot[:, 0], s.qdot[:, 1]), 0.4 * 2 * np.pi / 5.0,
                               rtol=1e-12)
    np.testing.assert_allclose(s.qdot[:, 2], 0.5 * 2 * np.pi / 5.0, rtol=1e-12)
    end = path.sample(path.duration)
    np.testing.assert_allclose(end.q[0], [0.0, 0.0, 0.5 * 2 * np.pi], atol=1e-12)  # one lap


def test_figure_eight_closes() -> None:
    path = FigureEightPath(laps=2)
    np.testing.assert_allclose(path.sample(path.duration).q[0], 0.0, atol=1e-12)


@pytest.mark.parametrize(("cls", "field", "value"), [
    (CirclePath, "radius", -0.1), (CirclePath, "period", 0.0), (CirclePath, "ramp", 20.0),
    (FigureEightPath, "amplitude", 0.0), (FigureEightPath, "heading_amplitude", 4.0),
])
def test_bad_path_parameters(cls: type, field: str, value: float) -> None:
    with pytest.raises(ParameterError, match=field):
        cls(**{field: value})


def test_bad_waypoints() -> None:
    with pytest.raises(ParameterError, match="poses"):
        WaypointPath(poses=np.zeros((1, 3)), move_times=np.ones(1), pauses=np.zeros(1))
    with pytest.raises(ParameterError, match=r"move_times\[1\]"):
        WaypointPath(poses=np.zeros((3, 3)), move_times=np.array([1.0, -1.0]),
                     pauses=np.zeros(2))


def test_csv_round_trip(tmp_path: Path) -> None:
    file = tmp_path / "path.csv"
    file.write_text("t,x,y,theta\n0,0,0,0\n1,0.1,0.2,0.3\n\n2,0.3,0.2,0.1\n")
    path = read_path_csv(file)
    assert isinstance(path, DesiredPath)
    np.testing.assert_allclose(path.sample([0.0, 1.0, 2.0]).q,
                               np.array([[0, 0, 0], [0.1, 0.2, 0.3], [0.3, 0.2, 0.1]]),
                               atol=1e-15)


@pytest.mark.parametrize(("text", "where"), [
    ("t,x,y\n0,0,0\n", r"path.csv:1"),
    ("t,x,y,theta\n0,0,0,0\n1,0.1,abc,0\n", r"path.csv:3 column 3 \(y\)"),
    ("t,x,y,theta\n0,0,0,0\n1,0.1,0.2\n", r"path.csv:3"),
    ("t,x,y,theta\n0,0,0,0\n1,0.1,nan,0\n", r"path.csv:3 column 3 \(y\)"),
    ("t,x,y,theta\n0,0,0,0\n1,0,0,0\n1,0,0,0\n", r"path.csv:4 column 1 \(t\)"),
    ("t,x,y,theta\n0,0,0,0\n", "at least 2"),
    ("", "empty"),
])
def test_csv_bad_rows(tmp_path: Path, text: str, where: str) -> None:
    file = tmp_path / "path.csv"
    file.write_text(text)
    with pytest.raises(ParameterError, match=where):
        read_path_csv(file)


def test_csv_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="cannot be read"):
        read_path_csv(tmp_path / "none.csv")


def test_tour_distances_are_what_the_tour_torques_do() -> None:
    from mecanum_mj.scenarios import TOUR_FRICTION, TOUR_LEG, tour

    scenario = tour()
    params = VehicleParams(f=(TOUR_FRICTION,) * 4)
    assert scenario.friction == params.f
    run = simulate(params, "corrected_rollers", scenario.torque,
                   t_end=scenario.duration, dt=1e-3, squeeze=True)
    ends = run.q[np.round(np.arange(len(TOUR_LEGS) + 1) * TOUR_LEG / 1e-3).astype(int)]
    # The constants are the open-loop run's leg displacements rounded to 0.1 mm (0.1 mrad):
    # at most 0.05 mm per leg, accumulated over ten legs (measured 0.04 mm, 0.04 mrad).
    np.testing.assert_allclose(tour_path().poses, ends, atol=2e-4)
