"""Offscreen rendering, scenes, video writing and plots (MUJOCO_GL defaults to egl, see mjtestbed/__init__.py)."""
