"""The loop object of a vehicle's lean path (Case.compiled; experiments/runner.py drives it): a compiled
`run_ticks(k0, k1, *args)` kernel over the case's own buffers, run in chunks. A vehicle subclasses it with its kernel
and the arguments.

The lean path is chosen by a capability, the kernel interface, not by type: a scheme or plant offers it when its
own class (not a base class) declares `kernel`, the compiled function its tick runs (a staticmethod: a scheme's
scheme_step, a plant's step kernel), and the object holds `kernel_args`, the buffers the compiled loops pass to it
(layout in the class's docstring). A vehicle's loop runs a case whose scheme and plant offer the kernels it calls
(`has_kernel`); a plain-Python scheme or plant, a wrapper, a subclass that does not declare `kernel` itself (it may
have changed what a tick does) or an object whose `step` is replaced on the instance runs on the Python loop.
"""

from __future__ import annotations

import numpy as np

from mjtestbed.experiments.lean_kernels import KINDS


def kernel_of(obj):
    """The compiled function obj's tick runs when obj offers the kernel interface (module docstring), else None."""
    own = vars(type(obj)).get("kernel")
    if isinstance(own, staticmethod):
        own = own.__func__
    return own if own is not None and hasattr(obj, "kernel_args") and "step" not in vars(obj) else None


def wind_or_none(wind: np.ndarray):
    """A plant's wind series (N, 3) for a compiled loop, None when it has no rows: a loop branching on `wind is None`
    then compiles no wind code in still air (numba prunes a branch on an argument that is None)."""
    return wind if wind.shape[0] else None


def has_kernel(obj, kernel) -> bool:
    """True when obj offers the kernel interface of the compiled function `kernel`."""
    return kernel is not None and kernel_of(obj) is kernel


class CompiledLoop:
    """run_ticks returns 0 or a divergence code (lean_kernels; codes: {code: 'input' | 'state' | 'initial' |
    'limit'}) and keeps prog = [tick in progress, ticks recorded] (int64 (2,)) and the plant time pt (1,) current."""

    codes: dict[int, str] = KINDS

    def __init__(self, run_ticks, args: tuple, plant, prog: np.ndarray, pt: np.ndarray):
        self._run_ticks, self._args, self._plant_obj, self.prog, self.pt = run_ticks, args, plant, prog, pt

    def run(self, k0: int, k1: int) -> tuple[int, str]:
        """Ticks k0..k1-1 -> (ticks recorded, '' or the kind of divergence)."""
        code = self._run_ticks(k0, k1, *self._args)
        self._plant_obj.t = float(self.pt[0])
        return int(self.prog[1]), self.codes.get(code, "")

    def progress(self) -> tuple[int, int]:
        """(the tick in progress or last run, ticks recorded)."""
        return int(self.prog[0]), int(self.prog[1])
