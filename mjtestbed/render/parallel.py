"""Video frames drawn by several processes, one EGL context each, encoded in order as they arrive.

A software rasteriser (Mesa llvmpipe) draws a 640x480 frame in 0.05-0.3 s on one core, so a 40 s run's 1200 frames
take minutes on one core while the others wait. Frames depend on the history only through the trails and the strip
chart, which `VideoSession.remember` rebuilds without drawing. So worker i of n walks every frame tick, remembers
each one, and draws the ticks j with j % n == i; the parent takes frame j from worker j % n and hands it to the
encoder at once (bounded queues: a few frames in flight per worker). Each worker gives Mesa's llvmpipe one raster
thread (LP_NUM_THREADS=1 unless set): the processes, not llvmpipe's threads, share the cores, and the serial part
of a frame (scene update, read-back, caption) is shared too. Each frame is drawn from the same samples and
history as in one process, hence the same pixels (a test compares them).

Workers are forked: they inherit the recorded timeseries and the vehicle records (plug-ins registered at run time
included) without pickling. Nothing is forked when there is one core, one frame or worker, os.fork is missing, other
threads run (forking beside them can inherit a held lock), or this process already holds a GL context (a context
must not cross a fork); the frames are then drawn here, one after the other.
"""

from __future__ import annotations

import os
import queue
import threading
import time
import traceback

IN_FLIGHT = 4           # frames a worker may have drawn ahead of the encoder
WAIT_S = 600.0          # the longest wait for one frame before a worker is taken for dead


def default_workers(n_frames: int) -> int:
    """Processes for n_frames: one per core (at most 8), one when forking is unsafe or pointless."""
    from mjtestbed.render import video

    if (n_frames < 2 or not hasattr(os, "fork") or threading.active_count() > 1 or video.contexts_made()):
        return 1
    return max(1, min(os.cpu_count() or 1, 8, n_frames))


def _worker(i: int, n: int, make_session, samples, ticks, out) -> None:
    """Worker i of n: draw frames i, i + n, ... (remembering every other tick) and put (j, frame) on out; a failure
    is put as (None, text). Leaves without running the parent's exit handlers."""
    code = 0
    try:
        os.environ.setdefault("LP_NUM_THREADS", "1")      # llvmpipe: one raster thread a process, the cores are ours
        session = make_session()
        out.put(("gl", (session.gl, session.camera)))
        for j, k in enumerate(ticks):
            s = samples(k)
            if j % n == i:
                out.put((j, session.add(s)))
            else:
                session.remember(s)
        out.put(("done", session.render_s))
        session.close()
    except BaseException:  # noqa: BLE001 - the parent reports it
        out.put((None, traceback.format_exc()))
        code = 1
    finally:
        out.close()
        out.join_thread()
        os._exit(code)


def draw_frames(make_session, samples, ticks: list[int], workers: int, on_frame) -> dict:
    """Draw the frames of `ticks` (samples(k) gives tick k's Sample) with `workers` forked processes, each with its
    own session from make_session(); on_frame(j, frame) is called in frame order in this process. Returns {gl,
    camera, render_s: the wall time of the drawing, processes}."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    queues = [ctx.Queue(maxsize=IN_FLIGHT) for _ in range(workers)]
    procs = [ctx.Process(target=_worker, args=(i, workers, make_session, samples, ticks, queues[i]), daemon=True)
             for i in range(workers)]
    t0 = time.perf_counter()
    for p in procs:
        p.start()
    first = None
    try:
        for i, q in enumerate(queues):
            _, value = _get(q, procs[i])
            first = first or value
        for j in range(len(ticks)):
            kind, frame = _get(queues[j % workers], procs[j % workers])
            on_frame(j, frame)
        for i, q in enumerate(queues):
            _get(q, procs[i])                     # ("done", its own drawing time)
    finally:
        for p in procs:
            if p.is_alive():
                p.join(timeout=5.0)
            if p.is_alive():
                p.kill()
                p.join()
    gl, camera = first
    return {"gl": gl, "camera": camera, "render_s": time.perf_counter() - t0, "processes": workers}


def _get(q, proc):
    """The next message of a worker: (tag, value); RuntimeError with its traceback when it failed or died."""
    deadline = time.monotonic() + WAIT_S
    while True:
        try:
            tag, value = q.get(timeout=1.0)
        except queue.Empty:
            if not proc.is_alive() or time.monotonic() > deadline:
                raise RuntimeError(f"video: frame process {proc.pid} ended without its frames "
                                   f"(exit code {proc.exitcode})") from None
            continue
        if tag is None:
            raise RuntimeError(f"video: a frame process failed:\n{value}")
        return tag, value
