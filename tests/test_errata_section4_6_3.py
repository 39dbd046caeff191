"""Proofs of the 4.6.3 errata (wheeled robot)."""

import numpy as np
import sympy as sp


def test_erratum_e4_6_3_atan2():
    xc, yc = -1.0, 1.0  # second quadrant: true polar angle 3 pi / 4
    assert np.isclose(np.arctan2(yc, xc), 3 * np.pi / 4)
    assert not np.isclose(np.arctan(yc / xc), 3 * np.pi / 4)
    # with the atan2 angle, z1_dot = u1 cos(z2 - theta) holds in every quadrant
    t = sp.Symbol("t")
    theta, u1 = sp.symbols("theta u1", real=True)
    x = sp.Function("x")(t)
    y = sp.Function("y")(t)
    z1 = sp.sqrt(x**2 + y**2)
    subs = {sp.Derivative(x, t): u1 * sp.cos(theta), sp.Derivative(y, t): u1 * sp.sin(theta)}
    z1dot = sp.diff(z1, t).subs(subs)
    for xv, yv, th in [(-1.0, 1.0, 0.3), (-2.0, -0.5, 2.0), (-0.5, -1.5, -1.0)]:
        z2 = np.arctan2(yv, xv)
        val = float(z1dot.subs({x: xv, y: yv, theta: th, u1: 1.0}))
        assert np.isclose(val, np.cos(z2 - th))
        z2_wrong = np.arctan(yv / xv)
        assert not np.isclose(val, np.cos(z2_wrong - th))


def test_erratum_e4_6_3_claim():
    z1, z2, z3 = sp.symbols("z1 z2 z3", real=True)
    u1 = -z1 * sp.cos(z3)
    ut = z3 + (z2 + z3) * sp.cos(z3) * sp.sin(z3) / z3
    z1d = u1 * sp.cos(z3)
    z2d = -u1 * sp.sin(z3) / z1
    z3d = -u1 * sp.sin(z3) / z1 - ut
    vdot = z1 * z1d + z2 * z2d + z3 * z3d
    assert sp.simplify(vdot - (-((z1 * sp.cos(z3)) ** 2) - z3**2)) == 0
    # semi-definite only: Vdot = 0 at z1 = z3 = 0 for any z2
    at_z2_axis = sp.limit(sp.limit(vdot, z3, 0), z1, 0)
    assert at_z2_axis == 0
    # on that set z3 cannot stay at 0 unless z2 = 0 (LaSalle): lim z3dot = -z2
    assert sp.simplify(sp.limit(z3d, z3, 0) - (-z2)) == 0
