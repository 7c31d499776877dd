"""`mjtestbed export RUN_DIR --format csv|parquet|npz`: a run's timeseries as one wide table.

One row per control tick; columns `t [s]` and every recorded signal as `group/name [unit]`
(experiments.table). Parquet needs pyarrow (mjtestbed[pandas]); npz is a plain archive for np.load, one float64
array per column keyed by its header.
"""

from __future__ import annotations

from pathlib import Path

from mjtestbed import api
from mjtestbed.cli.options import add_command, add_force


def register(subparsers) -> None:
    p = add_command(subparsers, "export", help="write a run's timeseries as one wide CSV, Parquet or npz table",
                    description=__doc__, epilog="""examples:
  mjtestbed export runs/quadrotor --format csv
  mjtestbed export runs/quadrotor --format parquet
  mjtestbed export runs/quadrotor --format npz     # runs/quadrotor/timeseries-table.npz, for np.load
""")
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a run directory (written by mjtestbed run)")
    p.add_argument("--format", default="csv", help="csv (default), parquet or npz")
    p.add_argument("--out", type=Path, help="output file (default RUN_DIR/timeseries.FORMAT)")
    add_force(p)
    p.set_defaults(func=cmd_export)


def cmd_export(args) -> int:
    path = api.export(args.run_dir, args.format, args.out, force=args.force)
    print(f"wrote {path}")
    return 0
