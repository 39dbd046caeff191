"""live_simulate: LSODA runs for panels agree with simulate, and escapes are found."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.live import live_simulate
from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

X, V = sp.symbols("x v")


def pendulum():
    k = Parameter("k", 1.0, 0.1, 5.0)
    return SymbolicSystem(
        [X, V], [V, -k.symbol * sp.sin(X) - 0.3 * V], params=[k], outputs={"e": X**2}
    )


def test_agrees_with_simulate_and_evaluates_outputs():
    sysm = pendulum()
    live = live_simulate(sysm, [1.0, 0.0], 10.0, {"k": 2.0}, n_points=101, rtol=1e-9, atol=1e-12)
    ref = simulate(sysm, [1.0, 0.0], 10.0, {"k": 2.0}, n_points=101)
    assert live.status == "ok" and live.t.shape == (101,)
    np.testing.assert_allclose(live.x, ref.x, atol=1e-6)
    np.testing.assert_allclose(live["e"], live.x[0] ** 2)


def test_finite_escape_time_is_located():
    # x = 1/(1 - t) passes 1e3 at t = 0.999 and blows up at t = 1: simulate classifies the tail
    tr = live_simulate(SymbolicSystem([X], [X**2]), [1.0], 2.0, n_points=101, escape_norm=1e3)
    assert tr.status == "escaped" and abs(tr.t_escape - 1.0) < 1e-3
    assert abs(tr.t_bound - 0.999) < 2e-3
    assert tr.t[-1] == tr.t_escape and np.isnan(tr.x[0, -1]) and np.isfinite(tr.x[0, :-1]).all()
    np.testing.assert_allclose(tr.x[0, :-1], 1 / (1 - tr.t[:-1]), rtol=1e-4)


def test_exponential_growth_is_divergence_not_escape():
    # x = e^t passes 1e3 at t = ln 1000 = 6.91 but has no finite escape time
    tr = live_simulate(SymbolicSystem([X], [X]), [1.0], 20.0, n_points=201, escape_norm=1e3)
    assert tr.status == "diverged" and tr.t_escape is None
    assert abs(tr.t_bound - np.log(1e3)) < 0.1 and tr.message.startswith("diverged")
    assert "still past it at the final time" in tr.message


def test_a_transient_past_the_bound_is_no_failure():
    # x = 40 t^2 e^(-t) * 1e2 peaks at 2.2e3 (t = 2) and decays: past the bound, then back
    t = sp.Symbol("t")
    sysm = SymbolicSystem([X], [sp.diff(4e3 * t**2 * sp.exp(-t), t)], time=t)
    tr = live_simulate(sysm, [0.0], 30.0, n_points=301, escape_norm=1e3)
    assert tr.status == "ok", tr.message
    exact = 4e3 * tr.t**2 * np.exp(-tr.t)
    assert np.abs(tr.x[0]).max() > 1e3 and np.abs(tr.x[0] - exact).max() < 1e-3


def test_ok_means_within_the_requested_tolerance():
    # the damped oscillator's exact solution: the error is within 10 (atol + rtol max|x|)
    w, z = 3.0, 0.1
    sysm = SymbolicSystem([X, V], [V, -(w**2) * X - 2 * z * w * V])
    tr = live_simulate(sysm, [1.0, 0.0], 20.0, n_points=401, rtol=1e-6, atol=1e-9)
    wd = w * np.sqrt(1 - z**2)
    exact = np.exp(-z * w * tr.t) * (np.cos(wd * tr.t) + z * w / wd * np.sin(wd * tr.t))
    err = np.abs(tr.x[0] - exact).max()
    assert tr.status == "ok" and err <= 10 * (1e-9 + 1e-6 * 1.0)
    assert tr.error_estimate >= err and "estimated error" in tr.accuracy


def test_a_sensitive_run_is_inaccurate_not_ok():
    # Lorenz over 60 s: solves 100x apart in tolerance disagree by O(10): never "ok"
    y, zz = sp.symbols("y z")
    lorenz = SymbolicSystem([X, y, zz], [10 * (y - X), X * (28 - zz) - y, X * y - 8 / 3 * zz])
    tr = live_simulate(lorenz, [1.0, 1.0, 1.0], 60.0, n_points=601, escape_norm=1e6)
    assert tr.status == "inaccurate" and "inaccurate" in tr.message
    assert tr.error_estimate > 1.0


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="horizon"):
        live_simulate(pendulum(), [1.0, 0.0], -1.0)
    with pytest.raises(ValueError, match="n_points"):
        live_simulate(pendulum(), [1.0, 0.0], 1.0, n_points=1)
    u = sp.Symbol("u")
    with pytest.raises(ValueError, match="no inputs"):
        live_simulate(SymbolicSystem([X], [u], inputs=[u]), [0.0], 1.0)


def test_a_right_hand_side_that_turns_nan_is_an_error_not_an_escape():
    # sqrt(1 - t) is NaN from t = 1 on, inside the escape bound: LSODA would carry on
    t = sp.Symbol("t")
    one = SymbolicSystem([X], [sp.sqrt(1 - t)], time=t)  # scalar path: math domain error
    two = SymbolicSystem([X, V], [sp.sqrt(1 - t), -V], time=t)  # array path: NaN
    for sysm in (one, two):
        tr = live_simulate(sysm, [0.0] * sysm.n_states, 2.0, n_points=101)
        assert tr.status == "error" and tr.t_escape is None, tr.message
        assert "not finite" in tr.message
        assert np.isfinite(tr.x).all() and 0.9 <= tr.t[-1] <= 1.0
