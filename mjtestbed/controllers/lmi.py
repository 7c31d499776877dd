"""LMI design of the FAHV reduced-order observer gain: TP Lemma 1, LMIs (36)/(57), inequality (34).

Vertices (TP eq. (35)): A_o^(i) = [[0, g], [0, -g]] with g = the upper and the lower bound of g_gamma; C_o = [1, 0].
Find P = P^T > 0 (2x2) and R (2x1) with

    [[-I/4, P], [P, A^(i)T P - C^T R^T + P A^(i) - R C]] < 0,  i = 1, 2          (36), (57)

then L = P^-1 R satisfies (A - L C)^T P + P (A - L C) + 4 P^T P < 0 for every A in the polytope (34), (37).
Solved with cvxpy and a free conic solver (Clarabel, SCS as a fallback), both in the optional extra
mjtestbed[lmi]: the runs use the paper's gain (63), so only a new design needs them. Strict inequalities are imposed
with a margin eps (M <= -eps I, P >= eps I).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjtestbed.errors import ConfigError

C_O = np.array([[1.0, 0.0]])
#: TP Sec. 6.1: bounds of g_gamma and the paper's gain (63).
G_GAMMA_BOUNDS = (0.0244, 0.3496)
PAPER_L = (7.9233, 7.1647)


def vertex(g: float) -> np.ndarray:
    """A_o of TP eq. (31) at g_gamma = g (1/s)."""
    return np.array([[0.0, g], [0.0, -g]])


def inequality_34(L, P, A) -> float:
    """Largest eigenvalue of (A - L C)^T P + P (A - L C) + 4 P^T P (negative: (34) holds)."""
    L = np.asarray(L, dtype=float).reshape(2, 1)
    P = np.asarray(P, dtype=float)
    Acl = A - L @ C_O
    Q = Acl.T @ P + P @ Acl + 4.0 * P.T @ P
    return float(np.max(np.linalg.eigvalsh(0.5 * (Q + Q.T))))


@dataclass(frozen=True)
class ObserverGain:
    """L (2,), P (2, 2), R (2,), solver status and the max eigenvalue of (34) at each vertex (all < 0 if valid)."""

    L: np.ndarray
    P: np.ndarray
    R: np.ndarray
    status: str
    solver: str
    eig34: tuple[float, ...]


def _cvxpy():
    """cvxpy, or a ConfigError saying how to install it."""
    try:
        import cvxpy
    except ImportError:
        raise ConfigError("lmi: the LMI design needs cvxpy; pip install 'mjtestbed[lmi]'") from None
    return cvxpy


def _solve(problem, solvers):
    cp = _cvxpy()

    last = None
    for s in solvers:
        try:
            problem.solve(solver=s)
            if problem.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
                return s
        except cp.error.SolverError as e:   # pragma: no cover - solver availability
            last = e
    if last is not None and problem.status is None:  # pragma: no cover
        raise ConfigError(f"lmi: no solver succeeded ({last})")
    return solvers[-1]


def design_observer_gain(g_bounds=G_GAMMA_BOUNDS, *, eps: float = 1e-6, trace_bound: float = 1.0,
                         solvers=("CLARABEL", "SCS")) -> ObserverGain:
    """Solve LMIs (57) at the vertices g_bounds = (lower, upper) and return L = P^-1 R.

    The LMIs are a feasibility problem; the solution is normalised with trace(P) <= trace_bound (the problem is
    homogeneous-ish in P, R and otherwise unbounded) and the solver's interior point is taken (objective 0).
    """
    cp = _cvxpy()
    lo, hi = (float(v) for v in g_bounds)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ConfigError(f"lmi: g_gamma bounds must satisfy 0 < lower < upper, got {g_bounds}")
    P = cp.Variable((2, 2), symmetric=True)
    R = cp.Variable((2, 1))
    I2 = np.eye(2)
    cons = [P >> eps * I2, cp.trace(P) <= trace_bound]
    for g in (hi, lo):
        A = vertex(g)
        blk = A.T @ P - C_O.T @ R.T + P @ A - R @ C_O
        M = cp.bmat([[-0.25 * I2, P], [P, blk]])
        cons.append(0.5 * (M + M.T) << -eps * np.eye(4))
    prob = cp.Problem(cp.Minimize(0), cons)
    solver = _solve(prob, list(solvers))
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise ConfigError(f"lmi: LMIs (57) infeasible for g_gamma in [{lo}, {hi}] (status {prob.status})")
    Pv, Rv = np.asarray(P.value), np.asarray(R.value)
    L = np.linalg.solve(Pv, Rv).ravel()
    eig = tuple(inequality_34(L, Pv, vertex(g)) for g in (hi, lo))
    if not (np.min(np.linalg.eigvalsh(Pv)) > 0 and max(eig) < 0):
        raise ConfigError(f"lmi: solver {solver} returned a point that fails the check (P eig "
                          f"{np.linalg.eigvalsh(Pv)}, (34) eig {eig})")
    return ObserverGain(L, Pv, Rv.ravel(), str(prob.status), solver, eig)


def certificate_for_gain(L, g_bounds=G_GAMMA_BOUNDS, *, eps: float = 1e-6, trace_bound: float = 1.0,
                         solvers=("CLARABEL", "SCS")) -> ObserverGain | None:
    """A common P > 0 for a given L such that (34) holds at both vertices (Schur form
    [[-I/4, P], [P, (A - LC)^T P + P (A - LC)]] < 0), or None if the LMI is infeasible."""
    cp = _cvxpy()
    L = np.asarray(L, dtype=float).reshape(2, 1)
    P = cp.Variable((2, 2), symmetric=True)
    I2 = np.eye(2)
    cons = [P >> eps * I2, cp.trace(P) <= trace_bound]
    for g in (g_bounds[1], g_bounds[0]):
        Acl = vertex(g) - L @ C_O
        M = cp.bmat([[-0.25 * I2, P], [P, Acl.T @ P + P @ Acl]])
        cons.append(0.5 * (M + M.T) << -eps * np.eye(4))
    prob = cp.Problem(cp.Minimize(0), cons)
    solver = _solve(prob, list(solvers))
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return None
    Pv = np.asarray(P.value)
    eig = tuple(inequality_34(L, Pv, vertex(g)) for g in (g_bounds[1], g_bounds[0]))
    if not (np.min(np.linalg.eigvalsh(Pv)) > 0 and max(eig) < 0):
        return None       # the solver's point does not verify (e.g. SCS 'optimal' on an infeasible problem)
    return ObserverGain(L.ravel(), Pv, (Pv @ L).ravel(), str(prob.status), solver, eig)
