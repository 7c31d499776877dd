"""mjtestbed.kernels: the cache directory follows every kernel module's source; kernels cache there; matvec."""

import numpy as np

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


def test_python_marked_kernel_is_a_plain_dispatcher():
    from mjtestbed.models import fahv_kernels
    assert not isinstance(fahv_kernels.forces, kernels.Kernel) and isinstance(fahv_kernels.rk4_tick, kernels.Kernel)
