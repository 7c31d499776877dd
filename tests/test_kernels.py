"""mjtestbed.kernels: the cache directory follows every kernel module's source; kernels cache there; matvec."""

import os
import subprocess
import sys

import numpy as np
import pytest

from mjtestbed import kernels
from mjtestbed.models import nsv_kernels


def test_cache_key_changes_with_any_kernel_source(tmp_path, monkeypatch):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "x_kernels.py").write_text("def f(): pass\n")
    (tmp_path / "b_kernels.py").write_text("def g(): pass\n")
    (tmp_path / "other.py").write_text("ignored\n")
    monkeypatch.setattr(kernels, "_ROOT", tmp_path)
    key = kernels._source_key()
    (tmp_path / "other.py").write_text("changed, not a kernel module\n")
    assert kernels._source_key() == key
    (tmp_path / "a" / "x_kernels.py").write_text("def f(): return 1\n")
    assert kernels._source_key() != key
    key = kernels._source_key()
    (tmp_path / "kernels.py").write_text("def matvec(): pass\n")          # the module's own kernels count too
    monkeypatch.setattr(kernels, "__file__", str(tmp_path / "kernels.py"))
    assert kernels._source_key() != key


def test_kernels_cache_in_the_keyed_directory():
    assert kernels.CACHE_DIR.endswith("kernels-" + kernels._source_key())
    assert nsv_kernels.rk4_tick.stats.cache_path.startswith(kernels.CACHE_DIR)


def test_matvec():
    rng = np.random.default_rng(0)
    a, v, out = rng.normal(size=(4, 6)), rng.normal(size=6), np.empty(4)
    kernels.matvec(a, v, out)
    np.testing.assert_allclose(out, a @ v, rtol=1e-14)


def test_a_kernel_is_built_without_the_python_wrapper_and_called_from_python_through_its_twin(tmp_path, monkeypatch):
    monkeypatch.setattr(kernels, "CACHE_DIR", str(tmp_path))

    def _twice(a, out):
        for i in range(a.shape[0]):
            out[i] = 2.0 * a[i]

    twice = kernels.njit(cache=True)(_twice)

    def _outer(a, out):
        twice(a, out)
        return out[0]

    outer = kernels.njit(cache=True)(_outer)
    a, out = np.arange(3.0), np.zeros(3)
    assert isinstance(twice, kernels.Kernel) and twice.targetoptions.get("no_cpython_wrapper")
    assert outer(a, out) == 0.0 and list(out) == [0.0, 2.0, 4.0]      # outer's Python call: its twin
    assert len(twice.signatures) == 1 and not twice.py.signatures     # twice compiled once, without the wrapper
    twice(a + 1.0, out)                                                # Python: the twin compiles, same numbers
    assert list(out) == [2.0, 4.0, 6.0] and len(twice.py.signatures) == 1
    # a signature the twin holds first is reused by compiled callers, not compiled again
    b = np.arange(4, dtype=np.float32)
    twice(b, np.zeros(4, dtype=np.float32))
    assert len(twice.py.signatures) == 2 and len(twice.signatures) == 1
    outer(b, np.zeros(4, dtype=np.float32))
    sig = twice.signatures[1]
    assert len(twice.signatures) == 2 and twice.overloads[sig] is twice.py.overloads[sig]


def test_builtin_typing_is_remembered_only_while_a_kernel_compiles(tmp_path, monkeypatch):
    import numba
    from numba.core.types.functions import BaseFunction, Function
    monkeypatch.setattr(kernels, "CACHE_DIR", str(tmp_path))
    memo = kernels._TYPING_MEMO
    calls = {"original": 0}
    original = BaseFunction.get_call_type

    def counted(*args):
        calls["original"] += 1
        return original(*args)

    monkeypatch.setattr(BaseFunction, "get_call_type", counted)      # numba's resolution, counted

    def _mixed(a, b, c, out):          # mixed dtypes, literal and negative indices, each statement repeated
        out[0] = a[0] * b[1] + c[-1]
        out[1] = a[0] * b[1] + c[-1]
        out[2] = a[1] * b[0] - c[0] / a[-1]
        out[3] = a[1] * b[0] - c[0] / a[-1]
        return out[0] + out[3]

    mixed = kernels.njit(_mixed)
    a, b, c = np.array([3, -7], np.int8), np.array([40000, 9], np.uint16), np.array([0.5, -1.25], np.float32)
    got, want = np.zeros(4), np.zeros(4)
    r = mixed(a, b, c, got)
    seen = calls["original"]
    assert 0 < seen and len(memo._memo) > 0 and memo._depth == 0
    assert "get_call_type" not in Function.__dict__                      # numba's own outside a compile
    calls["original"] = 0
    plain = numba.njit(_mixed)                                            # numba without the memo: same types
    assert r == plain(a, b, c, want) and type(r) is type(plain(a, b, c, want)) and got.tobytes() == want.tobytes()
    assert calls["original"] > seen                # the plain compile resolved every repeat itself, the kernel's not
    # the same statements under other flags are typed apart: bounds checking still raises
    @kernels.njit(boundscheck=True)
    def checked(a, i):
        return a[i] * a[0]

    @kernels.njit
    def unchecked(a, i):
        return a[i] * a[0]

    assert unchecked(a, 1) == checked(a, 1) == -21
    with pytest.raises(IndexError):
        checked(a, 5)


