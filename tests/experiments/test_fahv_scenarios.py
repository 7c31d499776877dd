"""FAHV scenarios: closed-loop bounds, readings (mass/inertia, hdot source, initial condition), the reproduction
plan, determinism, analysis, extra metrics, plots, bad input.

Stated bounds (docs/assumptions/fahv.md), after the 10 s transient, both schemes: tuned variants (m = 300 data),
nominal and uncertain: |V - V_d| <= 5 ft/s, |h - h_d| <= 5 ft; TP's Cases under the default readings (TP's gains):
nominal |e_V| <= 5 ft/s, |e_h| <= 5 ft; uncertain |e_V| <= 15 ft/s, |e_h| <= 10 ft.
"""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.registry import (build_case, get_scenario, holes, reading_options, readings_in_force,
                                           reproduction, scenario_names)
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import apply_overrides
from mjtestbed.experiments.readings import as_overrides
from mjtestbed.experiments.scenarios.fahv import (CALIBRATED_MODAL_LOADS, filtered_step, mass_params,
                                                 recalibrate, uncertainty_deltas)
from mjtestbed.models.fahv import trim
from mjtestbed.models.fahv_params import TABLE1_ETA, FahvParams
from mjtestbed.render.plots import vehicle_figures
from tests import figures

NAMES = ("fahv-nominal", "fahv-uncertain", "fahv-noisy")
SCHEMES = ("it2-observer-cfb", "luenberger-cfb")


def _run(name, scheme, **changes):
    scn = dataclasses.replace(get_scenario(name), scheme=scheme, **changes)
    return scn, simulate(scn)


def test_scenarios_are_registered_and_declare_units_and_schemes():
    names = scenario_names()
    for n in NAMES:
        assert n in names and n + "-tuned" in names
        scn = get_scenario(n)
        assert scn.schemes == SCHEMES and scn.dt == 0.01 and scn.duration == 100.0
    # default hdot reading: its own sensor, with the V channel's noise (a fourth output)
    case = build_case(get_scenario("fahv-noisy"))
    assert case.noise_std == pytest.approx(np.sqrt([25.0, 100.0, 1e-4, 25.0]))
    assert case.plant.spec.output_units == ("ft/s", "ft", "rad/s", "ft/s")


def test_reference_is_a_critically_damped_filtered_step():
    y, yd, ydd = filtered_step(1000.0, 0.1, 1e-9)
    assert abs(y) < 1e-6 and abs(yd) < 1e-6 and ydd == pytest.approx(10.0, rel=1e-6)
    y, yd, _ = filtered_step(1000.0, 0.1, 100.0)
    assert y == pytest.approx(1000.0, abs=1.0) and abs(yd) < 0.1
    # derivative consistency
    h = 1e-5
    assert (filtered_step(500.0, 0.1, 7.0 + h)[0] - filtered_step(500.0, 0.1, 7.0 - h)[0]) / (2 * h) == \
        pytest.approx(filtered_step(500.0, 0.1, 7.0)[1], rel=1e-6)


@pytest.mark.parametrize("name", ["fahv-nominal-tuned", "fahv-uncertain-tuned"])
@pytest.mark.parametrize("scheme", SCHEMES)
def test_closed_loop_tracking_errors_settle_within_the_stated_bound(name, scheme):
    scn, res = _run(name, scheme)
    assert res.status == "ok", res.reason
    ts = res.timeseries
    m = ts["t"] >= scn.transient
    eV = ts["x"][m, 0] - ts["r"][m, 0]
    eh = ts["x"][m, 1] - ts["r"][m, 2]
    assert np.max(np.abs(eV)) <= 5.0
    assert np.max(np.abs(eh)) <= 5.0
    # the steps settle: V and h at the end are at the commanded values
    assert ts["x"][-1, 0] == pytest.approx(7846.4 + 500.0, abs=2.0)
    assert ts["x"][-1, 1] == pytest.approx(85000.0 + 1000.0, abs=5.0)
    # observer errors stay small (bias under uncertainty: model error in F_gamma, F_alpha)
    est = res.case.analysis.estimation(ts)
    g_hat, g = est["gamma"]
    a_hat, a = est["alpha"]
    assert np.max(np.abs(g_hat - g)[m]) < 2e-4
    assert np.max(np.abs(a_hat - a)[m]) < (0.006 if "nominal" in name else 0.03)
    ex = res.case.analysis.extra(ts, scn)
    json.dumps(ex)
    assert set(ex) >= {"input_range", "time_at_limit_s", "eta_amplitude", "after_transient"}
    assert ex["after_transient"]["h_max_abs_error"] <= 5.0
    assert res.case.analysis.events(ts) == {}


