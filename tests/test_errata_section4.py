"""Proofs of the section 4.1-4.5 errata (Lyapunov stability)."""

import numpy as np
import scipy.linalg
import sympy as sp


def test_erratum_e4_3_thm42_strict():
    # Vdot vanishes at the equilibrium for any C1 V with V(0)=0 minimum, e.g. xdot = -x:
    x = sp.Symbol("x", real=True)
    V = x**2 / 2
    vdot = sp.diff(V, x) * (-x)
    assert vdot.subs(x, 0) == 0  # so "Vdot < 0 on all of B_r" is impossible
    assert sp.ask(sp.Q.negative(vdot), sp.Q.nonzero(x))  # strict only away from 0


def test_erratum_e4_4_lyap_eq():
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    Q = np.eye(2)
    # correct equation A'P + PA = -Q, solved by scipy as a X + X a^H = q with a = A'
    P = scipy.linalg.solve_continuous_lyapunov(A.T, -Q)
    assert np.allclose(A.T @ P + P @ A, -Q)
    assert np.all(np.linalg.eigvalsh(P) > 0)
    # Vdot = x'(A'P + PA)x = -x'Qx along xdot = Ax, for random x
    rng = np.random.default_rng(0)
    for xv in rng.normal(size=(5, 2)):
        vdot = (A @ xv) @ P @ xv + xv @ P @ (A @ xv)
        assert np.isclose(vdot, -xv @ Q @ xv)
    # the printed AP + A'P is not symmetric, so it cannot equal -Q
    printed = A @ P + A.T @ P
    assert not np.allclose(printed, printed.T)


def test_erratum_e4_4_1_proof_bound():
    # f(x) = Ax + f1(x) with a cubic f1; check the corrected bound chain numerically on B_r.
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    P = scipy.linalg.solve_continuous_lyapunov(A.T, -np.eye(2))
    beta = np.linalg.eigvalsh(P).max()
    rho = 0.4

    def f1(X):
        return np.vstack([np.zeros(X.shape[1]), -(X[0] ** 3)])

    # ||f1|| = |x1|^3 <= (rho/beta)||x|| holds for ||x||^2 <= rho/beta
    r = np.sqrt(rho / beta)
    rng = np.random.default_rng(1)
    X = rng.normal(size=(2, 4000))
    X *= r * rng.uniform(0, 1, 4000) / np.linalg.norm(X, axis=0)
    nx = np.linalg.norm(X, axis=0)
    assert np.all(np.linalg.norm(f1(X), axis=0) <= rho / beta * nx + 1e-15)
    cross = np.abs(2 * np.einsum("im,ij,jm->m", X, P, f1(X)))
    assert np.all(cross <= 2 * rho * nx**2 + 1e-15)
    F = A @ X + f1(X)
    vdot = 2 * np.einsum("im,ij,jm->m", X, P, F)
    assert np.all(vdot <= -(1 - 2 * rho) * nx**2 + 1e-15)  # negative definite, not positive
    # the printed bound ||f1|| <= (2 rho / beta) x'x does not give the cross-term bound:
    # it allows |2x'Pf1| up to 2*beta*||x||*(2 rho/beta)*||x||^2 = 4 rho ||x||^3, not O(x'x/beta)
    big = 10.0 * r
    assert 4 * rho * big**3 > (2 * rho / beta) * big**2


def test_erratum_e4_5_def12_limit():
    # x_{k+1} = 0.5 x_k: x_k -> 0 as k -> infinity, while "as k -> 0" just gives x_0
    k = sp.Symbol("k", integer=True, nonnegative=True)
    xk = sp.Rational(1, 2) ** k * 3
    assert sp.limit(xk, k, sp.oo) == 0
    assert sp.limit(xk, k, 0) == 3


def test_erratum_e4_5_thm47_norm():
    A = np.array([[0.5, 4.0], [0.0, 0.5]])
    rho = max(abs(np.linalg.eigvals(A)))
    assert np.isclose(rho, 0.5)
    x = np.array([0.0, 1.0])
    assert np.linalg.norm(A @ x) > 4 * np.linalg.norm(x)  # the printed bound fails badly
    assert np.linalg.norm(A, 2) >= rho
    # V = x'Px from the discrete Lyapunov equation decreases at every step
    P = scipy.linalg.solve_discrete_lyapunov(A.T, np.eye(2))  # A'PA - P = -I
    assert np.allclose(A.T @ P @ A - P, -np.eye(2))
    xs = [np.array([0.0, 1.0])]
    for _ in range(30):
        xs.append(A @ xs[-1])
    V = [xk @ P @ xk for xk in xs]
    assert np.all(np.diff(V) < 0)
    norms = [np.linalg.norm(xk) for xk in xs]
    assert norms[1] > norms[0]  # while ||x_k|| itself first grows
