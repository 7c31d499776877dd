"""Run a scenario into a run directory: simulate (optionally rendering), metrics, timeseries, plots, manifest."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.results import manifest, run_directory, write_json, write_timeseries
from mjtestbed.experiments.runner import RunResult, simulate
from mjtestbed.experiments.scenario import Scenario


def frame_text(scenario_name: str, t: float, position: np.ndarray, ref_position: np.ndarray | None) -> str:
    text = f"{scenario_name}  t = {t:6.2f} s"
    if ref_position is not None:
        text += f"\n|position error| = {np.linalg.norm(position - ref_position):.3f} m"
    return text


def run_to_directory(scenario: Scenario, out_dir: Path, *, video: bool = False, fps: float = 30.0,
                     size: tuple[int, int] = (640, 480), camera: str | None = None,
                     progress: bool = False) -> tuple[RunResult, dict, Path]:
    """Simulate and write config.json, metrics.json, timeseries.npz, manifest.json, plots (and video.mp4)."""
    from mjtestbed.render.plots import write_plots

    case = build_case(scenario)
    out_dir = Path(out_dir)
    with run_directory(out_dir) as tmp:
        extra_manifest = {}
        callback, closer = None, None
        if video:
            from mjtestbed.render.scenes import vehicle_scene
            from mjtestbed.render.video import PoseRenderer, VideoWriter, gl_info

            renderer = PoseRenderer(vehicle_scene(scenario.vehicle), width=size[0], height=size[1], camera=camera)
            writer = VideoWriter(tmp / "video.mp4", fps)
            extra_manifest["gl"] = gl_info()
            extra_manifest["video"] = {"fps": fps, "size": list(size), "camera": renderer.camera}

            def callback(t, plant, r):
                pos, quat = plant.pose()
                ref = case.reference_position(r) if case.reference_position else None
                writer.write(renderer.frame(np.concatenate([pos, quat]), ref, frame_text(scenario.name, t, pos, ref)))

            def closer():
                writer.close()
                renderer.close()
                extra_manifest["video"]["frames"] = writer.count

        try:
            result = simulate(scenario, case=case, progress=progress, frame_callback=callback, frame_dt=1.0 / fps)
        finally:
            if closer is not None:
                closer()
        metrics = compute_metrics(result)
        write_json(tmp / "config.json", scenario.to_dict())
        write_json(tmp / "metrics.json", metrics)
        write_timeseries(tmp / "timeseries.npz", result)
        plots = write_plots(result, tmp)
        extra_manifest["plots"] = [p.name for p in plots]
        write_json(tmp / "manifest.json", manifest(result, extra_manifest))
    return result, metrics, out_dir
