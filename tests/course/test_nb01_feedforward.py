import control
import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.course.nb01_beyond_nominal.feedforward import (
    approximate_inverse,
    exact_feedforward_signal,
    example_plant,
    feedforward_response,
    inverse_obstacles,
)

t_sym = sp.Symbol("t", real=True)
T = np.linspace(0.0, 10.0, 4001)
PI = control.tf([2.0, 2.0], [1.0, 0.0])


def test_notes_transfer_function_algebra():
    # X = P U + D, U = U_fb + U_ff, P U_ff = -D  =>  X = P U_fb (notes 1.2.2)
    P, U_fb, D = sp.symbols("P U_fb D")
    U_ff = sp.solve(sp.Eq(P * sp.Symbol("U"), -D), sp.Symbol("U"))[0]
    X = P * (U_fb + U_ff) + D
    assert sp.simplify(X - P * U_fb) == 0


def test_trim_multiplies_the_residual_by_the_sensitivity():
    P, C, D, U_ff, X = sp.symbols("P C D U_ff X")
    sol = sp.solve(sp.Eq(X, P * (U_ff - C * X) + D), X)[0]
    assert sp.simplify(sol - (P * U_ff + D) / (1 + P * C)) == 0


def test_exact_signal_is_the_inverse_laplace_transform():
    s = sp.Symbol("s")
    u = exact_feedforward_signal([1, 1], 1, sp.sin(t_sym), t_sym)
    U = sp.laplace_transform(u, t_sym, s, noconds=True)
    D = sp.laplace_transform(sp.sin(t_sym), t_sym, s, noconds=True)
    assert sp.simplify(U - (-(s + 1) * D)) == 0


@pytest.mark.parametrize("kind", ["first order", "second order"])
def test_exact_feedforward_cancels_a_smooth_disturbance(kind):
    num, den = {"first order": (1.0, [1, 1]), "second order": (1.0, [0.5, 1.5, 1])}[kind]
    d_expr = sp.sin(t_sym) ** 2  # d(0) = d'(0) = 0: starts from rest
    u_expr = exact_feedforward_signal(den, num, d_expr, t_sym)
    d = sp.lambdify(t_sym, d_expr, "numpy")(T)
    u = sp.lambdify(t_sym, u_expr, "numpy")(T)
    res = feedforward_response(example_plant(kind), PI, T, d, u_ff=u)
    assert np.abs(res.x_ff).max() < 1e-5  # exact up to the solver's input interpolation
    assert np.abs(res.x_fb).max() > 0.1


def test_gain_error_leaves_a_proportional_residual():
    d_expr = sp.sin(t_sym) ** 2
    u = sp.lambdify(t_sym, exact_feedforward_signal([1, 1], 1, d_expr, t_sym), "numpy")(T)
    d = np.sin(T) ** 2
    eps = 0.3
    res = feedforward_response(example_plant("first order", eps), PI, T, d, u_ff=u)
    assert np.allclose(res.x_ff, -eps * d, atol=1e-5)
    # the trim shrinks it: S is small at the low frequencies of d
    assert np.abs(res.x_ff_fb[T > 5]).max() < 0.5 * np.abs(res.x_ff[T > 5]).max()


def test_filtered_inverse_converges_linearly_in_tau():
    d = np.sin(T) ** 2
    P = example_plant("first order")
    errs = [
        np.abs(feedforward_response(P, PI, T, d, Q=approximate_inverse(P, tau)).x_ff).max()
        for tau in (0.02, 0.01, 0.005)
    ]
    assert errs[0] > errs[1] > errs[2]
    assert np.allclose(np.array(errs[:-1]) / np.array(errs[1:]), 2.0, rtol=0.05)


def test_rhp_zero_inverse_is_stable_all_pass_and_keeps_dc_gain():
    P = example_plant("RHP zero")
    info = inverse_obstacles(P)
    assert info["relative_degree"] == 1 and np.allclose(info["rhp_zeros"], [2.0])
    naive = control.tf(P.den[0][0], P.num[0][0])  # 1/P: unstable pole at s = 2
    assert np.any(naive.poles().real > 0)
    Q = approximate_inverse(P, tau=1e-4)
    assert np.all(Q.poles().real < 0)
    for w in (0.1, 1.0, 5.0):
        assert np.isclose(abs(complex(P(1j * w) * Q(1j * w))), 1.0, rtol=1e-3)
    assert np.isclose(complex(P(0) * Q(0)).real, 1.0)


def test_measurement_noise_is_amplified_more_by_a_faster_inverse():
    rng = np.random.default_rng(0)
    noise = 0.01 * rng.standard_normal(T.size)
    d = np.sin(T) ** 2
    P = example_plant("first order")
    rms = []
    for tau in (0.1, 0.01):
        Q = approximate_inverse(P, tau)
        clean = feedforward_response(P, PI, T, d, Q=Q).u_ff
        noisy = feedforward_response(P, PI, T, d, d + noise, Q=Q).u_ff
        rms.append(np.sqrt(np.mean((noisy - clean) ** 2)))
    assert rms[1] > 3 * rms[0]


def test_exact_plant_needs_no_filter():
    P = control.tf([1.0, 3.0], [1.0, 1.0])  # biproper, minimum phase
    assert inverse_obstacles(P)["exact"]
    Q = approximate_inverse(P, tau=0.5)
    assert np.isclose(complex(P(2j) * Q(2j)), 1.0)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: example_plant("third order"), "kind must be one of"),
        (lambda: example_plant(gain_error=-1.0), "gain_error"),
        (lambda: approximate_inverse(example_plant(), tau=0.0), "tau"),
        (lambda: approximate_inverse(control.tf([1.0, 0.0], [1.0, 1.0])), "imaginary axis"),
        (lambda: feedforward_response(example_plant(), PI, T, np.zeros_like(T)), "exactly one"),
        (lambda: exact_feedforward_signal([1, 1], 0, t_sym, t_sym), "gain"),
    ],
)
def test_bad_arguments_raise(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_unstable_trim_is_reported():
    P = example_plant("RHP zero")
    with pytest.raises(ValueError, match="unstable"):
        feedforward_response(
            P, control.tf([50.0], [1.0]), T, np.zeros_like(T), u_ff=np.zeros_like(T)
        )
