"""Re-render a saved run from its timeseries.npz, for any plant, without simulating again.

`mjtestbed render RUN_DIR [--camera NAME] [--size WxH] [--fps N] [--out FILE] [--still T]`: frames are taken at the
ticks the loop would have taken (video.frame_ticks) and drawn from the recorded values of those ticks through the
same VideoSession, so for the same camera, size and frame rate the frames equal those of `mjtestbed run --video`.
Defaults: the run's own video settings when it has a video, else 30 fps, 640x480 and the vehicle's default camera.
The output (default RUN_DIR/video-<camera>-<W>x<H>.mp4) is written to a temporary name and renamed; beside it a JSON
file records the GL vendor/renderer, frame count and render time; an existing output is kept unless --force.
--still T writes the frame at time T as a PNG: the trails of the earlier frames are rebuilt from the recorded poses and
only that one frame is drawn.
"""

from __future__ import annotations

import math
from pathlib import Path

from mjtestbed.errors import ConfigError


def load_run(run_dir: Path):
    """(timeseries dict, RunInfo, manifest dict) of a run directory; ConfigError when it is not one."""
    from mjtestbed.experiments.results import load_timeseries, read_json
    from mjtestbed.experiments.view import RunInfo

    run_dir = Path(run_dir)
    for name in ("config.json", "timeseries.npz"):
        if not (run_dir / name).is_file():
            raise ConfigError(f"RUN_DIR: {run_dir} has no {name}; pass a directory written by `mjtestbed run`")
    config = read_json(run_dir / "config.json")
    if not isinstance(config.get("vehicle"), str):
        raise ConfigError(f"{run_dir / 'config.json'}: no 'vehicle' (not a scenario written by `mjtestbed run`)")
    ts, meta = load_timeseries(run_dir / "timeseries.npz")
    n = len(ts["t"])
    for key, width in (("pose", 7), ("r", None), ("u", None), ("x", None)):
        a = ts.get(key)
        if a is None or a.ndim != 2 or a.shape[0] != n or (width and a.shape[1] != width):
            raise ConfigError(f"{run_dir / 'timeseries.npz'}: array {key!r} missing or not {n} recorded ticks")
    if n == 0:
        raise ConfigError(f"{run_dir / 'timeseries.npz'}: no recorded ticks")
    names = {k: tuple(v.get("names") or ()) for k, v in meta.items() if isinstance(v, dict)}
    mf = run_dir / "manifest.json"
    manifest = read_json(mf) if mf.is_file() else {}
    return ts, RunInfo(config, names), manifest


def render_frames(ts: dict, info, *, width: int = 640, height: int = 480, camera: str | None = None,
                  fps: float = 30.0, path: Path | None = None, progress: bool = False, keep: str = "all",
                  workers: int | None = None):
    """Render a recorded timeseries; returns (frames, VideoSession summary).

    path: MP4 to write (frames are then not kept unless keep="last").
    keep: "all" (frames list), "last" (a one-element list with the final frame) or "none".
    workers: frame processes (render.parallel; default one per core where forking is safe); the frames are the
    same for any number."""
    from mjtestbed.render import parallel
    from mjtestbed.render.video import VideoSession, VideoWriter, check_fps, frame_ticks, sample_at

    if keep not in ("all", "last", "none"):
        raise ValueError(f"keep: 'all', 'last' or 'none', got {keep!r}")
    ticks = frame_ticks(ts["t"], 1.0 / check_fps(fps))
    n = parallel.default_workers(len(ticks)) if workers is None else max(1, min(int(workers), len(ticks)))

    def make_session(path=None):
        return VideoSession(info, width=width, height=height, camera=camera, path=path, fps=fps)

    frames = []
    bar = None
    if progress:
        from mjtestbed.experiments.runner import progress_bar

        bar = progress_bar(total=len(ticks), desc=f"render {info.scenario}", unit="frame", leave=False)
    writer = VideoWriter(path, fps) if path is not None and n > 1 else None

    def take(img):
        if writer is not None:
            writer.write(img)
        if keep == "all":
            frames.append(img)
        elif keep == "last":
            frames[:] = [img]
        if bar is not None:
            bar.update(1)

    try:
        if n > 1:
            drawn = parallel.draw_frames(make_session, lambda k: sample_at(ts, k), ticks, n,
                                         lambda j, img: take(img))
            summary = {"fps": fps, "size": [width, height], "camera": drawn["camera"], "frames": len(ticks),
                       "render_s": round(drawn["render_s"], 3), "processes": n,
                       "s_per_frame": round(drawn["render_s"] / len(ticks), 4) if ticks else None}
            gl = drawn["gl"]
        else:
            session = make_session(path)
            try:
                for k in ticks:
                    take(session.add(sample_at(ts, k)))
            finally:
                session.close()
            summary, gl = session.summary(), session.gl
    finally:
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.close()
    if gl is not None and gl.get("note"):
        summary["note"] = gl["note"]
    summary["gl"] = gl
    return frames, summary


