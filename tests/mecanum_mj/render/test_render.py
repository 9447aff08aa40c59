"""Offscreen rendering: the picture shows the state, the ghost shows the difference."""

from __future__ import annotations

import math
import subprocess
from collections.abc import Iterator
from pathlib import Path

import mujoco
import numpy as np
import pytest
from PIL import Image

from analytic.core.errors import ParameterError, SimulationError
from analytic.core.params import VehicleParams
from mecanum_mj import render
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import names
from mecanum_mj.provenance import provenance_line
from mecanum_mj.records import Track
from mecanum_mj.render import gl

_BACKEND = gl.choice().backend
_NO_GL = gl.probe(_BACKEND) if _BACKEND in gl.BACKENDS else None
pytestmark = pytest.mark.skipif(
    _NO_GL is not None, reason=f"no headless GL backend: {_BACKEND}: {_NO_GL}")

W, H = 160, 120
OPTIONS = render.RenderOptions(width=W, height=H, fps=10.0, overlay=False)


SCENE = Path(__file__).resolve().parents[3] / "models" / "scene.xml"


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    """The committed vehicle scene, with the ghost added for rendering and styled."""
    spec = mujoco.MjSpec.from_file(str(SCENE))
    return render.load_scene(render.add_ghost(spec, VehicleParams(), ContactParams()), OPTIONS)


def test_scene_file_and_built_spec_both_render(model: mujoco.MjModel) -> None:
    built = render.vehicle_scene(VehicleParams(), ContactParams(), OPTIONS)
    plain = render.load_scene(SCENE, OPTIONS)
    assert plain.nmocap == 0  # the committed model has no ghost; rendering adds it
    for scene in (model, built):
        assert scene.body(names.GHOST).mocapid[0] >= 0
        assert {names.TRACK_CAMERA, names.OVERVIEW_CAMERA} <= set(render.camera_names(scene))
        with render.FrameRenderer(scene, OPTIONS) as renderer:
            image = renderer.render(scene.key(names.HOME_KEY).qpos)
        assert len(np.unique(image.reshape(-1, 3), axis=0)) > 200  # not blank


@pytest.fixture(scope="module")
def home(model: mujoco.MjModel) -> np.ndarray:
    key = model.key(names.HOME_KEY).id if model.nkey else -1
    return np.array(model.key_qpos[key] if key >= 0 else model.qpos0)


def _vehicle_groups(model: mujoco.MjModel) -> set[int]:
    """Geom groups drawn for the vehicle (chassis subtree), excluding the ghost."""
    chassis = model.body(names.CHASSIS).id
    groups = set()
    for g in range(model.ngeom):
        body = int(model.geom_bodyid[g])
        if model.body_rootid[body] == model.body_rootid[chassis]:
            groups.add(int(model.geom_group[g]))
    return groups


def _project(model: mujoco.MjModel, data: mujoco.MjData, camera: str, point: np.ndarray
             ) -> np.ndarray:
    """Pixel (column, row) of a world point in the named camera (pinhole, fovy)."""
    cam = model.camera(camera).id
    rot = data.cam_xmat[cam].reshape(3, 3)
    local = rot.T @ (point - data.cam_xpos[cam])
    # MuJoCo cameras look along their -z axis, with +x to the right and +y up.
    focal = 0.5 * H / math.tan(0.5 * math.radians(model.cam_fovy[cam]))
    return np.array([0.5 * W + focal * local[0] / -local[2],
                     0.5 * H - focal * local[1] / -local[2]])


def _pixels_per_metre(model: mujoco.MjModel, data: mujoco.MjData, camera: str,
                      point: np.ndarray) -> float:
    """Image scale [px/m] at a world point, across the line of sight."""
    cam = model.camera(camera).id
    depth = -(data.cam_xmat[cam].reshape(3, 3).T @ (point - data.cam_xpos[cam]))[2]
    return 0.5 * H / math.tan(0.5 * math.radians(model.cam_fovy[cam])) / depth


def _changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # 12 of 255 grey levels: well above the JPEG-free renderer's exact repeatability (0)
    # and the dithering of soft lighting, well below a drawn object's contrast.
    return np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 12


def _centroid(mask: np.ndarray) -> np.ndarray:
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()])


def _state(renderer: render.FrameRenderer, qpos: np.ndarray) -> mujoco.MjData:
    renderer.render(qpos)
    return renderer.data