@pytest.mark.parametrize("scheme", SCHEMES)
def test_paper_gains_fly_tp_cases_under_the_default_readings(scheme):
    """Default readings (m = 147.9, Iyy = 86 723: trim alpha 0.031 rad, g_gamma 0.14 1/s; Table 1 start): TP's own
    gains track within the stated bounds after 10 s."""
    for name, bV, bh in (("fahv-nominal", 5.0, 5.0), ("fahv-uncertain", 15.0, 10.0)):
        scn, res = _run(name, scheme)
        assert scn.scheme_params.k_gamma == 4.0 and scn.setup.start == "table1"   # TP's gains and start
        assert res.status == "ok", res.reason
        ts = res.timeseries
        m = ts["t"] >= scn.transient
        assert np.max(np.abs(ts["x"][m, 0] - ts["r"][m, 0])) <= bV
        assert np.max(np.abs(ts["x"][m, 1] - ts["r"][m, 2])) <= bh
    tr = trim(7846.4, 85000.0, scn.plant_params)
    assert np.allclose(tr.eta, TABLE1_ETA, rtol=1e-6)


def test_same_seed_gives_bit_identical_timeseries_and_seed_changes_the_draws():
    runs = [_run("fahv-noisy", "it2-observer-cfb", duration=1.0)[1] for _ in range(2)]
    for k in runs[0].timeseries:
        assert np.array_equal(runs[0].timeseries[k], runs[1].timeseries[k]), k
    scn = get_scenario("fahv-uncertain")
    d0 = uncertainty_deltas(scn)
    assert np.all(np.abs(d0) <= 0.3) and np.ptp(d0) > 0.3
    assert np.array_equal(d0, uncertainty_deltas(scn))
    assert not np.array_equal(d0, uncertainty_deltas(dataclasses.replace(scn, seed=1)))
    assert not np.any(uncertainty_deltas(get_scenario("fahv-nominal")))
    other = _run("fahv-noisy", "it2-observer-cfb", duration=1.0, seed=3)[1]
    assert not np.array_equal(other.timeseries["y"], runs[0].timeseries["y"])


def test_vehicle_plots_are_written(tmp_path):
    scn, res = _run("fahv-nominal-tuned", "it2-observer-cfb", duration=2.0)
    with figures.capture() as figs:
        paths = vehicle_figures(res.case.analysis, res.timeseries, scn, tmp_path)
    assert len(paths) == 4
    for p in paths:
        assert Path(p).suffix == ".png" and Path(p).parent == tmp_path and Path(p).name in figs
        figures.check_png(p, figs[Path(p).name])
        figures.check_axes_have_data(figs[Path(p).name])
    ts = res.timeseries
    t, x, r, u = ts["t"], ts["x"], ts["r"], ts["u"]
    tracking = [f for name, f in figs.items() if "tracking" in name]
    assert len(tracking) == 1
    # V and V_d on one axes, h and h_d on another, and the tracking errors; the applied inputs somewhere
    for ys in ((x[:, 0], r[:, 0]), (x[:, 1], r[:, 2]), (x[:, 0] - r[:, 0],), (x[:, 1] - r[:, 2],)):
        assert figures.axes_drawing(tracking[0], *ys, x=t) is not None
    for i in range(2):
        assert any(figures.axes_drawing(f, u[:, i], x=t) for f in figs.values()), i
    # the observer estimates against the true gamma and alpha
    for i, j in ((0, 2), (1, 3)):
        assert any(figures.axes_drawing(f, ts["sig/x_hat"][:, i], x[:, j], x=t) for f in figs.values()), i


