"""A run's timeseries as one wide table: time plus every recorded signal, each column with its unit.

Column names are ``group/name [unit]``: groups x (true state), y (measured output), u (plant input), r (reference),
d (disturbance), pose (render pose), sig (scheme signals; array signals get one column per element, ``sig/d_hat[0]``).
Units come from the run's timeseries.npz metadata (results.signal_meta: the plant's spec, the case's reference and
disturbance units and a scheme's optional ``signal_units`` mapping); a unit nobody declared is written ``[?]``,
dimensionless ones ``[1]``.
"""

from __future__ import annotations

import numpy as np

POSE = {"names": ("px", "py", "pz", "qw", "qx", "qy", "qz"), "units": ("m",) * 3 + ("1",) * 4}
UNKNOWN = "?"


def _unit(u) -> str:
    u = "" if u is None else str(u).strip()
    return "1" if u in ("", "-") else u


def group_units(names, units) -> tuple[str, ...]:
    """Units for a group's names: the given ones (one per name), else '?' for each."""
    names = list(names or ())
    if units is not None and len(units) == len(names):
        return tuple(_unit(u) for u in units)
    return (UNKNOWN,) * len(names)


def columns(arrays: dict, meta: dict) -> list[tuple[str, str, np.ndarray]]:
    """[(name, unit, values (n,))] for t and every signal of a loaded timeseries (results.load_timeseries)."""
    out = [("t", "s", np.asarray(arrays["t"], dtype=float))]
    for group in ("x", "y", "u", "r", "d", "pose"):
        if group not in arrays:
            continue
        a = np.asarray(arrays[group])
        m = meta.get(group, POSE if group == "pose" else {})
        names = list(m.get("names") or [f"{i}" for i in range(a.shape[1] if a.ndim == 2 else 1)])
        units = group_units(names, m.get("units"))
        for i, (name, unit) in enumerate(zip(names, units)):
            if a.ndim == 2 and i < a.shape[1]:
                out.append((f"{group}/{name}", unit, a[:, i].astype(float)))
    sig_units = meta.get("sig", {}).get("units", {}) if isinstance(meta.get("sig"), dict) else {}
    for key in sorted(k for k in arrays if k.startswith("sig/")):
        a = np.asarray(arrays[key], dtype=float)
        declared = sig_units.get(key[4:])
        flat = a.reshape(a.shape[0], -1)
        per = declared if isinstance(declared, (list, tuple)) else [declared] * flat.shape[1]
        for j in range(flat.shape[1]):
            name = key if a.ndim == 1 else f"{key}[{j}]" if a.ndim == 2 else \
                f"{key}[{','.join(map(str, np.unravel_index(j, a.shape[1:])))}]"
            unit = _unit(per[j]) if j < len(per) and per[j] is not None else UNKNOWN
            out.append((name, unit, flat[:, j]))
    return out


def header(name: str, unit: str) -> str:
    """'x/z [m]'."""
    return f"{name} [{unit}]"


def metric_units(meta: dict, tracking: dict, estimation: dict, declared: dict | None = None) -> dict:
    """{'tracking': {signal: unit}, 'estimation': {signal: unit}} for metrics.json: a tracked or estimated signal
    named like a state, output or disturbance channel of the run (meta: its timeseries metadata,
    results.signal_meta; D_x estimates d_x) takes its unit, else the vehicle's declaration (declared:
    Analysis.units); others '?'."""
    known = dict(declared or {})
    for group in ("x", "y"):
        m = meta.get(group, {})
        known.update(zip(m.get("names") or (), group_units(m.get("names"), m.get("units"))))
    d = meta.get("d", {})
    disturbances = dict(zip(d.get("names") or (), group_units(d.get("names"), d.get("units"))))

    def unit(name: str) -> str:
        if name in known:
            return known[name]
        return disturbances.get(name) or disturbances.get(name.lower()) or UNKNOWN

    return {"tracking": {n: unit(n) for n in tracking}, "estimation": {n: unit(n) for n in estimation}}


def column_unit(column: str, units: dict) -> str | None:
    """Unit of a flat metrics column ('tracking.rmse.x' -> 'm', 'estimation.mse_after_transient.D_x' ->
    '(m/s^2)^2', 'estimation.standard.rmse_after_transient.d_x' -> 'm/s^2', 'events.ratio.x' -> '1'), or None when
    unknown."""
    parts = column.split(".")
    if parts[:2] == ["estimation", "standard"] and len(parts) == 4:
        u = units.get("standard", {}).get(parts[3])
    elif parts[0] == "tracking" and len(parts) == 3:
        u = units.get("tracking", {}).get(parts[2])
    elif parts[0] == "estimation" and len(parts) == 3:
        u = units.get("estimation", {}).get(parts[2])
        u = None if u in (None, UNKNOWN) else ("1" if u == "1" else f"({u})^2" if " " in u or "/" in u else f"{u}^2")
    elif parts[0] == "events" and len(parts) == 3:
        u = "s" if parts[1] == "min_interval_s" else "1"
    elif column in ("duration_s",):
        u = "s"
    else:
        u = None
    return None if u in (None, UNKNOWN) else u
