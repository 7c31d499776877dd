"""Offscreen frames and H.264 video of a run, from vehicle poses (in the loop or from a saved run).

EGL by default (MUJOCO_GL=egl when unset); on machines without a GPU Mesa's llvmpipe serves EGL at roughly
0.05-0.3 s per frame, so the video frame rate is independent of the control rate.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

from mjtestbed.errors import ConfigError


def gl_info() -> dict:
    """GL vendor/renderer of the current context (call after a Renderer exists), with a note for llvmpipe."""
    try:
        from OpenGL import GL

        vendor = GL.glGetString(GL.GL_VENDOR).decode()
        renderer = GL.glGetString(GL.GL_RENDERER).decode()
    except Exception as e:  # noqa: BLE001 - report whatever the GL stack says
        return {"backend": os.environ.get("MUJOCO_GL"), "error": str(e)}
    info = {"backend": os.environ.get("MUJOCO_GL"), "vendor": vendor, "renderer": renderer}
    if "llvmpipe" in renderer.lower() or "softpipe" in renderer.lower():
        info["note"] = "software rasteriser: expect ~0.05-0.3 s per 640x480 frame (40-400x a GPU)"
    return info


class PoseRenderer:
    """Renders a vehicle scene (render.scenes.vehicle_scene) at given poses, with the past path as a trail, the
    reference path, and a text overlay burnt into the frame."""

    def __init__(self, model: mujoco.MjModel, *, width: int = 640, height: int = 480, camera: str | None = None):
        if width % 16 or height % 16:
            raise ConfigError(f"--size: width and height must be multiples of 16 for H.264, got {width}x{height}")
        self.model = model
        self.data = mujoco.MjData(model)
        cams = [model.camera(i).name for i in range(model.ncam)]
        if camera is None:
            camera = next((c for c in cams if c.endswith("/track")), cams[0] if cams else -1)
        elif camera not in cams:
            raise ConfigError(f"--camera: unknown camera {camera!r}; available: {', '.join(cams)}")
        self.camera = camera
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.trail: list[np.ndarray] = []
        self.ref_trail: list[np.ndarray] = []

    def _add_path(self, points: list[np.ndarray], rgba, width: float) -> None:
        scn = self.renderer.scene
        for a, b in zip(points[:-1], points[1:]):
            if scn.ngeom >= scn.maxgeom:
                return
            g = scn.geoms[scn.ngeom]
            mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.zeros(9),
                                np.asarray(rgba, dtype=np.float32))
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, width, a, b)
            scn.ngeom += 1

    def frame(self, pose: np.ndarray, ref_position: np.ndarray | None = None, text: str = "") -> np.ndarray:
        """Pose (7,) = position + quaternion (w-first); returns an (H, W, 3) uint8 image."""
        self.data.qpos[:7] = pose
        mujoco.mj_forward(self.model, self.data)
        self.trail.append(np.array(pose[:3]))
        if ref_position is not None:
            self.ref_trail.append(np.array(ref_position))
        self.renderer.update_scene(self.data, camera=self.camera)
        self._add_path(self.ref_trail[-600:], (0.1, 0.1, 0.1, 0.8), 0.008)
        self._add_path(self.trail[-600:], (0.95, 0.55, 0.1, 0.9), 0.012)
        img = self.renderer.render()
        return _overlay(img, text) if text else img

    def close(self) -> None:
        self.renderer.close()


def _overlay(img: np.ndarray, text: str) -> np.ndarray:
    from PIL import Image, ImageDraw

    im = Image.fromarray(img)
    draw = ImageDraw.Draw(im)
    lines = text.split("\n")
    h = 14 * len(lines) + 8
    w = 8 + 7 * max(len(s) for s in lines)
    draw.rectangle((4, 4, 4 + w, 4 + h), fill=(0, 0, 0))
    for i, s in enumerate(lines):
        draw.text((8, 8 + 14 * i), s, fill=(255, 255, 255))
    return np.asarray(im)


class VideoWriter:
    """H.264 MP4 through imageio-ffmpeg."""

    def __init__(self, path: Path, fps: float):
        import imageio.v2 as imageio

        self.path = Path(path)
        self.count = 0
        self._w = imageio.get_writer(str(self.path), fps=fps, codec="libx264", quality=7, macro_block_size=16,
                                     ffmpeg_log_level="error", pixelformat="yuv420p")

    def write(self, frame: np.ndarray) -> None:
        self._w.append_data(frame)
        self.count += 1

    def close(self) -> None:
        self._w.close()
