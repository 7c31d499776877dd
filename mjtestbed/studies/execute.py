"""Run a scenario into a run directory: simulate (optionally rendering), metrics, timeseries, plots, manifest, and
traceback.txt when the scheme or plant raised."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mjtestbed.experiments import registry
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import scenario_dict
from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.results import manifest, run_directory, write_json, write_text, write_timeseries
from mjtestbed.experiments.runner import RunResult, simulate
from mjtestbed.experiments.scenario import Scenario


def _video(scenario: Scenario, case, path: Path, fps: float, size: tuple[int, int], camera: str | None,
           extra_manifest: dict):
    """In-loop rendering: a frame every 1/fps s of simulated time, drawn from the values recorded at that tick
    (pose, r, u, x, signals) through render.video.VideoSession, as `mjtestbed render` does from timeseries.npz."""
    from mjtestbed.render.video import VideoSession
    from mjtestbed.experiments.view import RunInfo, Sample

    spec = case.plant.spec
    info = RunInfo(scenario.to_dict(), {"x": spec.state_names, "y": spec.output_names, "u": spec.input_names,
                                        "r": case.reference_names, "d": case.disturbance_names})
    session = VideoSession(info, width=size[0], height=size[1], camera=camera, path=path, fps=fps)
    extra_manifest["gl"] = session.gl

    def callback(t, plant, r, u):
        pos, quat = plant.pose()
        session.add(Sample(t, np.concatenate([pos, quat]), r, u, plant.state(), case.scheme.signals()))

    def closer():
        t0 = time.perf_counter()
        session.close()
        extra_manifest["video"] = session.summary()
        extra_manifest["video"]["wall_time_s"] = round(session.render_s + time.perf_counter() - t0, 3)  # s, frames
        # and encoding (the simulation loop's own time is metrics.json's wall_time_s)

    return callback, closer


def run_to_directory(scenario: Scenario, out_dir: Path, *, video: bool = False, fps: float = 30.0,
                     size: tuple[int, int] = (640, 480), camera: str | None = None,
                     progress: bool = False, case=None, compress: bool = False,
                     requirements: Sequence = ()) -> tuple[RunResult, dict, Path]:
    """Simulate and write config.json, metrics.json, timeseries.npz (deflated when compress), manifest.json, plots
    (and video.mp4); a run whose scheme or plant raised (status "error") is written the same way, with what was
    recorded up to the exception, and its traceback in traceback.txt. The run is judged at its end by its vehicle's requirements and `requirements` (more
    Requirement objects; metrics.json: requirements, verdict).

    `case`: a prebuilt case (e.g. with a user's scheme object in it); default build_case(scenario). An existing
    out_dir is replaced (callers check it first: results.check_output_dir)."""
    from mjtestbed.render.painters import Painters

    registry.requirements(scenario, requirements)       # a bad or doubled requirement fails before the run
    case = case or build_case(scenario)
    out_dir = Path(out_dir)
    with run_directory(out_dir) as tmp, Painters(scenario, case) as painters:   # forked now, to draw later
        extra_manifest = {}
        callback, closer = None, None
        if video:
            callback, closer = _video(scenario, case, tmp / "video.mp4", fps, size, camera, extra_manifest)

        try:
            result = simulate(scenario, case=case, progress=progress, frame_callback=callback,
                              frame_dt=1.0 / fps if video else None)
        except BaseException:
            if closer is not None:        # e.g. Ctrl-C also stopped the encoder: keep the original exception
                with contextlib.suppress(Exception):
                    closer()
            raise
        if closer is not None:
            closer()
        metrics = compute_metrics(result, requirements)
        write_json(tmp / "config.json", scenario_dict(scenario, case.scheme))
        write_json(tmp / "metrics.json", metrics)
        write_timeseries(tmp / "timeseries.npz", result, compress=compress)
        if result.traceback:
            write_text(tmp / "traceback.txt", result.traceback)
        plots = painters.draw(result, tmp)
        extra_manifest["plots"] = [p.name for p in plots]
        if case.analysis.skipped:
            extra_manifest["skipped"] = dict(case.analysis.skipped)   # plots included
        write_json(tmp / "manifest.json", manifest(result, extra_manifest))
    return result, metrics, out_dir
