"""Run a scenario into a run directory: simulate (optionally rendering), metrics, timeseries, plots, manifest, and
traceback.txt when the scheme or plant raised."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mjtestbed.errors import check_interrupt
from mjtestbed.experiments import registry
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import build_case, scenario_dict
from mjtestbed.experiments.results import manifest, run_directory, write_json, write_text, write_timeseries
from mjtestbed.experiments.runner import RunResult, simulate
from mjtestbed.experiments.scenario import Scenario


def _render_video(scenario: Scenario, case, stored: Path, path: Path, fps: float, size: tuple[int, int],
                  camera: str | None, progress: bool) -> dict:
    """The run's video from its recorded ticks as `stored` (its timeseries.npz) keeps them (a frame every 1/fps s
    of simulated time, drawn from the values recorded at that tick), in frame processes (render.parallel): the same
    frames as `mjtestbed render` draws. Returns the manifest's video summary with the wall time of drawing and
    encoding."""
    from mjtestbed.experiments.results import load_timeseries
    from mjtestbed.experiments.view import RunInfo
    from mjtestbed.render.replay import render_frames

    spec = case.plant.spec
    info = RunInfo(scenario.to_dict(), {"x": spec.state_names, "y": spec.output_names, "u": spec.input_names,
                                        "r": case.reference_names, "d": case.disturbance_names})
    t0 = time.perf_counter()
    _, summary = render_frames(load_timeseries(stored)[0], info, width=size[0], height=size[1], camera=camera,
                               fps=fps, path=path, progress=progress, keep="none")
    summary["wall_time_s"] = round(time.perf_counter() - t0, 3)     # drawing and encoding
    return summary


def run_to_directory(scenario: Scenario, out_dir: Path, *, video: bool = False, fps: float = 30.0,
                     size: tuple[int, int] = (640, 480), camera: str | None = None,
                     progress: bool = False, case=None, timeseries: str = "compact",
                     requirements: Sequence = ()) -> tuple[RunResult, dict, Path]:
    """Simulate and write config.json, metrics.json, timeseries.npz (results.save_timeseries: `timeseries`
    "compact" or "exact"), manifest.json, plots (and video.mp4); a run whose scheme or plant raised (status "error")
    is written the same way, with what was recorded up to the exception, and its traceback in traceback.txt. The run
    is judged at its end by its vehicle's requirements and `requirements` (more Requirement objects; metrics.json:
    requirements, verdict).

    `case`: a prebuilt case (e.g. with a user's scheme object in it); default build_case(scenario). An existing
    out_dir is replaced (callers check it first: results.check_output_dir)."""
    from mjtestbed.render.painters import Painters

    registry.requirements(scenario, requirements)       # a bad or doubled requirement fails before the run
    case = case or build_case(scenario)
    out_dir = Path(out_dir)
    with run_directory(out_dir) as tmp, Painters(scenario, case) as painters:   # forked now, to draw later
        extra_manifest = {}
        result = simulate(scenario, case=case, progress=progress)
        check_interrupt()
        metrics = compute_metrics(result, requirements)
        write_json(tmp / "config.json", scenario_dict(scenario, case.scheme))
        write_json(tmp / "metrics.json", metrics)
        write_timeseries(tmp / "timeseries.npz", result, storage=timeseries)
        if result.traceback:
            write_text(tmp / "traceback.txt", result.traceback)
        painters.start(tmp)                             # the figures are drawn while the video renders
        if video:
            summary = _render_video(scenario, case, tmp / "timeseries.npz", tmp / "video.mp4", fps, size, camera,
                                    progress)
            extra_manifest["gl"] = summary.pop("gl")
            extra_manifest["video"] = summary
        plots = painters.collect(result, tmp)
        extra_manifest["plots"] = [p.name for p in plots]
        if case.analysis.skipped:
            extra_manifest["skipped"] = dict(case.analysis.skipped)   # plots included
        write_json(tmp / "manifest.json", manifest(result, extra_manifest))
    return result, metrics, out_dir