def test_frame_shows_vehicle_where_tracking_camera_says(model: mujoco.MjModel,
                                                         home: np.ndarray) -> None:
    with render.FrameRenderer(model, OPTIONS) as renderer:
        shown = renderer.render(home)
        for group in _vehicle_groups(model):
            renderer.scene_option.geomgroup[group] = 0
        bare = renderer.render(home)
        data = renderer.data
        centre = _project(model, data, names.TRACK_CAMERA, data.xpos[model.body(
            names.CHASSIS).id])
    # Not blank: a textured floor and a lit vehicle give many distinct colours.
    assert len(np.unique(shown.reshape(-1, 3), axis=0)) > 200
    mask = _changed(shown, bare)
    # The vehicle covers a real part of a 160x120 tracking view (its half-width is
    # tens of pixels), so at least 3% of the pixels change.
    assert mask.mean() > 0.03
    # The changed pixels are centred on the projected chassis origin G to within 6 px
    # (5% of the height; the vehicle spans about 40 px): the silhouette is not symmetric
    # about G in perspective (its near side looks larger) and its shadow side differs.
    assert np.linalg.norm(_centroid(mask) - centre) < 0.05 * H
    # G itself is covered by the vehicle.
    col, row = np.round(centre).astype(int)
    assert mask[row - 2:row + 3, col - 2:col + 3].any()


def _planar_track(t: np.ndarray, q: np.ndarray) -> Track:
    zeros = np.zeros((t.size, 4))
    return Track(name="corrected", t=t, q=q, qdot=np.zeros_like(q), phi=zeros, phidot=zeros,
                 tau=zeros)


def test_ghost_appears_where_the_poses_differ(model: mujoco.MjModel, home: np.ndarray) -> None:
    options = render.RenderOptions(width=W, height=H, camera=names.OVERVIEW_CAMERA,
                                   overlay=False)
    with render.FrameRenderer(model, options) as renderer:
        data = _state(renderer, home)
        g = data.xpos[model.body(names.CHASSIS).id].copy()
        offset = np.array([0.9, 0.6, 0.0])
        track = _planar_track(np.array([0.0]), np.array([[g[0] + offset[0], g[1] + offset[1],
                                                          0.4]]))
        pos, quat = renderer.ghost_pose(track, [0.0])
        without = renderer.render(home)
        with_ghost = renderer.render(home, ghost=(pos[0], quat[0]))
        at = _project(model, renderer.data, names.OVERVIEW_CAMERA, pos[0])
        vehicle = _project(model, renderer.data, names.OVERVIEW_CAMERA, g)
    mask = _changed(with_ghost, without)
    assert mask.mean() > 0.005  # the ghost is a whole vehicle, hundreds of pixels here
    centre = _centroid(mask)
    # Centred on the ghost's projected G, to within 6 px as for the vehicle above ...
    assert np.linalg.norm(centre - at) < 0.05 * H
    # ... and much nearer to it than to the real vehicle, which it must not disturb.
    assert np.linalg.norm(centre - at) < 0.5 * np.linalg.norm(centre - vehicle)


def test_same_state_same_image(model: mujoco.MjModel, home: np.ndarray) -> None:
    qpos = home.copy()
    with render.FrameRenderer(model, OPTIONS) as first:
        a = first.render(qpos, time=1.25)
        first.render(qpos + 0.01)
        b = first.render(qpos, time=1.25)
    with render.FrameRenderer(model, OPTIONS) as second:
        c = second.render(qpos, time=1.25)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)


def test_wheel_angle_moves_rollers_in_the_picture(model: mujoco.MjModel,
                                                  home: np.ndarray) -> None:
    wheel = names.WHEEL_NAMES[0]
    adr = model.jnt_qposadr[model.joint(names.wheel_joint(wheel)).id]
    turned = home.copy()
    # Half a roller pitch: the most different the wheel can look from its rest angle.
    turned[adr] += math.pi / VehicleParams().n_rollers
    with render.FrameRenderer(model, OPTIONS) as renderer:
        a = renderer.render(home)
        b = renderer.render(turned)
        centre = renderer.data.xpos[model.body(names.wheel_body(wheel)).id]
        hub = _project(model, renderer.data, names.TRACK_CAMERA, centre)
        scale = _pixels_per_metre(model, renderer.data, names.TRACK_CAMERA, centre)
    mask = _changed(a, b)
    # The wheel spans about 10 px here; a turned roller pattern changes several of them.
    assert mask.sum() >= 5
    # Only that wheel changes: every changed pixel lies within the wheel's projected
    # radius r (plus 1.5 px of antialiasing at its rim) of the hub centre.
    rows, cols = np.nonzero(mask)
    reach = np.hypot(cols - hub[0], rows - hub[1])
    assert reach.max() < VehicleParams().r * scale + 1.5


