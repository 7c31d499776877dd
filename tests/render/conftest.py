"""Offscreen EGL for every render test, before any test module imports mujoco (mujoco picks its GL backend when it is
first imported; mjtestbed/__init__.py sets the same default)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
