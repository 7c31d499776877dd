"""Example: a user-written ADRC (examples/adrc.py) on the quadrotor through the Python API, then compared with the
paper's scheme and the cascaded-PID baseline on the same plant, references, disturbances and seeds.

    python examples/compare_adrc.py                      # 10 s, results in runs/example-adrc/
    python examples/compare_adrc.py --duration 2 --out /tmp/adrc

Writes OUT/adrc (a run directory) and OUT/compare (compare.md, compare.html, compare.json, plots).
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))   # so `adrc` imports from this folder

import mjtestbed  # noqa: E402
from adrc import ADRC  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--duration", type=float, default=10.0, help="seconds (default 10)")
    p.add_argument("--plant", default="mujoco", help="mujoco (default) or analytic")
    p.add_argument("--seeds", type=int, help="seeds per scheme (default: 20 with random draws, else 1)")
    p.add_argument("--out", type=Path, default=Path("runs/example-adrc"))
    args = p.parse_args(argv)

    scn = mjtestbed.scenario("quadrotor-tuned", duration=args.duration, plant=args.plant)
    run = mjtestbed.run(scn, scheme=ADRC, out=args.out / "adrc")
    print(f"ADRC alone: status {run.status}, run directory {run.dir}")
    for name in ("x", "y", "z"):
        print(f"  RMSE {name}: {run.metrics['tracking']['rmse'][name]:.4f} {run.timeseries.units['x/' + name]}")
    print(f"  signals the metrics skipped: {run.metrics['skipped']}")

    report = mjtestbed.compare(scn, [ADRC, "actor-critic-nndo-etc", "cascaded-pid"], seeds=args.seeds,
                               out=args.out / "compare", force=True)
    for label, s in report["schemes"].items():
        rmse = s["metrics"].get("tracking.rmse.z", {}).get("median")
        print(f"{label:<28} runs ok {s['ok']}/{len(s['runs'])}   verdict {s['verdict']}   median RMSE z {rmse:.4f} m")
    print(f"comparison report: {args.out / 'compare' / 'compare.md'}")
    return 0 if run.status == "ok" and all(s["ok"] == len(s["runs"]) for s in report["schemes"].values()) else 1


if __name__ == "__main__":
    sys.exit(main())