def test_python_marked_kernel_is_a_plain_dispatcher():
    from mjtestbed.models import fahv_kernels
    assert not isinstance(fahv_kernels.forces, kernels.Kernel) and isinstance(fahv_kernels.rk4_tick, kernels.Kernel)


_IR_MODULE = '''
from mjtestbed.kernels import njit


@njit(cache=True)
def twice(a, out):
    for i in range(a.shape[0]):
        out[i] = 2.0 * a[i]


@njit(cache=True)
def total(a, out):
    twice(a, out)
    s = 0.0
    for i in range(out.shape[0]):
        s += out[i]
    return s


@njit(cache=True)
def checked(x):
    if x < 0.0:
        raise ValueError("negative", x)     # an exception built from a run-time value: needs the environment
    return x


@njit(cache=True, python=True)
def loop(a, out, x):
    return total(a, out) + checked(x)
'''

_IR_SCRIPT = '''
import sys, numpy as np
sys.path.insert(0, sys.argv[1])
import irdemo_kernels as m
from mjtestbed import kernels
a, out = np.arange(4.0), np.zeros(4)
print("value", m.loop(a, out, 1.5))
try:
    m.loop(a, out, -2.0)
except ValueError as e:
    print("raised", e.args)
libs = [next(iter(k.overloads.values())).library if k.overloads else None for k in (m.twice, m.total, m.checked)]
print("ir", *(None if lib is None else "ir" if isinstance(lib, kernels._IRLibrary) and not lib._eager else "code"
              for lib in libs))
print("hits", sum(m.total.stats.cache_hits.values()), sum(m.loop.stats.cache_hits.values()))
'''


def test_a_kernel_is_kept_as_ir_cached_as_ir_and_linked_by_its_compiled_caller(tmp_path):
    """The kernels' code is generated once, in the loop that links it; a kernel whose code needs its numba
    environment (an exception with a run-time value) stays a normal library; a cached kernel's IR is linked by a
    caller compiled in a later process with the same result."""
    (tmp_path / "irdemo_kernels.py").write_text(_IR_MODULE)
    (tmp_path / "run.py").write_text(_IR_SCRIPT)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}

    def run():
        p = subprocess.run([sys.executable, str(tmp_path / "run.py"), str(tmp_path)], env=env, capture_output=True,
                           text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        return dict(line.split(" ", 1) for line in p.stdout.splitlines())

    first = run()
    assert first["value"] == "13.5"                       # 2 (0 + 1 + 2 + 3) + 1.5
    assert first["raised"] == "('negative', -2.0)"
    assert first["ir"] == "ir ir code"                     # twice, total as IR; checked a normal library
    assert first["hits"] == "0 0"
    loops = list((tmp_path / "cache").rglob("irdemo_kernels.loop-*"))
    assert loops
    for f in loops:                                          # the loop compiles again, its kernels come from disk
        f.unlink()
    second = run()
    assert second["value"] == first["value"] and second["raised"] == first["raised"]
    assert second["hits"] == "1 0"                         # total from disk, with twice's code in it
    assert second["ir"] == "None ir code"


_ALLOC_SCRIPT = '''
import sys
from dataclasses import replace
from numba.core.runtime import rtsys
from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.runner import simulate
for name, short, long in (("quadrotor-tuned", 0.5, 1.0), ("uuv-s1", 1.0, 3.0), ("uuv-s1-current", 1.0, 3.0),
                          ("fahv-nominal", 1.0, 3.0), ("nsv-nominal", 1.0, 3.0), ("nsv-perturbed-tuned", 1.0, 3.0)):
    scn = get_scenario(name)
    simulate(replace(scn, duration=0.2))                         # compiles (or loads) the loop
    counts = []
    for duration in (short, long):
        a0 = rtsys.get_allocation_stats().alloc
        ticks = len(simulate(replace(scn, duration=duration)).timeseries["t"])
        counts.append((ticks, rtsys.get_allocation_stats().alloc - a0))
    print(name, counts[1][0] - counts[0][0], counts[1][1] - counts[0][1])
'''


def test_the_compiled_loops_allocate_nothing_per_tick(tmp_path):
    """numba's allocation count over a run grows with the loop's calls from Python (its arrays are wrapped once
    per call of a chunk of ticks), not with the ticks: an array made per tick would add at least one per tick."""
    (tmp_path / "alloc.py").write_text(_ALLOC_SCRIPT)
    p = subprocess.run([sys.executable, str(tmp_path / "alloc.py")], capture_output=True, text=True, timeout=900,
                       env={**os.environ, "NUMBA_NRT_STATS": "1"})
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines()]
    assert len(rows) == 6
    for name, ticks, allocs in rows:
        assert int(ticks) >= 200, name
        assert int(allocs) <= int(ticks) // 10, f"{name}: {allocs} allocations over {ticks} more ticks"
