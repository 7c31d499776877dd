"""Closed loop of the quadrotor scheme on both plants; determinism; divergence guard; events."""

import dataclasses
import math

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments.metrics import compute_metrics
from mjtestbed.experiments.registry import get_scenario
from mjtestbed.experiments.runner import simulate
from mjtestbed.experiments.scenario import apply_overrides


def _scenario(name="quadrotor-tuned", **changes):
    return dataclasses.replace(get_scenario(name), **changes)


@pytest.fixture(scope="module", params=["mujoco", "analytic"])
def tuned_run(request):
    res = simulate(_scenario(plant=request.param, duration=16.0))
    return res, compute_metrics(res)


def test_closed_loop_meets_the_tracking_bounds(tuned_run):
    res, m = tuned_run
    assert m["status"] == "ok", m["reason"]
    after = m["tracking"]["rmse_after_transient"]
    for axis in ("x", "y", "z"):
        assert after[axis] < 0.05, (axis, after)
    for angle in ("phi", "theta", "psi"):
        assert after[angle] < 0.05, (angle, after)


def test_events_are_sparse_and_never_zeno(tuned_run):
    res, m = tuned_run
    ev = m["events"]
    for ch, count in ev["count"].items():
        assert 0 < count < res.scenario.n_ticks
        assert ev["min_interval_s"][ch] >= res.scenario.dt - 1e-12     # > 0: at most one event per tick
    # The held input changes only at recorded event ticks.
    u, events = res.timeseries["sig/u"], res.timeseries["sig/events"].astype(bool)
    changed = np.any(np.diff(u, axis=0) != 0, axis=0)
    assert changed.all()
    moved = np.diff(u, axis=0) != 0
    assert not np.any(moved & ~events[1:])


def test_nndo_estimation_is_reported_against_ground_truth(tuned_run):
    res, m = tuned_run
    mse = m["estimation"]["mse_after_transient"]
    for ch in ("phi", "theta", "psi", "z", "x", "y"):
        assert np.isfinite(mse[f"D_{ch}"]) and np.isfinite(mse[f"lumped_{ch}"])
    # In the horizontal channels Dhat follows the lumped term of (10) (what (19) estimates: the disturbance plus the
    # attitude-realisation error of U5, U6) much better than the external disturbance alone.
    for ch in ("x", "y"):
        assert mse[f"lumped_{ch}"] < 0.5 * mse[f"D_{ch}"], (ch, mse)
    assert m["paper"]["table2_nndo_mse"]["D_phi"] == 0.0120


def test_same_seed_gives_bit_identical_timeseries():
    scn = apply_overrides(_scenario(plant="mujoco", duration=1.0), ["setup.noise_std=0.001,0.001,0.001,1e-4,1e-4,1e-4"])
    a, b = simulate(scn).timeseries, simulate(scn).timeseries
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    c = simulate(dataclasses.replace(scn, seed=1)).timeseries
    assert not np.array_equal(a["y"], c["y"])


def test_diverging_run_stops_and_keeps_its_data():
    # A plant ten times lighter than the controller's model: the lift overshoots and the vehicle leaves the envelope.
    scn = apply_overrides(_scenario(plant="analytic", duration=20.0), ["plant_params.mass=0.2"])
    res = simulate(scn)
    assert res.status == "diverged"
    assert "diverged at t=" in res.reason and "state" in res.reason
    n = len(res.timeseries["t"])
    assert 10 < n < scn.n_ticks
    assert np.all(np.isfinite(res.timeseries["x"]))
    m = compute_metrics(res)
    assert m["status"] == "diverged" and m["duration_s"] < 20.0


def test_arithmetic_failure_in_the_scheme_is_an_error_not_a_divergence():
    from mjtestbed.experiments.registry import build_case

    scn = _scenario(plant="analytic", duration=1.0)
    case = build_case(scn)
    step = case.scheme.step

    def failing(t, y, ref):
        if t >= 0.25:
            raise ZeroDivisionError("float division by zero")
        return step(t, y, ref)

    case.scheme.step = failing
    res = simulate(scn, case=case)
    assert res.status == "error" and "ZeroDivisionError: float division by zero" in res.reason
    assert "t=0.25" in res.reason and f"{__file__}:" in res.reason and "Traceback" in res.traceback
    assert len(res.timeseries["t"]) == 250


def test_paper_gains_diverge_on_eq1_and_the_attitude_filter_decides():
    """Finding: with the printed sigma = 0.5 the coupled loop diverges within ~2 s; a fast attitude filter
    (sigma_att = 0.05) with the printed sigma_pos = 0.5 stays bounded although it violates Theorem 1's sigma <
    0.222 s (2/sigma - 9 > 0 in (52)) in three channels; a fast position filter with the printed sigma_att diverges."""
    scn = _scenario("quadrotor", plant="analytic", duration=5.0)
    assert 2 / scn.scheme_params.sigma[0] - 9 < 0
    assert simulate(scn).status == "diverged"
    fast_att = simulate(apply_overrides(scn, ["scheme_params.sigma=0.05,0.05,0.05,0.5,0.5,0.5"]))
    assert fast_att.status == "ok", fast_att.reason
    assert np.max(np.abs(fast_att.timeseries["x"][-1000:, 3:5])) < 0.1      # settled attitude
    fast_pos = simulate(apply_overrides(scn, ["scheme_params.sigma=0.5,0.5,0.5,0.05,0.05,0.05"]))
    assert fast_pos.status == "diverged"


