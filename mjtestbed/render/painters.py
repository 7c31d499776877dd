"""A run's figures drawn by processes forked before its simulation.

matplotlib draws on one core, and importing it and drawing a run's figures take longer than many runs' simulation
loop. So `run_to_directory` forks the painters first, while the process holds the built case but has not loaded its
kernels. Each painter imports the figure code (render.plots) while the run simulates, at a lower priority so the
loop keeps its core. Once the run has written timeseries.npz, every painter reads it and lists the run's figures
(plots.plot_jobs, ordered largest cost first: the same list in every process). The painters then take the figures
one at a time from a ticket pipe, as make's job server hands out jobs: each ticket (one byte, read atomically) is the
position of the next figure in that list, so a painter that finishes early takes the next figure and cost estimates
need only be rough. The parent imports no matplotlib at all. Figures are independent, so the files are the same as those
drawn in one process.

No painters are forked when PROCESSES < 2, the machine has one core, os.fork is missing, or other threads run
(a notebook's kernel, a dask worker): the figures are then drawn in this process after the run (plots.write_plots),
as in a sweep's workers.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
from pathlib import Path

PROCESSES = 2       # painter processes per run (1: draw in the running process once it has simulated)
TICKETS = 256       # figures a run can hand out (one ticket byte each)
NICE = 5            # painters' niceness increment while the run simulates (the loop's timing keeps its core)


class Painters:
    """Context manager: `processes` painters forked on entry; draw(result, out_dir) has them draw the run's figures
    (the paths written, in plots.write_plots' order; an analysis part a painter skipped is merged into
    case.analysis.skipped). On exit the painters are reaped, and killed when the run ends by an exception."""

    def __init__(self, scenario, case, processes: int | None = None):
        self.scenario, self.case = scenario, case
        n = PROCESSES if processes is None else processes
        alone = threading.active_count() == 1           # forking beside other threads can inherit a held lock
        self.n = n if n >= 2 and alone and (os.cpu_count() or 1) >= 2 and hasattr(os, "fork") else 1
        self.children: list[tuple[int, int, int]] = []     # (pid, write fd, read fd)
        self._tickets = -1

    def __enter__(self) -> Painters:
        if self.n > 1:
            sys.stdout.flush()
            sys.stderr.flush()
            self._tickets, tickets_in = os.pipe()
            os.write(tickets_in, bytes(range(TICKETS)))
            os.close(tickets_in)                            # the painters read them to the end: no more
            for _ in range(self.n):
                self.children.append(self._fork())
            os.close(self._tickets)
        return self

    def __exit__(self, kind, value, tb) -> None:
        for pid, wfd, rfd in self.children:
            for fd in (wfd, rfd):
                try:
                    os.close(fd)
                except OSError:
                    pass
            if kind is not None:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
        self.children = []

    def _fork(self) -> tuple[int, int, int]:
        from_parent, to_child = os.pipe()          # (read end, write end)
        from_child, to_parent = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(to_child)
            os.close(from_child)
            for _, wfd, rfd in self.children:              # the earlier painters' pipes are theirs
                os.close(wfd)
                os.close(rfd)
            _paint(self.scenario, self.case, self._tickets, from_parent, to_parent)     # never returns
        os.close(from_parent)
        os.close(to_parent)
        return pid, to_child, from_child

    def draw(self, result, out_dir: Path) -> list[Path]:
        """The run's figures from out_dir/timeseries.npz (written by then), drawn by the painters."""
        self.start(out_dir)
        return self.collect(result, out_dir)

    def start(self, out_dir: Path) -> None:
        """Have the painters start on out_dir/timeseries.npz (written by then); collect() waits for them, so other
        work (the video) can run in between."""
        order = json.dumps({"dir": str(out_dir)}).encode() + b"\n"
        for _, wfd, _ in self.children:
            try:
                os.write(wfd, order)
            except BrokenPipeError:                     # it has ended already; its reply says why
                pass

    def collect(self, result, out_dir: Path) -> list[Path]:
        """The figures start(out_dir) ordered (drawn here, now, when no painter was forked)."""
        if not self.children:
            from mjtestbed.render.plots import write_plots

            return write_plots(_stored(self.scenario, self.case, Path(out_dir)), Path(out_dir))
        replies = [_read_all(rfd) for _, _, rfd in self.children]
        drawn: dict[int, list[str]] = {}
        for raw in replies:
            reply = json.loads(raw) if raw else {"error": ["RuntimeError", "a figure process ended without reply"]}
            if "error" in reply:
                kind, text = reply["error"]
                if kind == "FigureError":
                    from mjtestbed.render.plots import FigureError

                    raise FigureError(text)
                raise RuntimeError(text)
            drawn.update({int(i): paths for i, paths in reply["paths"].items()})
            skipped = result.case.analysis.skipped
            if skipped is not None:
                for part, names in reply["skipped"].items():
                    skipped[part] = sorted(set(skipped.get(part, [])) | set(names))
        return [Path(p) for i in sorted(drawn) for p in drawn[i]]


def _stored(scenario, case, out_dir: Path):
    """The run as out_dir/timeseries.npz stores it (what every figure draws, whichever process draws it)."""
    from types import SimpleNamespace

    from mjtestbed.experiments.results import load_timeseries

    return SimpleNamespace(timeseries=load_timeseries(out_dir / "timeseries.npz")[0], case=case, scenario=scenario)


def _read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 16):
        chunks.append(chunk)
    return b"".join(chunks)


def _paint(scenario, case, tickets: int, orders: int, replies: int) -> None:
    """A painter's life: import the figure code, wait for the run directory (EOF: the run ended without one), draw
    the figures whose tickets it takes, reply {"paths": {job: [paths]}, "skipped": {...}} or {"error": [kind, text]}
    and leave without running the parent's exit handlers."""
    code = 0
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)      # an interrupt is the parent's to handle: it kills us
        os.nice(NICE)
        from mjtestbed.render import plots

        line = b""
        while not line.endswith(b"\n"):
            chunk = os.read(orders, 1 << 12)
            if not chunk:
                os._exit(0)
            line += chunk
        out_dir = Path(json.loads(line)["dir"])
        result = _stored(scenario, case, out_dir)
        ts = result.timeseries
        jobs = plots.plot_jobs(result, out_dir) if ts["t"].size >= 2 else []
        if len(jobs) > TICKETS:
            raise RuntimeError(f"{len(jobs)} figures: more than the {TICKETS} a run hands out")
        order = sorted(range(len(jobs)), key=lambda i: -jobs[i][0])
        paths = {}
        while (ticket := os.read(tickets, 1)) and ticket[0] < len(order):
            i = order[ticket[0]]
            paths[i] = [str(p) for p in plots.draw_job(jobs[i])]
        reply = {"paths": paths, "skipped": dict(case.analysis.skipped or {})}
    except BaseException as e:                          # noqa: BLE001 - reported to the parent, which raises
        reply, code = {"error": [type(e).__name__, str(e)]}, 1
    try:
        with os.fdopen(replies, "wb") as w:
            w.write(json.dumps(reply).encode())
    finally:
        os._exit(code)
