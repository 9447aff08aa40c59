"""Figure 6, Figure 7 and the error plot: valid PNGs of the asked size, written atomically,
and an image that depends on the data."""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest
from PIL import Image

from analytic.core.errors import ParameterError
from mecanum_mj.plots import plot_errors, plot_figure6, plot_figure7
from mecanum_mj.provenance import provenance_line
from mecanum_mj.records import Track, pose_errors

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def circle(name: str, radius: float = 1.0, omega: float = 0.5, n: int = 201) -> Track:
    """G on a circle about the origin, facing along its velocity; wheel signals made up
    (plots do not check kinematics)."""
    t = np.linspace(0.0, 4.0, n)
    a = omega * t
    q = np.column_stack([radius * np.cos(a), radius * np.sin(a), a])
    qdot = np.column_stack([-radius * omega * np.sin(a), radius * omega * np.cos(a),
                            np.full(n, omega)])
    wheels = np.column_stack([np.sin(t + i) for i in range(4)])
    return Track(name, t, q, qdot, wheels, wheels, wheels)


def png_size(path: str) -> tuple[int, int]:
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == PNG_SIGNATURE and head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


def pixels(path: str) -> np.ndarray:
    import imageio.v3 as iio

    return np.asarray(iio.imread(path))


TRACKS = [circle("contact"), circle("lin_shih", 1.05, 0.45), circle("corrected", 1.01)]


@pytest.mark.parametrize(("plot", "size"), [(plot_figure6, (900, 650)),
                                            (plot_figure7, (640, 600)),
                                            (plot_errors, (800, 500))])
def test_writes_png_of_requested_size_atomically(tmp_path: os.PathLike, plot, size) -> None:
    path = os.path.join(tmp_path, "fig.png")
    assert plot(TRACKS, path, size=size) == path
    assert png_size(path) == size
    image = pixels(path)
    assert image.shape[:2] == (size[1], size[0])
    assert os.listdir(tmp_path) == ["fig.png"]  # no temporary file left behind
    assert Image.open(path).info["Software"] == provenance_line()  # what produced it


@pytest.mark.parametrize("plot", [plot_figure6, plot_figure7, plot_errors])
def test_image_depends_on_the_data(tmp_path: os.PathLike, plot) -> None:
    first = os.path.join(tmp_path, "a.png")
    second = os.path.join(tmp_path, "b.png")
    again = os.path.join(tmp_path, "c.png")
    plot(TRACKS, first)
    plot([TRACKS[0], circle("lin_shih", 0.7, 0.8), TRACKS[2]], second)
    plot(TRACKS, again)
    assert np.any(pixels(first) != pixels(second))
    np.testing.assert_array_equal(pixels(first), pixels(again))  # Agg is deterministic


def test_bad_arguments_name_the_parameter(tmp_path: os.PathLike) -> None:
    with pytest.raises(ParameterError, match="path"):
        plot_figure6(TRACKS, os.path.join(tmp_path, "fig.jpg"))
    with pytest.raises(ParameterError, match="tracks"):
        plot_figure7([], os.path.join(tmp_path, "fig.png"))
    with pytest.raises(ParameterError, match="tracks"):
        plot_errors(TRACKS[:1], os.path.join(tmp_path, "fig.png"))
    with pytest.raises(ParameterError, match="size"):
        plot_figure6(TRACKS, os.path.join(tmp_path, "fig.png"), size=(10, 10))
    with pytest.raises(ParameterError, match="heading_interval"):
        plot_figure7(TRACKS, os.path.join(tmp_path, "fig.png"), heading_interval=0.0)
    assert os.listdir(tmp_path) == []


def test_pose_errors_of_a_shifted_copy_are_the_shift() -> None:
    """pose_errors (used by plot_errors): a copy translated by (dx, dy) and turned by
    dtheta, kept at every 4th time, is interpolated onto the reference's times; at the
    shared times the errors are the offsets, and theta being linear in t, dtheta is the
    offset everywhere."""
    ref = circle("contact", n=201)
    keep = slice(None, None, 4)
    q = ref.q[keep] + np.array([0.03, -0.02, 0.1])
    other = Track("shifted", ref.t[keep], q, ref.qdot[keep], ref.phi[keep],
                  ref.phidot[keep], ref.tau[keep])
    err = pose_errors(ref, other)
    on_grid = np.arange(0, ref.t.size, 4)
    # only the shared sample times are exact; float64 subtraction of numbers of order 1
    np.testing.assert_allclose(err["dx"][on_grid], 0.03, atol=1e-12)
    np.testing.assert_allclose(err["dy"][on_grid], -0.02, atol=1e-12)
    np.testing.assert_allclose(err["dpos"][on_grid], np.hypot(0.03, 0.02), atol=1e-12)
    np.testing.assert_allclose(err["dtheta"], 0.1, atol=1e-12)  # theta is linear in t


def test_figure6_shades_and_labels_the_phases(tmp_path: os.PathLike) -> None:
    plain = os.path.join(tmp_path, "plain.png")
    shaded = os.path.join(tmp_path, "shaded.png")
    plot_figure6(TRACKS, plain)
    plot_figure6(TRACKS, shaded, phases=[(0.0, "north"), (2.0, "east")],
                 pauses=[(1.6, 2.0), (3.6, 4.0)])
    a, b = pixels(plain), pixels(shaded)
    assert a.shape == b.shape
    assert np.mean(np.any(a != b, axis=-1)) > 0.02  # shaded bands across the plots
    with pytest.raises(ParameterError):
        plot_figure6(TRACKS, os.path.join(tmp_path, "x.jpg"), phases=[(0.0, "north")])
