"""Video frames drawn by several processes (render.parallel) equal those drawn by one, and a failing frame process
is reported, not waited for."""

import subprocess
import sys

import numpy as np
import pytest

from mjtestbed.cli import main

# Each check runs in a fresh interpreter: a process that has made a GL context (as this test process may have) draws
# in one process only, by design.
_COMPARE = """
import os, sys, numpy as np
from mjtestbed.render import parallel
from mjtestbed.render.replay import load_run, render_frames
ts, info, _ = load_run(sys.argv[1])
assert parallel.default_workers(30) == min(os.cpu_count(), 8), parallel.default_workers(30)
many, summary = render_frames(ts, info, width=320, height=240, fps=10, workers=3)
assert summary["processes"] == 3, summary
one, _ = render_frames(ts, info, width=320, height=240, fps=10, workers=1)
assert parallel.default_workers(30) == 1          # this process holds a GL context now
assert len(one) == len(many) == 15, (len(one), len(many))
same = [bool(np.array_equal(a, b)) for a, b in zip(one, many)]
moved = float(np.abs(one[0].astype(int) - one[-1].astype(int)).mean())
print(all(same), moved)
"""


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("par") / "run"
    assert main(["run", "quadrotor-tuned", "--duration", "1.5", "--out", str(out), "--quiet"]) == 0
    return out


def test_frames_from_three_processes_are_those_of_one(run_dir):
    res = subprocess.run([sys.executable, "-c", _COMPARE, str(run_dir)], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    same, moved = res.stdout.split()
    assert same == "True"
    assert float(moved) > 0.5                       # the frames are not all alike (trails, clock, vehicle)


def test_a_failing_frame_process_raises_with_its_traceback():
    from mjtestbed.render import parallel

    def broken_session():
        raise IndexError("no scene for this vehicle")

    with pytest.raises(RuntimeError, match="IndexError: no scene"):
        parallel.draw_frames(broken_session, lambda k: k, [0, 1, 2, 3], 2, lambda j, img: None)


def test_frames_arrive_in_order_from_interleaved_workers():
    from mjtestbed.render import parallel

    class Counter:                                   # a stand-in session: the "frame" is the tick drawn
        gl, camera, render_s = {}, "c", 0.0

        def add(self, s):
            return np.array([s])

        def remember(self, s):
            pass

        def close(self):
            pass

    seen = []
    out = parallel.draw_frames(Counter, lambda k: 10 * k, list(range(7)), 3, lambda j, img: seen.append(int(img[0])))
    assert seen == [10 * k for k in range(7)]
    assert out["processes"] == 3


def test_a_progress_bar_starts_no_thread_that_would_keep_the_frames_from_forking(capsys):
    """render.parallel and the painters fork only when this process runs no other thread; tqdm's monitor thread
    (started with the first bar, by default) made `run --video` with its progress bar draw the
    frames in one process."""
    import threading
    import time

    from mjtestbed.experiments.runner import progress_bar

    before = threading.active_count()
    bar = progress_bar(total=3, desc="ticks", mininterval=0.0)
    for _ in range(3):
        bar.update(1)
        time.sleep(0.01)
    assert threading.active_count() == before
    bar.close()
