import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.lyapunov import lie_derivative
from nlctrl_helpers.core.simulation import iterate_map, simulate, simulate_batch
from nlctrl_helpers.course.nb04_lyapunov.stability_examples import (
    X1,
    X2,
    cubic_decay,
    cubic_oscillator,
    damped_oscillator,
    damped_pendulum,
    fit_exponential_bound,
    harmonic_oscillator,
    linear_map,
    local_cubic,
    lyapunov_exponential_bound,
    pendulum_lyapunov,
    quadratic_escape,
    reversed_van_der_pol,
    saturating_map,
    vinograd,
)


def test_harmonic_oscillator_keeps_its_norm():
    tr = simulate(harmonic_oscillator(), [0.3, 0.0], 20.0)
    assert tr.ok and np.allclose(np.linalg.norm(tr.x, axis=0), 0.3, rtol=1e-6)


def test_cubic_decay_matches_closed_form():
    tr = simulate(cubic_decay(), [2.0], 5.0)
    assert np.allclose(tr.x[0], 2.0 / np.sqrt(1 + 8.0 * tr.t), rtol=1e-6)


def test_local_cubic_and_quadratic_escape():
    tr = simulate_batch(local_cubic(), [[0.9, 1.1, -0.9, -1.1]], 5.0)
    assert tr.escaped.tolist() == [False, True, False, True]
    tr = simulate(quadratic_escape(), [0.5], 5.0)  # escapes at t = 1/x0 = 2
    assert tr.status == "escaped" and abs(tr.t_escape - 2.0) < 1e-3


def test_vinograd_is_attractive_but_makes_large_excursions():
    x0 = 0.01 * np.array([np.cos(2.53), np.sin(2.53)])
    tr = simulate(vinograd(), x0, 300.0)
    n = np.linalg.norm(tr.x, axis=0)
    # over 300 s the pointwise path is not computable to rtol (runs at rtol 1e-11 and 1e-13
    # differ by 0.7 on the way): the accuracy check says so instead of reporting "ok"
    assert tr.status in ("ok", "inaccurate") and n.max() > 90 * n[0] and n[-1] < 0.01


def test_cubic_oscillator_vdot_and_linearisation():
    sys = cubic_oscillator()
    vdot = lie_derivative(X1**2 + X2**2, sys)
    sigma = sp.Symbol("sigma", real=True)
    assert sp.expand(vdot - 2 * sigma * (X1**4 + X2**4)) == 0
    A = sys.linearize([0, 0], [], {"sigma": -1.0}, 0.0)[0]
    assert np.allclose(np.linalg.eigvals(A).real, 0.0)


def test_pendulum_lyapunov_derivative():
    a, b = sp.symbols("a b", positive=True)
    p12 = sp.Symbol("p12", real=True)
    vdot = lie_derivative(pendulum_lyapunov(), damped_pendulum())
    assert sp.simplify(vdot - (-a * p12 * X1 * sp.sin(X1) - (b - p12) * X2**2)) == 0


def test_reversed_van_der_pol_and_damped_oscillator_jacobians():
    A = reversed_van_der_pol().linearize([0, 0], [], {"mu": 2.0}, 0.0)[0]
    assert np.allclose(A, [[0, -1], [1, -2]])
    A = damped_oscillator().linearize([0, 0], [], {"c": 0.4}, 0.0)[0]
    assert np.allclose(A, [[0, 1], [-1, -0.4]])


def test_discrete_maps():
    tr = iterate_map(linear_map([[0.5, 1.0], [0.0, 0.5]]), [0.0, 1.0], 3)
    assert np.allclose(tr.x[:, 3], np.linalg.matrix_power([[0.5, 1.0], [0.0, 0.5]], 3) @ [0, 1])
    tr = iterate_map(saturating_map(), [2.0], 2)
    assert np.allclose(tr.x[0], [2.0, 0.4, 0.4 / 1.16])


def test_exponential_bounds_agree_with_expm():
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    a_l, b_l = lyapunov_exponential_bound(A)
    t = np.linspace(0, 30, 151)
    # worst-case gain ||exp(At)|| against the Lyapunov bound
    gains = np.array([np.linalg.norm(scipy.linalg.expm(A * tk), 2) for tk in t])
    assert np.all(gains <= a_l * np.exp(-b_l * t) * (1 + 1e-9))
    tr = simulate_batch(damped_oscillator(), np.eye(2), 30.0, n_points=3001)
    a_fit = fit_exponential_bound(tr.t, tr.x, b_l)
    assert 1.0 <= a_fit <= a_l
    # b above the spectral abscissa 0.5: the fitted a grows with the horizon
    a10 = fit_exponential_bound(tr.t[:1001], tr.x[:, :, :1001], 0.7)
    a30 = fit_exponential_bound(tr.t, tr.x, 0.7)
    assert a30 > 5 * a10


def test_bad_input():
    with pytest.raises(ValueError, match="b must be in"):
        fit_exponential_bound([0.0, 1.0], [[1.0, 0.5]], -1.0)
    with pytest.raises(ValueError, match="x must have shape"):
        fit_exponential_bound([0.0, 1.0], [[1.0, 0.5, 0.2]], 1.0)
    with pytest.raises(ValueError, match="Hurwitz|eigenvalue"):
        lyapunov_exponential_bound([[1.0]])