def test_printed_gains_are_stable_on_the_decoupled_plant():
    """Eq. (3): each channel driven by its own input. The printed gains that diverge on eq. (1) by ~1.9 s keep
    the decoupled plant bounded; the scheme hands the plant its six channel inputs U (held between events)."""
    res = simulate(_scenario("quadrotor", plant="decoupled", duration=4.0))
    assert res.status == "ok", res.reason
    ts = res.timeseries
    np.testing.assert_array_equal(ts["u"], ts["sig/u"])
    att_err = np.abs(ts["x"][:, 3:5] - ts["sig/r_att"])
    assert np.max(att_err[-500:]) < 0.1 and np.max(att_err[-500:]) < 0.2 * np.max(att_err[:2000])


def _first_ticks(reading: str, ticks: int = 2):
    """The scheme's (r_att, rdot_att, first U) over the first ticks on eq. (1) under a reference_tick0 reading."""
    from mjtestbed.experiments.readings import as_overrides
    from mjtestbed.experiments.registry import holes
    from mjtestbed.experiments.registry import build_case

    scn = apply_overrides(_scenario("quadrotor", plant="analytic"),
                          as_overrides(holes("quadrotor")["reference_tick0"].reading(reading).options))
    case = build_case(scn)
    case.plant.reset(case.x0)
    case.scheme.reset(0.0, case.x0)
    r_att, rdot, u0 = [], [], None
    for k in range(ticks):
        t = k * scn.dt
        y = case.plant.output()
        u = case.scheme.step(t, y, case.reference(t))
        sig = case.scheme.signals()
        r_att.append(sig["r_att"].copy())
        rdot.append(case.scheme.rdot[:2].copy())
        u0 = sig["u"].copy() if u0 is None else u0
        case.plant.step(u, scn.dt, case.disturbance(t))
    return np.array(r_att), np.array(rdot), u0, case


def test_reference_tick0_readings():
    """eq4: r_phi(0), r_theta(0) are (4) with the first inputs U4..U6 and psi(0), so the reference rate stays small;
    zero: the references start at 0 and step to about -1 rad at tick 1, a ~50 rad/s kick of the dirty derivative."""
    r_att, rdot, u, case = _first_ticks("eq4")
    mg, psi0 = 2.0 * 9.8, case.x0[5]
    norm = math.sqrt((u[3] + mg) ** 2 + u[4] ** 2 + u[5] ** 2)
    expected = [math.asin((u[4] * math.sin(psi0) - u[5] * math.cos(psi0)) / norm),
                math.atan((u[4] * math.cos(psi0) + u[5] * math.sin(psi0)) / (u[3] + mg))]
    np.testing.assert_allclose(r_att[0], expected, atol=1e-12)
    assert r_att[0][1] < -0.5 and np.max(np.abs(rdot)) < 1.0
    r_zero, rdot_zero, _, _ = _first_ticks("zero")
    np.testing.assert_array_equal(r_zero[0], [0.0, 0.0])
    assert abs(r_zero[1][1] - r_att[1][1]) < 1e-6 and np.max(np.abs(rdot_zero[1])) > 40.0


@pytest.mark.parametrize("reading,amplitude", [("0.1", 0.1), ("1.0", 1.0)])
def test_d_theta_amplitude_reading_reaches_the_recorded_disturbance(reading, amplitude):
    from mjtestbed.experiments.readings import as_overrides
    from mjtestbed.experiments.registry import holes

    opts = holes("quadrotor")["d_theta_amplitude"].reading(reading).options
    res = simulate(apply_overrides(_scenario("quadrotor", plant="decoupled", duration=0.3), as_overrides(opts)))
    d = res.timeseries["d"]
    assert d[0, 4] == pytest.approx(amplitude)                   # d_theta = A cos(30 t) at t = 0
    assert np.max(np.abs(d[:, 4])) == pytest.approx(amplitude)
    np.testing.assert_allclose(np.max(np.abs(d[:, [0, 1, 2, 3, 5]]), axis=0), 0.1, rtol=1e-3)


