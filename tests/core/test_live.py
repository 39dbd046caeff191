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
    # x = 1/(1 - t) passes 1e3 at t = 0.999; the grid (0.02 s) is refined 100 times
    tr = live_simulate(SymbolicSystem([X], [X**2]), [1.0], 2.0, n_points=101, escape_norm=1e3)
    assert tr.status == "escaped" and abs(tr.t_escape - 0.999) < 1e-3
    assert tr.t[-1] == tr.t_escape and np.isnan(tr.x[0, -1]) and np.isfinite(tr.x[0, :-1]).all()
    assert tr.x[0, -2] <= 1e3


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
