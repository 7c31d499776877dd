"""Wind as scenario fields: --set paths and their errors, the labelled scenarios (recorded wind, compiled = Python
path), and wind off leaving the runs as they were."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.registry import build_case, get_scenario
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import apply_overrides


def test_wind_fields_are_settable_and_validated():
    s = apply_overrides(get_scenario("quadrotor"), ["setup.wind.mean=[1,2,0]", "setup.wind.w20=3",
                                                    "setup.wind.gust.amplitude=0,1,0", "setup.wind.gust.start=2"])
    assert s.setup.wind.mean == (1.0, 2.0, 0.0) and s.setup.wind.gust.start == 2.0 and s.setup.wind.on
    assert not get_scenario("quadrotor").setup.wind.on
    for bad, field in (("setup.wind.gust.shape=square", "gust.shape"), ("setup.wind.w20=-1", "setup.wind"),
                       ("setup.wind.exceedance=0.5", "exceedance"), ("setup.wind.gust.length=0", "gust")):
        with pytest.raises(ConfigError, match=field):
            apply_overrides(s, [bad])


@pytest.mark.parametrize("name, plant", [("quadrotor-wind", "mujoco"), ("quadrotor-wind", "analytic"),
                                         ("fahv-gusts", None), ("nsv-gusts", None)])
def test_labelled_wind_scenarios_record_the_wind_and_both_paths_agree(name, plant):
    scn = get_scenario(name)
    scn = replace(scn, duration=40 * scn.dt, **({"plant": plant} if plant else {}))
    compiled = simulate(scn)
    python = simulate(scn, case=replace(build_case(scn), compiled=None))
    assert compiled.status == "ok"
    wind = compiled.timeseries["sig/wind"]
    assert wind.shape == (scn.n_ticks, 3) and np.abs(wind).max() > 0
    for key in ("x", "u", "sig/wind"):
        np.testing.assert_array_equal(compiled.timeseries[key], python.timeseries[key])
    still = simulate(apply_overrides(scn, ["setup.wind.mean=0,0,0", "setup.wind.w20=0", "setup.wind.exceedance=0",
                                           "setup.wind.gust.amplitude=0,0,0"]))
    assert "sig/wind" not in still.timeseries
    assert not np.array_equal(still.timeseries["x"], compiled.timeseries["x"])
