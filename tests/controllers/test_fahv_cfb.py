"""FAHV: LMI observer gain (TP Lemma 1, (57), (34)), observer convergence with true model terms, nominal model,
scheme configuration."""

import math
import sys

import numpy as np
import pytest

from mjtestbed.controllers.fahv_cfb import FahvCfbGains, FahvCfbScheme, NominalModel
from mjtestbed.controllers.lmi import (
    G_GAMMA_BOUNDS,
    PAPER_L,
    certificate_for_gain,
    design_observer_gain,
    inequality_34,
    vertex,
)
from mjtestbed.errors import ConfigError
from mjtestbed.models.fahv import FahvPlant, trim
from mjtestbed.models.fahv_params import FahvParams
from mjtestbed.observers.fahv_observer import ReducedOrderObserver, SecondOrderFilter

V0, H0 = 7846.4, 85000.0


@pytest.fixture(scope="module")
def lmi_gain():
    return design_observer_gain()


def test_lmi_is_feasible_and_gain_satisfies_34_at_both_vertices(lmi_gain):
    g = lmi_gain
    assert g.status.startswith("optimal")
    assert np.all(np.linalg.eigvalsh(g.P) > 0)
    assert np.allclose(g.L, np.linalg.solve(g.P, g.R))
    for gg in G_GAMMA_BOUNDS:
        assert inequality_34(g.L, g.P, vertex(gg)) < 0
    # (34) holds across the polytope (convexity), e.g. at the model's nominal g_gamma
    gg_nom = NominalModel(FahvParams()).gains(V0, H0)[1]
    assert G_GAMMA_BOUNDS[0] < gg_nom < G_GAMMA_BOUNDS[1]
    assert inequality_34(g.L, g.P, vertex(gg_nom)) < 0
    assert np.all(g.L > 0)


def test_paper_gain_satisfies_34_with_a_common_certificate():
    c = certificate_for_gain(PAPER_L)
    assert c is not None
    assert max(c.eig34) < 0
    # and a gain with the wrong sign has no certificate
    assert certificate_for_gain((-1.0, 0.0)) is None


def test_lmi_refuses_bad_bounds():
    with pytest.raises(ConfigError):
        design_observer_gain((0.3, 0.1))


def test_lmi_without_cvxpy_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "cvxpy", None)     # import cvxpy raises ImportError
    with pytest.raises(ConfigError, match=r"mjtestbed\[lmi\]"):
        design_observer_gain()
    with pytest.raises(ConfigError, match=r"mjtestbed\[lmi\]"):
        certificate_for_gain(PAPER_L)


def test_second_order_filter_tracks_a_ramp_with_exact_discretisation():
    f = SecondOrderFilter(20.0, 0.9, 0.01)
    f.reset(0.0)
    for k in range(500):
        f.update(0.3 * k * 0.01 + 0.3 * 0.005)   # u held over each step: ramp midpoint
    assert f.x2 == pytest.approx(0.3, rel=5e-3)


def test_hdot_filter_is_exact_on_a_ramp_and_low_passes_noise():
    from mjtestbed.observers.fahv_observer import HdotFilter

    f = HdotFilter(50.0, 0.7, 0.01)
    f.reset(85000.0)
    for k in range(1, 200):
        f.update(85000.0 + 30.0 * k * 0.01)
    assert f.value == pytest.approx(30.0, rel=1e-9)
    r = np.random.default_rng(0)
    g = HdotFilter(10.0, 0.7, 0.01)
    g.reset(0.0)
    out = []
    for v in r.standard_normal(5000):
        g.update(v)
        out.append(g.value)
    assert np.std(out[500:]) < 0.5 * np.sqrt(2) / 0.01     # well below the raw difference quotient's noise


