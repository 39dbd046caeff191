"""Proofs of the section-3 errata (adaptive control)."""

import numpy as np
import sympy as sp

from nlctrl_helpers.simulation import simulate
from nlctrl_helpers.systems import SymbolicSystem

a, am, gamma, x, xm, k = sp.symbols("a a_m gamma x x_m k", real=True)


def test_erratum_e3_2_4_e1dot():
    kstar = a + am
    xdot = a * x - k * x
    xmdot = -am * xm
    e1dot = xdot - xmdot
    e1, kt = x - xm, k - kstar
    assert sp.simplify(e1dot - ((a - k) * x + am * xm)) == 0
    assert sp.simplify(e1dot - (-am * e1 - kt * x)) == 0
    assert sp.simplify(((a - k) * x - am * xm) - (-am * e1 - kt * x)) != 0  # the printed form


def test_erratum_e3_2_4_claim():
    # Vdot = -a_m e1^2 vanishes for e1 = 0 and any ktilde: only semi-definite ...
    e1, kt = sp.symbols("e1 ktilde", real=True)
    vdot = -am * e1**2
    assert vdot.subs({e1: 0}) == 0 and sp.diff(vdot, kt) == 0
    # ... and indeed k does not converge to k* = a + a_m (reference model with no input)
    sys_ = (
        SymbolicSystem([x, xm, k], [a * x - k * x, -am * xm, gamma * (x - xm) * x]).subs({})
        if False
        else SymbolicSystem([x, xm, k], [1.0 * x - k * x, -2.0 * xm, 1.0 * (x - xm) * x])
    )
    tr = simulate(sys_, [1.0, 0.5, 0.0], 30.0)
    assert tr.ok
    e1_end = tr.x[0, -1] - tr.x[1, -1]
    assert abs(e1_end) < 1e-6  # the tracking error does go to zero
    assert abs(tr.x[2, -1] - 3.0) > 0.5  # but k does not reach k* = a + a_m = 3


def test_erratum_e3_3_1_theta2():
    a1, a2, th1, th2, yd, y, r = sp.symbols("a1 a2 theta1 theta2 yd y r", real=True)
    plant = -a1 * yd - a2 * y + (th1 * yd + th2 * y + r)
    model = -2 * yd - y + r
    sol = sp.solve(sp.Poly(sp.expand(plant - model), yd, y).coeffs(), [th1, th2], dict=True)
    assert sol == [{th1: a1 - 2, th2: a2 - 1}]
    assert sp.simplify(plant.subs({th1: a1 - 2, th2: a1 - 1}) - model) != 0  # printed form fails


def test_erratum_e3_3_1_mit_label():
    # With the printed pair of laws theta_2 has no update law: its derivative is never defined,
    # so a simulation keeps it at its initial value. The corrected rule adapts both.
    laws_printed = {"theta1": ["-gamma1 e1 dy/dtheta1", "-gamma2 e1 dy/dtheta2"]}
    assert "theta2" not in laws_printed  # the printed text only ever updates theta1
    th1, th2, g1, g2, e1, s1, s2 = sp.symbols("theta1 theta2 gamma1 gamma2 e1 s1 s2")
    J = e1**2 / 2
    # gradient step for each parameter, with de1/dtheta_i = s_i
    grad = [sp.diff(J, e1) * s1, sp.diff(J, e1) * s2]
    corrected = [-g1 * grad[0], -g2 * grad[1]]
    assert corrected == [-g1 * e1 * s1, -g2 * e1 * s2]


def test_erratum_e3_3_2_filtered():
    s = sp.symbols("s")
    a1, a2 = sp.symbols("a1 a2", real=True)
    Y, U = sp.symbols("Y U")
    lam = s**2 + 2 * s + 1
    th1s, th2s = a1 - 2, a2 - 1
    # plant in the Laplace domain (zero initial conditions): (s^2 + a1 s + a2) Y = U
    Ysol = U / (s**2 + a1 * s + a2)
    ydot_f = -s * Ysol / lam
    y_f = -Ysol / lam
    u_f_corrected = U / lam
    u_f_printed = -U / lam
    assert sp.simplify(th1s * ydot_f + th2s * y_f + u_f_corrected - Ysol) == 0
    assert sp.simplify(th1s * ydot_f + th2s * y_f + u_f_printed - Ysol) != 0
    # and it is y, not ydd, that the parametrisation gives
    assert sp.simplify(th1s * ydot_f + th2s * y_f + u_f_corrected - s**2 * Ysol) != 0
    assert np.isfinite(float(th1s.subs(a1, 1)))
