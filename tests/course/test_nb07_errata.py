"""Proofs of the 4.6.4 errata (visual servoing)."""

from functools import cache

import numpy as np
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.lyapunov import difference
from nlctrl_helpers.course.nb07_visual_servoing.servoing import (
    pinv_control,
    range_projector,
    target_points,
)
from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import (
    finite_difference_jacobian,
    image_jacobian,
    jacobian_partitions,
    project,
)


def _stack_matches_camera(printed):
    P = target_points(4)
    s, r = project(P)
    fd = finite_difference_jacobian(P)  # the true 2N x 6 Jacobian of the features
    blocks = [jacobian_partitions(s[2 * i], s[2 * i + 1], r[i]) for i in range(4)]
    if printed:  # rows [L_{i,a}, L_{i+1,a}], the last [L_{N,a}, L_{N,a}]
        L = np.vstack([np.hstack([blocks[i][0], blocks[min(i + 1, 3)][0]]) for i in range(4)])
    else:
        L = np.vstack([np.hstack([La, Lb]) for La, Lb in blocks])
    return L.shape == fd.shape and bool(np.max(np.abs(L - fd)) < 1e-6)


def printed_4_6_4_stacked():
    return _stack_matches_camera(True)


def corrected_4_6_4_stacked():
    return _stack_matches_camera(False)


def test_erratum_e4_6_4_stacked():
    assert printed_4_6_4_stacked() is False and corrected_4_6_4_stacked() is True
    # real points: the finite-difference Jacobian of the stacked features is [L_ia, L_ib]
    P = target_points(4)
    s, r = project(P)
    fd = finite_difference_jacobian(P)
    assert fd.shape == (8, 6)  # 2N x 6, not N x 6
    blocks = [jacobian_partitions(s[2 * i], s[2 * i + 1], r[i]) for i in range(4)]
    stacked = np.vstack([np.hstack([La, Lb]) for La, Lb in blocks])
    assert np.allclose(stacked, image_jacobian(s, r))
    assert np.max(np.abs(fd - stacked)) < 1e-7
    # the printed matrix [L_{i,a}, L_{i+1,a}] (last row [L_{N,a}, L_{N,a}]) is a different map
    printed = np.vstack([np.hstack([blocks[i][0], blocks[min(i + 1, 3)][0]]) for i in range(4)])
    assert np.max(np.abs(printed - fd)) > 0.5
    # it has no rotational columns: it predicts the wrong feature rate for a pure rotation
    u = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    assert np.allclose(fd @ u, stacked @ u, atol=1e-7)
    assert not np.allclose(printed @ u, fd @ u, atol=1e-2)


def _expansion_holds(cross):
    n = 3
    s = sp.Matrix(sp.symbols(f"s1:{n + 1}", real=True))
    st = sp.Matrix(sp.symbols(f"t1:{n + 1}", real=True))
    Lb = sp.Matrix(sp.symbols(f"l1:{n + 1}", real=True))
    V_next = ((s + Lb - st).T * (s + Lb - st))[0]
    try:
        c = cross(s, st)
    except sp.ShapeError:  # the product is not defined
        return False
    rest = (s.T * s + 2 * Lb.T * (s - st) + Lb.T * Lb + st.T * st)[0]
    return sp.expand(V_next - (rest - 2 * c[0])) == 0


def printed_4_6_4_transpose():  # - 2 s_k s*
    return _expansion_holds(lambda s, st: s * st)


def corrected_4_6_4_transpose():  # - 2 s_k' s*
    return _expansion_holds(lambda s, st: s.T * st)


def test_erratum_e4_6_4_transpose():
    assert printed_4_6_4_transpose() is False and corrected_4_6_4_transpose() is True
    n = 3
    s = sp.Matrix(sp.symbols(f"s1:{n + 1}", real=True))
    st = sp.Matrix(sp.symbols(f"t1:{n + 1}", real=True))  # s*
    Lb = sp.Matrix(sp.symbols(f"l1:{n + 1}", real=True))  # Lbar
    V_next = ((s + Lb - st).T * (s + Lb - st))[0]
    corrected = (s.T * s + 2 * Lb.T * (s - st) + Lb.T * Lb - 2 * s.T * st + st.T * st)[0]
    assert sp.expand(V_next - corrected) == 0
    # the printed product s_k s* of two column vectors does not exist
    try:
        s * st
    except sp.ShapeError:
        pass
    else:  # pragma: no cover
        raise AssertionError("s s* should not be defined")