def test_render_frames_resamples_to_fps(model: mujoco.MjModel, home: np.ndarray) -> None:
    t = np.linspace(0.0, 0.5, 26)  # 50 Hz samples
    qpos = np.tile(home, (t.size, 1))
    frames = list(render.render_frames(model, qpos, t, None, OPTIONS))
    # frame times are k / fps on a 0.5 s run: rounding of multiples of 0.1 only (measured 0)
    np.testing.assert_allclose([f[0] for f in frames], np.arange(6) / 10.0, rtol=0,
                               atol=1e-12)
    assert all(f[1].shape == (H, W, 3) and f[1].dtype == np.uint8 for f in frames)
    # Equal states at every sample: every frame is the same image.
    for _, image in frames[1:]:
        np.testing.assert_array_equal(image, frames[0][1])


def test_overlay_draws_text_in_corner(model: mujoco.MjModel, home: np.ndarray) -> None:
    plain = render.RenderOptions(width=W, height=H, overlay=False)
    text = render.RenderOptions(width=W, height=H, overlay=True)
    with render.FrameRenderer(model, plain) as a, render.FrameRenderer(model, text) as b:
        mask = _changed(a.render(home, time=3.0), b.render(home, time=3.0))
    rows, cols = np.nonzero(mask)
    assert mask.any()
    # The panel sits in the top-left corner: no change in the bottom half.
    assert rows.max() < H // 2 and cols.min() < W // 4


# -- outputs -------------------------------------------------------------------------------


def _frames(n: int = 6) -> list[render.Frame]:
    rng = np.random.default_rng(0)
    base = rng.integers(0, 255, size=(H, W, 3), dtype=np.uint8)
    return [(k / 10.0, np.roll(base, 8 * k, axis=1)) for k in range(n)]


def test_pngs_are_lossless(tmp_path: Path) -> None:
    frames = _frames(3)
    paths = render.write_pngs(frames, tmp_path)
    assert [p.name for p in paths] == ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    for (_, image), path in zip(frames, paths, strict=True):
        np.testing.assert_array_equal(np.asarray(Image.open(path)), image)
        assert Image.open(path).info["Software"] == provenance_line()


def test_video_round_trip(tmp_path: Path) -> None:
    import imageio.v2 as imageio

    smooth = np.zeros((H, W, 3), dtype=np.uint8)
    smooth[:, :, 0] = np.linspace(0, 255, W, dtype=np.uint8)[None, :]
    smooth[:, :, 2] = np.linspace(0, 255, H, dtype=np.uint8)[:, None]
    frames = [(k / 10.0, smooth) for k in range(5)]
    path = tmp_path / "run.mp4"
    assert render.write_video(frames, path, fps=10.0) == 5
    reader = imageio.get_reader(str(path), format="FFMPEG")
    back = [np.asarray(f) for f in reader.iter_data()]
    fps = reader.get_meta_data()["fps"]
    reader.close()
    assert len(back) == 5 and back[0].shape == (H, W, 3)
    # the stream stores the rate as the rational 10/1, read back as 10.0 (measured exact);
    # 1e-9 is float rounding with margin
    assert fps == pytest.approx(10.0, rel=1e-9)
    # H.264 at quality 7 keeps a smooth gradient within a few grey levels on average.
    assert np.abs(back[2].astype(int) - smooth.astype(int)).mean() < 4.0
    assert not list(tmp_path.glob(".*"))  # no temporary file left
    import imageio_ffmpeg

    probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)],
                           capture_output=True, text=True, timeout=60)
    assert f"comment         : {provenance_line()}" in probe.stderr


