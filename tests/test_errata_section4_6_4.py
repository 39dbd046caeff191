"""Proofs of the 4.6.4 errata (visual servoing)."""

import numpy as np


def _random_jacobian(n_points, rng):
    return rng.normal(size=(2 * n_points, 6))


def test_erratum_e4_6_4_stacked():
    rng = np.random.default_rng(0)
    blocks = [(rng.normal(size=(2, 3)), rng.normal(size=(2, 3))) for _ in range(4)]
    L = np.vstack([np.hstack([La, Lb]) for La, Lb in blocks])
    assert L.shape == (8, 6)  # 2N x 6, not N x 6
    # row block i maps the camera twist to the velocity of feature i only
    u = rng.normal(size=6)
    for i, (La, Lb) in enumerate(blocks):
        assert np.allclose((L @ u)[2 * i : 2 * i + 2], La @ u[:3] + Lb @ u[3:])
    printed = np.vstack([np.hstack([blocks[i][0], blocks[min(i + 1, 3)][0]]) for i in range(4)])
    assert not np.allclose(printed @ u, L @ u)


def test_erratum_e4_6_4_pinv_order():
    rng = np.random.default_rng(1)
    dT = 0.1
    for n_points, gamma in [(3, 0.5), (4, 1.0), (6, 1.7)]:
        L = _random_jacobian(n_points, rng)
        e = rng.normal(size=2 * n_points)
        u = -gamma / dT * np.linalg.pinv(L) @ e
        Lbar = L @ u * dT
        Pi = L @ np.linalg.pinv(L)
        assert np.allclose(Lbar, -gamma * Pi @ e)
        assert np.allclose(Pi, Pi.T) and np.allclose(Pi @ Pi, Pi)  # orthogonal projector
        lhs = Lbar @ (Lbar + 2 * e)
        assert np.isclose(lhs, -gamma * (2 - gamma) * np.linalg.norm(Pi @ e) ** 2)
        assert lhs < 0
        # the printed product L^+ L (6 x 6) cannot even multiply e (2N entries)
        if e.size != 6:
            assert (np.linalg.pinv(L) @ L).shape != (e.size, e.size)


def test_erratum_e4_6_4_lemma_claim():
    # For 2N > 6 the error part outside range(L) never moves under the linear model:
    rng = np.random.default_rng(2)
    L = _random_jacobian(5, rng)  # 10 x 6
    e = rng.normal(size=10)
    V = [e @ e]
    for _ in range(60):
        e = (
            e - np.linalg.pinv(L).T.T @ np.zeros(6)
            if False
            else e - 1.0 * L @ np.linalg.pinv(L) @ e
        )
        V.append(e @ e)
    V = np.array(V)
    assert np.all(np.diff(V) <= 1e-12)  # V is non-increasing ...
    assert V[-1] > 1e-3  # ... but does not go to zero
    Pi = L @ np.linalg.pinv(L)
    assert np.allclose(e, (np.eye(10) - Pi) @ e)  # what is left is orthogonal to range(L)
    # and a strictly decreasing positive sequence need not converge to 0
    seq = 1 + 2.0 ** -np.arange(50)
    assert np.all(np.diff(seq) < 0) and seq[-1] > 1
