"""Frames rendered by worker processes are the bytes of one renderer's; the video's colour key
and a ghost that shows when it is close."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import mujoco
import numpy as np
import pytest

from analytic.core.params import VehicleParams
from mecanum_mj import render, style
from mecanum_mj.model.params import ContactParams
from mecanum_mj.model.spec import names
from mecanum_mj.render import gl
from mecanum_mj.render.frames import FrameInputs
from mecanum_mj.render.options import FRAMES_PER_WORKER
from mecanum_mj.render.overlay import LegendEntry, draw_overlay
from mecanum_mj.render.parallel import RANGE_FRAMES, render_in_workers

_BACKEND = gl.choice().backend
_NO_GL = gl.probe(_BACKEND) if _BACKEND in gl.BACKENDS else None
pytestmark = pytest.mark.skipif(
    _NO_GL is not None, reason=f"no headless GL backend: {_BACKEND}: {_NO_GL}")

P, C = VehicleParams(), ContactParams()
W, H = 160, 120
FRAMES = 3 * RANGE_FRAMES - 3
"""Three ranges, the last one short: two range boundaries and a ragged end."""


def _run(model: mujoco.MjModel, count: int) -> tuple[np.ndarray, np.ndarray]:
    """A run of ``count`` distinct states (a circle, wheels turning) at 10 samples/s."""
    home = np.array(model.key(names.HOME_KEY).qpos)
    qpos = np.tile(home, (count, 1))
    s = np.linspace(0.0, 2.0 * math.pi, count)
    qpos[:, 0] += 0.5 * np.sin(s)
    qpos[:, 1] += 0.5 * (1.0 - np.cos(s))
    qpos[:, 3], qpos[:, 6] = np.cos(0.5 * s), np.sin(0.5 * s)
    return qpos, np.arange(count) / 10.0


def _notes(time: float) -> list[str]:
    return [f"leg: {int(10 * time)}"]


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return render.vehicle_scene(P, C, render.RenderOptions(width=W, height=H))


def test_workers_render_the_bytes_of_one_renderer(model: mujoco.MjModel) -> None:
    """Workers started with ``spawn`` (this process has GL loaded): every frame, overlay and
    key included, equal to the single renderer's, in order."""
    qpos, t = _run(model, FRAMES)
    one = render.RenderOptions(width=W, height=H, fps=10.0, workers=1)
    single = list(render.render_frames(model, qpos, t, None, one, _notes))
    frames = list(render.render_frames(model, qpos, t, None,
                                       render.RenderOptions(width=W, height=H, fps=10.0,
                                                            workers=2), _notes))
    assert [f[0] for f in frames] == [f[0] for f in single]
    for (_, a), (_, b) in zip(single, frames, strict=True):
        np.testing.assert_array_equal(a, b)


