"""Files and run directories, written atomically (docs/architecture.md, a run's data flow). Every file the package
writes goes through atomic_path (or write_text, write_bytes, write_json), every run directory through run_directory.

A file is written to a hidden sibling `.STEM.tmp-PID.SUFFIX` (the suffix kept, for writers that infer the format from
it) and renamed onto its name only when complete; a run is assembled in a hidden sibling folder `.NAME.partial-PID`
and renamed to NAME likewise. So a crash never leaves a half-written file or run; an existing one is replaced in one
rename.
"""

from __future__ import annotations

import contextlib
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


def _compact(arrays: dict) -> tuple[dict, dict]:
    """(arrays to store, how they are stored): an array bit-identical to an earlier one is stored once (how["as"]:
    {name: the earlier one's}); a float array of integers in 0..255 as uint8 (how["dtype"]: {name: its dtype});
    how["names"]: the recorded names in order. Lossless: _expand restores every array bit for bit."""
    out, same, dtype = {}, {}, {}
    for name, a in arrays.items():
        a = np.asarray(a)
        twin = next((k for k, b in out.items() if k not in dtype and b.shape == a.shape and b.dtype == a.dtype
                     and a.tobytes() == b.tobytes()), None)
        if twin is not None:
            same[name] = twin
            continue
        if a.dtype.kind == "f" and a.size and np.all(np.isfinite(a)) and a.min() >= 0 and a.max() <= 255:
            small = a.astype(np.uint8)
            if small.astype(a.dtype).tobytes() == a.tobytes():
                out[name], dtype[name] = small, a.dtype.str
                continue
        out[name] = a
    return out, ({"names": list(arrays), "as": same, "dtype": dtype} if same or dtype else {})


def _expand(stored: dict, how: dict) -> dict:
    """The recorded arrays, in their recorded order, from those _compact stored and how."""
    if not how:
        return stored
    for name, dt in how["dtype"].items():
        stored[name] = stored[name].astype(np.dtype(dt))
    return {name: stored[how["as"][name]].copy() if name in how["as"] else stored[name] for name in how["names"]}


def save_timeseries(file, result: RunResult, *, compress: bool = False) -> None:
    """The recorded arrays and their 'meta' as an npz archive into file (a path or a binary file object), each array
    readable by np.load: an array identical to an earlier one is stored once and 0..255 integer-valued arrays as
    uint8 (meta '_stored' says how; load_timeseries restores them bit for bit); deflated at zlib level 1 when
    compress (smaller, slower to write). load_timeseries reads either."""
    arrays, how = _compact(dict(result.timeseries))
    meta = signal_meta(result)
    if how:
        meta = {**meta, "_stored": how}
    arrays["meta"] = np.array(json.dumps(meta, default=_json_default))
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(file, "w", compression=method, compresslevel=1 if compress else None,
                         allowZip64=True) as z:
        for name, a in arrays.items():
            with z.open(name + ".npy", "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(a), allow_pickle=False)


def write_timeseries(path: Path, result: RunResult, *, compress: bool = False) -> None:
    """save_timeseries into path, atomically."""
    with atomic_path(path) as tmp:
        save_timeseries(tmp, result, compress=compress)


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
    for pkg in ("mjtestbed", "mujoco", "numpy", "scipy", "dm-control", "cvxpy", "imageio", "matplotlib"):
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