def test_nominal_model_reproduces_the_rigid_plant_at_trim():
    """TP Sec. 3's control-oriented model (eta dropped, small angles, T sin(alpha) dropped) against eqs. (1)-(5)
    of the rigid-only plant at its trim: V' and q' agree to the dropped terms, gamma' to T sin(alpha)/(mV)."""
    p = FahvParams(flexible=False)
    tr = trim(V0, H0, p)
    m = NominalModel(p)
    fV, fg, fa, fq = m.f(V0, H0, 0.0, tr.alpha, tr.phi, tr.delta_e)
    gV, gg, gq = m.gains(V0, H0)
    d = FahvPlant(p).derivative(tr.x, tr.u)
    T = FahvPlant(p).forces(tr.x, tr.u).T
    assert fV + gV * tr.phi == pytest.approx(d[0] + T * (1 - math.cos(tr.alpha)) / p.mass, abs=1e-9)
    assert fq + gq * tr.delta_e == pytest.approx(d[4], abs=1e-12)
    assert fg + gg * tr.alpha == pytest.approx(d[2] - T * math.sin(tr.alpha) / (p.mass * V0), abs=1e-12)
    assert fa == -fg


def test_observer_converges_on_the_nominal_plant_fed_true_model_terms():
    """Closed loop on the nominal plant (tuned baseline keeps it flying); a second observer (27)-(28) gets the true
    F_gamma = gamma' - g alpha, F_alpha = alpha' + g alpha - q and hdot/V = sin(gamma): its error decays as the
    (A - L C) dynamics predict (slow pole ~ g (1 + l_a/l_g) ~ 0.13 1/s)."""
    from mjtestbed.experiments.registry import build_case, get_scenario

    scn = get_scenario("fahv-nominal-tuned")
    import dataclasses
    scn = dataclasses.replace(scn, scheme="luenberger-cfb")
    case = build_case(scn)
    plant, scheme = case.plant, case.scheme
    plant.reset(case.x0)
    y = plant.output()
    scheme.reset(0.0, y)
    model = NominalModel(FahvParams())
    obs = ReducedOrderObserver(PAPER_L, gamma_hat0=0.005, alpha_hat0=case.x0[3] - 0.02)
    dt = scn.dt
    errs = []
    for k in range(4000):
        t = k * dt
        x = plant.state()
        u = scheme.step(t, y, case.reference(t))
        d = plant.derivative(x, plant.saturate(u))
        gg = model.gains(x[0], x[1])[1]
        Fg = d[2] - gg * x[3]
        Fa = d[3] + gg * x[3] - x[4]
        nu = math.sin(x[2]) - obs.gamma_hat
        errs.append((x[2] - obs.gamma_hat, x[3] - obs.alpha_hat))
        obs.step(dt, Fg, Fa, gg, 1.0, x[4], nu)
        plant.step(u, dt)
        y = plant.output()
    e = np.abs(np.array(errs))
    assert e[0, 1] == pytest.approx(0.02, rel=1e-6)
    assert e[-1, 0] < 1e-4 and e[-1, 1] < 2e-3          # after 40 s: e^{-0.13*40} ~ 0.006 of 0.02
    assert e[3000:, 1].max() < e[1000:2000, 1].max()    # decaying


def test_scheme_configuration_is_validated():
    with pytest.raises(ConfigError, match="scheme_params.k_q"):
        FahvCfbGains(k_q=-1.0)
    with pytest.raises(ConfigError, match="filter_alpha"):
        FahvCfbGains(filter_alpha=(0.0, 0.9))
    with pytest.raises(ConfigError, match="V_range"):
        FahvCfbGains(V_range=(9000.0, 7000.0))
    with pytest.raises(ConfigError, match="sensor_filter"):
        FahvCfbGains(sensor_filter=(1.0, 0.0, 1.0))
    with pytest.raises(ConfigError, match="estimator"):
        FahvCfbScheme(FahvCfbGains(), 0.01, estimator="magic")


