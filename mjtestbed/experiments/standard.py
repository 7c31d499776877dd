"""Standard signals: what any scheme's observer reports in a layout its vehicle documents, scored against the truth.

A vehicle declares its standard signals in its record (Vehicle.signals): each is recorded as `sig/<name>`, one
component per true plant quantity it estimates (a disturbance channel `d/<name>` or a state `x/<name>`), in that
quantity's unit. A scheme, the user's included, that returns such a signal from `signals()` has its estimate scored
against the recorded truth (metrics.json: estimation.standard; the figure standard_estimation.png), next to the
paper-specific analyses of the vehicle's own schemes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjtestbed.errors import ConfigError

TRUTH_GROUPS = ("d", "x")        # the disturbance the plant is driven by, the plant's true state


@dataclass(frozen=True)
class StandardSignal:
    """One standard signal of a vehicle.

    name: recorded as sig/<name>, shape (len(truth),).
    truth: per component, the true quantity it is scored against: 'd/<disturbance name>' or 'x/<state name>'
        (the case's disturbance_names, the plant's spec.state_names).
    units: per component, the truth's unit (the case's disturbance_units, the plant's spec.state_units).
    frame: the frame and layout, in words. what: what it estimates, in words.
    """

    name: str
    truth: tuple[str, ...]
    units: tuple[str, ...]
    frame: str
    what: str = ""

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise ConfigError(f"standard signal: name {self.name!r} must be an identifier (recorded as sig/NAME)")
        bad = [q for q in self.truth if not (isinstance(q, str) and q.split("/", 1)[0] in TRUTH_GROUPS
                                             and len(q.split("/", 1)) == 2 and q.split("/", 1)[1])]
        if bad or not self.truth:
            raise ConfigError(f"standard signal {self.name}: truth {bad or self.truth!r}: each component needs "
                              f"'d/<disturbance>' or 'x/<state>'")
        if len(self.units) != len(self.truth):
            raise ConfigError(f"standard signal {self.name}: {len(self.units)} units for {len(self.truth)} "
                              f"components {self.truth}")

    @property
    def components(self) -> tuple[str, ...]:
        """The truth's channel names ('d_x', 'gamma'): the keys of its metrics."""
        return tuple(q.split("/", 1)[1] for q in self.truth)

    def to_dict(self) -> dict:
        return {"name": f"sig/{self.name}", "components": [f"sig/{self.name}[{i}]" for i in range(len(self.truth))],
                "truth": list(self.truth), "units": list(self.units), "frame": self.frame, "what": self.what}


def pairs(ts: dict, meta: dict, signals) -> tuple[dict, dict, list[str]]:
    """The standard signals a run recorded, against their truth.

    ts: the run's timeseries (runner.Recorder.arrays()); meta: its names and units (results.signal_meta).
    Returns ({component: (estimate (n,), truth (n,))}, {component: unit}, [what is missing: 'sig/<name>', or
    'sig/<name> (shape S, needs (k,))' for one of another shape]). ConfigError when a declared truth is not a
    channel of the run (a wrong vehicle record).
    """
    out, units, missing = {}, {}, []
    for s in signals:
        key = f"sig/{s.name}"
        if key not in ts:
            missing.append(key)
            continue
        est = np.asarray(ts[key], dtype=float)
        if est.shape[1:] != (len(s.truth),):
            missing.append(f"{key} (shape {est.shape[1:]}, needs ({len(s.truth)},))")
            continue
        for i, (q, unit) in enumerate(zip(s.truth, s.units)):
            group, name = q.split("/", 1)
            names = list(meta.get(group, {}).get("names") or ())
            if name not in names:
                raise ConfigError(f"standard signal {s.name}: its truth {q!r} is not a channel of the run "
                                  f"({group}: {', '.join(names) or 'none'})")
            out[name] = (est[:, i], np.asarray(ts[group])[:, names.index(name)])
            units[name] = unit
    return out, units, missing
