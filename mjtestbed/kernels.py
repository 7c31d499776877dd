"""Numba kernels: the decorator every kernel module uses, an on-disk cache that cannot go stale, a compile notice,
and the array kernels every layer shares (`matvec`, `copy`).

numba keys a cached kernel on its own source file only, so a kernel that calls into an edited kernel module would
load stale machine code. `njit` therefore places the cache (cache=True) in a directory named after a hash of every
`*_kernels.py` module of the package and of this module: any edit of any kernel starts a fresh cache. The directory
lies under $NUMBA_CACHE_DIR, else $XDG_CACHE_HOME (default ~/.cache), as `mjtestbed/kernels-<hash>`; processes
(sweep workers included) share it. The first compilation in a process prints "compiling kernels ..." on stderr. A
kernel is built without the wrappers only a call from Python needs (`Kernel`) and kept as LLVM IR that the compiled
loop linking it optimises and generates once (`_IRLibrary`); the typing of indexing and arithmetic is remembered
across a compile's kernels (`_TypingMemo`; docs/kernels.md, "The cache").
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
from pathlib import Path

import numba
from llvmlite import binding as ll
from numba.core import cgutils, event, sigutils, targetconfig
from numba.core.caching import CompileResultCacheImpl, FunctionCache
from numba.core.codegen import JITCodeLibrary
from numba.core.compiler import Compiler
from numba.core.compiler_lock import global_compiler_lock
from numba.core.registry import CPUDispatcher
from numba.core.types.functions import Function

_ROOT = Path(__file__).resolve().parent


def _source_key() -> str:
    h = hashlib.sha1(Path(__file__).read_bytes())          # this module's kernels (matvec) too
    for p in sorted(_ROOT.rglob("*_kernels.py")):
        h.update(p.relative_to(_ROOT).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "mjtestbed")
    return os.path.join(base, f"kernels-{_source_key()}")


CACHE_DIR = _cache_dir()


class Kernel(CPUDispatcher):
    """A kernel as compiled code calls it: built without numba's CPython wrapper (the code that unboxes Python
    arguments, a large part of compiling a small kernel, and dead weight in a kernel only kernels call). A call
    from Python goes to `py`, the same function built with the wrapper (cached apart); a signature `py` already
    holds is reused here rather than compiled again."""

    py: CPUDispatcher

    def __call__(self, *args, **kwargs):
        return self.py(*args, **kwargs)

    def compile(self, sig):
        with global_compiler_lock:
            args = tuple(sigutils.normalize_signature(sig)[0])
            cres = self.py.overloads.get(args)
            if cres is not None and args not in self.overloads:
                self.add_overload(cres)                 # py's compile registered it with the target context
                return cres.entry_point
            return super().compile(sig)


_LOADS_ENV = re.compile(r"load [^\n]*@\"?_ZN08NumbaEnv")
_IR_KIND = "mjtestbed-ir"


class _IRLibrary(JITCodeLibrary):
    """A Kernel's code library, kept as LLVM IR: numba optimises each library's module and turns it into machine code
    when it is compiled, so a kernel's code was optimised and generated once for itself and again in every kernel
    that links it, while only the outermost (a loop Python calls) is ever run. Here a kernel's module is linked, not
    optimised or generated; the compiled caller that links it does both once for all the code it holds. A kernel
    whose code loads its numba environment (print, an exception built from run-time values) stays a normal library:
    its callers' code finds that environment in the execution engine."""

    _eager = False

    def add_ir_module(self, ir_module):
        # numba's CPUCodeLibrary.add_ir_module, with a look at the text for a load of the environment
        self._raise_if_finalized()
        ir = cgutils.normalize_ir_text(str(ir_module))
        self._eager = self._eager or _LOADS_ENV.search(ir) is not None
        ll_module = ll.parse_assembly(ir)
        ll_module.name = ir_module.name
        ll_module.verify()
        self.add_llvm_module(ll_module)

    def _optimize_final_module(self):
        if self._eager:
            super()._optimize_final_module()

    def _finalize_final_module(self):
        if self._eager:
            return super()._finalize_final_module()
        self._finalize_dynamic_globals()
        self._verify_declare_only_symbols()
        self._finalized = True

    def get_pointer_to_function(self, name):
        if self._eager:
            return super().get_pointer_to_function(name)
        self._ensure_finalized()
        return 0                                     # no machine code: compiled callers link the IR

    @property
    def codegen(self):
        return self._codegen if self._eager else _NoEnvironment(self._codegen)

    def serialize_using_object_code(self):
        if self._eager:
            return super().serialize_using_object_code()
        self._ensure_finalized()
        return (self.name, _IR_KIND, self._final_module.as_bitcode())

    @classmethod
    def load(cls, codegen, state):
        """The library of a cached kernel, from `serialize_using_object_code`'s IR."""
        name, _, bitcode = state
        self = cls(codegen, name)
        self._final_module = ll.parse_bitcode(bitcode)
        self._finalize_final_module()
        return self


class _NoEnvironment:
    """The codegen, as a library kept as IR passes it on: no environment to set (its code is not in the engine)."""

    def __init__(self, codegen):
        self._codegen = codegen

    def __getattr__(self, name):
        return getattr(self._codegen, name)

    def set_env(self, env_name, env):
        pass


