"""The loop object of a vehicle's lean path (Case.compiled; experiments/runner.py drives it): a compiled
`run_ticks(k0, k1, *args)` kernel over the case's own buffers, run in chunks. A vehicle subclasses it with its kernel
and the arguments."""

from __future__ import annotations

import numpy as np

from mjtestbed.experiments.lean_kernels import KINDS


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
