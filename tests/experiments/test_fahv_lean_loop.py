"""The FAHV lean path (fahv_kernels.run_ticks) against the runner's Python loop: the same numbers bit for bit, the
same divergence reasons; a wrapped plant (actuator model) and frame callbacks take the Python loop."""

from dataclasses import replace

import pytest

from mjtestbed.experiments.registry import build_case, get_scenario
from mjtestbed.experiments.runner import Recorder, simulate
from tests.experiments.test_lean_loop import _python_path, _same
from tests.fixtures.record_fahv import CASES
from tests.replay import scenario

_BY_LABEL = {c[0]: c[1:] for c in CASES}


@pytest.mark.parametrize("label, duration", [
    ("tuned-it2", 3.0),                           # IT2 estimator, hdot sensor, trim start
    ("noisy-it2", 2.0),                           # sensor noise on four outputs drawn up front, perturbed plant
    ("noisy-luenberger-lowpass", 2.0),            # baseline, differenced h, measurement low-pass
    ("departing-luenberger", 4.0),                # departs at 3.63 s (state alpha)
])
def test_lean_path_equals_python_loop_bit_for_bit(label, duration):
    scn = scenario(*_BY_LABEL[label], duration)
    lean = simulate(scn)
    assert build_case(scn).compiled is not None
    _same(lean, _python_path(scn))
    if label == "departing-luenberger":
        assert lean.status == "diverged" and "state alpha" in lean.reason


def test_actuated_plant_and_frame_callback_take_the_python_loop():
    scn = replace(get_scenario("fahv-actuated"), duration=0.3)
    case = build_case(scn)
    rec = Recorder(scn.n_ticks, case, case.scheme.signals(), case.scheme.layout)
    assert case.compiled(scn, case, rec, case.plant.output(), None) is None        # a wrapped plant: declined
    frames = []
    tuned = replace(get_scenario("fahv-nominal-tuned"), duration=0.5)
    res = simulate(tuned, frame_callback=lambda t, plant, r, u: frames.append(t), frame_dt=0.1)
    assert len(frames) == 5
    _same(res, simulate(tuned))
