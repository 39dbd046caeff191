import numpy as np
import pytest

from nlctrl_helpers.course.nb04_lyapunov.norms import (
    equivalence_constants,
    in_ball,
    p_norm,
    unit_ball_boundary,
)


def test_p_norm_matches_the_formula_and_the_max():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(3, 20))
    for p in (1, 1.5, 2, 7):
        assert np.allclose(p_norm(X, p), (np.abs(X) ** p).sum(axis=0) ** (1 / p))
    assert np.allclose(p_norm(X, "inf"), np.abs(X).max(axis=0))
    assert np.allclose(p_norm(X, 300), np.abs(X).max(axis=0), rtol=0.02)


@pytest.mark.parametrize("p", [1, 2, np.inf, 3])
def test_ball_boundary_has_norm_r_and_known_area(p):
    b = unit_ball_boundary(p, n_points=4000, radius=2.0)
    assert np.allclose(p_norm(b, p), 2.0)
    x, y = b
    area = abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2
    exact = {1: 2 * 4.0, 2: np.pi * 4.0, np.inf: 4 * 4.0}.get(p)
    if exact is not None:
        assert np.isclose(area, exact, rtol=1e-4)


def test_in_ball_and_equivalence_constants():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(4, 500))
    for p, q in [(1, 2), (2, np.inf), (np.inf, 1), (2, 1)]:
        c1, c2 = equivalence_constants(p, q, 4)
        ratio = p_norm(X, p) / p_norm(X, q)
        assert np.all(ratio >= c1 - 1e-12) and np.all(ratio <= c2 + 1e-12)
    # attained: unit vector and all-ones vector
    assert np.isclose(
        p_norm(np.ones(4), 1) / p_norm(np.ones(4), 2), equivalence_constants(1, 2, 4)[1]
    )
    assert in_ball([0.5, 0.5], 1.0, p=1) and not in_ball([0.6, 0.5], 1.0, p=1)


def test_bad_p_is_rejected():
    with pytest.raises(ValueError, match=r"p must be in \[1, inf\]"):
        p_norm([1.0, 2.0], 0.5)
    with pytest.raises(ValueError, match="n_points must be an integer >= 8"):
        unit_ball_boundary(2, n_points=3)
    with pytest.raises(ValueError, match="radius must be in"):
        in_ball([0.0], -1.0)