class _TypingMemo:
    """Typing of numba's built-in functions (getitem, mul, setitem, ...), remembered while a kernel compiles.

    numba types each call of such a function anew (`Function.get_call_type`), trying its registered templates in turn,
    most of which fail with a formatted error, and it types every indexing again when it lowers it: a cold NSV compile
    resolved 4593 calls, 4300 of them repeats (getitem alone 1383 times, 0.6 ms each). The memo answers a repeat of
    (function, typing context, argument types, keyword types, compile flags) with the signature and implementation key
    the first resolution gave; failures are not remembered (they raise as before). It is installed only while one of
    this module's dispatchers compiles (under numba's compiler lock; functions such a compile calls are typed
    through it too) and keyed on the flags as numba's own overload cache is; any other compile types as numba does."""

    def __init__(self):
        self._memo: dict = {}
        self._flags: dict = {}            # id(flags) -> (flags, index of its values in _values)
        self._values: list[dict] = []
        self._depth = 0
        self._own = None

    def __enter__(self):
        if self._depth == 0:
            original, memo, flags_index = Function.get_call_type, self._memo, self._flags_index

            def get_call_type(fnty, context, args, kws):
                try:
                    key = (fnty, context, tuple(args), tuple(sorted(kws.items())), flags_index())
                    hit = memo.get(key)
                except TypeError:                   # an unhashable argument type: numba's own path
                    return original(fnty, context, args, kws)
                if hit is not None:
                    fnty._impl_keys[hit[0].args] = hit[1]
                    return hit[0]
                sig = original(fnty, context, args, kws)
                memo[key] = (sig, fnty._impl_keys[sig.args])
                return sig

            self._own = Function.__dict__.get("get_call_type")     # None: Function inherits numba's
            Function.get_call_type = get_call_type
        self._depth += 1

    def __exit__(self, *exc):
        self._depth -= 1
        if self._depth == 0:
            if self._own is None:
                del Function.get_call_type
            else:
                Function.get_call_type = self._own
            self._flags.clear()                         # each compile's flags are a new copy

    def _flags_index(self):
        flags = targetconfig.ConfigStack.top_or_none()
        if flags is None:
            return None
        seen = self._flags.get(id(flags))
        if seen is None or seen[0] is not flags:
            values = flags.values()
            index = next((i for i, v in enumerate(self._values) if v == values), None)
            if index is None:
                self._values.append(values)
                index = len(self._values) - 1
            seen = self._flags[id(flags)] = (flags, index)
        return seen[1]


_TYPING_MEMO = _TypingMemo()


class _MemoCompiler(Compiler):
    """numba's pipeline, typing built-in functions through `_TypingMemo`."""

    def compile_extra(self, func):
        with global_compiler_lock, _TYPING_MEMO:
            return super().compile_extra(func)


class _IRCompiler(_MemoCompiler):
    """numba's pipeline, with an `_IRLibrary` for the kernel's code."""

    def compile_extra(self, func):
        self.state.library = _IRLibrary(self.state.targetctx.codegen(), func.__qualname__)
        self.state.library.enable_object_caching()
        return super().compile_extra(func)


class _IRCacheImpl(CompileResultCacheImpl):
    """numba's cache entry of a compile result; one saved as IR comes back as an `_IRLibrary`."""

    def rebuild(self, target_context, payload):
        if payload[0][1] != _IR_KIND:
            return super().rebuild(target_context, payload)
        codegen = target_context.codegen()
        codegen.unserialize_library = lambda state: _IRLibrary.load(codegen, state)   # for this one call
        try:
            return super().rebuild(target_context, payload)
        finally:
            del codegen.unserialize_library


class _IRCache(FunctionCache):
    """A Kernel's on-disk cache (numba's FunctionCache with the entries above)."""

    _impl_class = _IRCacheImpl


def _jit(fn, cache_dir: str, **kwargs):
    old = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = cache_dir
    try:
        # no kernel is a first-class function (no C-callback wrapper)
        disp = numba.njit(**{"no_cfunc_wrapper": True, "pipeline_class": _MemoCompiler, **kwargs})(fn)
        if kwargs.get("no_cpython_wrapper") and kwargs.get("cache"):
            disp._cache = _IRCache(fn)
        return disp
    finally:
        numba.config.CACHE_DIR = old


def njit(*args, python: bool = False, **kwargs):
    """numba.njit (same arguments) with the cache directory above, as a Kernel; python=True: a plain dispatcher
    with the wrapper, for a kernel that Python code calls in a run after compiled code has (an analysis that
    evaluates the model per recorded tick), which as a Kernel would compile twice."""

    def deco(fn):
        if python:
            return _jit(fn, CACHE_DIR, **kwargs)
        kernel = _jit(fn, CACHE_DIR, no_cpython_wrapper=True, pipeline_class=_IRCompiler, **kwargs)
        kernel.__class__ = Kernel
        kernel.py = _jit(fn, os.path.join(CACHE_DIR, "py"), **kwargs)
        return kernel

    return deco(args[0]) if args and callable(args[0]) else deco


class _Notice(event.Listener):
    """Prints the compile notice once per process, when numba starts compiling a kernel of this package (loading
    one from the cache fires no compile event)."""

    said = False

    def on_start(self, ev):
        disp = (ev.data or {}).get("dispatcher")
        module = getattr(getattr(disp, "py_func", None), "__module__", "") or ""
        if not _Notice.said and module.startswith("mjtestbed."):
            _Notice.said = True
            print("compiling kernels (first run after install or change; cached on disk for later runs) ...",
                  file=sys.stderr, flush=True)

    def on_end(self, ev):
        pass


event.register("numba:compile", _Notice())


@njit(cache=True)
def matvec(A, v, out):
    """out (n,) = A (n, m) v (m,), each entry summed over j in order."""
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * v[j]
        out[i] = acc


@njit(cache=True)
def copy(dst, src):
    """dst[i] = src[i] for i < dst.shape[0] (1-D, equal sizes): dst[:] = src without numba's broadcast and the
    compiled shape-error message it brings (a few seconds of first compile)."""
    for i in range(dst.shape[0]):
        dst[i] = src[i]
