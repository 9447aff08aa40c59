"""Importing the package leaves MuJoCo's warning handler to the application: the package
routes warnings only while its own runs step (``tests/mecanum_mj/render/test_gl.py`` checks
the GL side)."""

from __future__ import annotations

import os
import subprocess
import sys

# A model with one free body and a tiny timestep; a NaN in its state makes MuJoCo warn.
_WARN = """
import mujoco, numpy as np
m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><freejoint/>'
                                   '<geom size=".1"/></body></worldbody></mujoco>')
d = mujoco.MjData(m)
d.qpos[0] = np.nan
mujoco.mj_step(m, d)
"""


def _run(code: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=120, check=False, cwd="/")


def test_unrelated_model_warnings_still_print_after_import() -> None:
    plain = _run(_WARN)
    after = _run("import mecanum_mj, mecanum_mj.sim\n" + _WARN)
    assert "WARNING" in plain.stderr  # MuJoCo's own handler prints to stderr
    assert after.stderr == plain.stderr


def test_our_runs_restore_the_previous_handler() -> None:
    code = (
        "import mujoco\n"
        "seen = []\n"
        "mujoco.set_mju_user_warning(seen.append)\n"
        "import mecanum_mj\n"
        "from analytic import TorqueProfile, VehicleParams\n"
        "mecanum_mj.simulate_contact(VehicleParams(), None, TorqueProfile.constant([0.0] * 4),"
        " 0.02)\n"
        + _WARN.replace("import mujoco, numpy as np", "import numpy as np")
        + "assert seen, 'the application handler got no warning'\n"
    )
    proc = _run(code)
    assert proc.returncode == 0, proc.stderr
