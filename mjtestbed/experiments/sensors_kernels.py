"""The per-tick arithmetic of the sensor models (experiments/sensors.py), compiled."""

from __future__ import annotations

import math

from mjtestbed.kernels import njit


@njit(cache=True)
def sensor_tick(k, truth, idx, period, delay, sw, sb, b0, quantum, p_drop, ring, walk, held, normals, uniforms, out):
    """Tick k's measurement: out = truth (ny,), then for each modelled channel i (output index idx[i]):

    the true value of tick max(k - delay[i], 0) (ring (L, nc): the last L ticks' true values, L > max delay);
    at ticks k = 0 (mod period[i]), a sample: walk[i] += sb[i] normals[k, i, 0] (k > 0), value = delayed +
    b0[i] + walk[i] + sw[i] normals[k, i, 1], rounded to quantum[i] (floor(v / q + 1/2) q; q = 0: none); kept
    in held[i] unless uniforms[k, i] < p_drop[i] (lost: the last value held; the first sample is never lost);
    out[idx[i]] = held[i]."""
    L = ring.shape[0]
    for i in range(idx.shape[0]):
        ring[k % L, i] = truth[idx[i]]
    for j in range(truth.shape[0]):
        out[j] = truth[j]
    for i in range(idx.shape[0]):
        if k % period[i] == 0:
            if k > 0:
                walk[i] += sb[i] * normals[k, i, 0]
            v = ring[max(k - delay[i], 0) % L, i] + b0[i] + walk[i] + sw[i] * normals[k, i, 1]
            if quantum[i] > 0.0:
                v = math.floor(v / quantum[i] + 0.5) * quantum[i]
            if k == 0 or uniforms[k, i] >= p_drop[i]:
                held[i] = v
        out[idx[i]] = held[i]