def test_scheme_output_is_its_command_saturated_to_the_actuator_limits_and_deterministic():
    """u = clip(u_cmd) per channel: equal to the commanded law inside the limits, at the limit outside. Three
    references (small, large negative, large positive errors) drive both inputs to both limits."""
    p = FahvParams()
    lo, hi = np.array([p.phi_limits[0], -p.de_limit]), np.array([p.phi_limits[1], p.de_limit])
    runs = []
    for dV, dh in ((1.0, 1.0), (-300.0, 0.0), (300.0, -500.0), (1.0, 1.0)):
        s = FahvCfbScheme(FahvCfbGains(), 0.01, estimator="it2", rng=np.random.default_rng(5))
        y = np.array([V0, H0, 0.0])
        s.reset(0.0, y)
        u, cmd = [], []
        for k in range(50):
            u.append(s.step(k * 0.01, y, np.array([V0 + dV, 0.0, H0 + dh, 0.0, 0.0])))
            cmd.append(s.signals()["u_cmd"].copy())
        runs.append((np.array(u), np.array(cmd)))
    assert np.array_equal(runs[0][0], runs[3][0])             # deterministic for one rng seed
    u = np.concatenate([r[0] for r in runs])
    cmd = np.concatenate([r[1] for r in runs])
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(cmd))
    np.testing.assert_array_equal(u, np.clip(cmd, lo, hi))
    inside = (cmd > lo) & (cmd < hi)
    assert inside[:, 0].any() and inside[:, 1].any()
    for i in range(2):                                        # each input is driven past both of its limits
        assert np.any(cmd[:, i] < lo[i]) and np.any(cmd[:, i] > hi[i])
        assert np.any(u[:, i] == lo[i]) and np.any(u[:, i] == hi[i])


@pytest.mark.parametrize("estimator", ["nominal", "it2"])
def test_compensating_signals_dissipate_with_the_cross_terms_cancelling(estimator):
    """(44), (48), (52) with zero command-filter error: d/dt 1/2 ||xi||^2 = -k_gamma xi_g^2 - k_alpha xi_a^2
    - k_q xi_q^2, the couplings g_gamma xi_g xi_a and g_alpha xi_a xi_q cancelling pairwise (TP Sec. 5). On the
    first tick after a reset the command filters start at their (unsaturated) inputs, alpha_d = alpha_d0 and
    q_d = q_d0, so the Euler step of the scheme gives xi' itself."""
    g = FahvCfbGains()
    dt = 0.01
    s = FahvCfbScheme(g, dt, estimator=estimator, rng=np.random.default_rng(1))
    y = np.array([V0, H0, 0.0])
    s.reset(0.0, y)
    xi = np.array([0.02, -0.03, 0.015])
    s.xi_g, s.xi_a, s.xi_q = xi
    s.step(0.0, y, np.array([V0, 0.0, H0, 0.0, 0.0]))
    sig = s.signals()
    _, a_d, q_d = sig["virtual"]
    lo, hi = g.alpha_d_limits
    assert lo < a_d < hi and abs(q_d) < g.q_d_max           # the filters' inputs were not limited
    xi_dot = (np.array([s.xi_g, s.xi_a, s.xi_q]) - xi) / dt
    gg = sig["g"][1]
    assert gg > 0.05                                          # the coupling is not negligible (~0.07 1/s)
    dissipation = -(g.k_gamma * xi[0] ** 2 + g.k_alpha * xi[1] ** 2 + g.k_q * xi[2] ** 2)
    assert float(xi @ xi_dot) == pytest.approx(dissipation, rel=1e-9)
    # and each equation on its own (g_alpha = 1)
    np.testing.assert_allclose(xi_dot, [-g.k_gamma * xi[0] + gg * xi[1], -g.k_alpha * xi[1] - gg * xi[0] + xi[2],
                                        -g.k_q * xi[2] - xi[1]], rtol=1e-9)


