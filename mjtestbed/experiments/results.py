"""Files and run directories, written atomically (docs/architecture.md, a run's data flow). Every file the package
writes goes through atomic_path (or write_text, write_bytes, write_json), every run directory through run_directory.

A file is written to a hidden sibling `.STEM.tmp-PID.SUFFIX` (the suffix kept, for writers that infer the format from
it) and renamed onto its name only when complete; a run is assembled in a hidden sibling folder `.NAME.partial-PID`
and renamed to NAME likewise. So a crash never leaves a half-written file or run; an existing one is replaced in one
rename.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
import zipfile
from collections.abc import Iterator
from importlib import metadata
from pathlib import Path

import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.runner import RunResult


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """Yield a temporary path beside `path` (same suffix) for a writer that needs a path (np.savez, savefig, an
    encoder, a copy); when the block ends normally rename it onto `path` in one step, otherwise remove it."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text(path: Path, text: str) -> None:
    """Write text to path atomically (atomic_path)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_bytes(path: Path, data: bytes) -> None:
    """Write bytes to path atomically (atomic_path)."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def write_json(path: Path, obj) -> None:
    """Write obj as indented JSON atomically (atomic_path); NaN/inf become null, numpy values plain numbers."""
    write_text(path, json.dumps(_nan_to_none(obj), indent=2, default=_json_default, allow_nan=False) + "\n")


def _nan_to_none(o):
    if isinstance(o, float) and not np.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _nan_to_none(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_nan_to_none(v) for v in o]
    return o


@contextlib.contextmanager
def run_directory(final: Path):
    """Yield a temporary directory; on success rename it to `final` (replacing it), on error remove it."""
    final = Path(final).resolve()
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.parent / f".{final.name}.partial-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if final.exists():
        old = final.parent / f".{final.name}.old-{os.getpid()}"
        os.replace(final, old)
    os.replace(tmp, final)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def signal_meta(result: RunResult) -> dict:
    """Names and units of the recorded arrays (stored in timeseries.npz as 'meta'); a scheme signal's units are the
    scheme's `signal_units`, else for a standard signal the vehicle's (Vehicle.signals); the world's (Case.world)."""
    from mjtestbed.experiments.registry import standard_signals
    from mjtestbed.experiments.table import group_units

    spec, case = result.case.plant.spec, result.case
    sig_units = {s.name: s.units for s in standard_signals(result.scenario.vehicle)}
    sig_units.update(getattr(case.scheme, "signal_units", None) or {})
    sig_units.update({name: unit for name, (_, unit) in case.world.items()})      # the world's, e.g. wind
    return {
        "t": {"units": "s"},
        "x": {"names": spec.state_names, "units": spec.state_units},
        "y": {"names": spec.output_names, "units": spec.output_units},
        "u": {"names": spec.input_names, "units": spec.input_units},
        "r": {"names": case.reference_names, "units": group_units(case.reference_names, case.reference_units)},
        "d": {"names": case.disturbance_names, "units": group_units(case.disturbance_names, case.disturbance_units)},
        "pose": {"names": ("px", "py", "pz", "qw", "qx", "qy", "qz"), "units": ("m",) * 3 + ("",) * 4},
        "sig": {"units": sig_units},
    }


STORAGES = ("compact", "exact")    # how timeseries.npz keeps the recorded float64 arrays (save_timeseries)
TOLERANCE = 1e-6                   # compact: no value moves by more than this share of its column's range


def check_storage(storage: str) -> str:
    """storage if one of STORAGES, else ConfigError naming --timeseries and the allowed values."""
    if storage not in STORAGES:
        raise ConfigError(f"--timeseries: {storage!r} is not allowed; allowed: {', '.join(STORAGES)}")
    return storage


