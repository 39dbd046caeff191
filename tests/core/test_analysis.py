"""Equilibria, classification and LaSalle on textbook systems not in the notes."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.analysis import classify, equilibria, lasalle
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

x, x1, x2 = sp.symbols("x x1 x2")


def tunnel_diode():
    # Khalil, Nonlinear Systems (3rd ed.), Section 1.2.2 / Example 2.1: tunnel-diode circuit
    # with u = 1.2, R = 1.5 (x1' = 0.5(-h(x1) + x2), x2' = 0.2(-x1 - 1.5 x2 + 1.2)).
    h = 17.76 * x1 - 103.79 * x1**2 + 229.62 * x1**3 - 226.31 * x1**4 + 83.72 * x1**5
    return ([0.5 * (-h + x2), 0.2 * (-x1 - 1.5 * x2 + 1.2)], [x1, x2])


def test_tunnel_diode_equilibria_and_types_match_khalil():
    # Khalil's answer: Q1 = (0.063, 0.758) stable node, Q2 = (0.285, 0.61) saddle,
    # Q3 = (0.884, 0.21) stable node.
    sysm = tunnel_diode()
    eq = equilibria(sysm, [(-0.5, 1.5), (-0.5, 1.5)])
    assert len(eq) == 3
    np.testing.assert_allclose(eq.points, [[0.063, 0.285, 0.884], [0.758, 0.61, 0.21]], atol=2e-3)
    types = [classify(sysm, p).type for p in eq]
    assert types == ["stable node", "saddle", "stable node"]
    # sympy.solve returns no root for this quintic system: the list is not claimed complete
    assert not eq.complete


def test_pendulum_equilibria_periodic_and_types():
    # Khalil Example 2.2 (pendulum with friction): (0, 0) stable focus, (pi, 0) saddle.
    k = Parameter(sp.Symbol("k"), 0.5, 0.0, 2.0)
    pend = SymbolicSystem([x1, x2], [x2, -sp.sin(x1) - k.symbol * x2], params=[k])
    eq = equilibria(pend, [(-7, 7), (-1, 1)])
    np.testing.assert_allclose(eq.points[0], np.pi * np.arange(-2, 3), atol=1e-9)
    np.testing.assert_allclose(eq.points[1], 0.0, atol=1e-12)
    assert not eq.complete and eq.method == "symbolic+numeric"
    types = [classify(pend, p).type for p in eq]
    assert types == ["stable focus", "saddle", "stable focus", "saddle", "stable focus"]
    # without friction the linearisation at the origin is a centre: inconclusive
    c = classify(pend, [0, 0], params={"k": 0.0})
    assert (c.type, c.stability, c.hyperbolic) == ("centre or inconclusive", "inconclusive", False)


def test_cubic_scalar_systems_are_inconclusive_not_silent():
    for sign in (1, -1):
        c = classify(([sign * x**3], [x]), [0.0])
        assert c.stability == "inconclusive" and not c.hyperbolic
        assert "imaginary axis" in c.theorem
        np.testing.assert_array_equal(c.A, [[0.0]])


def test_polynomial_equilibria_complete_and_exact():
    # undamped Duffing oscillator x1' = x2, x2' = x1 - x1**3: saddle at 0, linear
    # centres (non-hyperbolic) at (+-1, 0), found exactly
    sysm = ([x2, x1 - x1**3], [x1, x2])
    eq = equilibria(sysm, 3)
    assert eq.complete and eq.method == "symbolic"
    assert eq.exact == [(-1, 0), (0, 0), (1, 0)]
    assert [classify(sysm, p).type for p in eq] == [
        "centre or inconclusive",
        "saddle",
        "centre or inconclusive",
    ]


def test_unstable_non_hyperbolic_is_unstable():
    # eigenvalues 0 and 1: not hyperbolic, but Theorem 4.7 still gives instability
    c = classify(([x1**2, x2], [x1, x2]), [0, 0])
    assert c.stability == "unstable" and not c.hyperbolic


def test_classify_rejects_a_non_equilibrium():
    with pytest.raises(ValueError, match="not an equilibrium"):
        classify(([x2, -sp.sin(x1)], [x1, x2]), [1.0, 0.0])


def test_equilibria_bad_region_names_the_argument():
    with pytest.raises(ValueError, match="region"):
        equilibria(([x2, -x1], [x1, x2]), [(0, 1)])


def test_lasalle_pendulum_with_friction_origin_only():
    # Khalil, Section 4.2 (pendulum with friction, energy V): Vdot = -b x2^2 is only
    # semi-definite; LaSalle gives M = {x2 = 0, sin x1 = 0}, the origin in |x1| < pi.
    b = sp.Rational(1, 2)
    pend = ([x2, -sp.sin(x1) - b * x2], [x1, x2])
    V = 1 - sp.cos(x1) + x2**2 / 2
    res = lasalle(V, pend, [(-7, 7), (-3, 3)])
    assert sp.simplify(res.vdot + b * x2**2) == 0
    assert [str(e) for e in res.zero_set] == ["x2"]
    assert set(map(str, res.invariant_equations)) == {"x2", "sin(x1)"}
    # M in the box: the five (k pi, 0); in the origin's component of {V < c}: the origin
    np.testing.assert_allclose(res.points[0], np.pi * np.arange(-2, 3), atol=1e-9)
    assert res.only_origin and res.applies
    assert res.level == pytest.approx(1 - np.cos(7), rel=1e-3)
    assert "Corollary 4.1" in res.conclusion


def test_lasalle_reports_a_non_autonomous_system_and_a_positive_vdot():
    t = sp.Symbol("t", real=True)
    sysm = SymbolicSystem([x1], [-x1 * (2 + sp.sin(t))], time=t)
    res = lasalle(x1**2, sysm, 1, n_sim=0)
    assert not res.applies and "not autonomous" in res.conclusion
    res = lasalle(x1**2 + x2**2, ([x2, -x1 + x2], [x1, x2]), 1, n_sim=0)
    assert not res.applies and "does not apply" in res.conclusion


def test_lasalle_invariant_set_larger_than_origin():
    # x1' = 0, x2' = -x2: V = x2^2, Vdot = -2 x2^2; every point of {x2 = 0} is invariant
    res = lasalle(x2**2, ([0 * x1, -x2], [x1, x2]), 1, n_sim=0)
    assert [str(e) for e in res.invariant_equations] == ["x2"]
    assert not res.only_origin
