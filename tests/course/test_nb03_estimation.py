"""Recursive least squares equals batch least squares."""

import numpy as np
import pytest

from nlctrl_helpers.course.nb03_adaptive.estimation import (
    RecursiveLeastSquares,
    batch_least_squares,
)


@pytest.mark.parametrize("forgetting", [1.0, 0.9])
def test_rls_equals_regularised_batch_least_squares(forgetting):
    rng = np.random.default_rng(3)
    Phi = rng.normal(size=(40, 3))
    y = Phi @ np.array([1.0, -2.0, 0.5]) + 0.1 * rng.normal(size=40)
    theta0 = np.array([0.3, 0.3, 0.3])
    rls = RecursiveLeastSquares(3, theta0=theta0, p0=5.0, forgetting=forgetting)
    for phi, yk in zip(Phi, y, strict=True):
        rls.update(phi, yk)
    expected = batch_least_squares(Phi, y, theta0=theta0, p0=5.0, forgetting=forgetting)
    assert np.allclose(rls.theta, expected, rtol=1e-10, atol=1e-12)
    # P is the inverse of the (weighted, regularised) information matrix
    w = forgetting ** np.arange(39, -1, -1)
    H = Phi.T @ (w[:, None] * Phi) + forgetting**40 / 5.0 * np.eye(3)
    assert np.allclose(rls.P, np.linalg.inv(H), rtol=1e-8)


def test_plain_batch_least_squares_matches_lstsq():
    rng = np.random.default_rng(0)
    Phi, y = rng.normal(size=(20, 2)), rng.normal(size=20)
    assert np.allclose(batch_least_squares(Phi, y), np.linalg.lstsq(Phi, y, rcond=None)[0])


def test_no_excitation_leaves_the_estimate_undetermined():
    rls = RecursiveLeastSquares(2, p0=1e6)
    for x in np.linspace(1, 2, 30):  # regressors all parallel to (1, 1)
        rls.update([x, x], 3.0 * x)
    assert np.isclose(rls.theta.sum(), 3.0, rtol=1e-6)
    assert np.linalg.eigvalsh(rls.P).max() > 1e5  # one direction never learned


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_params": 0}, "n_params must be an integer >= 1"),
        ({"n_params": 2, "p0": -1.0}, "p0 must be in"),
        ({"n_params": 2, "forgetting": 1.5}, r"forgetting must be in \(0, 1\]"),
        ({"n_params": 2, "theta0": [1.0]}, r"theta0 must have shape \(2,\)"),
    ],
)
def test_bad_input_is_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RecursiveLeastSquares(**kwargs)
    with pytest.raises(ValueError, match="phi must have shape"):
        RecursiveLeastSquares(2).update([1.0], 1.0)
