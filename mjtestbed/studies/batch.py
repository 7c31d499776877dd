"""The batch engine: many runs on a local process pool, in this process or on an existing Dask distributed cluster,
each written atomically as its own run directory; resumable, and losing nothing. Sweep, envelope, compare and
reproduce run through it.

A task (the `Task` protocol) is plain picklable data: it runs in a worker (`execute`, returning its outcome as plain
data) and only this process writes files (`write`: its run directory under the store, atomically, through
experiments.results.run_directory). So a cluster needs no shared file system and a killed batch leaves at worst a
hidden partial directory (removed on restart). `SampleTask`, one run of a registered scenario with --set overrides,
is the task most studies use: its directory's sample.json is its completion record, a run that diverges is an
ordinary outcome (status "diverged") and one that raises (in its scheme's or plant's code, or in building it) is
recorded with status "error" and its traceback; neither stops the batch. A worker writes a task's figures in this
process's figure format and dpi (render.plots.figure_output).

    run_tasks(tasks, out_dir, definition)   the resumable entry point: under an exclusive lock on out_dir, checks
                                            that out_dir's definition file describes the same work, runs the tasks
                                            whose sample.json is not yet in out_dir/samples (store=...), and on
                                            Ctrl-C keeps what finished (errors.Interrupted says how much)
    recorded(store, tasks)                  each task's (sample.json, metrics.json), in the tasks' order
    execute_tasks(tasks, store)             run and write the tasks, nothing more (no lock, record or resumption);
                                            pool=local_pool(workers) keeps one process pool over many calls
    finished_samples(store)                 {index: sample.json} of the sample-NNNNN directories in a store
    connect(address), default_workers()     a Dask client; the local cores

Ask/tell studies submit one batch after another into the same directory: `run_tasks(batch, out, definition)` with
names that continue from the previous batch, then `recorded(out / "samples", batch)`; rerunning the study skips every
batch already recorded and hands back the same results, read from disk.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import os
import re
import shlex
import shutil
import signal
import socket
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from mjtestbed.errors import ConfigError, Interrupted
from mjtestbed.experiments.scenario import Scenario

RECORD = "sample.json"        # a task's completion record, in its run directory
REFRESH_S = 60.0              # run_tasks' refresh() is called at most this often while tasks finish
LOCK = ".sweep.lock"          # in out_dir, while run_tasks writes it
SAMPLE_DIR = re.compile(r"^sample-(\d{5,})$")
DEFAULT_OUTPUT = ("png", None)  # (figure_format, dpi) of figures when nothing else is set (render.plots)


class Task(Protocol):
    """What the engine runs: picklable data (it travels to a worker process or a Dask worker)."""

    @property
    def path(self) -> str:
        """Its run directory, relative to the store ('sample-00003', 'fahv/000-fahv-nominal-analytic')."""

    def build_scenario(self) -> Scenario:
        """The scenario it runs (built here to compile a cold kernel cache once before the workers start)."""

    def execute(self) -> dict:
        """Run it (in a worker): the outcome as plain picklable data, with 'status' and 'simulated_s' (s)."""

    def failed(self, exc: BaseException) -> dict:
        """The outcome of a task whose execution raised (in the worker or on the way back), or raise to stop."""

    def write(self, store: Path, outcome: dict) -> None:
        """Write its run directory store/path from the outcome, atomically (in this process)."""


# --------------------------------------------------------------------------------------------------------- samples

@dataclass(frozen=True)
class SampleTask:
    """One run of a registered scenario with --set overrides, as plain picklable data: how to build its scenario
    and what to keep. Its run directory holds config.json, metrics.json, manifest.json, timeseries.npz with
    timeseries, extra_files, and sample.json (index, seed, status, error, values, the reproducing command)."""

    index: int
    name: str
    seed: int
    scenario: str
    plant: str
    scheme: str
    duration: float
    overrides: tuple[str, ...]     # base --set overrides, then the sampled ones
    values: dict                   # varied key -> sampled value
    timeseries: bool
    command: str
    plots: bool = False            # draw the run's figures into the sample's directory (--plots)

    @property
    def path(self) -> str:
        return self.name

    def same_work(self, record: dict) -> bool:
        """Whether a sample.json found at its path records this task (run_tasks refuses or reruns one that does
        not): the same seed."""
        return record.get("seed") == self.seed

    def extra_files(self, result) -> dict:
        """{file name: bytes} to add to the sample's directory, from its RunResult: the run's figures with --plots
        (a subclass may keep others, e.g. reproduce.RowTask)."""
        if not self.plots:
            return {}
        import tempfile

        from mjtestbed.render import plots

        with tempfile.TemporaryDirectory() as tmp:
            paths = plots.write_plots(result, Path(tmp))     # in this worker: the sweep's workers share the cores
            return {p.name: p.read_bytes() for p in paths}

    def build_scenario(self) -> Scenario:
        """The sample's scenario, built exactly as `mjtestbed run` builds it from the command in self.command."""
        from mjtestbed.experiments.registry import scenario_from_options

        return scenario_from_options(self.scenario, plant=self.plant, scheme=self.scheme, duration=self.duration,
                                     seed=self.seed, overrides=self.overrides)

    def execute(self) -> dict:
        """Run the sample; never raises for a failure of the sample itself. Returns plain data:
        {index, status ('ok' | 'diverged' | 'error'), reason, error, traceback, config, metrics, manifest,
        timeseries (npz bytes or None), files (extra_files), wall_time_s, cpu_time_s, simulated_s, worker}."""
        from mjtestbed.experiments.metrics import compute_metrics
        from mjtestbed.experiments.registry import scenario_dict
        from mjtestbed.experiments.registry import build_case
        from mjtestbed.experiments.results import manifest, save_timeseries
        from mjtestbed.experiments.runner import simulate

        out = {"index": self.index, "status": "error", "reason": "", "error": "", "traceback": "", "config": None,
               "metrics": None, "manifest": None, "timeseries": None, "files": {}, "wall_time_s": 0.0,
               "simulated_s": 0.0, "worker": f"{socket.gethostname()}:{os.getpid()}"}
        wall0, cpu0 = time.perf_counter(), time.process_time()
        try:
            scn = self.build_scenario()
            out["config"] = scenario_dict(scn)
            case = build_case(scn)
            result = simulate(scn, case=case)
            metrics = compute_metrics(result)
            out["metrics"] = metrics
            out["status"], out["reason"] = result.status, result.reason
            out["simulated_s"] = result.simulated_s
            out["manifest"] = manifest(result, {"command": self.command, "sweep_sample": self.index})
            if self.timeseries:
                buf = io.BytesIO()
                save_timeseries(buf, result)
                out["timeseries"] = buf.getvalue()
            out["files"] = self.extra_files(result)
            if result.traceback:      # the scheme or plant raised during the run (runner: status "error")
                out["error"], out["traceback"] = result.reason, result.traceback
                out["files"]["traceback.txt"] = result.traceback.encode()
        except Exception as e:  # noqa: BLE001 - a failing sample is a result, recorded with its traceback
            out["status"] = "error"
            out["error"] = f"{type(e).__name__}: {e}"
            out["traceback"] = traceback.format_exc()
        out["wall_time_s"] = time.perf_counter() - wall0
        out["cpu_time_s"] = time.process_time() - cpu0
        return out

    def failed(self, exc: BaseException) -> dict:
        """An 'error' outcome (e.g. a worker killed by the OS), recorded like a sample that raised."""
        return {"index": self.index, "status": "error", "reason": "", "error": f"{type(exc).__name__}: {exc}",
                "traceback": "".join(traceback.format_exception(exc)), "config": None, "metrics": None,
                "manifest": None, "timeseries": None, "wall_time_s": 0.0, "simulated_s": 0.0, "worker": "?"}

    def write(self, store: Path, outcome: dict) -> None:
        """Write the sample's run directory atomically; sample.json is its completion record."""
        from mjtestbed.experiments.results import run_directory, write_json

        with run_directory(Path(store) / self.path) as tmp:
            if outcome["config"] is not None:
                write_json(tmp / "config.json", outcome["config"])
            if outcome["metrics"] is not None:
                write_json(tmp / "metrics.json", outcome["metrics"])
            if outcome["manifest"] is not None:
                write_json(tmp / "manifest.json", outcome["manifest"])
            if outcome["timeseries"] is not None:
                (tmp / "timeseries.npz").write_bytes(outcome["timeseries"])
            for name, data in outcome.get("files", {}).items():
                (tmp / name).write_bytes(data)
            record = {
                "index": self.index,
                "name": self.name,
                "seed": self.seed,
                "status": outcome["status"],
                "reason": outcome["reason"],
                "error": outcome["error"],
                "traceback": outcome["traceback"],
                "values": {k: list(v) if isinstance(v, tuple) else v for k, v in self.values.items()},
                "overrides": list(self.overrides),
                "command": self.command,
                "wall_time_s": outcome["wall_time_s"],
                "cpu_time_s": outcome.get("cpu_time_s"),
                "simulated_s": outcome["simulated_s"],
                "worker": outcome["worker"],
                "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            }
            write_json(tmp / RECORD, record)


def sample_name(index: int) -> str:
    return f"sample-{index:05d}"


def run_command(task_scenario: str, plant: str, scheme: str, duration: float, seed: int,
                overrides: tuple[str, ...], out: str) -> str:
    """The `mjtestbed run` command line that reproduces a sample exactly."""
    argv = ["mjtestbed", "run", task_scenario, "--plant", plant, "--scheme", scheme, "--duration", repr(duration),
            "--seed", str(seed)]
    for o in overrides:
        argv += ["--set", o]
    return shlex.join(argv + ["--out", out])


# ----------------------------------------------------------------------------------------------------------- store

def _record(run_dir: Path) -> dict | None:
    """A run directory's sample.json, or None while it has none (or an unreadable one: not done)."""
    try:
        return json.loads((run_dir / RECORD).read_text())
    except (OSError, json.JSONDecodeError):
        return None       # cannot be half-written (atomic renames); treat as not done


def finished_samples(store: Path) -> dict[int, dict]:
    """{index: sample.json} of every complete sample-NNNNN directory in store."""
    out = {}
    if not store.is_dir():
        return out
    for p in store.iterdir():
        m = SAMPLE_DIR.match(p.name)
        if m and (rec := _record(p)) is not None:
            out[int(m.group(1))] = rec
    return out


def recorded(store: Path, tasks: Iterable) -> list[tuple[dict | None, dict | None]]:
    """(sample.json, metrics.json) of each task's run directory in store, in the tasks' order; None for a task not
    recorded yet, and for the metrics of a run that raised."""
    out = []
    for t in tasks:
        run_dir = Path(store) / t.path
        rec = _record(run_dir)
        metrics = None
        if rec is not None and (run_dir / "metrics.json").is_file():
            metrics = json.loads((run_dir / "metrics.json").read_text())
        out.append((rec, metrics))
    return out


def _recorded_count(store: Path) -> int:
    """How many run directories in store hold their record (hidden partial ones aside)."""
    if not store.is_dir():
        return 0
    return sum(1 for p in store.rglob(RECORD)
               if not any(part.startswith(".") for part in p.relative_to(store).parts))


def _remove_partials(store: Path) -> int:
    """Remove the hidden partial (and replaced) run directories an interrupted batch left in store."""
    n = 0
    if store.is_dir():
        for p in store.iterdir():
            if p.name.startswith(".") and (".partial-" in p.name or ".old-" in p.name):
                shutil.rmtree(p, ignore_errors=True)
                n += 1
    return n


@contextlib.contextmanager
def _lock(out_dir: Path):
    """An exclusive lock on out_dir (released by the OS if this process dies)."""
    import fcntl

    f = open(out_dir / LOCK, "w")
    try:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise ConfigError(f"--out {out_dir}: another sweep is writing this directory") from None
        yield
    finally:
        f.close()


def _check_definition(out_dir: Path, definition: dict, name: str, identity: tuple[str, ...]) -> None:
    """Create out_dir/name, or check that the existing one describes the same work (its identity fields)."""
    from mjtestbed.experiments.results import write_json

    path = out_dir / name
    if path.exists():
        old = json.loads(path.read_text())
        diffs = [k for k in identity if old.get(k) != json.loads(json.dumps(definition.get(k), default=list))]
        if diffs:
            raise ConfigError(
                f"--out {out_dir}: holds a different {Path(name).stem} ({', '.join(f'{k}: {old.get(k)!r}' for k in diffs)}); "
                "rerun with the same options to resume it, or choose another --out")
    write_json(path, definition)


# ------------------------------------------------------------------------------------------------------- executors

def _execute(task, output: tuple = DEFAULT_OUTPUT) -> dict:
    """What a worker runs: the task, its figures written as output (figure_output) says."""
    if tuple(output) == DEFAULT_OUTPUT:
        return task.execute()
    from mjtestbed.render.plots import figure_output

    with figure_output(*output):
        return task.execute()


def _output() -> tuple:
    """The parent's (figure_format, dpi) for its workers: render.plots.current_output where that is loaded (only it
    sets another), else DEFAULT_OUTPUT."""
    plots = sys.modules.get("mjtestbed.render.plots")
    return plots.current_output() if plots is not None else DEFAULT_OUTPUT


def _warm_kernels(task) -> None:
    """Run two ticks of the first task here, so that a cold kernel cache is compiled once (and written to disk,
    mjtestbed.kernels) before the workers start, instead of once per worker. Failures are the task's to report."""
    from mjtestbed.experiments.runner import simulate

    try:
        scn = task.build_scenario()
        simulate(dataclasses.replace(scn, duration=2 * scn.dt))
    except Exception:  # noqa: BLE001 - the task itself will fail and say why
        pass


def _here(tasks: list) -> Iterator[tuple]:
    """Yield (task, outcome), running the tasks one after the other in this process."""
    for t in tasks:
        try:
            outcome = t.execute()
        except Exception as e:  # noqa: BLE001 - the task says whether that is an outcome or the end
            outcome = t.failed(e)
        yield t, outcome


@contextlib.contextmanager
def local_pool(workers: int, first=None):
    """A local process pool of `workers` processes (forkserver: workers fork from a clean server that has already
    imported mjtestbed) for one or more execute_tasks(pool=...) calls, e.g. the ask/tell batches of a search;
    `first`, a task, compiles a cold kernel cache once before the workers start. Interrupted: the workers are
    terminated (their tasks are rerun on resume)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    if first is not None:
        _warm_kernels(first)
    ctx = mp.get_context("forkserver") if "forkserver" in mp.get_all_start_methods() else mp.get_context("spawn")
    if ctx.get_start_method() == "forkserver":
        ctx.set_forkserver_preload(["mjtestbed.studies.batch", "mjtestbed.experiments.runner",
                                    "mjtestbed.experiments.metrics"])
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_ignore_sigint)
    try:
        yield pool
    except BaseException:               # interrupted: drop the tasks in flight (they are rerun on resume)
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _pool_results(tasks: list, pool) -> Iterator[tuple]:
    """Yield (task, outcome) as tasks finish on a concurrent.futures pool."""
    from concurrent.futures import as_completed

    output = _output()
    futures = {pool.submit(_execute, t, output): t for t in tasks}
    for fut in as_completed(futures):
        task = futures[fut]
        try:
            outcome = fut.result()
        except Exception as e:  # noqa: BLE001 - e.g. a worker killed by the OS: BrokenProcessPool
            outcome = task.failed(e)
        yield task, outcome


def _local_results(tasks: list, workers: int) -> Iterator[tuple]:
    """Yield (task, outcome) as tasks finish on a local process pool of their own (local_pool)."""
    with local_pool(workers, tasks[0]) as pool:
        yield from _pool_results(tasks, pool)


def _ignore_sigint() -> None:
    """Worker initializer: Ctrl-C reaches the whole process group; only the parent handles it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def connect(address: str, timeout_s: float = 5.0):
    """A dask.distributed Client of the scheduler at address; ConfigError when it does not answer within timeout_s."""
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError("--scheduler needs dask.distributed: pip install 'mjtestbed[dask]'") from None
    if not (math.isfinite(timeout_s) and timeout_s > 0):
        raise ConfigError(f"--connect-timeout: must be a positive number of seconds, got {timeout_s}")
    try:
        return Client(address, timeout=timeout_s, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise ConfigError(f"--scheduler {address}: cannot connect within {timeout_s:g} s "
                          f"({type(e).__name__}: {e})") from None


def _dask_results(tasks: list, client) -> Iterator[tuple]:
    """Yield (task, outcome) as tasks finish on an existing dask.distributed cluster (run_tasks closes the
    client)."""
    from distributed import as_completed

    futures, output = {}, _output()
    try:
        with client.as_current():
            for t in tasks:
                fut = client.submit(_execute, t, output, pure=False, key=f"mjtestbed-{t.path}-{os.getpid()}")
                futures[fut.key] = (fut, t)
            for fut in as_completed([f for f, _ in futures.values()]):
                task = futures[fut.key][1]
                try:
                    outcome = fut.result()
                except Exception as e:  # noqa: BLE001 - KilledWorker, lost worker, unpicklable result ...
                    outcome = task.failed(e)
                fut.release()
                yield task, outcome
    except BaseException:
        client.cancel([f for f, _ in futures.values()])
        raise


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


# ------------------------------------------------------------------------------------------------------------- run

@dataclass
class TasksReport:
    ran: int
    skipped: int
    wall_time_s: float
    simulated_s: float


def _in_this_process(n_tasks: int, workers: int, in_process: bool | None) -> bool:
    """Whether execute_tasks runs n_tasks local tasks in this process."""
    return bool(in_process) or (in_process is None and min(workers, max(n_tasks, 1)) == 1)


def _pending(task, rec: dict | None, out_dir: Path, retry_failed: bool, rerun_changed: bool, rerun_all: bool) -> bool:
    """Whether run_tasks runs the task, given the record found at its path (ConfigError for other work)."""
    if rec is None or rerun_all:
        return True
    if not task.same_work(rec):
        if rerun_changed:
            return True
        raise ConfigError(f"--out {out_dir}: {rec.get('name', task.path)} has seed {rec.get('seed')}, this run gives "
                          f"{task.seed}: not the same work")
    return retry_failed and rec.get("status") == "error"


def execute_tasks(tasks: list[Task], store: Path, *, workers: int = 1, client=None, in_process: bool | None = False,
                  progress: bool = True, desc: str = "", unit: str = "run",
                  refresh: Callable[[], None] | None = None, pool=None) -> TasksReport:
    """Run every task and write each one's run directory under store as it finishes (nothing is skipped, locked
    or recorded beyond what task.write writes).

    Where: on the Dask client when given, else on `pool` when given (local_pool: kept for later calls), else in
    this process when in_process (None: when a single worker would run them), else on min(workers, len(tasks))
    local worker processes. progress: a bar with the outcomes'
    status counts. refresh(), if given, is called at most every REFRESH_S while tasks finish."""
    store = Path(store)
    wall0 = time.perf_counter()
    simulated = 0.0
    if not tasks:
        return TasksReport(0, 0, 0.0, 0.0)
    if client is not None:
        outcomes = _dask_results(tasks, client)
    elif pool is not None:
        outcomes = _pool_results(tasks, pool)
    elif _in_this_process(len(tasks), workers, in_process):
        outcomes = _here(tasks)
    else:
        outcomes = _local_results(tasks, min(workers, len(tasks)))
    bar = None
    if progress:
        from mjtestbed.experiments.runner import progress_bar

        bar = progress_bar(total=len(tasks), unit=unit, desc=desc, file=sys.stderr, dynamic_ncols=True,
                           mininterval=0.5)
    counts = {"ok": 0, "diverged": 0, "error": 0}
    last_refresh = time.monotonic()
    try:
        for task, outcome in outcomes:
            task.write(store, outcome)
            if refresh is not None and time.monotonic() - last_refresh > REFRESH_S:
                refresh()                     # watchable while a long batch runs
                last_refresh = time.monotonic()
            simulated += outcome["simulated_s"]
            counts[outcome["status"]] = counts.get(outcome["status"], 0) + 1
            if bar is not None:
                bar.set_postfix(counts, refresh=False)
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        outcomes.close()
    return TasksReport(len(tasks), 0, time.perf_counter() - wall0, simulated)


def run_tasks(tasks: list[Task], out_dir: Path, definition: dict | None = None, *, store: str = "samples",
              definition_file: str = "batch.json", identity: tuple[str, ...] = (), workers: int | None = None,
              scheduler: str | None = None, connect_timeout_s: float = 5.0, in_process: bool | None = False,
              retry_failed: bool = False, rerun_changed: bool = False, rerun_all: bool = False,
              progress: bool = True, desc: str = "", unit: str = "run", noun: str = "samples", what: str = "batch",
              log=print, refresh: Callable[[], None] | None = None) -> TasksReport:
    """Run the tasks not yet recorded in out_dir/store (execute_tasks), under an exclusive lock on out_dir, after
    writing out_dir/definition_file (when a definition is given) or checking that the one there describes the same
    work (its identity fields).

    tasks: SampleTask-like (besides the Task protocol, a seed, same_work(record), and a write that leaves
    sample.json). A task counts as recorded when its run directory holds sample.json; it is run again when that
    records an error and retry_failed, when it records other work (not task.same_work) and rerun_changed (otherwise:
    ConfigError, before anything runs), and always with rerun_all. The tasks are submitted in the order given.
    The scheduler is reached before out_dir is touched, so a failed connection leaves it as it was. On SIGINT the
    finished tasks stay recorded and errors.Interrupted says how many ("{what} interrupted; N {noun} kept, rerun to
    resume")."""
    out_dir = Path(out_dir)
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"--workers: must be a positive integer, got {workers!r}")
    workers = workers or default_workers()
    client = connect(scheduler, connect_timeout_s) if scheduler else None
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        with _lock(out_dir):
            if definition is not None:
                _check_definition(out_dir, definition, definition_file, identity)
            store_dir = out_dir / store
            store_dir.mkdir(exist_ok=True)
            removed = sum(_remove_partials(d) for d in dict.fromkeys((store_dir / t.path).parent for t in tasks))
            todo = [t for t in tasks
                    if _pending(t, _record(store_dir / t.path), out_dir, retry_failed, rerun_changed, rerun_all)]
            skipped = len(tasks) - len(todo)
            where = (f"Dask scheduler {scheduler}" if client is not None
                     else "this process" if _in_this_process(len(todo), workers, in_process)
                     else f"{min(workers, max(len(todo), 1))} local worker(s)")
            log(f"{desc}: {len(tasks)} {noun}, {skipped} already recorded (skipped), {len(todo)} to run on {where}"
                + (f"; removed {removed} partial" if removed else ""))
            rep = execute_tasks(todo, store_dir, workers=workers, client=client, in_process=in_process,
                                progress=progress, desc=desc, unit=unit, refresh=refresh)
        return TasksReport(rep.ran, skipped, rep.wall_time_s, rep.simulated_s)
    except KeyboardInterrupt:
        raise Interrupted(f"{what} interrupted; {_recorded_count(out_dir / store)} {noun} kept, rerun to resume") \
            from None
    finally:
        if client is not None:
            client.close()