def render_run(run_dir: Path, *, camera: str | None = None, size: tuple[int, int] | None = None,
               fps: float | None = None, out: Path | None = None, progress: bool = True,
               force: bool = False) -> tuple[Path, dict]:
    """Render RUN_DIR to an MP4; returns (path, summary with GL info, frames, timing). An existing output file is
    replaced only with force (ConfigError otherwise)."""
    from mjtestbed.experiments.results import atomic_path, check_output_dir, write_json
    from mjtestbed.render.video import check_size

    ts, info, manifest = load_run(run_dir)
    video = manifest.get("video") or {}
    fps = float(fps if fps is not None else video.get("fps", 30.0))
    width, height = size if size is not None else tuple(video.get("size", (640, 480)))
    check_size(width, height)
    if camera is None:
        camera = video.get("camera")
    out = Path(out) if out is not None else None
    from mjtestbed.render.scenes import build_scene

    cam_name = build_scene(info.vehicle, ghosts=False).camera_name(camera)
    if out is None:
        out = Path(run_dir) / f"video-{cam_name.replace('/', '-')}-{width}x{height}.mp4"
    if out.suffix.lower() != ".mp4":
        raise ConfigError(f"--out: expected a .mp4 file, got {out}")
    check_output_dir(out, force)
    check_output_dir(out.with_suffix(".json"), force)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        _, summary = render_frames(ts, info, width=width, height=height, camera=cam_name, fps=fps, path=tmp,
                                   progress=progress, keep="none")
    summary["run_dir"] = str(run_dir)
    summary["video"] = out.name
    write_json(out.with_suffix(".json"), summary)
    return out, summary


def render_still(run_dir: Path, t: float, out: Path, *, camera: str | None = None,
                 size: tuple[int, int] | None = None, fps: float | None = None, colors: int = 0,
                 force: bool = False) -> Path:
    """The frame at simulated time t (the last frame tick <= t, trails included) as a PNG, drawn directly: the
    earlier frames' positions only feed the trails. colors > 0 quantises to that many palette colours (small files
    for docs). ConfigError when t lies outside the run or out exists (unless force)."""
    from PIL import Image

    from mjtestbed.experiments.results import atomic_path, check_output_dir
    from mjtestbed.render.video import VideoSession, check_fps, check_size, frame_ticks, sample_at

    ts, info, manifest = load_run(run_dir)
    video = manifest.get("video") or {}
    fps = check_fps(float(fps if fps is not None else video.get("fps", 30.0)))
    width, height = size if size is not None else tuple(video.get("size", (640, 480)))
    check_size(width, height)
    t_rec = ts["t"]
    if not (math.isfinite(t) and t_rec[0] - 1e-9 <= t <= t_rec[-1] + 1e-9):
        raise ConfigError(f"--still: {t:g} s lies outside the run ({t_rec[0]:g} to {t_rec[-1]:g} s)")
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise ConfigError(f"--out: a still is written as .png, got {out}")
    check_output_dir(out, force)
    ticks = [k for k in frame_ticks(t_rec, 1.0 / fps) if t_rec[k] <= t + 1e-12]
    session = VideoSession(info, width=width, height=height, camera=camera, fps=fps)
    try:
        # the first frame fixes the origin; the trails keep the last max_trail positions, as in a full render
        for k in ([ticks[0]] + ticks[1:-1][-session.max_trail:]) if len(ticks) > 1 else []:
            session.remember(sample_at(ts, k))
        frame = session.add(sample_at(ts, ticks[-1]))
    finally:
        session.close()
    im = Image.fromarray(frame)
    if colors:
        im = im.quantize(colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        im.save(tmp, optimize=True)
    return out
