"""A run's timeseries as one wide table (`mjtestbed export`): one row per control tick, columns `t [s]` and every
recorded signal as `group/name [unit]` (experiments.table), as CSV, Parquet (pyarrow, mjtestbed[pandas]) or a
plain npz archive (one float64 array per column, keyed by its header, for np.load)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from mjtestbed.errors import ConfigError

FORMATS = ("csv", "parquet", "npz")


def export_run(run_dir, fmt: str = "csv", out=None, *, force: bool = False) -> Path:
    """Write the table of run_dir's timeseries.npz to `out` (default RUN_DIR/timeseries.<fmt>, for npz
    RUN_DIR/timeseries-table.npz); returns its path. An existing out is kept (ConfigError) unless force."""
    from mjtestbed.experiments.results import atomic_path, check_output_dir, load_timeseries
    from mjtestbed.experiments.table import columns, header

    if fmt not in FORMATS:
        raise ConfigError(f"--format: {fmt!r} is not supported; allowed: {', '.join(FORMATS)}")
    run_dir = Path(run_dir)
    arrays, meta = load_timeseries(run_dir / "timeseries.npz")
    cols = columns(arrays, meta)
    names = [header(n, u) for n, u, _ in cols]
    default = run_dir / ("timeseries-table.npz" if fmt == "npz" else f"timeseries.{fmt}")
    out = check_output_dir(Path(out) if out is not None else default, force)
    if out.resolve() == (run_dir / "timeseries.npz").resolve():
        raise ConfigError(f"--out {out}: is the run's own record; choose another path")
    if fmt == "parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ConfigError("--format parquet: pyarrow is not installed; pip install 'mjtestbed[pandas]'") from None
    with atomic_path(out) as tmp:
        if fmt == "csv":
            with open(tmp, "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(names)
                for row in zip(*(v for _, _, v in cols)):
                    w.writerow([repr(float(x)) for x in row])
        elif fmt == "npz":
            with open(tmp, "wb") as f:
                np.savez(f, **{n: np.asarray(v, dtype=float) for n, (_, _, v) in zip(names, cols)})
        else:
            pq.write_table(pa.table({n: v for n, (_, _, v) in zip(names, cols)}), tmp)
    return out
