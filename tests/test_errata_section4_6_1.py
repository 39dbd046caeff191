"""Proofs of the 4.6.1-4.6.2 errata (backstepping)."""

import sympy as sp

xi, eta, k1, k2, nu = sp.symbols("xi eta k1 k2 nu", real=True)
phi = -(xi**4) - sp.sin(xi) - k1 * xi
xi_dot = xi**4 + sp.sin(xi) + eta


def test_erratum_e4_6_1_closed_loop():
    assert sp.simplify(xi_dot.subs(eta, phi) - (-k1 * xi)) == 0
    assert sp.simplify(phi - (-k1 * xi)) != 0


def test_erratum_e4_6_1_v1dot():
    v1dot = xi * xi_dot.subs(eta, phi)
    assert sp.simplify(v1dot - (-k1 * xi**2)) == 0
    assert sp.simplify(v1dot - (-k2 * xi**2)) != 0


def test_erratum_e4_6_1_nu():
    z = sp.Symbol("z", real=True)
    # dynamics in (xi, z): xi_dot = z - k1 xi, z_dot = nu + (4 xi^3 + cos xi + k1)(z - k1 xi)
    zdot = nu + (4 * xi**3 + sp.cos(xi) + k1) * (z - k1 * xi)
    law = -xi - (4 * xi**3 + sp.cos(xi) + k1) * (z - k1 * xi) - k2 * z
    vdot = xi * (z - k1 * xi) + z * zdot.subs(nu, law)
    assert sp.simplify(vdot - (-k1 * xi**2 - k2 * z**2)) == 0
    # the printed law has nu on its right-hand side: solving nu = (...) - k2 nu gives
    # nu = (...)/(1 + k2), which does not produce the negative definite Vdot
    printed = sp.solve(
        sp.Eq(nu, -xi - (4 * xi**3 + sp.cos(xi) + k1) * (z - k1 * xi) - k2 * nu), nu
    )[0]
    vdot_printed = xi * (z - k1 * xi) + z * zdot.subs(nu, printed)
    assert sp.simplify(vdot_printed - (-k1 * xi**2 - k2 * z**2)) != 0
    # and the change of variables (4.32) reproduces the z dynamics
    zexpr = eta - phi
    zdot_direct = sp.diff(zexpr, eta) * nu + sp.diff(zexpr, xi) * xi_dot
    assert sp.simplify(zdot_direct - zdot.subs(z, zexpr)) == 0


def test_erratum_e4_6_2_phidot_sign():
    f = sp.Function("f")
    phi_g = -f(xi) - k1 * xi
    z = eta - phi_g
    xidot = f(xi) + eta
    phidot = sp.diff(phi_g, xi) * xidot
    zdot = nu - phidot  # d/dt (eta - phi)
    assert sp.simplify(sp.diff(z, eta) * nu + sp.diff(z, xi) * xidot - zdot) == 0
    V_dot = lambda law: sp.expand(xi * xidot + z * zdot.subs(nu, law))  # noqa: E731
    corrected = -xi + phidot - k2 * z
    printed = -xi - phidot - k2 * z
    target = sp.expand(-k1 * xi**2 - k2 * z**2)
    assert sp.simplify(V_dot(corrected) - target) == 0
    assert sp.simplify(V_dot(printed) - target) != 0
