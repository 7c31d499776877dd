"""Standard signals: every vehicle declares them in its plant's units, any scheme that returns them is scored against
the recorded truth (metrics and figure), and the paper scheme's d_hat is the disturbance in the plant's layout."""

import numpy as np
import pytest

import mjtestbed
from mjtestbed.errors import ConfigError
from mjtestbed.experiments import registry
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.standard import StandardSignal
from tests import figures

# slow, distinct disturbances (d_x, d_y, d_z, d_phi, d_theta, d_psi): a channel taken for another, or a unit off by a
# factor, cannot pass for the truth
AMPLITUDE = (0.5, 1.0, 1.5, 0.2, 0.4, 0.3)
FREQUENCY = (0.5,) * 6


@pytest.mark.parametrize("name", ["quadrotor", "uuv", "fahv", "nsv"])
def test_each_vehicle_declares_its_standard_signals_in_the_units_of_their_truth(name):
    """Each truth is a channel of the vehicle's case, in that channel's unit, and the vehicle's own scheme emits
    every standard signal with one component per truth."""
    signals = mjtestbed.standard_signals(name)
    assert signals and signals == registry.vehicle(name).signals
    case = registry.build_case(registry.get_scenario(registry.first_scenario(name)))
    spec = case.plant.spec
    known = {"d": dict(zip(case.disturbance_names, case.disturbance_units)),
             "x": dict(zip(spec.state_names, spec.state_units))}
    emitted = case.scheme.signals()
    for s in signals:
        assert [known[q.split("/")[0]][q.split("/")[1]] for q in s.truth] == list(s.units), s.name
        assert np.shape(emitted[s.name]) == (len(s.truth),), s.name


def test_a_record_refuses_a_standard_signal_without_a_truth():
    with pytest.raises(ConfigError, match="truth"):
        StandardSignal("d_hat", ("y/z",), ("m",), "world")
    with pytest.raises(ConfigError, match="units"):
        StandardSignal("d_hat", ("d/d_x", "d/d_y"), ("m/s^2",), "world")


class OffsetObserver:
    """A user's scheme: the altitude PD of docs/api.md, and as d_hat the scenario's disturbance formula (Sec. 4:
    cos for x, z, theta; sin for y, phi, psi) plus a known offset per channel: its error is the offset exactly."""

    offset = np.array([0.01, -0.02, 0.03, -0.04, 0.05, -0.06])

    def __init__(self, scenario):
        self.m, self.g = scenario.scheme_params.mass, scenario.scheme_params.gravity
        setup = scenario.setup
        self.amp, self.freq = np.array(setup.disturbance_amplitude), np.array(setup.disturbance_frequency)
        self.d_hat = np.zeros(6)

    def reset(self, t0, y0):
        pass

    def step(self, t, y, ref):
        wt = self.freq * t
        self.d_hat[:] = self.amp * np.where([1, 0, 1, 0, 1, 0], np.cos(wt), np.sin(wt)) + self.offset
        lift = self.m * (self.g - 4 * (y[2] - ref[2]) - 4 * (y[8] - ref[6]))
        return np.array([lift, -y[3] - 0.3 * y[9], -y[4] - 0.3 * y[10], -0.3 * y[11]])

    def signals(self):
        return {"d_hat": self.d_hat}


def test_a_user_scheme_returning_only_d_hat_gets_estimation_metrics_and_the_figure(tmp_path):
    scn = mjtestbed.scenario("quadrotor-tuned", plant="analytic", duration=0.6, transient=0.3,
                             overrides=[f"setup.disturbance_amplitude={','.join(map(str, AMPLITUDE))}"])
    with figures.capture() as figs:
        run = mjtestbed.run(scn, scheme=OffsetObserver, out=tmp_path / "run")
    m = run.metrics
    names = ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")
    std = m["estimation"]["standard"]
    np.testing.assert_allclose([std["rmse_after_transient"][n] for n in names], np.abs(OffsetObserver.offset),
                               rtol=1e-9)
    np.testing.assert_allclose([std["max_abs_after_transient"][n] for n in names], np.abs(OffsetObserver.offset),
                               rtol=1e-9)
    assert m["units"]["standard"] == {"d_x": "m/s^2", "d_y": "m/s^2", "d_z": "m/s^2", "d_phi": "rad/s^2",
                                      "d_theta": "rad/s^2", "d_psi": "rad/s^2"}
    # the paper's analysis (its own coordinates) is skipped, the standard signal is not
    assert "sig/D_hat" in m["skipped"]["estimation"] and "sig/d_hat" not in m["skipped"]["estimation"]
    assert run.timeseries.units["sig/d_hat[2]"] == "m/s^2"          # the vehicle's declaration, for exports
    ts = run.timeseries.arrays
    png = "standard_estimation.png"
    figures.check_png(tmp_path / "run" / png, figs[png])
    after = ts["t"] >= scn.transient             # the right-hand panels: after the transient
    for i in range(6):
        assert figures.axes_drawing(figs[png], ts["sig/d_hat"][after, i], ts["d"][after, i],
                                    x=ts["t"][after]) is not None, i


class WrongShape(OffsetObserver):
    def signals(self):
        return {"d_hat": self.d_hat[:3]}


def test_a_standard_signal_of_another_shape_is_named_not_scored(tmp_path):
    run = mjtestbed.run(mjtestbed.scenario("quadrotor-tuned", plant="analytic", duration=0.2, transient=0.1),
                        scheme=WrongShape, out=tmp_path / "run")
    assert run.metrics["estimation"]["standard"]["rmse_after_transient"] == {}
    assert "sig/d_hat (shape (3,), needs (6,))" in run.metrics["skipped"]["estimation"]


def test_the_paper_scheme_d_hat_is_the_disturbance_in_its_layout_and_units():
    """On the plant of the scheme's own model (eq. (3)), the NNDO and actor's estimate, recorded in the
    disturbance layout, follows d_z and d_psi within a tenth of their RMS after the transient. The channel order of
    the scheme (phi, theta, psi, z, x, y) or a force (m d, 2 kg) instead of an acceleration misses by about their
    RMS (the other channels carry the event-triggered attitude loops' chatter and are not held to a bound)."""
    scn = mjtestbed.scenario("quadrotor-tuned", plant="decoupled", duration=8.0, transient=4.0, overrides=[
        f"setup.disturbance_amplitude={','.join(map(str, AMPLITUDE))}",
        f"setup.disturbance_frequency={','.join(map(str, FREQUENCY))}"])
    res = simulate(scn)
    from mjtestbed.experiments.metrics import compute_metrics

    rmse = compute_metrics(res)["estimation"]["standard"]["rmse_after_transient"]
    ts = res.timeseries
    after = ts["t"] >= scn.transient
    rms = np.sqrt(np.mean(ts["d"][after] ** 2, axis=0))
    names = ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")
    err = np.array([rmse[n] for n in names])
    assert err[2] <= 0.1 * rms[2] and err[5] <= 0.1 * rms[5], (err, rms)
    in_channel_order = ts["sig/d_hat"][:, [3, 4, 5, 2, 0, 1]]
    for wrong in (in_channel_order, scn.scheme_params.mass * ts["sig/d_hat"]):
        miss = np.sqrt(np.mean((wrong - ts["d"])[after] ** 2, axis=0))
        assert miss[2] > 0.5 * rms[2] or miss[5] > 0.5 * rms[5]
    np.testing.assert_allclose(ts["d"][:, 2], AMPLITUDE[2] * np.cos(FREQUENCY[2] * ts["t"]), rtol=1e-12)   # d_z
