"""MIT rule: sensitivities, convergence for small gains, the threshold and its scaling."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import second_order_symbols
from nlctrl_helpers.course.nb03_adaptive.mit_rule import (
    classify_run,
    floquet_multiplier,
    mit_rule_system,
    mit_rule_threshold,
    sensitivity_transfer_functions,
)

S = second_order_symbols()


def test_exact_sensitivities_are_derivatives_of_the_closed_loop_response():
    s, Y0 = sp.symbols("s Y0")
    den = s**2 + (S["a1"] - S["theta1"]) * s + (S["a2"] - S["theta2"])
    Y = Y0 / den  # closed-loop output for reference transform Y0 (frozen theta)
    tf = sensitivity_transfer_functions()
    assert sp.simplify(sp.diff(Y, S["theta1"]) - tf["exact1"] * Y) == 0
    assert sp.simplify(sp.diff(Y, S["theta2"]) - tf["exact2"] * Y) == 0


def test_approximations_are_exact_at_the_ideal_parameters():
    tf = sensitivity_transfer_functions()
    ideal = {S["theta1"]: S["a1"] - 2, S["theta2"]: S["a2"] - 1}
    for i in ("1", "2"):
        assert sp.simplify(tf["exact" + i].subs(ideal) - tf["approx" + i]) == 0
        assert sp.simplify(tf["exact" + i] - tf["approx" + i]) != 0


def test_one_filter_gives_both_sensitivities():
    sys_ = mit_rule_system("sine")
    names = sys_.state_names
    # s' = sd, sd' = -2 sd - s + y: s = y/(p+1)^2 and sd = p y/(p+1)^2
    assert sys_.rhs[names.index("s")] == sp.Symbol("sd", real=True)


def test_small_gain_converges_to_the_ideal_parameters_with_a_sine():
    res = classify_run(mit_rule_system("sine"), {"gamma": 4.0}, horizon=100.0)
    assert res.converged
    tr = res.trajectory
    assert abs(tr["theta1"][-1] + 1) < 1e-3 and abs(tr["theta2"][-1] - 1) < 1e-3


def test_floquet_threshold_is_eight_for_omega_one():
    assert floquet_multiplier(7.8) < 1 < floquet_multiplier(8.2)
    # it depends on gamma * A^2 only
    assert np.isclose(floquet_multiplier(2.0, amplitude=2.0), floquet_multiplier(8.0), rtol=1e-6)


def test_threshold_by_bisection_agrees_with_floquet_and_scales_like_one_over_a_squared():
    kw = {"horizon": 100.0, "rel_width": 0.05}
    one = mit_rule_threshold(low=3.0, high=24.0, **kw)
    two = mit_rule_threshold(params={"A": 2.0}, low=0.75, high=6.0, **kw)
    assert 7.0 < one.gamma < 8.5  # finite-horizon estimate, slightly below the exact 8
    assert np.isclose(one.gamma / two.gamma, 4.0, rtol=0.06)
    assert one.verdicts[one.low] == "converged" and one.verdicts[one.high] != "converged"


def test_large_gain_and_amplitude_escape():
    # past escape_norm = 1e3 for good (diverged: no finite escape time), verdict "escaped"
    res = classify_run(mit_rule_system("sine"), {"gamma": 40.0, "A": 3.0}, horizon=60.0)
    assert res.verdict == "escaped" and res.ratio == float("inf")
    assert res.trajectory.status == "diverged" and res.trajectory.t_bound is not None


def test_scaling_symmetry_is_exact():
    sys_ = mit_rule_system("square")
    t = np.linspace(0, 30, 61)
    big = simulate(sys_, np.zeros(8), t, {"gamma": 0.5, "A": 2.0})
    small = simulate(sys_, np.zeros(8), t, {"gamma": 2.0, "A": 1.0})
    assert np.allclose(big["y"], 2 * small["y"], atol=1e-6)
    assert np.allclose(big["theta1"], small["theta1"], atol=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"low": 30.0, "high": 40.0}, "low=30 must be a gain at which the MIT rule converges"),
        ({"low": 3.0, "high": 4.0}, "high=4 must be a gain at which the MIT rule fails"),
        ({"low": -1.0}, "low must be in"),
    ],
)
def test_threshold_rejects_bad_brackets(kwargs, match):
    with pytest.raises(ValueError, match=match):
        mit_rule_threshold(horizon=100.0, **kwargs)


def test_bad_options_are_rejected():
    with pytest.raises(ValueError, match="sensitivity must be one of"):
        mit_rule_system("sine", "exact")
    with pytest.raises(ValueError, match="gamma must be in"):
        floquet_multiplier(0.0)


def test_runs_are_bounded_by_step_budgets_not_the_clock():
    # deterministic on any machine: a too-small step budget always fails the same way
    with pytest.raises(RuntimeError, match="step budget"):
        floquet_multiplier(8.0, max_steps=5)
    with pytest.raises(RuntimeError, match="step budget"):
        classify_run(mit_rule_system("sine"), {"gamma": 4.0}, horizon=100.0, max_steps=20)