def _pinv_prediction(order):
    """Is Lbar = L u dT equal to -gamma (order) e for the pseudo-inverse law? (2N = 8)"""
    rng = np.random.default_rng(1)
    L, e, gamma, dT = rng.normal(size=(8, 6)), rng.normal(size=8), 0.7, 0.1
    Lbar = L @ pinv_control(L, e, gamma, dT) * dT
    M = order(L, np.linalg.pinv(L))
    return M.shape[1] == e.size and bool(np.allclose(Lbar, -gamma * M @ e))


def printed_4_6_4_pinv():  # Lbar = -gamma L^+ L e
    return _pinv_prediction(lambda L, Lp: Lp @ L)


def corrected_4_6_4_pinv():  # Lbar = -gamma L L^+ e
    return _pinv_prediction(lambda L, Lp: L @ Lp)


def test_erratum_e4_6_4_pinv_order():
    assert printed_4_6_4_pinv() is False and corrected_4_6_4_pinv() is True
    rng = np.random.default_rng(1)
    dT = 0.1
    for n_points, gamma in [(3, 0.5), (4, 1.0), (6, 1.7)]:
        L = rng.normal(size=(2 * n_points, 6))
        e = rng.normal(size=2 * n_points)
        u = pinv_control(L, e, gamma, dT)
        Lbar = L @ u * dT
        Pi = range_projector(L)
        assert np.allclose(Lbar, -gamma * Pi @ e)
        assert np.allclose(Pi, Pi.T) and np.allclose(Pi @ Pi, Pi)  # orthogonal projector
        check = Pi.T @ (2 * np.eye(2 * n_points) - gamma * Pi)
        assert np.allclose(check, (2 - gamma) * Pi)
        lhs = Lbar @ (Lbar + 2 * e)
        assert np.isclose(lhs, -gamma * (2 - gamma) * np.linalg.norm(Pi @ e) ** 2)
        assert np.isclose(lhs, -gamma * e @ check @ e)
        assert lhs < 0
        Lp_L = np.linalg.pinv(L) @ L  # the printed order: 6 x 6
        assert Lp_L.shape == (6, 6)
        if n_points != 3:
            assert Lp_L.shape[1] != e.size  # cannot multiply e
        else:  # square invertible L: both orders give I, the notes' special case is right
            assert np.allclose(Lp_L, np.eye(6)) and np.allclose(Pi, np.eye(6))


def _camera_projector():
    L = image_jacobian(*project(target_points(5)))  # 10 x 6, a real camera
    return L, range_projector(L)


def printed_4_6_4_pd():  # some gamma in (0, 2) makes (2 - gamma) L L^+ positive definite
    L, Pi = _camera_projector()
    null = scipy.linalg.null_space(L.T)  # v with L'v = 0, so Pi v = 0 and v'(2-g)Pi v = 0
    return null.shape[1] == 0 and np.linalg.matrix_rank(L) == L.shape[0]


def corrected_4_6_4_pd():  # never: rank <= 6 < 10; the decrease holds iff L'e != 0
    L, Pi = _camera_projector()
    null = scipy.linalg.null_space(L.T)
    e_stuck = null[:, 0]
    rng = np.random.default_rng(5)
    e_ok = rng.normal(size=10)
    lbar_ok = L @ pinv_control(L, e_ok, 1.0, 0.05) * 0.05
    return (
        null.shape[1] == 4
        and np.allclose(Pi @ e_stuck, 0, atol=1e-10)
        and bool(lbar_ok @ (lbar_ok + 2 * e_ok) < 0)
    )


