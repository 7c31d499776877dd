"""Verdicts over random draws: how many seeds judge a setup, and the statistics compare, envelope and reproduce
report over them.

A setup has random draws when its vehicle record declares any for it (Vehicle.draws, read through
registry.draws: sensor noise, random initial weights, a drawn model perturbation); such a setup is judged over
DRAW_SEEDS seeds unless told otherwise, one without draws by one run (more seeds would repeat it exactly).

Over the K runs of a setup: the counts of each verdict (pass, fail, diverged, error), the pass rate k/K with its
95 % Wilson score interval, and each figure as median and interquartile range over the finished runs (status ok)
only: a diverged or errored run is counted, never averaged into a metric.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from mjtestbed.errors import ConfigError

DRAW_SEEDS = 20                       # seeds per setup with random draws, unless --seeds says otherwise
VERDICTS = ("pass", "fail", "diverged", "error")
Z95 = 1.959963984540054               # the standard normal's 97.5 % quantile


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval [lo, hi] of a proportion k/n (Wilson, J. Am. Stat. Assoc. 22, 1927; without
    continuity correction, method 3 of Newcombe, Stat. Med. 17, 1998): centre (p + z^2/2n) / (1 + z^2/n),
    half-width z sqrt(p (1 - p)/n + z^2/4n^2) / (1 + z^2/n), p = k/n. z = 1.96: 95 %."""
    if not (isinstance(n, int) and isinstance(k, int) and n >= 1 and 0 <= k <= n):
        raise ConfigError(f"wilson: needs 0 <= k <= n and n >= 1, got k={k!r}, n={n!r}")
    p, z2 = k / n, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return (0.0 if k == 0 else centre - half), (1.0 if k == n else centre + half)   # exact ends, no rounding


def spread(values: Iterable) -> dict:
    """{'median', 'q1', 'q3', 'n'} of the finite numbers among values (None elsewhere: n counts them); median and
    quartiles by linear interpolation (numpy.percentile's default)."""
    v = np.array([x for x in values if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)],
                 dtype=float)
    if not v.size:
        return {"median": None, "q1": None, "q3": None, "n": 0}
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "n": int(v.size)}


def counts(verdicts: Sequence[str]) -> dict[str, int]:
    """{'pass', 'fail', 'diverged', 'error'} counts of the runs' verdicts (another verdict: ConfigError)."""
    out = dict.fromkeys(VERDICTS, 0)
    for v in verdicts:
        if v not in out:
            raise ConfigError(f"verdict: {v!r} is not one of {', '.join(VERDICTS)}")
        out[v] += 1
    return out


def pass_rate(verdicts: Sequence[str]) -> dict:
    """{'n', 'counts', 'pass_rate', 'ci95': [lo, hi], 'verdict'} over the runs of one setup. verdict: 'pass' only
    when every run passes (the setup meets its requirements only if every counted draw does); the runs' common
    verdict when they share one ('diverged', 'error'); else 'fail'."""
    c = counts(verdicts)
    n = len(verdicts)
    if n == 0:
        return {"n": 0, "counts": c, "pass_rate": None, "ci95": None, "verdict": "fail"}
    return {"n": n, "counts": c, "pass_rate": c["pass"] / n, "ci95": list(wilson(c["pass"], n)),
            "verdict": next((v for v in VERDICTS if c[v] == n), "fail")}


def rate_text(summary: dict) -> str:
    """'pass 12/20 (60 %, 95 % CI 39-78 %)', with ', 3 diverged, 1 error' where there are any; the verdict and
    '(1 run)' for a single run."""
    n, c = summary["n"], summary["counts"]
    if not n:
        return "no runs"
    if n == 1:
        return f"{next(v for v in VERDICTS if c[v])} (1 run)"
    lo, hi = summary["ci95"]
    text = f"pass {c['pass']}/{n} ({100 * summary['pass_rate']:.0f} %, 95 % CI {100 * lo:.0f}-{100 * hi:.0f} %)"
    rest = [f"{c[v]} {'failed' if v == 'fail' else v}" for v in VERDICTS[1:] if c[v]]
    return text + (", " + ", ".join(rest) if rest else "")


def spread_text(s: dict | None, spec: str = ".4g") -> str:
    """'median [q1, q3]' (one value when n is 1 or the quartiles coincide; '-' without finished runs)."""
    if not s or s.get("median") is None:
        return "-"
    if s["n"] == 1 or s["q1"] == s["q3"]:
        return format(s["median"], spec)
    return f"{s['median']:{spec}} [{s['q1']:{spec}}, {s['q3']:{spec}}]"


def seed_count(draws: Sequence[str], seeds: int | None) -> int:
    """How many seeds judge a setup: seeds when given (a positive integer), else DRAW_SEEDS with random draws and 1
    without."""
    if seeds is None:
        return DRAW_SEEDS if draws else 1
    if not isinstance(seeds, int) or isinstance(seeds, bool) or seeds < 1:
        raise ConfigError(f"--seeds: must be a positive integer, got {seeds!r}")
    return seeds


def identical(arrays: Sequence[dict]) -> bool:
    """Whether two or more runs' timeseries ({name: array}) are all identical, bit for bit."""
    if len(arrays) < 2:
        return False
    first = arrays[0]
    return all(a.keys() == first.keys() and all(np.array_equal(a[k], first[k], equal_nan=True) for k in first)
               for a in arrays[1:])
