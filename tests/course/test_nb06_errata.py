"""Proofs of the 4.6.3 errata (wheeled robot)."""

from functools import cache

import numpy as np
import sympy as sp


def _polar_model_holds(angle):
    """The notes' polar rates z1' = u1 cos z3, z2' = -u1 sin z3/z1 at a left-half-plane pose."""
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import derive_polar_dynamics

    xv, yv, th, u1v = -1.2, 0.5, 0.4, 1.0
    r = np.hypot(xv, yv)
    xdot, ydot = u1v * np.cos(th), u1v * np.sin(th)
    true = [(xv * xdot + yv * ydot) / r, (xv * ydot - yv * xdot) / r**2]
    z2v = angle(yv, xv)
    vals = {sp.Symbol("z1", real=True): r, sp.Symbol("z2", real=True): z2v}
    vals[sp.Symbol("z3", real=True)] = z2v - th
    vals[sp.Symbol("u1", real=True)] = u1v
    rhs = derive_polar_dynamics()
    return bool(np.allclose([float(rhs[0].subs(vals)), float(rhs[1].subs(vals))], true))


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_6_3_atan2():
    return _polar_model_holds(lambda y, x: np.arctan(y / x))


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_6_3_atan2():
    return _polar_model_holds(np.arctan2)


CLAIMS = {"4.6.3-atan2": [(printed_4_6_3_atan2, corrected_4_6_3_atan2)]}


def test_erratum_e4_6_3_atan2():
    assert printed_4_6_3_atan2() is False and corrected_4_6_3_atan2() is True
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
    _polar_rates_flip_sign_with_arctan()


def test_beyond_e4_6_3_claim():
    z1, z2, z3 = sp.symbols("z1 z2 z3", real=True)
    u1 = -z1 * sp.cos(z3)
    ut = z3 + (z2 + z3) * sp.cos(z3) * sp.sin(z3) / z3
    z1d = u1 * sp.cos(z3)
    z2d = -u1 * sp.sin(z3) / z1
    z3d = -u1 * sp.sin(z3) / z1 - ut
    vdot = z1 * z1d + z2 * z2d + z3 * z3d
    assert sp.simplify(vdot - (-((z1 * sp.cos(z3)) ** 2) - z3**2)) == 0  # the notes' Vdot: right
    # semi-definite only: Vdot = 0 at z1 = z3 = 0 for any z2
    at_z2_axis = sp.limit(sp.limit(vdot, z3, 0), z1, 0)
    assert at_z2_axis == 0
    # on that set z3 cannot stay at 0 unless z2 = 0 (LaSalle): lim z3dot = -z2
    assert sp.simplify(sp.limit(z3d, z3, 0) - (-z2)) == 0
    _closed_loop_smooth_and_converges()


def _polar_rates_flip_sign_with_arctan():
    # with arctan(y/x) in the left half plane both polar rates of the notes change sign
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import derive_polar_dynamics

    xv, yv, th, u1v = -1.2, 0.5, 0.4, 1.0
    r = np.hypot(xv, yv)
    xdot, ydot = u1v * np.cos(th), u1v * np.sin(th)
    true = [(xv * xdot + yv * ydot) / r, (xv * ydot - yv * xdot) / r**2]
    rhs = derive_polar_dynamics()
    for z2v, sign in [(np.arctan2(yv, xv), 1), (np.arctan(yv / xv), -1)]:
        vals = {sp.Symbol("z1", real=True): r, sp.Symbol("z2", real=True): z2v}
        vals[sp.Symbol("z3", real=True)] = z2v - th
        vals[sp.Symbol("u1", real=True)] = u1v
        got = [float(rhs[0].subs(vals)), float(rhs[1].subs(vals))]
        assert np.allclose(got, sign * np.array(true))


def _closed_loop_smooth_and_converges():
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_sim import simulate_polar
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import polar_closed_loop

    z1 = sp.Symbol("z1", real=True)
    for e in polar_closed_loop(gains=False).rhs:
        assert z1 not in sp.denom(sp.together(e)).free_symbols
    # started on the line where Vdot = 0 (z1 = z3 = 0, z2 = 1), z3 leaves it at once
    tr = simulate_polar([0.0, 1.0, 0.0], 40.0)
    assert tr.ok and tr["z3"][1] < 0
    assert np.abs(tr.x[:, -1]).max() < 1e-6
