"""The runner's lean path (a vehicle's compiled loop) against its Python loop: the same numbers bit for bit, the
same divergence reasons; plain-Python schemes and frame callbacks take the Python loop; the lean path is chosen by
the kernel interface (experiments/lean.py), not by type."""

from dataclasses import replace

import numpy as np
import pytest

from mjtestbed.controllers.nsv_kernels import scheme_step
from mjtestbed.controllers.nsv_tsm import NSVTerminalSliding
from mjtestbed.experiments import lean
from mjtestbed.experiments.registry import build_case, get_scenario
from mjtestbed.experiments.runner import Recorder, simulate
from mjtestbed.experiments.scenario import apply_overrides
from mjtestbed.models import nsv_kernels
from mjtestbed.models.nsv import NSVPlant


def _python_path(scn):
    case = build_case(scn)
    case.compiled = None
    return simulate(scn, case=case)


def _same(a, b):
    assert (a.status, a.reason) == (b.status, b.reason)
    assert a.timeseries.keys() == b.timeseries.keys()
    for k in a.timeseries:
        assert np.array_equal(a.timeseries[k], b.timeseries[k]), k


@pytest.mark.parametrize("name, overrides, duration", [
    ("nsv-perturbed-tuned", [], 3.0),                                   # saturation, anti-windup
    ("nsv-nominal", ["setup.noise_std=1e-4,1e-3,0"], 2.0),             # sensor noise drawn up front
    ("nsv-perturbed", [], 4.0),                                         # diverges at 3.62 s (state beta)
])
def test_lean_path_equals_python_loop_bit_for_bit(name, overrides, duration):
    scn = replace(apply_overrides(get_scenario(name), overrides), duration=duration)
    lean = simulate(scn)
    assert build_case(scn).compiled is not None
    _same(lean, _python_path(scn))
    if name == "nsv-perturbed":
        assert lean.status == "diverged" and "state beta" in lean.reason


class PlainScheme:
    """A user's scheme in plain Python (here delegating to the built-in one): no kernel, so no compiled loop."""

    def __init__(self, inner):
        self.inner = inner

    def reset(self, t0, y0):
        self.inner.reset(t0, y0)

    def step(self, t, y, ref):
        return self.inner.step(t, y, ref)

    def signals(self):
        return self.inner.signals()


def test_plain_python_scheme_runs_on_the_python_loop_with_the_same_numbers():
    scn = replace(get_scenario("nsv-perturbed-tuned"), duration=1.0)
    case = build_case(scn)
    case.scheme = PlainScheme(case.scheme)
    _same(simulate(scn, case=case), simulate(scn))


def test_frame_callback_takes_the_python_loop():
    scn = replace(get_scenario("nsv-nominal"), duration=0.5)
    frames = []
    res = simulate(scn, frame_callback=lambda t, plant, r, u: frames.append(t), frame_dt=0.1)
    assert len(frames) == 5
    _same(res, simulate(scn))


class KernelNSV:
    """A plug-in scheme of its own type that offers the kernel interface of the NSV scheme tick: the NSV scheme's
    buffers, stepped by controllers/nsv_kernels.scheme_step. Counts its Python steps."""

    kernel = staticmethod(scheme_step)

    def __init__(self, scenario):
        self.inner = NSVTerminalSliding(scenario.scheme_params, scenario.dt, scenario.plant_params)
        self.kernel_args, self.layout = self.inner.kernel_args, self.inner.layout
        self.python_steps = 0

    def reset(self, t0, y0):
        self.inner.reset(t0, y0)

    def step(self, t, y, ref):
        self.python_steps += 1
        self.kernel(np.asarray(y, dtype=float), np.asarray(ref, dtype=float), *self.kernel_args)
        return self.inner.u.copy()

    def signals(self):
        return self.inner.signals()


class PlainNSV(KernelNSV):
    """The same plug-in without the kernel interface (a subclass does not inherit it): the Python loop."""


class SubclassedNSV(NSVTerminalSliding):
    """A user's subclass of the paper scheme: it does not declare the kernel itself, so it runs on the Python loop."""


class SubclassedPlant(NSVPlant):
    """Likewise for a plant."""


def _offers(scn, case) -> bool:
    case.plant.reset(case.x0)
    y = case.plant.output()
    case.scheme.reset(0.0, y)
    rec = Recorder(scn.n_ticks, case, case.scheme.signals(), getattr(case.scheme, "layout", None))
    return case.compiled(scn, case, rec, y, None) is not None


@pytest.mark.parametrize("plugin, compiled", [("KernelNSV", True), ("PlainNSV", False)])
def test_a_plugin_scheme_runs_compiled_when_it_offers_the_kernel_interface(plugin, compiled):
    """Through the plug-in machinery (module:Factory): the scheme with the kernel interface runs on the compiled
    loop (no Python step), the one without on the Python loop (a step per tick); both give the built-in numbers."""
    base = replace(get_scenario("nsv-perturbed-tuned"), duration=1.0)
    scn = replace(base, scheme=f"{__name__}:{plugin}")
    assert _offers(scn, build_case(scn)) is compiled
    res = simulate(scn)
    scheme = res.case.scheme
    plugin_obj = scheme if isinstance(scheme, KernelNSV) else scheme.inner     # a plain scheme is wrapped (checked)
    assert plugin_obj.python_steps == (0 if compiled else scn.n_ticks)
    _same(res, simulate(base))


def test_subclasses_and_replaced_steps_take_the_python_loop():
    scn = replace(get_scenario("nsv-perturbed-tuned"), duration=0.5)
    case = build_case(scn)
    assert lean.has_kernel(case.scheme, scheme_step) and lean.has_kernel(case.plant, nsv_kernels.rk4_tick)
    assert not lean.has_kernel(case.scheme, nsv_kernels.rk4_tick)         # the kernel of another loop
    assert _offers(scn, case)
    sub = build_case(scn)
    sub.scheme = SubclassedNSV(scn.scheme_params, scn.dt, scn.nominal)
    assert not _offers(scn, sub)
    _same(simulate(scn, case=sub), simulate(scn))
    sub = build_case(scn)
    sub.plant = SubclassedPlant(scn.plant_params)
    assert not lean.has_kernel(sub.plant, nsv_kernels.rk4_tick) and not _offers(scn, sub)
    patched = build_case(scn)
    patched.scheme.step = patched.scheme.step                               # replaced on the instance
    assert not _offers(scn, patched)
