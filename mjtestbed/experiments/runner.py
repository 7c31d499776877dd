"""The closed-loop runner (docs/architecture.md, A run's data flow).

Per control tick k (t = k dt): y = sensor(plant.output()); u = scheme.step(t, y, r(t)); record; plant.step(u, dt, d(t))
with u and d held over the tick (zero-order hold). Two ways a run stops early, both keeping what was recorded:

- diverged: the runner's own guard found a non-finite or out-of-envelope state, or a non-finite input;
- error: the scheme's or the plant's code (reset, step, output, ...) raised an exception. Every exception counts,
  numerical ones included (ZeroDivisionError, FloatingPointError, OverflowError, a math domain ValueError): what
  raises is the code, not the closed loop, so it is never counted as divergence. The reason names the exception,
  its message and the file:line where it was raised (innermost frame); RunResult.traceback holds the whole
  traceback. ConfigError (bad input, e.g. a plant refusing an input outside its limits), KeyboardInterrupt and an
  exception of the frame callback (the renderer's) are raised as they are.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from mjtestbed.errors import ConfigError, check_interrupt, in_one_line
from mjtestbed.experiments.lean import kernel_of
from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.sensors import sensor_model
from mjtestbed.experiments.vehicle import Case
from mjtestbed.experiments.scenario import Scenario, rng


def progress_bar(**kwargs):
    """A tqdm progress bar (same arguments) without tqdm's monitor thread: a thread beside the loop would keep the
    video's frame processes and the figure painters from forking (render.parallel, render.painters)."""
    from tqdm import tqdm

    tqdm.monitor_interval = 0
    return tqdm(**kwargs)


class Recorder:
    """Preallocated per-tick arrays; `arrays()` gives them trimmed to the recorded length.

    layout: {signal name: slice of the scheme's flat float buffer} when the scheme keeps its float signals in one
    buffer (compiled schemes): they are then recorded as columns of one (n, width) array `flat` (a compiled loop
    writes a row per tick) and `sig[name]` are views of it; signals outside the layout get arrays of their own."""

    def __init__(self, n: int, case: Case, signals: dict, layout: dict[str, slice] | None = None):
        spec = case.plant.spec
        self.n = n
        self.k = 0
        self.t = np.zeros(n)
        self.x = np.zeros((n, spec.nx))
        self.y = np.zeros((n, spec.ny))
        self.u = np.zeros((n, spec.nu))
        self.r = np.zeros((n, len(case.reference_names)))
        self.d = np.zeros((n, len(case.disturbance_names)))
        self.pose = np.zeros((n, 7))
        self.flat = None
        if layout:
            self.flat = np.zeros((n, max(sl.stop for sl in layout.values())))
        self.sig = {name: (self.flat[:, layout[name]] if layout and name in layout
                           else np.zeros((n,) + np.shape(v)))
                    for name, v in signals.items()}
        self._sig_items = list(self.sig.items())
        self.world = {name: v for name, (v, _) in case.world.items()}

    def record(self, k, t, x, y, u, r, d, signals, pose) -> None:
        self.t[k] = t
        self.pose[k, :3], self.pose[k, 3:] = pose
        self.x[k] = x
        self.y[k] = y
        self.u[k] = u
        self.r[k] = r
        if d is not None:
            self.d[k] = d
        for name, buf in self._sig_items:
            buf[k] = signals[name]
        self.k = k + 1

    def arrays(self) -> dict[str, np.ndarray]:
        """{'t', 'x', 'y', 'u', 'r', 'd', 'pose', 'sig/<name>'...} (the scheme's signals and the case's world
        signals), each trimmed to the recorded ticks."""
        k = self.k
        out = {"t": self.t[:k], "x": self.x[:k], "y": self.y[:k], "u": self.u[:k], "r": self.r[:k], "d": self.d[:k],
               "pose": self.pose[:k]}
        out.update({f"sig/{name}": buf[:k] for name, buf in self.sig.items()})
        out.update({f"sig/{name}": v[:k] for name, v in self.world.items()})
        return out