def test_bad_settings_are_refused():
    scn = get_scenario("fahv-nominal")
    with pytest.raises(ConfigError, match="setup.start"):
        apply_overrides(scn, ["setup.start=upside-down"])
    with pytest.raises(ConfigError, match="setup.uncertainty"):
        apply_overrides(scn, ["setup.uncertainty=1.5"])
    with pytest.raises(ConfigError, match="noise_variance"):
        apply_overrides(scn, ["setup.noise_variance=-1,0,0"])
    with pytest.raises(ConfigError, match="setup.hdot_source"):
        apply_overrides(scn, ["setup.hdot_source=radar"])
    with pytest.raises(ConfigError, match="setup.hdot_noise_variance"):
        apply_overrides(scn, ["setup.hdot_noise_variance=-1"])
    with pytest.raises(ConfigError, match="scheme"):
        apply_overrides(scn, ["scheme=pid"])
    with pytest.raises(ConfigError):
        apply_overrides(scn, ["plant_params.h_min=90000"])


def _with(name, **readings):
    scn = get_scenario(name)
    return apply_overrides(scn, as_overrides(reading_options("fahv", readings)))


def test_registered_scenarios_state_their_readings():
    for n in NAMES:
        assert readings_in_force(get_scenario(n)) == {h.name: h.default for h in holes("fahv").values()}
        assert readings_in_force(get_scenario(n + "-tuned")) == {
            "mass_inertia": "m300-i5e5", "hdot_source": "sensor", "initial_condition": "trim-prior"}


def test_mass_readings_reach_the_plant_and_the_controller_model():
    """Each mass/inertia reading sets the plant and the scheme's nominal model alike; the modal loads keep the trim
    eta at Table 1; m300-i86723 keeps m = 300's g_gamma and scales g_q by 5e5 / 86 723."""
    gains = {}
    for name, (m, iyy) in {"m147.9-i86723": (147.9, 86723.0), "m300-i5e5": (300.0, 5e5),
                           "m300-i86723": (300.0, 86723.0)}.items():
        case = build_case(_with("fahv-nominal", mass_inertia=name))
        for p in (case.plant.params, case.scheme.model.p):
            assert (p.mass, p.Iyy) == (m, iyy)
        assert np.allclose(trim(7846.4, 85000.0, case.plant.params).eta, TABLE1_ETA, rtol=1e-6)
        gains[name] = case.scheme.model.gains(7846.4, 85000.0)
    assert gains["m300-i86723"][1] == pytest.approx(gains["m300-i5e5"][1], rel=1e-12)
    assert gains["m300-i86723"][2] == pytest.approx(gains["m300-i5e5"][2] * 5e5 / 86723.0, rel=1e-12)
    assert gains["m147.9-i86723"][1] == pytest.approx(gains["m300-i86723"][1] * 300.0 / 147.9, rel=1e-12)


def _hdot_errors(reading, seconds=2.0):
    scn = dataclasses.replace(_with("fahv-noisy", hdot_source=reading), duration=seconds)
    ts = simulate(scn).timeseries
    true = ts["x"][:, 0] * np.sin(ts["x"][:, 2])
    return ts, ts["sig/hdot_hat"][:, 0] - true, true


def test_hdot_readings_have_the_stated_noise():
    """sensor: hdot error std = the V channel's sigma (5 ft/s); sensor-exact: none; difference: the raw difference
    of h has sqrt(2) sigma_h / dt = 1414 ft/s of noise, the 50 rad/s low-pass leaves ~180 ft/s."""
    _, err, _ = _hdot_errors("sensor")
    assert np.std(err[1:]) == pytest.approx(5.0, rel=0.15)
    _, err, _ = _hdot_errors("sensor-exact", 0.5)
    assert np.max(np.abs(err)) < 1e-9
    ts, err, true = _hdot_errors("difference", 1.0)
    raw = np.diff(ts["y"][:, 1]) / 0.01 - true[1:]
    assert ts["y"].shape[1] == 3
    assert np.std(raw) == pytest.approx(np.sqrt(2.0) * 10.0 / 0.01, rel=0.15)
    assert 100.0 < np.std(err[20:]) < 300.0