def test_forked_workers_render_the_same_bytes() -> None:
    """In a fresh process (no GL loaded yet) the workers are forked; their frames equal the
    single renderer's, rendered afterwards in the same process."""
    code = textwrap.dedent(f"""
        import numpy as np
        from analytic.core.params import VehicleParams
        from mecanum_mj import render
        from mecanum_mj.model.params import ContactParams
        from mecanum_mj.render.parallel import start_method
        assert start_method() == "fork", start_method()
        model = render.vehicle_scene(VehicleParams(), ContactParams(),
                                     render.RenderOptions(width={W}, height={H}))
        qpos = np.tile(model.key("home").qpos, ({FRAMES}, 1))
        qpos[:, 0] += np.linspace(0.0, 1.0, {FRAMES})
        t = np.arange({FRAMES}) / 10.0
        opts = [render.RenderOptions(width={W}, height={H}, fps=10.0, workers=n)
                for n in (2, 1)]
        two, one = (list(render.render_frames(model, qpos, t, None, o)) for o in opts)
        assert len(two) == len(one) == {FRAMES}
        assert all(np.array_equal(a[1], b[1]) for a, b in zip(two, one))
        print("same")
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "same"


def test_closing_early_stops_the_workers(model: mujoco.MjModel) -> None:
    import multiprocessing

    # Children of earlier tests in this process may still be winding down: only the
    # render workers started here must be gone.
    before = set(multiprocessing.active_children())
    qpos, t = _run(model, FRAMES)
    inputs = FrameInputs(t, qpos, None, None, None, ((),) * FRAMES)
    frames = render_in_workers(model, render.RenderOptions(width=W, height=H), inputs, 2,
                               method="spawn")
    first = next(frames)
    assert first[0] == 0.0
    frames.close()  # type: ignore[attr-defined]
    assert set(multiprocessing.active_children()) <= before


def test_worker_count_follows_the_option() -> None:
    assert render.RenderOptions(workers=3).worker_count(2) == 2  # never more than frames
    assert render.RenderOptions(workers=1).worker_count(10_000) == 1
    # left to the renderer: no worker for fewer than FRAMES_PER_WORKER frames each
    assert render.RenderOptions().worker_count(FRAMES_PER_WORKER - 1) == 1
    with pytest.raises(Exception, match="workers"):
        render.RenderOptions(workers=0)


def test_colour_key_shows_each_model_in_its_colour() -> None:
    image = np.full((H * 4, W * 4, 3), 128, dtype=np.uint8)
    ghost = style.model_color("corrected_rollers")
    keyed = draw_overlay(image, ["t = 0.00 s"],
                         [LegendEntry("contact model", (0.25, 0.27, 0.3)),
                          LegendEntry("ghost: corrected_rollers", ghost, outline=True)])
    target = np.round(255 * np.array(ghost)).astype(int)
    hits = np.argwhere(np.all(keyed.astype(int) == target, axis=2))
    assert hits.size  # the ghost's swatch, exactly in its colour
    # ... in the top-right corner, apart from the text panel on the left
    assert hits[:, 0].max() < H and hits[:, 1].min() > 2 * W


def test_a_close_ghost_shows_and_leaves_the_vehicle_its_colour() -> None:
    """The video's ghost 3 cm and 1 deg off the vehicle, at 640 x 480 from the tracking
    camera: its outline moves visibly, and the vehicle under its faces keeps its own
    colour rather than taking the ghost's (the video no longer reads as one blue vehicle)."""
    options = render.RenderOptions(overlay=False, workers=1)
    model = render.vehicle_scene(P, C, options)
    home = np.array(model.key(names.HOME_KEY).qpos)
    z = float(model.body(names.GHOST).pos[2])
    yaw = math.radians(1.0)
    with render.FrameRenderer(model, options) as renderer:
        bare = renderer.render(home).astype(int)
        on = renderer.render(home, ghost=(np.array([0.0, 0.0, z]), np.array([1.0, 0, 0, 0])))
        off = renderer.render(home, ghost=(np.array([0.03, 0.0, z]),
                                           np.array([math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])))
    on, off = on.astype(int), off.astype(int)
    # 3 cm moves the outline across 2.3 % of the image (measured; 12 levels: the threshold
    # of test_render's _changed); 1 % is a line a person sees, not a hair.
    assert (np.abs(off - on).max(axis=2) > 12).mean() > 0.01
    ghost = 255.0 * np.array(style.model_color(style.DEFAULT_GHOST))
    # Outline pixels within 60 levels of the ghost's colour: measured 1071, 0 without it.
    assert (np.linalg.norm(off - ghost, axis=2) < 60).sum() > 500
    assert (np.linalg.norm(bare - ghost, axis=2) < 60).sum() == 0
    # The vehicle's own (dark) pixels stay nearer its colour than the ghost's: measured
    # 98.6 % at the video's face opacity, 83 % at the MCAP scene's 0.35.
    dark = bare.max(axis=2) < 90
    to_vehicle = np.linalg.norm(off[dark] - bare[dark], axis=1)
    to_ghost = np.linalg.norm(off[dark] - ghost, axis=1)
    assert (to_vehicle < to_ghost).mean() > 0.95
