"""The compiled UUV scheme, observer and plants against fixtures recorded from the numpy code and the
Python-stepped MuJoCo plant before the port (tests/fixtures/record_uuv.py): per-tick replay to 1e-9 relative,
closed-loop metrics within 2 % (event counts within 2 %)."""

from pathlib import Path

import numpy as np
import pytest

from mjtestbed.experiments.registry import build_case
from mjtestbed.experiments.runner import simulate
from tests.fixtures.record_uuv import CASES, full_metrics, scenario

FIXTURES = np.load(Path(__file__).parents[1] / "fixtures" / "uuv_replay.npz")
RTOL = 1e-9          # of each signal's largest magnitude over the fixture (signals cross zero)
LABELS = [c[0] for c in CASES]
FULL = [c[0] for c in CASES if c[5]]


def _scn(label, duration=None):
    _, name, plant, scheme, overrides, _ = CASES[LABELS.index(label)]
    return scenario(name, plant, scheme, overrides, duration)


def _fixture(label):
    return {k.split("/", 1)[1]: FIXTURES[k] for k in FIXTURES.files if k.startswith(label + "/")}


def _close(got, want, scale, what):
    err = np.max(np.abs(np.asarray(got, dtype=float) - want))
    assert err <= RTOL * max(scale, 1e-300), f"{what}: error {err:.3g}, scale {scale:.3g}"


@pytest.mark.parametrize("label", LABELS)
def test_scheme_replays_recorded_ticks(label):
    """The recorded y and r through the compiled scheme give the recorded u and every signal, tick by tick."""
    scn = _scn(label)
    scheme = build_case(scn).scheme
    f = _fixture(label)
    y, r = f["y"], f["r"]
    names = [k[4:] for k in f if k.startswith("sig/")]
    assert set(names) == set(scheme.signals())
    scale = {n: np.abs(f[f"sig/{n}"].astype(float)).max() for n in names}
    scheme.reset(0.0, y[0])
    for k in range(len(y)):
        u = scheme.step(k * scn.dt, y[k], r[k])
        _close(u, f["u"][k], np.abs(f["u"]).max(), f"u at tick {k}")
        sig = scheme.signals()
        for n in names:
            _close(sig[n], f[f"sig/{n}"][k], scale[n], f"{n} at tick {k}")
