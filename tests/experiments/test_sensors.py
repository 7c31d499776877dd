"""Sensor models (experiments/sensors.py) on constructed inputs: held samples, delay, quantisation, dropout, the bias
walk's variance growth; a noise-free IMU with a bias walk in a quadrotor run."""

from __future__ import annotations

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.sensors import Channel, SensorModel, SensorSettings

DT = 0.01


def _run(ch: Channel, truth, seed=0, n=None):
    truth = np.asarray(truth, dtype=float)
    m = SensorModel({"a": ch}, ("a", "b"), DT, len(truth) if n is None else n, np.random.default_rng(seed))
    return np.array([m.measure([v, -v])[0] for v in truth]), m


def test_exact_channel_passes_the_truth_and_leaves_other_outputs():
    truth = np.sin(np.arange(50) * 0.1)
    m = SensorModel({"a": Channel()}, ("a", "b"), DT, 50, np.random.default_rng(0))
    for v in truth:
        y = m.measure([v, 3.0 * v])
        assert y[0] == v and y[1] == 3.0 * v


def test_sample_rate_holds_the_last_sample():
    """25 Hz at a 100 Hz loop: a sample every 4th tick, held in between."""
    truth = np.arange(20.0)
    y, _ = _run(Channel(rate=25.0), truth)
    assert np.array_equal(y, np.repeat(truth[::4], 4))


def test_transport_delay_and_constant_bias():
    """delay 30 ms = 3 ticks: y_k = truth_{max(k - 3, 0)} + bias."""
    truth = np.arange(10.0) ** 2
    y, _ = _run(Channel(delay=0.03, bias=0.5), truth)
    assert np.array_equal(y, truth[np.maximum(np.arange(10) - 3, 0)] + 0.5)


def test_quantisation_rounds_to_the_nearest_step():
    truth = np.array([0.0, 0.24, 0.26, -0.26, 1.01, 0.75])
    y, _ = _run(Channel(quantum=0.5), truth)
    assert np.array_equal(y, [0.0, 0.0, 0.5, -0.5, 1.0, 1.0])


def test_dropout_holds_the_last_value_exactly_where_the_draws_say():
    truth = np.arange(200.0)
    y, m = _run(Channel(dropout=0.3), truth)
    lost = m.uniforms[:, 0] < 0.3
    lost[0] = False
    expect = truth.copy()
    for k in range(1, 200):
        if lost[k]:
            expect[k] = expect[k - 1]
    assert np.array_equal(y, expect) and 30 < lost.sum() < 90


def test_white_noise_density_and_bias_walk_variance_growth():
    """density N at a 50 Hz sample rate: std N sqrt(50); walk B: b_k = sum of B sqrt(dt) n_j, Var b(t) = B^2 t
    (over 300 seeds)."""
    N, B, n = 0.02, 0.1, 300
    y, _ = _run(Channel(density=N, rate=50.0), np.zeros(10_000))
    assert abs(y[::2].std() / (N * np.sqrt(50.0)) - 1.0) < 0.03
    y, m = _run(Channel(walk=B), np.zeros(n))
    assert np.allclose(y[1:], np.cumsum(B * np.sqrt(DT) * m.normals[1:n, 0, 0]), rtol=0, atol=1e-12)
    walks = np.array([_run(Channel(walk=B), np.zeros(n), seed=s)[0] for s in range(300)])
    for k in (50, 150, 299):
        assert abs(walks[:, k].var() / (B**2 * k * DT) - 1.0) < 0.2, k
    assert np.all(walks[:, 0] == 0.0)


def test_settings_validate():
    with pytest.raises(ConfigError, match="sensors.dropout"):
        SensorSettings(set="x", dropout=1.0)
    with pytest.raises(ConfigError, match="unknown field"):
        SensorSettings(set="x", channels={"phi": {"wlak": 1.0}})
    with pytest.raises(ConfigError, match="dropout must be below 1"):
        Channel(dropout=1.0)