def _rounded(a: np.ndarray) -> np.ndarray:
    """a (float64, ticks first) with each column's mantissas rounded to the fewest bits that keep every finite value
    within TOLERANCE of the column's range over the run (bit rounding, Klöwer et al. 2021, Nature Computational
    Science 1, 713-724): the dropped low bits are zero, which deflate then stores in almost nothing. A column of
    one value, and every inf and NaN, is kept as recorded."""
    cols = a.reshape(len(a), -1)
    fin = np.isfinite(cols)
    with np.errstate(divide="ignore", invalid="ignore"):
        span = np.max(np.where(fin, cols, -np.inf), axis=0) - np.min(np.where(fin, cols, np.inf), axis=0)
        top = np.floor(np.log2(np.max(np.where(fin, np.abs(cols), 0.0), axis=0)))    # exponent of the largest value
        keep = np.ceil(top - np.log2(TOLERANCE * span))       # half a unit of the last kept bit <= TOLERANCE * span
    usable = np.isfinite(span) & (span > 0) & np.isfinite(keep)
    drop = np.where(usable, 52 - np.clip(np.nan_to_num(keep), 0, 52), 0).astype(np.uint64)
    if not drop.any():
        return a
    one = np.uint64(1)
    half = np.where(drop > 0, one << np.maximum(drop, one) - one, 0).astype(np.uint64)
    mask = ~((one << drop) - one)
    bits = cols.view(np.uint64)
    out = np.where(fin, (bits + half) & mask, bits).view(np.float64)   # round half away from zero, in magnitude
    return out.reshape(a.shape)


def _planes(a: np.ndarray) -> np.ndarray:
    """The bytes of float array a (ticks first) as planes (itemsize, count): byte k of every value, each column's
    values in time order, so that deflate finds the slowly changing sign, exponent and high mantissa bytes together."""
    along = np.ascontiguousarray(np.moveaxis(a, 0, -1))
    return np.ascontiguousarray(along.reshape(-1).view(np.uint8).reshape(-1, a.dtype.itemsize).T)


def _unplanes(planes: np.ndarray, dtype: str, shape: list) -> np.ndarray:
    """The array _planes(a) came from: dtype and shape (ticks first) as recorded."""
    shape = tuple(shape)
    along = np.ascontiguousarray(planes.T).view(np.dtype(dtype)).reshape(shape[1:] + shape[:1])
    return np.ascontiguousarray(np.moveaxis(along, -1, 0))


def _compact(arrays: dict, storage: str) -> tuple[dict, dict]:
    """(arrays to store, how they are stored; save_timeseries). how["names"]: the recorded names in order;
    how["as"]: {name: an earlier, bit-identical array's name} (stored once); how["dtype"]: {name: the recorded dtype}
    of a float array of integers in 0..255, stored as uint8 (exactly); how["rounded"]: the float64 arrays whose
    mantissas storage "compact" rounded (_rounded; never t); how["planes"]: {name: [dtype, shape]} of each float
    array stored as byte planes (_planes)."""
    out, same, dtype, rounded, planes, seen = {}, {}, {}, [], {}, {}
    for name, a in arrays.items():
        a = np.asarray(a)
        key = (a.dtype.str, a.shape, hashlib.blake2b(np.ascontiguousarray(a).data, digest_size=16).digest())
        if key in seen:
            same[name] = seen[key]
            continue
        seen[key] = name
        if a.dtype.kind == "f" and a.size and np.all(np.isfinite(a)) and a.min() >= 0 and a.max() <= 255:
            small = a.astype(np.uint8)
            if small.astype(a.dtype).tobytes() == a.tobytes():
                out[name], dtype[name] = small, a.dtype.str
                continue
        if storage == "compact" and name != "t" and a.dtype == np.float64 and a.ndim and a.size:
            r = _rounded(a)
            if r is not a:
                a = r
                rounded.append(name)
        if a.dtype.kind == "f" and a.ndim and a.size:
            planes[name] = [a.dtype.str, list(a.shape)]
            a = _planes(a)
        out[name] = a
    return out, {"names": list(arrays), "as": same, "dtype": dtype, "rounded": rounded, "planes": planes}


