"""The NNDO (19) with the SPEM (17) on a known plant: a double integrator X'' = G U + D(t)."""

import math

import numpy as np

from mjtestbed.observers.nndo import SerialParallelNNDO
from mjtestbed.observers.rbf import GaussianRBF, diagonal_centres


def test_nndo_converges_to_a_known_disturbance():
    """With v_c = 0 and no actor (Fa = 0) the lumped term of (10) is exactly D, so Dhat must track D."""
    G, c, dt = 0.5, 10.0, 1e-3
    obs = SerialParallelNNDO(p1=[4.0], p2=[5.0], c=[c])
    x1, x2 = np.array([0.2]), np.array([0.0])
    obs.reset(x1, x2)
    errs = []
    for k in range(8000):
        t = k * dt
        d = 0.3 + 0.8 * math.sin(0.5 * t)
        d_hat = obs.measure(x1, x2).copy()
        u = np.array([(-2.0 * x1[0] - 3.0 * x2[0]) / G])      # any stabilising input
        obs.integrate(dt, x2, np.zeros(1), -x2 * 0, G * u, np.zeros(1))
        # The plant (exact for a double integrator over one step with constant input and disturbance).
        a = G * u[0] + d
        x1 = x1 + dt * x2 + 0.5 * dt * dt * a
        x2 = x2 + dt * a
        errs.append(abs(d_hat[0] - d))
    errs = np.array(errs)
    assert errs[:10].max() > 0.25            # starts from Dhat = 0 against D(0) = 0.3
    assert errs[3000:].max() < 0.08          # after 3 s: within |Ddot|/c plus the SPEM coupling
    assert errs[6000:].mean() < 0.05


def test_rbf_basis_values():
    rbf = GaussianRBF(diagonal_centres(6, 3, 2.5), 2.0, channels=2)
    z = np.array([[0.0, 0.0, 0.0], [2.5, 2.5, 2.5]])
    s = rbf.evaluate(z)
    assert s.shape == (2, 6)
    assert np.all((s > 0) & (s <= 1))
    assert s[1, 5] == 1.0                    # at its own centre
    c = diagonal_centres(6, 3, 2.5)
    np.testing.assert_allclose(s[0], np.exp(-np.sum(c**2, axis=1) / 4.0))