def test_gif_keeps_at_most_fps(tmp_path: Path) -> None:
    frames = _frames(6)  # 10 frames/s
    path = tmp_path / "run.gif"
    assert render.write_gif(frames, path, fps=5.0, scale=0.5) == 3
    gif = Image.open(path)
    assert getattr(gif, "n_frames", 1) == 3 and gif.size == (W // 2, H // 2)
    assert gif.info["duration"] == 200  # 1 / (5 frames/s), in ms
    assert gif.info["comment"].decode() == provenance_line()


def test_images_into_mcap(tmp_path: Path, model: mujoco.MjModel, home: np.ndarray) -> None:
    from mcap.reader import make_reader

    from mecanum_mj.log import McapRunWriter

    t = np.linspace(0.0, 1.0, 11)
    qpos = np.tile(home, (t.size, 1))
    path = tmp_path / "run.mcap"
    with McapRunWriter(path, models=("contact",), params=VehicleParams()) as writer:
        outputs = render.RenderOutputs(mcap=writer, mcap_rate=4.0)
        assert render.render_run(model, qpos, t, None, OPTIONS, outputs) == 11
    with open(path, "rb") as stream:
        messages = [(channel.topic, schema.name if schema else "", message.log_time)
                    for schema, channel, message in make_reader(stream).iter_messages(
                        topics=[f"/camera/{names.TRACK_CAMERA}"])]
    # 10 frames/s rendered, at most 4/s logged: every third frame, t = 0, 0.3, 0.6, 0.9 s.
    assert [m[2] for m in messages] == [0, 300_000_000, 600_000_000, 900_000_000]
    assert {m[1] for m in messages} == {"foxglove.CompressedImage"}


def test_failed_stream_leaves_no_file(tmp_path: Path) -> None:
    def broken() -> Iterator[render.Frame]:
        yield from _frames(2)
        raise SimulationError("diverged at t = 0.2 s")

    for path, write in ((tmp_path / "a.mp4", lambda p: render.write_video(broken(), p, 10.0)),
                        (tmp_path / "a.gif", lambda p: render.write_gif(broken(), p))):
        with pytest.raises(SimulationError):
            write(path)
        assert not path.exists()
    assert not list(tmp_path.iterdir())


# -- bad input -----------------------------------------------------------------------------


def test_large_image_enlarges_buffer_or_refuses(model: mujoco.MjModel, home: np.ndarray
                                                ) -> None:
    wide = model.vis.global_.offwidth + 40
    options = render.RenderOptions(width=wide, height=16, overlay=False)
    with render.FrameRenderer(model, options) as renderer:
        assert renderer.render(home).shape == (16, wide, 3)
    assert model.vis.global_.offwidth == wide - 40  # the caller's model is untouched
    with pytest.raises(ParameterError, match="width"):
        render.RenderOptions(width=render.MAX_IMAGE_SIDE + 1)


def test_unknown_camera_lists_valid_names(model: mujoco.MjModel) -> None:
    with pytest.raises(ParameterError, match=names.OVERVIEW_CAMERA) as err:
        render.FrameRenderer(model, render.RenderOptions(camera="nope"))
    assert err.value.name == "camera" and names.TRACK_CAMERA in err.value.valid


@pytest.mark.parametrize("field,value", [("width", 0), ("height", 10_000), ("fps", 0.0),
                                         ("fps", math.nan), ("camera", ""), ("shadows", 1)])
def test_bad_options(field: str, value: object) -> None:
    with pytest.raises(ParameterError, match=field):
        render.RenderOptions(**{field: value})  # type: ignore[arg-type]


def test_unwritable_paths_are_refused_before_rendering(tmp_path: Path) -> None:
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    with pytest.raises(ParameterError, match="does not exist"):
        render.write_video(iter(()), tmp_path / "missing" / "run.mp4", 30.0)
    with pytest.raises(ParameterError, match="does not exist"):
        render.write_gif(iter(()), a_file / "run.gif")
    with pytest.raises(ParameterError, match="must end in"):
        render.write_video(iter(()), tmp_path / "run.avi", 30.0)
    with pytest.raises(ParameterError, match="video"):
        render.RenderOutputs(video=tmp_path / "missing" / "run.mp4")


def test_bad_runs(model: mujoco.MjModel, home: np.ndarray) -> None:
    t = np.array([0.0, 0.1])
    with pytest.raises(ParameterError, match="qpos"):
        render.render_frames(model, np.zeros((2, model.nq + 1)), t)
    with pytest.raises(ParameterError, match="t="):
        render.render_frames(model, np.tile(home, (2, 1)), t[::-1])
    broken = np.tile(home, (2, 1))
    broken[1, 0] = math.nan
    with pytest.raises(SimulationError, match=r"t = 0\.1 s"):
        render.render_frames(model, broken, t)


def test_ghost_without_ghost_body_is_refused(home: np.ndarray, model: mujoco.MjModel) -> None:
    options = render.RenderOptions(width=W, height=H, ghost_body="no_such_body")
    track = _planar_track(np.array([0.0]), np.zeros((1, 3)))
    with pytest.raises(ParameterError, match="no_such_body"):
        render.render_frames(model, home[None], np.zeros(1), track, options)


def test_backend_probe_names_backends() -> None:
    with pytest.raises(ParameterError, match="egl"):
        gl.probe("vulkan")
    assert gl.probe(_BACKEND) is None


def test_qpos_from_run_places_every_joint_by_name(model: mujoco.MjModel) -> None:
    rng = np.random.default_rng(1)
    count, n = 3, VehicleParams().n_rollers
    pos = rng.normal(size=(count, 3))
    quat = rng.normal(size=(count, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    phi = rng.normal(size=(count, 4))
    rollers = rng.normal(size=(count, 4, n))
    qpos = render.qpos_from_run(model, pos, quat, phi, rollers)
    assert qpos.shape == (count, model.nq)
    data = mujoco.MjData(model)
    for k in range(count):
        data.qpos[:] = qpos[k]
        mujoco.mj_kinematics(model, data)
        chassis = model.body(names.CHASSIS).id
        # Exact copies and unit quaternions: only float rounding separates them.
        np.testing.assert_allclose(data.xpos[chassis], pos[k], atol=1e-12)
        np.testing.assert_allclose(data.xquat[chassis], quat[k], atol=1e-12)
        for i, wheel in enumerate(names.WHEEL_NAMES):
            assert data.joint(names.wheel_joint(wheel)).qpos[0] == phi[k, i]
            assert data.joint(names.roller_joint(wheel, n - 1)).qpos[0] == rollers[k, i, -1]
    with pytest.raises(ParameterError, match="phi"):
        render.qpos_from_run(model, pos, quat, phi[:, :3])


def test_no_backend_error_names_both_and_what_to_install(monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    failed = gl.BackendChoice(backend="egl", user_set=False,
                              problems={"egl": "libEGL missing", "osmesa": "libOSMesa missing"})
    monkeypatch.setattr(gl, "choice", lambda: failed)
    with pytest.raises(gl.GLBackendError) as err:
        gl.require_backend()
    message = str(err.value)
    for needed in ("libEGL missing", "libOSMesa missing", "libegl1", "libosmesa6",
                   "PyOpenGL", "MUJOCO_GL"):
        assert needed in message


def test_overlay_names_the_ghost_form_and_shows_the_notes() -> None:
    from mecanum_mj.render.overlay import overlay_lines, torque_line

    lines = overlay_lines(1.25, "track", (0.0123, 0.01), ghost_name="corrected_rollers",
                          notes=["leg: north east", torque_line([0.2, -0.2, 0.2, -0.2])])
    assert lines[1].startswith("ghost (corrected_rollers):   12.3 mm")
    assert lines[2:] == ["leg: north east", "tau [N m]: +0.20 -0.20 +0.20 -0.20"]


def test_gif_frames_share_one_palette_and_stay_small(tmp_path: Path) -> None:
    """A camera sweeping a textured scene: every frame on one undithered palette, and the
    file a fraction of the raw pixels."""
    from PIL import Image

    rng = np.random.default_rng(0)
    base = (rng.integers(0, 4, size=(60, 80, 1)) * 60).astype(np.uint8).repeat(3, axis=2)
    base = base.repeat(4, axis=0).repeat(4, axis=1)  # 240 x 320 blocks of 4 shades
    frames = [(0.1 * k, np.roll(base, k, axis=1)) for k in range(20)]
    path = tmp_path / "moving.gif"
    assert render.write_gif(iter(frames), path, fps=10.0) == 20
    with Image.open(path) as gif:
        palettes = set()
        for k in range(getattr(gif, "n_frames", 1)):
            gif.seek(k)
            palettes.add(bytes(gif.getpalette() or []))
    assert len(palettes - {b""}) == 1  # one palette; frames without their own use it
    # 20 frames of 76,800 pixels in 4 shades, random blocks of 4 x 4: 2 bits of entropy a
    # block row, so well under the quarter of a byte per pixel it would take unpacked
    assert path.stat().st_size < 20 * 320 * 240 / 4
