"""metrics.json formulas against numbers computed here from first principles, on hand-made timeseries (and on tiny
real runs for the vehicles' extra metrics): RMSE, MSE and max |error| after the transient, event counts, ratios and
minimum inter-event times, bound violations, ours/paper ratios."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.models.base import PlantSpec
from mjtestbed.experiments.registry import build_case, get_scenario
from mjtestbed.experiments.vehicle import Analysis, Case
from mjtestbed.experiments.runner import RunResult, simulate
from mjtestbed.experiments.table import column_unit


def _rms(values) -> float:
    return math.sqrt(math.fsum(v * v for v in values) / len(values))


def _ms(values) -> float:
    return math.fsum(v * v for v in values) / len(values)


# ten ticks of 0.1 s; transient 0.35 s: the window after it is ticks 4..9
T = [0.1 * k for k in range(10)]
ERR = [5.0, -3.0, 2.0, 1.0, -4.0, 3.0, 0.0, -1.0, 2.0, 2.0]          # tracking error of "p"
EST = [0.5, 0.5, -0.5, 0.5, 0.2, -0.1, 0.3, 0.0, -0.2, 0.1]          # estimation error of "d"
EVENTS = {"A": [0, 3, 4, 8], "B": [6], "C": []}                        # ticks with a transmission
U = [[3.0, -1.0], [4.0, 0.0], [0.0, 2.0], [0.0, -6.0], [0.0, 0.0]] * 2  # inputs "a" (N), "b" (N m)


def _hand_result() -> RunResult:
    t = np.array(T)
    ref = np.sin(t)
    truth = np.cos(t)
    ts = {"t": t, "ref": ref, "act": ref + np.array(ERR), "truth": truth, "est": truth + np.array(EST),
          "u": np.array(U)}
    flags = {name: np.isin(np.arange(10), idx) for name, idx in EVENTS.items()}
    analysis = Analysis(tracking=lambda ts: {"p": (ts["act"], ts["ref"])},
                        estimation=lambda ts: {"d": (ts["est"], ts["truth"])},
                        events=lambda ts: flags)
    scn = dataclasses.replace(get_scenario("quadrotor-tuned"), plant="analytic", duration=1.0, dt=0.1,
                              transient=0.35)
    spec = PlantSpec(("p",), ("m",), ("a", "b"), ("N", "N m"), ("p",), ("m",), (1e3,), 0.1)
    case = Case(SimpleNamespace(spec=spec), None, np.zeros(12), None, (), None, (), None, analysis)
    return RunResult(scn, case, ts, "ok", "", wall_time_s=0.25, simulated_s=1.0)


def test_compute_metrics_equals_hand_computed_values():
    m = compute_metrics(_hand_result())
    tr = m["tracking"]
    after = [e for tk, e in zip(T, ERR) if tk >= 0.35]
    assert len(after) == 6
    assert tr["transient_s"] == 0.35
    assert tr["rmse"]["p"] == pytest.approx(_rms(ERR), rel=1e-12)                 # sqrt(73 / 10)
    assert tr["rmse"]["p"] == pytest.approx(math.sqrt(73 / 10), rel=1e-12)
    assert tr["rmse_after_transient"]["p"] == pytest.approx(math.sqrt(34 / 6), rel=1e-12)
    assert tr["max_abs_after_transient"]["p"] == pytest.approx(4.0, rel=1e-12)
    est_after = [e for tk, e in zip(T, EST) if tk >= 0.35]
    assert m["estimation"]["mse_after_transient"]["d"] == pytest.approx(_ms(est_after), rel=1e-12)
    assert m["estimation"]["mse_after_transient"]["d"] == pytest.approx(0.19 / 6, rel=1e-12)
    ev = m["events"]
    assert ev["count"] == {"A": 4, "B": 1, "C": 0}
    assert ev["ratio"] == pytest.approx({"A": 0.4, "B": 0.1, "C": 0.0})
    # A fires at t = 0, 0.3, 0.4, 0.8 s: the shortest gap is 0.1 s; one or no event has no interval
    assert ev["min_interval_s"]["A"] == pytest.approx(0.1, rel=1e-9)
    assert ev["min_interval_s"]["B"] is None and ev["min_interval_s"]["C"] is None
    assert m["inputs"]["rms"] == pytest.approx({"a": math.sqrt(25 / 5), "b": math.sqrt(41 / 5)}, rel=1e-12)
    assert m["inputs"]["peak"] == {"a": 4.0, "b": 6.0}
    assert m["real_time_factor"] == pytest.approx(4.0)
    assert m["duration_s"] == 1.0 and m["dt_s"] == 0.1 and m["status"] == "ok"


def test_units_are_those_the_case_declares_for_its_states_and_disturbances():
    res = _hand_result()
    assert compute_metrics(res)["units"] == {"tracking": {"p": "m"}, "estimation": {"d": "?"}, "standard": {}}
    # an estimate named like a disturbance channel takes the unit the case declares for it
    res.case = dataclasses.replace(res.case, disturbance_names=("d",), disturbance_units=("N m",))
    units = compute_metrics(res)["units"]
    assert units == {"tracking": {"p": "m"}, "estimation": {"d": "N m"}, "standard": {}}
    assert column_unit("estimation.mse_after_transient.d", units) == "(N m)^2"
    with pytest.raises(ConfigError, match="1 disturbance_units for 2 disturbance_names"):
        dataclasses.replace(res.case, disturbance_names=("d", "e"))


def test_an_empty_window_and_a_non_finite_error_give_null():
    res = _hand_result()
    res.scenario = dataclasses.replace(res.scenario, transient=5.0)
    res.timeseries["act"] = res.timeseries["act"].copy()
    res.timeseries["act"][2] = np.nan
    m = compute_metrics(res)
    assert m["tracking"]["rmse_after_transient"]["p"] is None
    assert m["tracking"]["max_abs_after_transient"]["p"] is None
    assert m["tracking"]["rmse"]["p"] is None                       # NaN in the window: null, not a number


# ------------------------------------------------------------------------------- UUV extra (hand-made timeseries)

# Table 2 of the UUV paper (Mathematics 2021, 9, 1144), proposed scheme, scenario 1: steady-state position MSE (m^2)
UUV_S1_TABLE2 = {"x": 0.0048, "y": 0.003, "z": 0.0025}
UUV_S1_TABLE3 = {"chi2_1": 5.18e-5, "chi2_2": 5.26e-7, "chi2_3": 3.97e-5, "chi2_4": 3.06e-5, "chi2_5": 0.0019,
                 "chi2_6": 1.07e-4}


@pytest.fixture(scope="module")
def uuv_case():
    """uuv-s1 with asymmetric prescribed-performance bounds phi1 = 0.5, phi2 = 1 on every axis."""
    base = get_scenario("uuv-s1")
    gains = dataclasses.replace(base.scheme_params, phi1=(0.5, 0.5, 0.5), phi2=(1.0, 1.0, 1.0),
                                rho0=(40.0, 40.0, 40.0))
    scn = dataclasses.replace(base, plant="fossen", scheme_params=gains)
    return scn, build_case(scn).analysis


def _uuv_ts(scn):
    g = scn.scheme_params
    n = 21
    t = np.arange(n, dtype=float)                                  # 0..20 s: t >= 10 s is the steady state
    rng = np.random.default_rng(3)
    rho = np.array([[(r0 - ri) * math.exp(-gi * tk) + ri for r0, ri, gi in zip(g.rho0, g.rho_inf, g.g)]
                    for tk in t])
    # gamma / rho per tick: inside, above phi2, below -phi1, and -0.7 (outside only because phi1 = 0.5 < 0.7)
    frac = np.tile([0.3, 1.2, -0.7, -0.2, 0.7, -0.4, 0.9], 3)[:n]
    gamma = np.stack([frac, np.roll(frac, 1), np.roll(frac, 2)], axis=1) * rho
    r = np.zeros((n, 9))
    r[:, :3] = rng.normal(size=(n, 3)) * 10
    x = np.zeros((n, 12))
    x[:, :3] = r[:, :3] + gamma
    x[:, 6:12] = rng.normal(size=(n, 6))
    omega = np.linspace(0.5, 0.2, n)[:, None]
    chi2_hat = omega * x[:, 6:12] + rng.normal(size=(n, 6)) * 0.01
    events = np.zeros((n, 3), dtype=bool)
    events[[0, 4, 6, 11, 13, 19], :] = True                          # gaps 4, 2, 5, 2, 6 s (ticks 1 s)
    ts = {"t": t, "x": x, "r": r, "u": rng.normal(size=(n, 3)) * 5, "sig/Omega": omega, "sig/chi2_hat": chi2_hat,
          "sig/nu_hat": chi2_hat / omega, "sig/events": events}
    return ts, gamma, rho


def test_uuv_extra_equals_hand_computed_values(uuv_case):
    scn, analysis = uuv_case
    ts, gamma, rho = _uuv_ts(scn)
    ex = analysis.extra(ts, scn)
    ss = ts["t"] >= 10.0
    for i, ax in enumerate("xyz"):
        mse = _ms(gamma[ss, i].tolist())
        assert ex["position_mse_ss"][ax] == pytest.approx(mse, rel=1e-12)
        assert ex["position_mse_ss_over_paper"][ax] == pytest.approx(mse / UUV_S1_TABLE2[ax], rel=1e-12)
        assert ex["max_abs_error_over_bound"][ax] == pytest.approx(np.max(np.abs(gamma[:, i]) / rho[:, i]),
                                                                   rel=1e-12)
    for j in range(6):
        err = ts["sig/chi2_hat"][ss, j] - ts["sig/Omega"][ss, 0] * ts["x"][ss, 6 + j]
        key = f"chi2_{j + 1}"
        assert ex["velocity_estimate_mse_ss_transformed"][key] == pytest.approx(_ms(err.tolist()), rel=1e-12)
        assert ex["velocity_mse_transformed_over_paper"][key] == pytest.approx(
            _ms(err.tolist()) / UUV_S1_TABLE3[key], rel=1e-12)
    # bounds (-phi1 rho, phi2 rho) = (-0.5 rho, rho): fractions 1.2 and -0.7 are outside, 3 of every 7 ticks
    frac = np.tile([0.3, 1.2, -0.7, -0.2, 0.7, -0.4, 0.9], 3)[:21]
    expected_x = int(np.sum((frac >= 1.0) | (frac <= -0.5)))
    assert expected_x == 6
    assert ex["samples_outside_bounds"] == {"x": 6, "y": 6, "z": 6}
    assert ex["events"]["count"] == 6 and ex["events"]["ticks"] == 21
    assert ex["events"]["ratio"] == pytest.approx(6 / 21)
    assert ex["events"]["min_inter_event_s"] == pytest.approx(2.0)
    assert ex["events"]["mean_inter_event_s"] == pytest.approx(19 / 5)


# ------------------------------------------------------------------------- NSV and FAHV extras (tiny real runs)

def _rmse_from(ts_a, ts_b, mask):
    return _rms((np.asarray(ts_a)[mask] - np.asarray(ts_b)[mask]).tolist())


def _tiny_run(name: str, duration: float, transient: float):
    """(scenario, result, timeseries, extra metrics, after-transient mask) of a short real run."""
    scn = dataclasses.replace(get_scenario(name), duration=duration, transient=transient)
    res = simulate(scn)
    assert res.status == "ok", res.reason
    ts = res.timeseries
    return scn, res, ts, res.case.analysis.extra(ts, scn), ts["t"] >= transient


def test_nsv_extra_tracking_and_surface_statistics():
    scn, res, ts, ex, after = _tiny_run("nsv-nominal", 0.4, 0.2)
    deg = math.pi / 180
    u = ts["u"]
    for i in range(3):
        err = ts["x"][:, i] - ts["r"][:, i]
        assert ex["tracking_deg"]["rmse_after_transient"][i] == pytest.approx(
            _rms(err[after].tolist()) / deg, rel=1e-10)
        assert ex["tracking_deg"]["max_abs_after_transient"][i] == pytest.approx(
            np.max(np.abs(err[after])) / deg, rel=1e-12)
        assert ex["surfaces"]["rms_deg"][i] == pytest.approx(_rms(u[:, i].tolist()) / deg, rel=1e-10)
        assert ex["surfaces"]["max_abs_deg"][i] == pytest.approx(np.max(np.abs(u[:, i])) / deg, rel=1e-12)
        sat = ts["sig/saturated"][:, i].astype(bool)
        assert ex["surfaces"]["time_in_saturation_s"][i] == pytest.approx(sat.sum() * scn.dt)
        assert ex["surfaces"]["fraction_in_saturation"][i] == pytest.approx(sat.sum() / len(sat))
    m = compute_metrics(res)
    err0 = ts["x"][:, 0] - ts["r"][:, 0]
    assert m["tracking"]["rmse_after_transient"]["alpha"] == pytest.approx(_rms(err0[after].tolist()), rel=1e-10)
    assert m["tracking"]["rmse"]["alpha"] == pytest.approx(_rms(err0.tolist()), rel=1e-10)


def test_fahv_extra_after_transient_and_time_at_limits():
    scn, _, ts, ex, after = _tiny_run("fahv-nominal", 0.3, 0.1)
    x, r, xh = ts["x"], ts["r"], ts["sig/x_hat"]
    at = ex["after_transient"]
    assert at["V_rmse"] == pytest.approx(_rmse_from(x[:, 0], r[:, 0], after), rel=1e-10)
    assert at["h_rmse"] == pytest.approx(_rmse_from(x[:, 1], r[:, 2], after), rel=1e-10)
    assert at["gamma_obs_rmse"] == pytest.approx(_rmse_from(xh[:, 0], x[:, 2], after), rel=1e-10)
    assert at["alpha_obs_rmse"] == pytest.approx(_rmse_from(xh[:, 1], x[:, 3], after), rel=1e-10)
    assert at["V_max_abs_error"] == pytest.approx(np.max(np.abs(x[after, 0] - r[after, 0])), rel=1e-12)
    p = scn.plant_params
    u = ts["u"]
    at_phi = np.sum((u[:, 0] <= p.phi_limits[0] + 1e-9) | (u[:, 0] >= p.phi_limits[1] - 1e-9))
    at_de = np.sum(np.abs(u[:, 1]) >= p.de_limit - 1e-9)
    assert ex["time_at_limit_s"]["phi"] == pytest.approx(at_phi * scn.dt)
    assert ex["time_at_limit_s"]["delta_e"] == pytest.approx(at_de * scn.dt)
    assert ex["input_range"]["phi"] == [pytest.approx(u[:, 0].min()), pytest.approx(u[:, 0].max())]
