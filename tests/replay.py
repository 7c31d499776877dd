"""Helpers shared by the fixture recorders (tests/fixtures/record_<vehicle>.py) and the replay tests of the compiled
schemes: a scenario with a scheme and overrides, a label's fixture entries, the per-tick replay of a scheme."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.scenario import apply_overrides

RTOL = 1e-9          # of each signal's largest magnitude over the fixture (signals cross zero)


def scenario(name: str, scheme: str, overrides, duration: float | None = None):
    """The registered scenario `name` run with `scheme`, the overrides ("path=value") applied, optionally shortened."""
    scn = apply_overrides(replace(get_scenario(name), scheme=scheme), list(overrides))
    return scn if duration is None else replace(scn, duration=duration)


def fixture(npz, label: str) -> dict:
    """{key: array} of the entries '<label>/<key>' of a loaded fixture file."""
    return {k[len(label) + 1:]: npz[k] for k in npz.files if k.startswith(label + "/")}


def close(got, want, scale, what: str) -> None:
    err = np.max(np.abs(np.asarray(got, dtype=float) - want))
    assert err <= RTOL * max(scale, 1e-300), f"{what}: error {err:.3g}, scale {scale:.3g}"


def replay_scheme(scheme, f: dict, dt: float) -> None:
    """The recorded y and r (f['y'], f['r']) through the scheme give the recorded u and every signal f['sig/...'],
    tick by tick, to RTOL of each signal's largest magnitude."""
    y, r = f["y"], f["r"]
    names = [k[4:] for k in f if k.startswith("sig/")]
    assert set(names) == set(scheme.signals())
    scale = {n: np.abs(f[f"sig/{n}"].astype(float)).max() for n in names}
    scheme.reset(0.0, y[0])
    for k in range(len(y)):
        u = scheme.step(k * dt, y[k], r[k])
        close(u, f["u"][k], np.abs(f["u"]).max(), f"u at tick {k}")
        sig = scheme.signals()
        for n in names:
            close(sig[n], f[f"sig/{n}"][k], scale[n], f"{n} at tick {k}")