def test_initial_condition_readings_start_at_table1_or_trim():
    """table1: TP Table 1's state, alpha_hat(0) = 0.021, theta_k(0) in [-1, 1]; trim: the plant's trim (an
    equilibrium), alpha_hat(0) = trim alpha; trim-prior: theta_k(0) within 1 of the prior theta'_k."""
    case = build_case(get_scenario("fahv-nominal"))
    assert case.x0[3] == 0.021 and case.scheme.observer.alpha_hat == 0.021
    assert np.all(np.abs(case.scheme.fz_bank.theta) <= 1.0)
    for reading in ("trim", "trim-prior"):
        case = build_case(_with("fahv-nominal", initial_condition=reading))
        tr = trim(7846.4, 85000.0, case.plant.params)
        assert np.allclose(case.x0, tr.x) and case.scheme.observer.alpha_hat == tr.alpha
        assert np.max(np.abs(case.plant.derivative(case.x0, tr.u))) < 1e-8
        dev = np.abs(case.scheme.fz_bank.theta - case.scheme.fz_bank.theta_prime)
        assert np.all(dev <= 1.0) if reading == "trim-prior" else np.any(dev > 1.0)


def test_reproduction_plan_covers_every_reading_and_its_findings_read_rows():
    plan = reproduction("fahv")
    used = {(h, r) for row in plan.rows for h, r in row.readings.items()}
    for hole in holes("fahv").values():
        for r in hole.readings:
            assert r.name == hole.default or (hole.name, r.name) in used, (hole.name, r.name)
    n = len(plan.rows)
    for f in plan.findings:
        assert f.evidence and all(0 <= i < n for i in f.evidence)
    fake = [{"status": "diverged", "reason": "diverged at t=1.9800 s: state alpha=0.5", "metrics": {}}] * n
    for f in plan.findings:
        text = f.claim(fake)
        assert isinstance(text, str) and ("departs at 1.98 s" in text or "n/a" in text)
    scn = get_scenario("fahv-nominal")
    extra = {"final": {"V": 8346.0, "h": 85999.0}, "after_transient": {"V_rmse": 0.5, "h_rmse": 0.3},
             "hdot_error_std": 5.0, "time_at_limit_s": {"phi": 0.1, "delta_e": 0.0}}
    ours, paper = plan.compare({"status": "ok", "extra": extra}, scn)
    assert set(paper) <= set(ours) and paper["trim alpha (rad)"] == 0.021
    assert ours["trim alpha (rad)"] == pytest.approx(trim(7846.4, 85000.0, scn.plant_params).alpha)
    assert ours["V step reached (ft/s)"] == pytest.approx(499.6) and ours["h step reached (ft)"] == 999.0
    assert paper["V step reached (ft/s)"] == 500.0 and ours["V RMSE (ft/s)"] == 0.5
    # a departed (or shortened) run compares the trim only and quotes no errors
    ours, paper = plan.compare({"status": "diverged", "extra": extra}, scn)
    assert set(paper) == {"trim alpha (rad)"} and ours["V RMSE (ft/s)"] is None
    ours, paper = plan.compare({"status": "ok", "extra": extra}, dataclasses.replace(scn, duration=20.0))
    assert set(paper) == {"trim alpha (rad)"} and ours["V RMSE (ft/s)"] == 0.5


@pytest.mark.parametrize("mass", sorted(CALIBRATED_MODAL_LOADS))
def test_tabulated_modal_loads_are_the_calibration_bit_for_bit(mass):
    """mass_params takes the default vehicle's calibrated loads from the table: they are recalibrate's, exactly, and
    the trim with them has Table 1's eta."""
    p = dataclasses.replace(FahvParams(), mass=mass, Iyy=86723.0)
    assert recalibrate(p).modal_load_per_CL == CALIBRATED_MODAL_LOADS[mass] == mass_params(mass, 86723.0).modal_load_per_CL
    assert np.allclose(trim(7846.4, 85000.0, mass_params(mass, 86723.0)).eta, TABLE1_ETA, rtol=1e-5, atol=1e-7)
    other = dataclasses.replace(FahvParams(), CL_0=FahvParams().CL_0 * 1.01)      # not the default: calibrated anew
    assert mass_params(mass, 86723.0, other).modal_load_per_CL != CALIBRATED_MODAL_LOADS[mass]