def _expand(stored: dict, how: dict) -> dict:
    """The recorded arrays (as rounded), in their recorded order, from those _compact stored and how."""
    if not how:
        return stored
    for name, (dt, shape) in how.get("planes", {}).items():
        stored[name] = _unplanes(stored[name], dt, shape)
    for name, dt in how["dtype"].items():
        stored[name] = stored[name].astype(np.dtype(dt))
    return {name: stored[how["as"][name]].copy() if name in how["as"] else stored[name] for name in how["names"]}


def save_timeseries(file, result: RunResult, *, storage: str = "compact") -> None:
    """The recorded arrays and their 'meta' as a deflated npz archive into file (a path or a binary file object).
    An array identical to an earlier one is stored once, 0..255 integer-valued arrays as uint8, and float arrays as
    byte planes (_planes: about half the deflated size). storage "compact" (default) rounds the mantissas of every
    float64 array but t so that no value moves by more than TOLERANCE (1e-6) of its column's range over the run
    (_rounded: a 40 s quadrotor run in 7 MB instead of 22); "exact" keeps every bit. Meta '_stored' says how; read
    it with load_timeseries (mjtestbed.load, `export`)."""
    arrays, how = _compact(dict(result.timeseries), check_storage(storage))
    meta = {**signal_meta(result), "_stored": how}
    arrays["meta"] = np.array(json.dumps(meta, default=_json_default))
    with zipfile.ZipFile(file, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1, allowZip64=True) as z:
        for name, a in arrays.items():
            with z.open(name + ".npy", "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(a), allow_pickle=False)


def write_timeseries(path: Path, result: RunResult, *, storage: str = "compact") -> None:
    """save_timeseries into path, atomically."""
    with atomic_path(path) as tmp:
        save_timeseries(tmp, result, storage=storage)


def check_timeseries(path: Path) -> Path:
    """The path of a run's timeseries.npz; ConfigError naming the file when it is missing or not an npz archive."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such file (a run directory holds timeseries.npz)")
    if not zipfile.is_zipfile(path):
        raise ConfigError(f"{path}: not an npz archive (truncated or not written by mjtestbed)")
    return path


def load_timeseries(path: Path) -> tuple[dict, dict]:
    """(arrays, meta) from a run's timeseries.npz; ConfigError naming the file when it is missing or unreadable."""
    path = check_timeseries(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k != "meta"}
            meta = json.loads(str(z["meta"])) if "meta" in z.files else {}
            arrays = _expand(arrays, meta.pop("_stored", {}))
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as e:
        raise ConfigError(f"{path}: not a readable timeseries archive ({type(e).__name__}: {e})") from None
    if "t" not in arrays or arrays["t"].ndim != 1:
        raise ConfigError(f"{path}: no 1-D time array 't'")
    return arrays, meta


def read_json(path: Path) -> dict:
    """A JSON object from a file; ConfigError naming the file when it is missing, unreadable or not an object."""
    path = Path(path)
    try:
        obj = json.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ConfigError(f"{path}: not valid JSON ({e})") from None
    if not isinstance(obj, dict):
        raise ConfigError(f"{path}: expected a JSON object, got {type(obj).__name__}")
    return obj


def check_output_dir(path: Path, force: bool = False, *, flag: str = "--out") -> Path:
    """Refuse (ConfigError) to write into an existing, non-empty path unless force; returns the path."""
    path = Path(path)
    if path.exists() and not force and (not path.is_dir() or any(path.iterdir())):
        raise ConfigError(f"{flag} {path}: already exists and is not empty; choose another path or pass --force "
                          "to replace it")
    return path


def _git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent, capture_output=True,
                             text=True, timeout=5)
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def manifest(result: RunResult, extra: dict | None = None) -> dict:
    versions = {}
    for pkg in ("mjtestbed", "mujoco", "numpy", "scipy", "dm-control", "numba", "imageio", "matplotlib"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    out = {
        "scenario": result.scenario.name,
        "seed": result.scenario.seed,
        "versions": versions,
        "git_commit": _git_commit(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "command": sys.argv,
    }
    if result.case.plugins:
        out["plugins"] = result.case.plugins
    out.update(extra or {})
    return out
