"""The recording and the divergence guard of every compiled loop (the runner's rules, experiments/runner.py) and
the guard's codes.

A loop records tick k (`record`, then its vehicle's own columns), then calls `recorded` (the tick counted; the input
finite; at k = 0 the initial state inside the envelope), steps the plant, then calls `inside` (the new state inside
the envelope; `sensed` adds the next measurement when the outputs are the first states); the first non-OK code ends
the chunk and lean.CompiledLoop.codes names it for the runner.
"""

from __future__ import annotations

import math

from mjtestbed.kernels import njit

OK, INPUT_NOT_FINITE, STATE_OUT, INPUT_OVER_LIMIT, INITIAL_STATE_OUT = 0, 1, 2, 3, 4
KINDS = {INPUT_NOT_FINITE: "input", STATE_OUT: "state", INPUT_OVER_LIMIT: "limit", INITIAL_STATE_OUT: "initial"}


@njit(cache=True)
def row(a, k, v):
    """a[k, :] = v (no view made)."""
    for i in range(v.shape[0]):
        a[k, i] = v[i]


@njit(cache=True, inline="always")
def record(k, t, x, y, u, r, rec):
    """Tick k's time t, state x, measurement y, input u and reference r into rec[0:5] = (t, x, y, u, r), the
    recorder's first arrays (runner.Recorder)."""
    rec[0][k] = t
    row(rec[1], k, x)
    row(rec[2], k, y)
    row(rec[3], k, u)
    row(rec[4], k, r)


@njit(cache=True)
def recorded(k, u, x, env, prog):
    """Tick k counted as recorded (prog[1] = k + 1), then INPUT_NOT_FINITE when an entry of u (the tick's input)
    is not finite; at k = 0 INITIAL_STATE_OUT when the first env.size entries of x leave +/-env; else OK."""
    prog[1] = k + 1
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