@dataclass
class RunResult:
    scenario: Scenario
    case: Case
    timeseries: dict[str, np.ndarray]
    status: str            # "ok" (finished), "diverged" or "error"
    reason: str            # "", "diverged at t=... s: <signal>=<value>" or "error at t=... s: <Type>: <message>
    # (<file>:<line>)"
    wall_time_s: float     # the simulation loop alone: frame_callback's time and set-up excluded (see timed_s)
    simulated_s: float
    callback_s: float = 0.0   # time spent in frame_callback (in-loop video rendering)
    timed_s: float | None = None  # simulated time wall_time_s covers (None: simulated_s). The Python loop starts
    # its clock at the second tick: in the first, a fresh process loads the compiled kernels the tick calls
    traceback: str = ""    # status "error": the exception's full traceback


def _error(e: Exception, t: float) -> tuple[str, str, str]:
    """("error", the one-line reason, the full traceback) of an exception raised at simulated time t (s)."""
    return "error", f"error at t={t:.4f} s: {in_one_line(e)}", "".join(traceback.format_exception(e))


def divergence(x, u, envelope, spec) -> str:
    """'' if x and u are finite and x lies inside the envelope, else the offending signal."""
    if not np.all(np.isfinite(u)):
        i = int(np.argmin(np.isfinite(u)))
        return f"input {spec.input_names[i]}={u[i]}"
    if np.all(np.isfinite(x)) and np.all(np.abs(x) <= envelope):
        return ""
    bad = ~np.isfinite(x) | (np.abs(x) > envelope)
    i = int(np.argmax(bad))
    return f"state {spec.state_names[i]}={x[i]:.6g} (envelope +/-{envelope[i]:.6g})"


def simulate(
    scenario: Scenario,
    *,
    case: Case | None = None,
    progress: bool = False,
    frame_callback: Callable[[float, object, np.ndarray, np.ndarray], None] | None = None,
    frame_dt: float | None = None,
) -> RunResult:
    """Run the scenario in closed loop and return the recorded timeseries.

    frame_callback(t, plant, r, u) is called at t = 0, frame_dt, 2 frame_dt, ... (video frames, independent of dt),
    after the scheme has produced the tick's input u and before the plant advances.
    When the case offers a compiled loop (Case.compiled) and no frame callback is given, the ticks run compiled
    (the lean path, same numbers as the Python loop); otherwise, and for every plain-Python scheme or plant, the
    Python loop below runs them, as it does every run with sensor models (Scenario.sensors).
    """
    case = case or build_case(scenario)
    plant, scheme = case.plant, case.scheme
    spec = plant.spec
    dt, n = scenario.dt, scenario.n_ticks
    envelope = np.asarray(spec.envelope, dtype=float)
    noise = None if case.noise_std is None else np.asarray(case.noise_std, dtype=float)
    sensor_rng = rng(scenario.seed, "sensor")
    noise_buf = np.zeros(spec.ny)
    sensors = sensor_model(scenario.sensors, scenario.vehicle, spec.output_names, dt, n, rng(scenario.seed, "sensors"))
    if sensors is not None and noise is not None:
        noise = np.where(sensors.modelled, 0.0, noise)        # a modelled channel gets its sensor's noise alone

    def measure() -> np.ndarray:
        y = plant.output()
        if noise is not None:
            sensor_rng.standard_normal(out=noise_buf)
            y = y + noise * noise_buf
        return y if sensors is None else sensors.measure(y)

    if case.compiled is not None and frame_callback is None and sensors is None and kernel_of(scheme) is not None:
        return _simulate_compiled(scenario, case, sensor_rng, progress)     # (a scheme without kernels: no offer)
    rec = None
    next_frame = 0.0
    bar = None
    if progress:
        bar = progress_bar(total=n, desc=scenario.name, unit="tick", mininterval=0.5, leave=False)
    status, reason, trace = "ok", "", ""
    callback_s = 0.0
    wall0 = time.perf_counter()
    untimed, callback0 = 0, 0.0          # ticks before the clock started; callback time by then
    t, rendering = 0.0, False
    try:
        plant.reset(case.x0)
        x = plant.state()
        y = measure()
        scheme.reset(0.0, y)
        for k in range(n):
            if k & 1023 == 1:       # after the first tick, which loads the kernels, and every 1024 ticks
                check_interrupt()
            if k == 1:              # the first tick, which loads the kernels it calls, is set-up: not timed
                wall0, callback0, untimed = time.perf_counter(), callback_s, 1
            t = k * dt
            r = case.reference(t)
            u = scheme.step(t, y, r)
            d = case.disturbance(t) if case.disturbance is not None else None
            if rec is None:
                rec = Recorder(n, case, scheme.signals(), getattr(scheme, "layout", None))
            rec.record(k, t, x, y, u, r, d, scheme.signals(), plant.pose())
            if frame_callback is not None and t >= next_frame - 1e-12:
                c0, rendering = time.perf_counter(), True
                frame_callback(t, plant, r, u)
                callback_s += time.perf_counter() - c0
                next_frame, rendering = next_frame + frame_dt, False
            if not (np.isfinite(u).all() and (k > 0 or (np.abs(x) <= envelope).all())):
                status, reason = "diverged", f"diverged at t={t:.4f} s: {divergence(x, u, envelope, spec)}"
                break
            plant.step(u, dt, d)
            x = plant.state()
            if not (np.abs(x) <= envelope).all():
                status = "diverged"
                reason = f"diverged at t={t + dt:.4f} s: {divergence(x, u, envelope, spec)}"
                break
            y = measure()
            if bar is not None and k % 1000 == 0:
                bar.n = k
                bar.refresh()
    except Exception as e:  # noqa: BLE001 - the scheme's or plant's exception is the run's outcome (docstring)
        if isinstance(e, ConfigError) or rendering:    # bad input; the frame callback's own failure
            raise
        status, reason, trace = _error(e, t)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0 - (callback_s - callback0)
    ts = rec.arrays() if rec is not None else {}
    simulated = rec.k * dt if rec is not None else 0.0
    return RunResult(scenario, case, ts, status, reason, wall, simulated, callback_s,
                     max(simulated - untimed * dt, 0.0), trace)


