"""A scenario whose world models draw from the seed says so (Vehicle.draws), and its seeds do give other runs."""

import dataclasses

import numpy as np
import pytest

from mjtestbed.experiments import registry
from mjtestbed.experiments.runner import simulate


@pytest.mark.parametrize("name, drawn, signal", [("quadrotor-wind", "turbulence", "sig/wind"),
                                                  ("uuv-s1-current", "current", "sig/current"),
                                                  ("nsv-gusts", "turbulence", "sig/wind"),
                                                  ("quadrotor-tuned-sensors", "sensor models", "y")])
def test_the_world_draws_are_declared_and_differ_between_seeds(name, drawn, signal):
    scn = registry.get_scenario(name)
    assert drawn in registry.vehicle(scn.vehicle).draws(scn)
    short = dataclasses.replace(scn, duration=0.2)
    a, b = (simulate(dataclasses.replace(short, seed=s)).timeseries[signal] for s in (0, 1))
    assert not np.array_equal(a, b)
    assert np.array_equal(a, simulate(short).timeseries[signal])          # the same seed, the same draw


def test_a_scenario_without_world_models_draws_nothing_from_them():
    for name in ("quadrotor-tuned", "uuv-s1", "nsv-perturbed-tuned"):
        scn = registry.get_scenario(name)
        assert not {"turbulence", "current", "sensor models"} & set(registry.vehicle(scn.vehicle).draws(scn))
