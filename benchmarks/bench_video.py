"""Wall time of rendering a run's video (`mjtestbed render`: frames drawn and H.264-encoded) in one process against
several frame processes (render.parallel), same run, same machine.

A 40 s quadrotor-tuned run is simulated once and saved; then each round renders its 1200 frames at 640x480 in a fresh
Python process, in three ways, the order rotating from round to round: one process as it runs by default (Mesa's
llvmpipe then rasterises on as many threads as there are cores), one process with one raster thread
(LP_NUM_THREADS=1: one core drawing while the others wait), and --workers processes (default: one per core, one
raster thread each). Each render happens in its own process so that none inherits another's GL context or warm
caches. Prints each wall time and CPU time, the ratios parallel / single (the aim: at most 0.6 on 2 cores) and
whether the MP4 files are byte-identical (the frames are: tests/render/test_parallel_video.py).

    .venv/bin/python benchmarks/bench_video.py [--duration 40] [--rounds 1] [--workers N]
"""

from __future__ import annotations

import argparse
import hashlib
import os
import resource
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


def _render(run_dir: Path, out: Path, workers: int, env: dict) -> tuple[float, float, str]:
    """(render wall s, CPU s of the process and its children, sha256 of the MP4) from a fresh process."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = subprocess.run([sys.executable, "-c", _CHILD, str(run_dir), str(out), str(workers)],
                         capture_output=True, text=True, check=True, env=env)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return float(res.stdout.strip().splitlines()[-1]), cpu, hashlib.sha256(out.read_bytes()).hexdigest()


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
        one = dict(os.environ, LP_NUM_THREADS="1")
        arms = {"1 process": (1, dict(os.environ)), "1 process, 1 raster thread": (1, one),
                f"{args.workers} processes": (args.workers, dict(os.environ))}
        times = {a: [] for a in arms}
        digests = set()
        names = list(arms)
        for r in range(args.rounds):
            for a in names[r % 3:] + names[:r % 3]:
                n, env = arms[a]
                t, cpu, digest = _render(run_dir, Path(tmp) / f"video-{len(digests)}.mp4", n, env)
                times[a].append(t)
                digests.add(digest)
                print(f"round {r}: {a}: {t:.1f} s ({cpu:.1f} s CPU, {cpu / t:.1f} cores busy)", flush=True)
    best = {a: min(v) for a, v in times.items()}
    par = best[names[2]]
    print(f"cores: {os.cpu_count()}; frames: {int(args.duration * 30)}")
    for a in names[:2]:
        print(f"{names[2]} / {a}: {par:.1f} / {best[a]:.1f} s = {par / best[a]:.2f} (aim <= 0.6)")
    print(f"MP4 files identical: {len(digests) == 1}")

if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"benchmark wall time {time.perf_counter() - t0:.0f} s")
