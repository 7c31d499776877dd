"""The divergence guard of every compiled loop (the runner's rule, experiments/runner.py) and its codes.

A loop records tick k, then calls `recorded` (the input finite; at k = 0 the initial state inside the envelope),
steps the plant, then calls `inside` (the new state inside the envelope; `sensed` adds the next measurement when the
outputs are the first states); the first non-OK code ends the chunk and
lean.CompiledLoop.codes names it for the runner.
"""

from __future__ import annotations

import math

from mjtestbed.kernels import njit

OK, INPUT_NOT_FINITE, STATE_OUT, INPUT_OVER_LIMIT, INITIAL_STATE_OUT = 0, 1, 2, 3, 4
KINDS = {INPUT_NOT_FINITE: "input", STATE_OUT: "state", INPUT_OVER_LIMIT: "limit", INITIAL_STATE_OUT: "initial"}


@njit(cache=True)
def recorded(k, u, x, env):
    """INPUT_NOT_FINITE when an entry of u (the tick's input) is not finite; at k = 0 INITIAL_STATE_OUT when the
    first env.size entries of x leave +/-env; else OK."""
    for i in range(u.shape[0]):
        if not math.isfinite(u[i]):
            return INPUT_NOT_FINITE
    if k == 0:
        for i in range(env.shape[0]):
            if not abs(x[i]) <= env[i]:
                return INITIAL_STATE_OUT
    return OK


@njit(cache=True)
def inside(x, env):
    """STATE_OUT when one of the first env.size entries of x leaves +/-env (or is NaN), else OK."""
    for i in range(env.shape[0]):
        if not abs(x[i]) <= env[i]:
            return STATE_OUT
    return OK


@njit(cache=True)
def sensed(k, x, y, env, std, noise):
    """After the plant step of tick k: `inside`, then the next measurement of a plant whose outputs are its first
    y.size states, y = x[:ny] + std * noise[k + 1] (noise has 0 rows when noise-free)."""
    code = inside(x, env)
    if code != OK:
        return code
    for i in range(y.shape[0]):
        y[i] = x[i] + std[i] * noise[k + 1, i] if noise.shape[0] else x[i]
    return OK
