"""Offscreen frames and H.264 video of a run, from recorded vehicle poses (in the loop or from a saved run).

EGL by default (MUJOCO_GL=egl when unset, mjtestbed/__init__.py); on machines without a GPU Mesa's llvmpipe serves
EGL at roughly 0.05-0.3 s per 640x480 frame, so the video frame rate is independent of the control rate: frames are
taken at the ticks `frame_ticks` selects (the runner's rule), and every frame is drawn from one recorded tick
(`experiments.view.Sample`), so a saved run re-renders to the same frames as the loop did.

Layers: PoseRenderer draws one scene state (vehicle pose, ghosts, surface angles, trails, marker, caption);
VideoSession turns samples into frames through the vehicle's view (scale, trails, caption) and writes the MP4.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import mujoco
import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.render.scenes import GHOSTS, Scene, build_scene
from mjtestbed.experiments.view import RunInfo, Sample

LLVMPIPE_NOTE = ("software rasteriser (Mesa llvmpipe): expect ~0.05-0.3 s per 640x480 frame, 40-400x a GPU "
                 "(docs/reference/mujoco_notes.md §6); the video frame rate is decoupled from the control rate")


def gl_info() -> dict:
    """GL vendor/renderer of the current context (call after a Renderer exists), with a note for llvmpipe."""
    try:
        from OpenGL import GL

        vendor = GL.glGetString(GL.GL_VENDOR).decode()
        renderer = GL.glGetString(GL.GL_RENDERER).decode()
        version = GL.glGetString(GL.GL_VERSION).decode()
    except Exception as e:  # noqa: BLE001 - report whatever the GL stack says
        return {"backend": os.environ.get("MUJOCO_GL"), "error": str(e)}
    info = {"backend": os.environ.get("MUJOCO_GL"), "vendor": vendor, "renderer": renderer, "version": version}
    if is_software(info):
        info["software"] = True
        info["note"] = LLVMPIPE_NOTE
    return info


_BACKENDS = {"egl": "mujoco.egl", "osmesa": "mujoco.osmesa", "glfw": "mujoco.glfw"}


def align_gl_backend() -> None:
    """Make mujoco's classic renderer use the backend MUJOCO_GL names. mujoco picks its GL context class when it is
    first imported; a script that imports mujoco before mjtestbed (which sets MUJOCO_GL=egl when unset) would otherwise
    get GLFW, which needs a display."""
    import importlib

    from mujoco.rendering.classic import gl_context

    module = _BACKENDS.get(os.environ.get("MUJOCO_GL", "").lower())
    if module is None or gl_context.GLContext is None or gl_context.GLContext.__module__ == module:
        return
    try:
        gl_context.GLContext = importlib.import_module(module).GLContext
    except ImportError as e:
        raise ConfigError(f"MUJOCO_GL={os.environ['MUJOCO_GL']}: cannot load {module} ({e}); "
                          "headless machines need libegl1, libegl-mesa0, libgl1-mesa-dri") from None


_CONTEXTS = [0]         # GL contexts made in this process (render.parallel forks only before the first)


def contexts_made() -> int:
    """How many renderers (GL contexts) this process has made."""
    return _CONTEXTS[0]


def is_software(info: dict) -> bool:
    r = str(info.get("renderer", "")).lower()
    return any(s in r for s in ("llvmpipe", "softpipe", "swrast", "software"))


def frame_ticks(t: np.ndarray, frame_dt: float) -> list[int]:
    """Indices of the ticks that become frames: the runner's rule (runner.simulate, frame_callback): a frame at the
    first tick with t >= next - 1e-12, then next += frame_dt. Same float operations, hence the same ticks."""
    ticks, nxt = [], 0.0
    for k, tk in enumerate(np.asarray(t, dtype=float)):
        if tk >= nxt - 1e-12:
            ticks.append(k)
            nxt += frame_dt
    return ticks


def check_fps(fps: float) -> float:
    if not (isinstance(fps, (int, float)) and np.isfinite(fps) and fps > 0):
        raise ConfigError(f"--fps: must be a positive number of frames per simulated second, got {fps}")
    return float(fps)


def check_size(width: int, height: int) -> None:
    if width % 16 or height % 16 or width <= 0 or height <= 0:
        raise ConfigError(f"--size: width and height must be positive multiples of 16 for H.264, got {width}x{height}")
    if width > 1920 or height > 1088:
        raise ConfigError(f"--size: at most 1920x1088, got {width}x{height}")


class PoseRenderer:
    """Draws a render scene (scenes.build_scene) at one state: vehicle pose, optional ghosts, control-surface angles,
    polylines (trails) and a marker, with a text caption burnt into the frame."""

    def __init__(self, scene: Scene | mujoco.MjModel | str, *, width: int = 640, height: int = 480,
                 camera: str | None = None):
        check_size(width, height)
        align_gl_backend()
        if isinstance(scene, str):
            scene = build_scene(scene)
        if isinstance(scene, mujoco.MjModel):
            raise ConfigError("PoseRenderer: pass a scenes.Scene (build_scene(vehicle)), not a bare MjModel")
        self.scene = scene
        self.model = scene.model
        self.data = mujoco.MjData(self.model)
        self.camera = scene.camera_name(camera)
        self.cam_id = self.model.camera(self.camera).id
        self.width, self.height = width, height
        self.renderer = mujoco.Renderer(self.model, height=height, width=width, max_geom=4000)
        _CONTEXTS[0] += 1
        self.option = mujoco.MjvOption()
        self.fog = scene.view.arena in ("sea", "sky")
        self._park = np.array([0.0, 0.0, -1.0e6, 1.0, 0.0, 0.0, 0.0])
        for name, adr in scene.ghost_adr.items():
            self.data.qpos[adr:adr + 7] = self._park

    def set_state(self, pose, *, estimate=None, command=None, surfaces=()) -> None:
        """Poses (7,) in render metres; ghosts hidden (and parked far away) when None; surfaces: hinge angles."""
        d, sc = self.data, self.scene
        d.qpos[sc.pose_adr:sc.pose_adr + 7] = pose
        for name, value in (("estimate", estimate), ("command", command)):
            if name not in sc.ghost_adr:
                continue
            adr = sc.ghost_adr[name]
            d.qpos[adr:adr + 7] = self._park if value is None else value
            self.option.geomgroup[GHOSTS[name][0]] = value is not None
        if len(surfaces):
            d.qpos[sc.surface_adr] = np.asarray(surfaces, dtype=float)[None, :]
        if len(sc.follow_geoms):
            self.model.geom_pos[sc.follow_geoms, :2] = np.round(np.asarray(pose[:2]) / sc.follow_step) * sc.follow_step
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        mujoco.mj_camlight(self.model, d)

    def _add_polyline(self, points: np.ndarray, rgba, width: float) -> None:
        points = decimate(points)
        scn = self.renderer.scene
        rgba = np.asarray(rgba, dtype=np.float32)
        z3, z9 = np.zeros(3), np.zeros(9)
        for i in range(len(points) - 1):
            if scn.ngeom >= scn.maxgeom:
                return
            g = scn.geoms[scn.ngeom]
            mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_LINE, z3, z3, z9, rgba)
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, width, points[i], points[i + 1])
            g.emission = 1.0
            scn.ngeom += 1

    def _add_marker(self, pos, size: float, rgba) -> None:
        scn = self.renderer.scene
        if scn.ngeom < scn.maxgeom:
            mujoco.mjv_initGeom(scn.geoms[scn.ngeom], mujoco.mjtGeom.mjGEOM_SPHERE, np.full(3, size),
                                np.asarray(pos, dtype=float), np.eye(3).reshape(-1), np.asarray(rgba, np.float32))
            scn.ngeom += 1

    def update_scene(self, *, trail=None, ref_trail=None, marker=None, marker_size: float = 0.05) -> None:
        self.renderer.update_scene(self.data, camera=self.camera, scene_option=self.option)
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = self.fog
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        if ref_trail is not None and len(ref_trail) > 1:
            self._add_polyline(ref_trail, (0.05, 0.05, 0.05, 1.0), 2.0)
        if trail is not None and len(trail) > 1:
            self._add_polyline(trail, (1.0, 0.55, 0.05, 1.0), 3.0)
        if marker is not None:
            self._add_marker(marker, marker_size, (0.9, 0.1, 0.1, 0.7))

    def render(self, text: str = "") -> np.ndarray:
        img = self.renderer.render()
        return overlay(img, text) if text else img

    def frame(self, pose: np.ndarray, ref_position: np.ndarray | None = None, text: str = "") -> np.ndarray:
        """Pose (7,) in render metres, with no history (the first version's call); returns (H, W, 3) uint8."""
        self.set_state(pose)
        self.update_scene(marker=ref_position)
        return self.render(text)

    def segmentation(self) -> np.ndarray:
        """(H, W) bool: pixels of the vehicle's own geoms in the current scene (ghosts and trails excluded)."""
        self.renderer.enable_segmentation_rendering()
        try:
            self.renderer.update_scene(self.data, camera=self.camera, scene_option=self.option)
            seg = self.renderer.render()
        finally:
            self.renderer.disable_segmentation_rendering()
        obj, typ = seg[..., 0], seg[..., 1]
        return (typ == int(mujoco.mjtObj.mjOBJ_GEOM)) & np.isin(obj, self.scene.vehicle_geoms)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (n, 2) as (column, row) of world points (n, 3) through the current camera's matrices
        (pinhole: vertical field of view fovy, square pixels, principal point at the image centre; the camera looks
        along its -z axis with +y up, MuJoCo's convention)."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        pos = self.data.cam_xpos[self.cam_id]
        rot = self.data.cam_xmat[self.cam_id].reshape(3, 3)          # columns: camera x, y, z in world
        pc = (pts - pos) @ rot                                         # camera coordinates
        f = 0.5 * self.height / np.tan(np.deg2rad(self.model.cam_fovy[self.cam_id]) / 2)
        col = 0.5 * self.width + f * pc[:, 0] / -pc[:, 2]
        row = 0.5 * self.height - f * pc[:, 1] / -pc[:, 2]
        return np.stack([col, row], axis=1)

    def close(self) -> None:
        self.renderer.close()


_FONTS: dict[int, object] = {}


def _font(height: int):
    """PIL's built-in font, scaled with the frame height (FreeType when Pillow has it, else the bitmap font)."""
    from PIL import ImageFont

    size = max(10, int(round(height / 34)))
    if size not in _FONTS:
        try:
            _FONTS[size] = ImageFont.load_default(size=size)
        except (TypeError, OSError, ImportError):        # Pillow < 10.1 or no FreeType
            _FONTS[size] = ImageFont.load_default()
    return _FONTS[size]


def decimate(points: np.ndarray, recent: int = 200, total: int = 400) -> np.ndarray:
    """A polyline of at most ~`total` points: the last `recent` at full density, older ones thinned evenly (the
    Python cost of adding segments is ~2.5 us each, noticeable against a GPU frame)."""
    n = len(points)
    if n <= total:
        return points
    older = points[: n - recent]
    step = int(np.ceil(len(older) / (total - recent)))
    return np.concatenate([older[::step], points[n - recent - 1:]])


def overlay(img: np.ndarray, text: str) -> np.ndarray:
    """Text burnt into the top-left corner on a dark box."""
    from PIL import Image, ImageDraw

    im = Image.fromarray(img)
    draw = ImageDraw.Draw(im)
    font = _font(img.shape[0])
    lines = text.split("\n")
    pad = 3
    boxes = [draw.textbbox((0, 0), s, font=font) for s in lines]
    line_h = max(b[3] for b in boxes) + 2
    w = max(b[2] for b in boxes) + 2 * pad
    draw.rectangle((3, 3, 3 + w, 3 + line_h * len(lines) + 2 * pad), fill=(0, 0, 0))
    for i, s in enumerate(lines):
        draw.text((3 + pad, 3 + pad + line_h * i), s, fill=(255, 255, 255), font=font)
    return np.asarray(im)


def draw_strip(img: np.ndarray, t: np.ndarray, values: np.ndarray, labels: list[str], window: float) -> np.ndarray:
    """An instrument strip in the bottom-right corner: per label a trace of values (n, m) against t (n,) over the
    last `window` s, each scaled to its own range in that window, with its current value and range as text."""
    from PIL import Image, ImageDraw

    h, w = img.shape[:2]
    m = len(labels)
    if m == 0 or len(t) == 0:
        return img
    im = Image.fromarray(img)
    draw = ImageDraw.Draw(im)
    font = _font(h)
    row = max(18, int(h * 0.075))
    small = _font(int(h * 0.8))
    pw, ph = int(w * 0.46), row * m + row // 2 + 8
    x0, y0 = w - pw - 4, h - ph - 4
    draw.rectangle((x0, y0, x0 + pw, y0 + ph), fill=(0, 0, 0))
    keep = t >= t[-1] - window
    tt, vv = t[keep], values[keep]
    tx0, tx1 = x0 + int(pw * 0.45), x0 + pw - 4
    colours = ((255, 170, 40), (90, 200, 255), (150, 255, 120), (255, 120, 200))
    for i, label in enumerate(labels):
        top = y0 + 3 + i * row
        v = vv[:, i]
        lo, hi = float(np.min(v)), float(np.max(v))
        draw.text((x0 + 4, top), f"{label} {v[-1]:+.4g}", fill=(255, 255, 255), font=font)
        span = hi - lo if hi > lo else 1.0
        xs = tx0 + (tt - (t[-1] - window)) / window * (tx1 - tx0)
        ys = top + row - 3 - (v - lo) / span * (row - 6) if hi > lo else np.full(v.size, top + row / 2)
        draw.line(list(zip(xs.tolist(), ys.tolist())), fill=colours[i % len(colours)], width=2)
    draw.text((x0 + 4, y0 + ph - row // 2 - 4), f"last {window:g} s, each trace at its own scale",
              fill=(170, 170, 170), font=small)
    return np.asarray(im)


PRESET = "veryfast"    # x264's: half the encoding CPU of its default (medium) for 1 dB less PSNR, at 43.8 dB


class VideoWriter:
    """H.264 MP4 (yuv420p) through imageio-ffmpeg, x264 preset PRESET."""

    def __init__(self, path: Path, fps: float):
        import imageio.v2 as imageio

        self.path = Path(path)
        self.count = 0
        self._w = imageio.get_writer(str(self.path), fps=fps, codec="libx264", quality=7, macro_block_size=16,
                                     ffmpeg_log_level="error", pixelformat="yuv420p",
                                     output_params=["-preset", PRESET])

    def write(self, frame: np.ndarray) -> None:
        self._w.append_data(frame)
        self.count += 1

    def close(self) -> None:
        self._w.close()


class VideoSession:
    """Frames of one run from recorded samples, through the vehicle's view; optionally written to an MP4.

    add(sample) renders one frame (and writes it when a path was given) and returns it. The trails are the
    positions of the frames so far (the last `trail` of them), so the loop and a replay draw the same history.
    """

    def __init__(self, info: RunInfo, *, width: int = 640, height: int = 480, camera: str | None = None,
                 path: Path | None = None, fps: float = 30.0, trail: int = 900, scene: Scene | None = None):
        check_fps(fps)
        self.info = info
        self.scene = scene or build_scene(info.vehicle, info=info)
        self.view = self.scene.view
        self.renderer = PoseRenderer(self.scene, width=width, height=height, camera=camera)
        self.camera = self.renderer.camera
        self.gl = gl_info()
        self.writer = VideoWriter(path, fps) if path is not None else None
        self.fps = fps
        self.max_trail = trail
        self._trail = np.zeros((trail, 3))
        self._ref = np.zeros((trail, 3))
        self._n = 0
        self._nref = 0
        self.origin = None
        self._strip_t = np.zeros(0)
        self._strip_v = np.zeros((0, 0))
        self._strip_labels: list[str] = []
        self.count = 0
        self.render_s = 0.0
        self.last_position = None     # render-frame position of the last frame (tests, projection)

    def to_render(self, pose) -> np.ndarray:
        """Pose (7,) in pose units -> render metres (scale, recentre on the first frame)."""
        out = np.array(pose, dtype=float)
        out[:3] = (out[:3] - self.origin) * self.view.scale
        return out

    def _push(self, buf: np.ndarray, n: int, p: np.ndarray) -> int:
        if n < self.max_trail:
            buf[n] = p
            return n + 1
        buf[:-1] = buf[1:]
        buf[-1] = p
        return n

    def caption(self, s: Sample, ref) -> str:
        text = f"{self.info.scenario}  t = {s.t:7.2f} s"
        if self.view.caption is not None:
            line = self.view.caption(s, self.info, ref)
            if line:
                text += "\n" + line
        return text

    def remember(self, s: Sample):
        """Push the sample's position (and reference point) onto the trails without drawing; returns (pose in
        render metres, reference in pose units or None, reference in render metres or None)."""
        view, info = self.view, self.info
        if self.origin is None:
            self.origin = np.array(s.pose[:3], dtype=float) if view.recentre else np.zeros(3)
        pose = self.to_render(s.pose)
        ref = view.reference(s, info) if view.reference is not None else None
        self._n = self._push(self._trail, self._n, pose[:3])
        self._remember_strip(s)
        ref_r = None
        if ref is not None:
            ref_r = (np.asarray(ref, dtype=float) - self.origin) * view.scale
            self._nref = self._push(self._ref, self._nref, ref_r)
        return pose, ref, ref_r

    def _remember_strip(self, s: Sample) -> None:
        """Append the view's strip values of the sample (the last strip_window s of them are kept)."""
        if self.view.strip is None:
            return
        vals = self.view.strip(s, self.info)
        if not self._strip_labels:
            self._strip_labels = list(vals)
            self._strip_v = np.zeros((0, len(vals)))
        keep = self._strip_t >= s.t - self.view.strip_window - 1e-9
        self._strip_t = np.append(self._strip_t[keep], s.t)
        self._strip_v = np.vstack([self._strip_v[keep], [[vals.get(k, np.nan) for k in self._strip_labels]]])

    def add(self, s: Sample) -> np.ndarray:
        """Render the sample's frame (trails: the positions of every sample added or remembered so far)."""
        t0 = time.perf_counter()
        view, info = self.view, self.info
        pose, ref, ref_r = self.remember(s)
        est = view.estimate(s, info) if view.estimate is not None else None
        cmd = view.command(s, info) if view.command is not None else None
        r = self.renderer
        r.set_state(pose, estimate=None if est is None else self.to_render(est),
                    command=None if cmd is None else self.to_render(cmd), surfaces=view.surface_angles(s, info))
        r.update_scene(trail=self._trail[:self._n], ref_trail=self._ref[:self._nref] if ref is not None else None,
                       marker=ref_r, marker_size=0.035 * view.length)
        img = r.render(self.caption(s, ref))
        if self._strip_labels:
            img = draw_strip(img, self._strip_t, self._strip_v, self._strip_labels, self.view.strip_window)
        self.last_position = pose[:3]
        if self.writer is not None:
            self.writer.write(img)
        self.count += 1
        self.render_s += time.perf_counter() - t0
        return img

    def summary(self) -> dict:
        out = {"fps": self.fps, "size": [self.renderer.width, self.renderer.height], "camera": self.camera,
               "frames": self.count, "render_s": round(self.render_s, 3),
               "s_per_frame": round(self.render_s / self.count, 4) if self.count else None}
        if is_software(self.gl):
            out["note"] = LLVMPIPE_NOTE
        return out

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
        self.renderer.close()


def sample_at(ts: dict, k: int) -> Sample:
    """Sample of tick k from a timeseries dict (runner.Recorder.arrays() or load_timeseries)."""
    sig = {name[4:]: ts[name][k] for name in ts if name.startswith("sig/")}
    return Sample(float(ts["t"][k]), ts["pose"][k], ts["r"][k], ts["u"][k], ts["x"][k], sig)
