"""mjtestbed: observer-based robust/adaptive controllers from four papers, held against physics."""

import os

# Offscreen EGL unless the user chose a backend; must be set before mujoco/dm_control are imported.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"

from mjtestbed.api import (Run, Timeseries, compare, describe, load, register_plant, register_scheme, run,  # noqa: E402
                           save_scenario, scenario, scenario_from_file, standard_signals)
from mjtestbed.controllers.base import Scheme  # noqa: E402
from mjtestbed.errors import ConfigError, UserCodeError  # noqa: E402
from mjtestbed.experiments.vehicle import register_scenario, register_vehicle  # noqa: E402
from mjtestbed.models.base import Plant, PlantSpec  # noqa: E402

__all__ = ["scenario", "scenario_from_file", "save_scenario", "run", "load", "compare", "describe", "Run", "Timeseries", "Plant", "PlantSpec", "Scheme",
           "ConfigError", "UserCodeError", "register_scheme", "register_plant", "register_scenario",
           "register_vehicle",
           "standard_signals", "__version__"]
