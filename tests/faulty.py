"""User schemes that raise at a given tick, for the tests of runs that end in an exception (status "error").

`ValueAt500` and `IndexAt500` (`--scheme tests.faulty:ValueAt500`) wrap the scenario's own scheme, as the vehicle
builds it, and raise ValueError / IndexError in step() at tick 500 (the lines named RAISES_AT mark where)."""

from __future__ import annotations

import numpy as np

from mjtestbed.experiments.registry import vehicle

TICK = 500


class _Faulty:
    """The vehicle's scheme for the scenario, delegated to, until step() raises at tick TICK."""

    def __init__(self, scenario):
        self.inner = vehicle(scenario.vehicle).build(scenario).scheme
        self.k = 0

    def reset(self, t0, y0):
        self.k = 0
        self.inner.reset(t0, y0)

    def step(self, t, y, ref):
        if self.k == TICK:
            self.fail()
        self.k += 1
        return self.inner.step(t, y, ref)

    def signals(self):
        return self.inner.signals()


class ValueAt500(_Faulty):
    def fail(self):
        raise ValueError("gain table has no entry for this speed")   # RAISES_AT ValueError


class IndexAt500(_Faulty):
    def fail(self):
        return np.zeros(3)[7]                                         # RAISES_AT IndexError


def raising_line(kind: str) -> int:
    """The line of this file that raises `kind` (ValueError or IndexError)."""
    with open(__file__) as f:
        return next(i for i, line in enumerate(f, 1) if f"# RAISES_AT {kind}" in line)


def factory_raises(scenario):
    """A scheme factory that fails before the run."""
    raise KeyError("gain schedule")                                   # RAISES_AT KeyError