def test_every_reading_is_recognised_in_the_config_and_the_plan_is_runnable():
    """Each reading's options, applied to `quadrotor`, are reported back as that reading (config.json); every plan
    row resolves to valid scenarios on plants of its setup, decoupled rows only on eq. (3)."""
    from mjtestbed.experiments.readings import as_overrides
    from mjtestbed.experiments.registry import holes, reading_options, readings_in_force, reproduction

    base = get_scenario("quadrotor")
    assert readings_in_force(base) == {name: h.default for name, h in holes("quadrotor").items()}
    for name, hole in holes("quadrotor").items():
        for r in hole.readings:
            scn = apply_overrides(base, as_overrides(r.options))
            assert readings_in_force(scn)[name] == r.name, (name, r.name)
    plan = reproduction("quadrotor")
    for row in plan.rows:
        opts = reading_options("quadrotor", row.readings)
        scn = apply_overrides(get_scenario(row.setup), as_overrides(opts) + list(row.overrides))
        assert row.plants and set(row.plants) <= set(scn.plants)
        decoupled = opts.get("plant") == "decoupled"
        assert (row.plants == ("decoupled",)) == decoupled, row
    metrics = {"estimation": {"mse_after_transient": {"D_phi": 0.024}}, "paper": base.paper,
               "tracking": {"rmse_after_transient": {"x": 0.03, "y": 0.04, "z": None}},
               "events": {"ratio": {"phi": 0.021}}}
    ours, paper = plan.compare(metrics, base)
    assert set(paper) <= set(ours) and len(paper) == 6
    assert ours["MSE D_phi"] == 0.024 and paper["MSE D_phi"] == 0.0120 and ours["MSE D_x"] is None
    assert ours["events phi (%)"] == pytest.approx(2.1) and ours["position RMSE (m)"] is None


def test_findings_quote_the_finished_rows():
    """The claims read rows as reproduce.json has them (compare's keys and simulated_s under "metrics") and quote
    every row they name: none is left "not run" when all rows are there."""
    from mjtestbed.experiments.registry import reproduction

    plan = reproduction("quadrotor")
    rows = []
    for k, row in enumerate(plan.rows):
        for plant in row.plants:
            paper = {f"MSE {ch}": v for ch, v in get_scenario(row.setup).paper["table2_nndo_mse"].items()}
            ours = {key: 0.5 * v for key, v in paper.items()} | {"events phi (%)": 2.5 + k}
            rows.append({"setup": row.setup, "reading": row.reading_label, "plant": plant, "status": "ok",
                         "metrics": ours | {"simulated_s": 40.0}, "paper_values": paper})
    for f in plan.findings:
        text = f.claim(rows)
        assert "not run" not in text and "no MSEs" not in text and "- %" not in text, text
        assert f.evidence and max(f.evidence) < len(plan.rows)
    assert "ours/paper 0.5-0.5x" in plan.findings[2].claim(rows)
    assert "diverges" in plan.findings[0].claim([dict(r, status="diverged") for r in rows])


def test_bad_overrides_are_refused():
    scn = _scenario()
    with pytest.raises(ConfigError, match="unknown field 'nope'"):
        apply_overrides(scn, ["scheme_params.nope=1"])
    with pytest.raises(ConfigError, match="gamma1"):
        apply_overrides(scn, ["scheme_params.gamma1=0.001"])
    with pytest.raises(ConfigError, match="setup.initial_position"):
        apply_overrides(scn, ["setup.initial_position=1,2"])
    with pytest.raises(ConfigError, match="dt"):
        dataclasses.replace(scn, dt=-1.0)


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_nndo_and_actor_recover_a_constant_disturbance_on_the_true_plant(plant):
    """Hover at a fixed point under constant d_x = 0.3, d_z = 0.2 m/s^2, d_theta = 0.5 rad/s^2 (cos(0 t) channels):
    once the loop settles, F_i and varsigma_i/sigma_i vanish, so (17)-(19) give Fa_i + Dhat_i -> d_i in the directly
    actuated channels (theta; z through the inverse lift). In x the estimate also carries the attitude-realisation
    error of U5, U6 (the residual tilt error times g), a few hundredths of a m/s^2. The event-triggered roll and pitch
    loops chatter (std ~0.5 rad/s^2) and their 2 s means wander by ~0.04 with a period of ~8 s, so the mean is taken
    over one such period (8-16 s)."""
    scn = apply_overrides(_scenario(plant=plant, duration=16.0), [
        "setup.radius=0", "setup.climb_rate=0", "setup.initial_position=0.2,-0.1,0.3",
        "setup.disturbance_frequency=0,0,0,0,0,0", "setup.disturbance_amplitude=0.3,0,0.2,0,0.5,0"])
    ts = simulate(scn).timeseries
    late = ts["t"] >= 8.0
    total = (ts["sig/D_hat"] + ts["sig/actor"])[late].mean(axis=0)   # channels (phi, theta, psi, z, x, y)
    np.testing.assert_allclose(total[[0, 1, 2, 3]], [0.0, 0.5, 0.0, 0.2], atol=0.02)
    np.testing.assert_allclose(total[[4, 5]], [0.3, 0.0], atol=0.06)
    # the standard signal is that sum in the disturbance layout (d_x, d_y, d_z, d_phi, d_theta, d_psi)
    np.testing.assert_array_equal(ts["sig/d_hat"], (ts["sig/D_hat"] + ts["sig/actor"])[:, [4, 5, 3, 0, 1, 2]])
