"""The quadrotor's lean path (compiled loop: mj_step on the real model, or the analytic plants' RK4) against the
runner's Python loop: the same numbers bit for bit, the same divergence reasons; other cases take the Python loop."""

from dataclasses import replace

import numpy as np
import pytest

from mjtestbed.experiments.registry import build_case, get_scenario
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import apply_overrides
from tests.experiments.test_lean_loop import _python_path, _same


@pytest.mark.parametrize("name, plant, overrides, duration", [
    ("quadrotor-tuned", "mujoco", ["setup.noise_std=0.002,0.002,0.002,0.001,0.001,0.001"], 1.0),  # noise up front
    ("quadrotor-tuned", "mujoco", ["scheme_params.lift=norm", "plant_params.rotor_thrust_limits=1,7"], 0.5),
    ("quadrotor-tuned", "analytic", ["plant_params.rotor_thrust_limits=1,7",
                                     "scheme_params.attitude_reference_start=zero"], 1.0),     # saturation
    ("quadrotor", "decoupled", ["setup.disturbance_amplitude=0.1,0.1,0.1,0.1,1.0,0.1"], 1.0),
    ("quadrotor", "analytic", [], 2.0),                                  # diverges at 1.853 s (state theta)
])
def test_lean_path_equals_python_loop_bit_for_bit(name, plant, overrides, duration):
    scn = replace(apply_overrides(replace(get_scenario(name), plant=plant), overrides), duration=duration)
    lean = simulate(scn)
    assert build_case(scn).compiled is not None
    _same(lean, _python_path(scn))
    if duration == 2.0:
        assert lean.status == "diverged" and "state theta" in lean.reason


def test_the_plant_after_a_lean_run_is_where_the_python_loop_leaves_it():
    scn = replace(get_scenario("quadrotor-tuned"), duration=0.3)
    lean, py = simulate(scn), _python_path(scn)
    assert lean.case.plant.t == py.case.plant.t
    np.testing.assert_array_equal(lean.case.plant.state(), py.case.plant.state())
    np.testing.assert_array_equal(lean.case.plant.pose()[1], py.case.plant.pose()[1])


def test_actuated_plant_and_frame_callback_take_the_python_loop():
    """An actuator wrapper around the plant has no kernel: the lean path declines; a frame callback (video) runs
    the Python loop with the same numbers."""
    scn = replace(get_scenario("quadrotor-tuned"), duration=0.2)
    frames = []
    res = simulate(scn, frame_callback=lambda t, plant, r, u: frames.append(t), frame_dt=0.05)
    assert len(frames) == 4
    _same(res, simulate(scn))
    act = apply_overrides(scn, ["actuators.coordinates=rotors", "actuators.time_constant=0.01,0.01,0.01,0.01"])
    case = build_case(act)
    assert case.compiled(act, case, None, None, None) is None