def test_erratum_e4_6_4_pd_claim():
    assert printed_4_6_4_pd() is False and corrected_4_6_4_pd() is True
    rng = np.random.default_rng(3)
    dT = 0.05
    L = image_jacobian(*project(target_points(5)))  # 10 x 6, a real camera
    Pi = range_projector(L)
    for gamma in (0.1, 1.0, 1.9):
        eig = np.linalg.eigvalsh((2 - gamma) * Pi)
        assert np.sum(eig < 1e-10) == 4  # 2N - 6 zero eigenvalues: never positive definite
        assert np.allclose(eig[eig > 1e-10], 2 - gamma)
    # an error orthogonal to range(L): no input decreases V of the linear model
    e = (np.eye(10) - Pi) @ rng.normal(size=10)
    assert np.linalg.norm(e) > 0.1 and np.allclose(L.T @ e, 0, atol=1e-12)
    for _ in range(200):
        Lbar = L @ rng.normal(scale=3.0, size=6) * dT
        assert Lbar @ (Lbar + 2 * e) >= -1e-12
        assert np.isclose(Lbar @ (Lbar + 2 * e), Lbar @ Lbar)
    # and the pseudo-inverse law does nothing there
    assert np.allclose(pinv_control(L, e, 1.0, dT), 0, atol=1e-10)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_6_4_lemma():
    """The condition at every step gives e_k -> 0: here V_k -> V_0 prod (1 - 2^-(k+2))^2.

    prod (1 - a_k) >= 1 - sum a_k = 1/2 for a_k = 2^-(k+2) (sum 1/2), so V_k >= V_0/4 > 0.
    """
    k = sp.Symbol("k", integer=True, nonnegative=True)
    total = sp.summation(sp.Rational(1, 2) ** (k + 2), (k, 0, sp.oo))
    lower = (1 - total) ** 2  # Weierstrass: prod(1 - a_k) >= 1 - sum a_k, a_k in [0, 1]
    return not bool(lower > 0)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_6_4_lemma():  # a uniform decrease (pseudo-inverse, square L) gives e_k -> 0
    rng = np.random.default_rng(2)
    L, e = rng.normal(size=(6, 6)), rng.normal(size=6)
    gamma, dT = 0.5, 0.1
    V = [e @ e]
    for _ in range(60):
        Lbar = L @ pinv_control(L, e, gamma, dT) * dT
        assert Lbar @ (Lbar + 2 * e) <= -gamma * (2 - gamma) * (e @ e) * (1 - 1e-9)
        e = e + Lbar
        V.append(e @ e)
    ratios = np.array(V[1:]) / np.array(V[:-1])
    return bool(np.allclose(ratios, (1 - gamma) ** 2) and V[-1] < 1e-30)


def test_erratum_e4_6_4_lemma_claim():
    assert printed_4_6_4_lemma() is False and corrected_4_6_4_lemma() is True
    # a control that meets the lemma's condition at every step, with V tending to a positive limit
    rng = np.random.default_rng(2)
    dT = 0.1
    L = rng.normal(size=(6, 6))
    e = rng.normal(size=6)
    V = [e @ e]
    for k in range(40):
        alpha = 2.0 ** -(k + 2)
        u = -(alpha / dT) * np.linalg.solve(L, e)
        Lbar = L @ u * dT
        assert Lbar @ (Lbar + 2 * e) < 0  # the lemma's condition holds at every step
        e = e + Lbar
        V.append(e @ e)
    V = np.array(V)
    assert np.all(np.diff(V) < 0)
    limit = V[0] * np.prod((1 - 2.0 ** -(np.arange(40) + 2)) ** 2)
    assert np.isclose(V[-1], limit) and V[-1] > 0.3 * V[0]  # ... but e does not go to 0
    # Delta V of e[k+1] = e + Lbar symbolically: the identity of the proof, V = e'e
    es = sp.symbols("e1:5", real=True)
    ls = sp.symbols("l1:5", real=True)
    Vs = sum(x**2 for x in es)
    dV = difference(Vs, ([x + y for x, y in zip(es, ls, strict=True)], list(es)))
    claim = sum(y * (y + 2 * x) for x, y in zip(es, ls, strict=True))
    assert sp.expand(dV - claim) == 0


CLAIMS = {
    "4.6.4-stacked": [(printed_4_6_4_stacked, corrected_4_6_4_stacked)],
    "4.6.4-transpose": [(printed_4_6_4_transpose, corrected_4_6_4_transpose)],
    "4.6.4-pinv-order": [(printed_4_6_4_pinv, corrected_4_6_4_pinv)],
    "4.6.4-pd-claim": [(printed_4_6_4_pd, corrected_4_6_4_pd)],
    "4.6.4-lemma-claim": [(printed_4_6_4_lemma, corrected_4_6_4_lemma)],
}