@pytest.mark.parametrize("estimator", ["nominal", "it2"])
def test_backstepping_errors_dissipate_with_the_coupling_terms_cancelling(estimator):
    """Laws (41), (42), (46), (50) close the loop of the errors (e_gamma, e_alpha, e_q) so that, with the
    observer (27)-(28) driven by the scheme's own estimates F, the control-oriented pitch dynamics
    q' = F_q + g_q delta_e and xi = 0, d/dt 1/2 ||e||^2 = -sum_k k_k e_k^2 - sum_k eta_k e_k tanh(eta_k e_k / kappa):
    the couplings g_gamma e_gamma e_alpha and g_alpha e_alpha e_q cancel between consecutive steps (TP (45), (49),
    (53)). First tick after a reset: the filters start at their inputs (alpha_d = alpha_d0, q_d = q_d0, zero
    derivatives); k_I = 0 and a constant reference keep gamma_d' = 0 with gamma_hat = 0."""
    g = FahvCfbGains(k_I=0.0)
    s = FahvCfbScheme(g, 0.01, estimator=estimator, rng=np.random.default_rng(2))
    y = np.array([V0, H0 + 2.0, 0.01])                        # 2 ft above the reference: gamma_d < 0
    s.reset(0.0, y)
    s.step(0.0, y, np.array([V0, 0.0, H0, 0.0, 0.0]))
    sig = s.signals()
    gh, ah = sig["x_hat"]
    e = np.array(sig["errors"][2:5])
    np.testing.assert_allclose(sig["errors_bar"], e)          # xi = 0
    _, a_d, q_d = sig["virtual"]
    lo, hi = g.alpha_d_limits
    assert lo < a_d < hi and abs(q_d) < g.q_d_max
    assert np.all(np.abs(e) > 1e-4), e                        # every error and so every coupling is active
    _, Fg, Fa, Fq = sig["F_hat"]
    _, gg, gq = sig["g"]
    nu = sig["hdot_hat"][0] / V0 - gh
    obs = ReducedOrderObserver(g.L, gh, ah)
    gh_dot, ah_dot = obs.derivative(Fg, Fa, gg, 1.0, y[2], nu)
    e_dot = np.array([gh_dot, ah_dot, Fq + gq * sig["u_cmd"][1]])   # gamma_d' = alpha_d' = q_d' = 0
    k = np.array([g.k_gamma, g.k_alpha, g.k_q])
    eta = np.array(g.eta_bar[1:])
    expected = -np.sum(k * e**2) - np.sum(eta * e * np.tanh(eta * e / g.kappa))
    assert float(e @ e_dot) == pytest.approx(expected, rel=1e-9)


def test_hdot_source_sensor_takes_the_fourth_output_and_difference_the_altitude():
    """'sensor': the observer's hdot is y[3] as it comes; 'difference': the filtered difference of y[1], which a
    fourth output does not change. alpha_hat0=None starts the observer at TP Table 1's alpha."""
    y0 = np.array([V0, H0, 0.0, 0.0])
    s = FahvCfbScheme(FahvCfbGains(), 0.01, estimator="nominal", hdot_source="sensor")
    d = FahvCfbScheme(FahvCfbGains(), 0.01, estimator="nominal")
    assert s.observer.alpha_hat == pytest.approx(0.021)
    ref = np.array([V0, 0.0, H0, 0.0, 0.0])
    for sch in (s, d):
        sch.reset(0.0, y0)
    s.step(0.0, np.array([V0, H0, 0.0, 123.0]), ref)
    assert s.signals()["hdot_hat"][0] == 123.0
    d.step(0.0, np.array([V0, H0 + 1.0, 0.0, 123.0]), ref)
    assert 0.0 < d.signals()["hdot_hat"][0] < 100.0        # 100 ft/s raw difference, low-passed
    with pytest.raises(ConfigError, match="hdot_source"):
        FahvCfbScheme(FahvCfbGains(), 0.01, hdot_source="radar")
