"""mjtestbed: observer-based robust/adaptive controllers from four papers, held against physics."""

import os

# Offscreen EGL unless the user chose a backend; must be set before mujoco/dm_control are imported.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