CHUNK = 1000     # ticks per compiled call on the lean path (the progress bar advances between calls)


def _simulate_compiled(scenario: Scenario, case: Case, sensor_rng, progress: bool) -> RunResult:
    """The lean path: the sensor's normals drawn up front (the same stream as the Python loop's per-tick draws),
    then the vehicle's compiled loop in chunks of CHUNK ticks. Falls back to the Python loop when the case's
    compiled factory declines (returns None)."""
    plant, scheme, spec = case.plant, case.scheme, case.plant.spec
    dt, n = scenario.dt, scenario.n_ticks
    noise = None
    try:
        plant.reset(case.x0)
        y = plant.output()
        if case.noise_std is not None:
            noise = sensor_rng.standard_normal((n + 1, spec.ny))
            y = y + np.asarray(case.noise_std, dtype=float) * noise[0]
        scheme.reset(0.0, y)
    except ConfigError:
        raise
    except Exception as e:  # noqa: BLE001 - as in simulate
        status, reason, trace = _error(e, 0.0)
        return RunResult(scenario, case, {}, status, reason, 0.0, 0.0, traceback=trace)
    rec = Recorder(n, case, scheme.signals(), getattr(scheme, "layout", None))
    loop = case.compiled(scenario, case, rec, y, noise)
    if loop is None:
        return simulate(scenario, case=replace(case, compiled=None), progress=progress)
    status, reason, kind, trace = "ok", "", "", ""
    bar = None
    if progress:
        bar = progress_bar(total=n, desc=scenario.name, unit="tick", mininterval=0.5, leave=False)
    loop.run(0, 0)              # no tick: loads the compiled loop before the clock starts
    wall0 = time.perf_counter()
    k = 0
    try:
        while k < n and not kind:
            check_interrupt()
            k, kind = loop.run(k, min(n, k + CHUNK))
            if bar is not None:
                bar.n = k
                bar.refresh()
    except ConfigError:
        raise
    except Exception as e:  # noqa: BLE001 - as in simulate
        tick, k = loop.progress()
        status, reason, trace = _error(e, tick * dt)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0
    rec.k = k
    if kind:
        j = k - 1                                      # the tick that failed (recorded)
        u, x = rec.u[j], (rec.x[j] if kind == "initial" else plant.state())
        if kind == "limit":
            plant.step(u, dt, rec.d[j])                # the plant's own error (ConfigError) for the input
        t_fail = j * dt if kind in ("input", "initial") else (j + 1) * dt
        status, reason = "diverged", f"diverged at t={t_fail:.4f} s: {divergence(x, u, np.asarray(spec.envelope, dtype=float), spec)}"
    return RunResult(scenario, case, rec.arrays(), status, reason, wall, rec.k * dt, 0.0, traceback=trace)
