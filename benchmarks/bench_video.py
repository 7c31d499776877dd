"""Wall time of rendering a run's video (`mjtestbed render`: frames drawn and H.264-encoded) in one process against
several frame processes (render.parallel), same run, same machine.

A 40 s quadrotor-tuned run is simulated once and saved; then each round renders its 1200 frames at 640x480 in a fresh
Python process, once with one process and once with --workers (default: one per core), the order alternating from
round to round. Each render happens in its own process so that neither inherits the other's GL context or warm
caches. Prints each wall time, the ratio parallel / single (the aim: at most 0.6 on 2 cores) and whether the two
MP4 files are byte-identical (the frames are: tests/render/test_parallel_video.py).

    .venv/bin/python benchmarks/bench_video.py [--duration 40] [--rounds 1] [--workers N]
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_CHILD = """
import sys, time
from pathlib import Path
from mjtestbed.render.replay import load_run, render_frames
ts, info, _ = load_run(Path(sys.argv[1]))
t0 = time.perf_counter()
render_frames(ts, info, path=Path(sys.argv[2]), keep="none", workers=int(sys.argv[3]))
print(time.perf_counter() - t0)
"""


def _render(run_dir: Path, out: Path, workers: int) -> tuple[float, str]:
    """(render wall s, sha256 of the MP4) from a fresh process."""
    res = subprocess.run([sys.executable, "-c", _CHILD, str(run_dir), str(out), str(workers)],
                         capture_output=True, text=True, check=True)
    return float(res.stdout.strip().splitlines()[-1]), hashlib.sha256(out.read_bytes()).hexdigest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=40.0)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "run"
        subprocess.run([sys.executable, "-m", "mjtestbed.cli", "run", "quadrotor-tuned", "--duration",
                        str(args.duration), "--out", str(run_dir), "--quiet"], check=True, capture_output=True)
        times = {1: [], args.workers: []}
        digests = set()
        for r in range(args.rounds):
            for n in ((1, args.workers) if r % 2 == 0 else (args.workers, 1)):
                t, digest = _render(run_dir, Path(tmp) / f"video-{n}.mp4", n)
                times[n].append(t)
                digests.add(digest)
                print(f"round {r}: {n} process{'es' if n > 1 else ''}: {t:.1f} s", flush=True)
    single, par = min(times[1]), min(times[args.workers])
    print(f"cores: {os.cpu_count()}; frames: {int(args.duration * 30)}")
    print(f"single process {single:.1f} s; {args.workers} processes {par:.1f} s; ratio {par / single:.2f} "
          f"(aim <= 0.6); MP4 files identical: {len(digests) == 1}")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"benchmark wall time {time.perf_counter() - t0:.0f} s")
