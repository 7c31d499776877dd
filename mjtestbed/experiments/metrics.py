"""metrics.json: one schema for every scenario (see README, Results)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mjtestbed.experiments import registry, standard
from mjtestbed.experiments.requirements import judge, verdict
from mjtestbed.experiments.results import signal_meta
from mjtestbed.experiments.runner import RunResult
from mjtestbed.experiments.table import metric_units


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def _window_stats(pairs: dict, mask: np.ndarray, *, squared: bool) -> tuple[dict, dict]:
    """Per signal: RMSE (or MSE when squared) and max |error| over the masked samples; None for an empty window."""
    main, peak = {}, {}
    for name, (a, b) in pairs.items():
        err = np.asarray(a)[mask] - np.asarray(b)[mask]
        if err.size == 0:
            main[name] = peak[name] = None
            continue
        ms = float(np.mean(err**2))
        main[name] = _finite(ms if squared else np.sqrt(ms))
        peak[name] = _finite(np.max(np.abs(err)))
    return main, peak


def event_stats(events: dict, t: np.ndarray) -> dict:
    """count, ratio (events per control tick) and min_interval_s per channel."""
    count, ratio, min_interval = {}, {}, {}
    n = max(len(t), 1)
    for name, flags in events.items():
        times = t[np.asarray(flags, dtype=bool)]
        count[name] = int(times.size)
        ratio[name] = times.size / n
        min_interval[name] = float(np.min(np.diff(times))) if times.size > 1 else None
    return {"count": count, "ratio": ratio, "min_interval_s": min_interval}


def input_stats(u: np.ndarray, names: tuple[str, ...]) -> dict:
    """Input effort over the run, per input (the scheme's commanded input, in the plant's input units): rms, peak."""
    if u.size == 0:
        return {"rms": {n: None for n in names}, "peak": {n: None for n in names}}
    return {"rms": {n: _finite(np.sqrt(np.mean(u[:, i] ** 2))) for i, n in enumerate(names)},
            "peak": {n: _finite(np.max(np.abs(u[:, i]))) for i, n in enumerate(names)}}


def compute_metrics(result: RunResult, requirements: Sequence = ()) -> dict:
    """The metrics dict: scenario, plant, scheme, status, verdict, durations, tracking, estimation (the vehicle's
    analysis, and estimation.standard: its standard signals against the truth, keyed by the truth's channel),
    events, paper, extra, requirements, warnings. wall_time_s and real_time_factor count the simulation loop only
    (video rendering and the loading of compiled kernels excluded: RunResult.timed_s). The run is judged here, once
    at its end, by its vehicle's requirements and `requirements` (more Requirement objects;
    registry.requirements)."""
    scn, ts, analysis = result.scenario, result.timeseries, result.case.analysis
    meta = signal_meta(result)
    judged = judge(registry.requirements(scn, requirements), ts, meta)
    timed = result.simulated_s if result.timed_s is None else result.timed_s
    t = ts.get("t", np.zeros(0))
    after = t >= scn.transient
    tracking = analysis.tracking(ts) if t.size else {}
    estimation = analysis.estimation(ts) if t.size else {}
    rmse, _ = _window_stats(tracking, np.ones(t.size, dtype=bool), squared=False)
    rmse_after, max_after = _window_stats(tracking, after, squared=False)
    mse_after, _ = _window_stats(estimation, after, squared=True)
    scored, scored_units, lacking = standard.pairs(ts, meta, registry.standard_signals(scn.vehicle)) if t.size \
        else ({}, {}, [])
    std_rmse, std_max = _window_stats(scored, after, squared=False)
    events = event_stats(analysis.events(ts), t) if t.size else {"count": {}, "ratio": {}, "min_interval_s": {}}
    extra = analysis.extra(ts, scn) if t.size else {}
    skipped = dict(analysis.skipped or {})     # filled as the analysis' parts are read (plugins.tolerant)
    if lacking:
        skipped["estimation"] = sorted(set(skipped.get("estimation", [])) | set(lacking))
    return {
        "scenario": scn.name,
        "plant": scn.plant,
        "scheme": scn.scheme,
        "status": result.status,
        "verdict": verdict(result.status, judged),
        "reason": result.reason,
        "duration_s": result.simulated_s,
        "dt_s": scn.dt,
        "wall_time_s": result.wall_time_s,
        "real_time_factor": timed / result.wall_time_s if result.wall_time_s > 0 and timed > 0 else None,
        "tracking": {"transient_s": scn.transient, "rmse": rmse, "rmse_after_transient": rmse_after,
                     "max_abs_after_transient": max_after},
        # the vehicle-specific analysis (paper coordinates), then the standard signals against the truth
        "estimation": {"mse_after_transient": mse_after,
                       "standard": {"rmse_after_transient": std_rmse, "max_abs_after_transient": std_max}},
        "inputs": input_stats(ts.get("u", np.zeros((0, 0))), result.case.plant.spec.input_names),
        "events": events,
        "paper": scn.paper,
        "extra": extra,
        # {part: [scheme signals it needed but the scheme did not provide]}: those entries are left out above
        "skipped": skipped,
        "requirements": judged,
        "units": {**metric_units(meta, tracking, estimation, result.case.analysis.units), "standard": scored_units},
        "warnings": warnings(scn, result.simulated_s),
    }


def warnings(scn, simulated_s: float) -> list[str]:
    """Why some metrics are empty: the run ended before the scenario's transient (s)."""
    if simulated_s <= scn.transient:
        return [f"the run ({simulated_s:g} s) ends before the transient ({scn.transient:g} s): the after-transient "
                "metrics are empty"]
    return []
