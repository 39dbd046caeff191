"""Strict-feedback backstepping with the designer's virtual control (textbook answers)."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.backstepping import design_strict_feedback
from nlctrl_helpers.core.lyapunov import check_definite
from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import SymbolicSystem

x1, x2, x3, u = sp.symbols("x1 x2 x3 u")


def test_khalil_example_14_8_keeps_the_helpful_term():
    # Khalil (3rd ed.), Example 14.8: x1' = x1^2 - x1^3 + x2, x2' = u with phi = -x1^2 - x1,
    # V1dot = -x1^2 - x1^4, and u = -(2 x1 + 1)(x1^2 - x1^3 + x2) - x1 - (x2 + x1^2 + x1)
    # (k = 1): a law of degree 4; cancelling -x1^3 (the default) gives degree 5.
    f, g = [x1**2 - x1**3, 0], [1, 1]
    mine = design_strict_feedback(f, g, [x1, x2], u, phi=-(x1**2) - x1)
    khalil = -(2 * x1 + 1) * (x1**2 - x1**3 + x2) - x1 - (x2 + x1**2 + x1)
    assert sp.expand(mine.law - khalil) == 0
    assert sp.expand(mine.V1dot + x1**2 + x1**4) == 0
    assert sp.Poly(mine.law, x1, x2).total_degree() == 4
    default = design_strict_feedback(f, g, [x1, x2], u)
    assert sp.Poly(sp.expand(default.law), x1, x2).total_degree() == 5
    assert check_definite(mine.Vdot, [x1, x2], "negative", region=2).holds


def test_a_phi_that_does_not_stabilise_is_rejected():
    with pytest.raises(ValueError, match="negative definite"):
        # V1dot = x1^2 - x1^4 > 0 near the origin
        design_strict_feedback([x1**2 - x1**3, 0], [1, 1], [x1, x2], u, phi=-(x1**2) + x1)
    with pytest.raises(ValueError, match="strict feedback"):
        design_strict_feedback([x2, 0], [1, 1], [x1, x2], u)
    with pytest.raises(ValueError, match="gains"):
        design_strict_feedback([0, 0], [1, 1], [x1, x2], u, gains=[1, -2])


def test_three_states_with_input_gains_closed_loop_converges():
    # x1' = x1^2 + (2 + sin x1) x2, x2' = x1 x2 + (1 + x1^2) x3, x3' = x2^2 + 2 u
    f = [x1**2, x1 * x2, x2**2]
    g = [2 + sp.sin(x1), 1 + x1**2, 2]
    d = design_strict_feedback(f, g, [x1, x2, x3], u, gains=[1, 2, 3])
    assert d.Vdot_check.holds
    # V1dot = x1 (x1^2 + (2 + sin x1) phi) with the default phi = -(x1^2 + x1)/(2 + sin x1)
    assert sp.simplify(d.V1dot + x1**2) == 0
    # Vdot < 0 at sample points off the origin (an independent numeric evaluation)
    fn = sp.lambdify([x1, x2, x3], d.Vdot)
    pts = np.random.default_rng(0).uniform(-1, 1, (3, 200))
    assert np.all(fn(*pts) < 0)
    cl = SymbolicSystem([x1, x2, x3], d.closed_loop)
    tr = simulate(cl, [0.3, -0.2, 0.1], 15.0)
    assert tr.status == "ok" and np.max(np.abs(tr.x[:, -1])) < 1e-4
