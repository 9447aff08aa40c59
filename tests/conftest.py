"""Test-wide settings: headless rendering over EGL unless the caller chose otherwise."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
