"""The GL backend is chosen when rendering is first used, not when the package is imported."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from mecanum_mj.render import gl

_BACKEND = gl.choice().backend
_NO_GL = gl.probe(_BACKEND) if _BACKEND in gl.BACKENDS else None

_SCRIPT = """
import os, sys
import mecanum_mj, mecanum_mj.sim
assert 'MUJOCO_GL' not in os.environ, os.environ['MUJOCO_GL']
assert 'PYOPENGL_PLATFORM' not in os.environ
import mujoco
from mecanum_mj import render
before = render.gl._context_module().GLContext
model = mujoco.MjModel.from_xml_string(
    '<mujoco><worldbody><light pos="0 0 2"/><geom type="sphere" size=".1"/>'
    '<camera name="c" pos="0 -1 0" xyaxes="1 0 0 0 0 1"/></worldbody></mujoco>')
options = render.RenderOptions(width=32, height=24, camera="c", overlay=False)
with render.FrameRenderer(model, options) as renderer:
    image = renderer.render(model.qpos0)
assert image.shape == (24, 32, 3) and image.max() > 0
# probing again (a later choice, another library) leaves renderers working, open or new
assert render.gl.probe(render.gl.choice().backend) is None
with render.FrameRenderer(model, options) as renderer:
    again = renderer.render(model.qpos0)
assert (again == image).all()
assert render.gl._context_module().GLContext is before  # other renderers keep theirs
assert 'MUJOCO_GL' not in os.environ
print(render.gl.choice().backend)
"""


@pytest.mark.skipif(_NO_GL is not None, reason=f"no headless GL backend: {_BACKEND}: {_NO_GL}")
def test_import_sets_no_backend_and_rendering_still_works() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    done = subprocess.run([sys.executable, "-c", _SCRIPT], env=env, capture_output=True,
                          text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() in gl.BACKENDS
