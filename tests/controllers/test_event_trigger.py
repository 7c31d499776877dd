"""The relative-threshold trigger (38)-(39)."""

import numpy as np
import pytest

from mjtestbed.controllers.event_trigger import RelativeThresholdTrigger
from mjtestbed.errors import ConfigError


def test_trigger_holds_between_events_and_fires_on_threshold():
    trig = RelativeThresholdTrigger(np.array([0.1]), np.array([0.05]))
    rng = np.random.default_rng(3)
    u_bar = np.cumsum(rng.normal(scale=0.02, size=500)) + 1.0
    held, fired = [], []
    for v in u_bar:
        held.append(trig.update(np.array([v]))[0])
        fired.append(bool(trig.fired[0]))
    held, fired = np.array(held), np.array(fired)
    assert fired[0]                                      # t_0 = 0 always transmits
    changes = np.flatnonzero(np.diff(held) != 0) + 1
    np.testing.assert_array_equal(changes, np.flatnonzero(fired[1:]) + 1)   # held changes exactly at events
    np.testing.assert_allclose(held[fired], u_bar[fired])                   # events transmit the current value
    # Between events the condition (39) was false at every tick, against the held value.
    for k in np.flatnonzero(~fired):
        assert abs(u_bar[k] - held[k]) < 0.1 * abs(held[k]) + 0.05
    assert 5 < fired.sum() < 400


def test_trigger_rejects_impossible_parameters():
    with pytest.raises(ConfigError, match="rho"):
        RelativeThresholdTrigger(np.array([1.5]), np.array([0.1]))
    with pytest.raises(ConfigError, match="gamma2"):
        RelativeThresholdTrigger(np.array([0.1]), np.array([0.0]))
