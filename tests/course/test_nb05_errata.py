"""Proofs of the 4.6.1-4.6.2 errata (backstepping)."""

import re
from functools import cache

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.linalg import expm

xi, eta, k1, k2, nu = sp.symbols("xi eta k1 k2 nu", real=True)
phi = -(xi**4) - sp.sin(xi) - k1 * xi
xi_dot = xi**4 + sp.sin(xi) + eta


def printed_4_6_1_loop():  # "in closed loop phi(xi) = -k1 xi"
    return sp.simplify(phi - (-k1 * xi)) == 0


def corrected_4_6_1_loop():  # with eta = phi(xi): xi_dot = -k1 xi
    return sp.simplify(xi_dot.subs(eta, phi) - (-k1 * xi)) == 0


def test_erratum_e4_6_1_closed_loop():
    assert printed_4_6_1_loop() is False and corrected_4_6_1_loop() is True


def _v1dot_is(gain):
    v1dot = sp.diff(xi**2 / 2, xi) * xi_dot.subs(eta, phi)
    return sp.simplify(v1dot - (-gain * xi**2)) == 0


def printed_4_6_1_v1dot():
    return _v1dot_is(k2)


def corrected_4_6_1_v1dot():
    return _v1dot_is(k1)


def test_erratum_e4_6_1_v1dot():
    assert printed_4_6_1_v1dot() is False and corrected_4_6_1_v1dot() is True
    # the same V1 is the first term of the composite V = (xi^2 + z^2) / 2
    z = sp.Symbol("z", real=True)
    assert sp.simplify(xi**2 / 2 + z**2 / 2 - (xi**2 + z**2) / 2) == 0


def _law_gives_target(last_term):
    """The law nu = -xi - (4 xi^3 + cos xi + k1)(z - k1 xi) - last_term (solved for nu if it
    contains nu) makes Vdot = -k1 xi^2 - k2 z^2."""
    z = sp.Symbol("z", real=True)
    zdot = nu + (4 * xi**3 + sp.cos(xi) + k1) * (z - k1 * xi)
    law = sp.solve(sp.Eq(nu, -xi - (4 * xi**3 + sp.cos(xi) + k1) * (z - k1 * xi) - last_term(z)),
                   nu)[0]  # fmt: skip
    vdot = xi * (z - k1 * xi) + z * zdot.subs(nu, law)
    return sp.simplify(vdot - (-k1 * xi**2 - k2 * z**2)) == 0


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_6_1_nu():
    return _law_gives_target(lambda z: k2 * nu)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_6_1_nu():
    return _law_gives_target(lambda z: k2 * z)


def test_erratum_e4_6_1_nu():
    assert printed_4_6_1_nu() is False and corrected_4_6_1_nu() is True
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


def _general_law_works(sign):
    f = sp.Function("f")
    phi_g = -f(xi) - k1 * xi
    z = eta - phi_g
    xidot = f(xi) + eta
    phidot = sp.diff(phi_g, xi) * xidot
    zdot = sp.diff(z, eta) * nu + sp.diff(z, xi) * xidot  # chain rule, not the formula
    law = -xi + sign * phidot - k2 * z
    vdot = sp.expand(xi * xidot + z * zdot.subs(nu, law))
    return sp.simplify(vdot - sp.expand(-k1 * xi**2 - k2 * z**2)) == 0


def printed_4_6_2_sign():  # nu = -xi - phidot - k2 z
    return _general_law_works(-1)


def corrected_4_6_2_sign():  # nu = -xi + phidot - k2 z
    return _general_law_works(+1)


def test_erratum_e4_6_2_phidot_sign():
    assert printed_4_6_2_sign() is False and corrected_4_6_2_sign() is True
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


# ---------------------------------------------------------------- the simulation of figure 7
K = 5.0
X0 = np.array([1.8, 7.4])
T_FINAL = 5.0
T_EVAL = np.linspace(0.0, T_FINAL, 201)


def closed_loop(t, x):
    """(4.29)-(4.30) with the corrected (4.33), written out by hand."""
    s, e = x
    z = e + s**4 + np.sin(s) + K * s
    nu = -s - (4 * s**3 + np.cos(s) + K) * (z - K * s) - K * z
    return np.array([s**4 + np.sin(s) + e, nu])


def exact(t):
    """In (xi, z) the closed loop is linear: (xi, z)(t) = expm(A t) (xi, z)(0)."""
    A = np.array([[-K, 1.0], [-1.0, -K]])
    w0 = np.array([X0[0], X0[1] + X0[0] ** 4 + np.sin(X0[0]) + K * X0[0]])
    W = np.column_stack([expm(A * ti) @ w0 for ti in t])
    s, z = W
    return np.vstack([s, z - s**4 - np.sin(s) - K * s])


def jacobian(x, h=1e-6):
    return np.column_stack(
        [(closed_loop(0, x + h * e) - closed_loop(0, x - h * e)) / (2 * h) for e in np.eye(2)]
    )


def run(method, rtol, atol):
    """Integrate; return (accepted steps, RHS evaluations, max error against the exact solution)."""
    sol = solve_ivp(
        closed_loop, (0.0, T_FINAL), X0, method=method, rtol=rtol, atol=atol, dense_output=True
    )
    assert sol.success
    return sol.t.size - 1, sol.nfev, float(np.max(np.abs(sol.sol(T_EVAL) - exact(T_EVAL))))


def fixed_step_error(method, h):
    """Max error against the exact solution of a fixed-step run (every step has length h)."""
    sol = solve_ivp(
        closed_loop, (0.0, T_FINAL), X0, method=method, rtol=1.0, atol=1e9, first_step=h,
        max_step=h, dense_output=True,
    )  # fmt: skip
    assert sol.success and np.allclose(np.diff(sol.t)[:-1], h)
    return float(np.max(np.abs(sol.sol(T_EVAL) - exact(T_EVAL))))


def test_beyond_e4_6_1_stiff():
    # the exact solution is right: it satisfies the ODE (central differences in time)
    t = np.linspace(0.0, T_FINAL, 2001)
    x = exact(t)
    dxdt = np.gradient(x, t, axis=1, edge_order=2)
    f = np.column_stack([closed_loop(0, x[:, i]) for i in range(t.size)])
    assert np.max(np.abs(dxdt - f)[:, 5:-5]) < 1e-2 * np.max(np.abs(f))
    # Jacobian eigenvalues along the trajectory stay moderate
    lam = np.array([np.abs(np.linalg.eigvals(jacobian(x[:, i]))).max() for i in range(0, 2001, 10)])
    assert lam.max() < 30.0
    assert np.all(lam[lam.size // 5 :] < 5.2)  # |-5 +- i| = 5.1 after the first second
    # MATLAB's defaults (RelTol 1e-3, AbsTol 1e-6): ode45's pair is the more accurate here
    _, _, e23 = run("RK23", 1e-3, 1e-6)
    _, _, e45 = run("RK45", 1e-3, 1e-6)
    assert e45 < e23
    # the same work with fixed steps (atol = 1e9 accepts every step; max_step sets it): RK23 costs
    # 3 evaluations per step and RK45 6, so RK45 at 2h does RK23's work at h; no counts asserted
    for h in (0.01, 0.005):
        assert fixed_step_error("RK45", 2 * h) < fixed_step_error("RK23", h) / 4
    # in (xi, z) the loop is linear with eigenvalues -5 +- i
    assert np.allclose(sorted(np.linalg.eigvals(np.array([[-K, 1.0], [-1.0, -K]])).imag), [-1, 1])


def _undefined_names(matlab: str) -> list[str]:
    """Names read before they are assigned (function handles @f and calls excluded)."""
    assigned, undefined = set(), []
    for line in matlab.strip().splitlines():
        lhs, rhs = line.split("=", 1)
        rhs = re.sub(r"'[^']*'(?=;)", "", rhs)  # string literals such as 'Ex1p1closedloop'
        for match in re.finditer(r"(@?)([A-Za-z_]\w*)(\s*\()?", rhs):
            handle, name, call = match.groups()
            if handle or call or name in assigned:
                continue
            undefined.append(name)
        assigned |= set(re.findall(r"[A-Za-z_]\w*", lhs))
    return undefined


PRINTED = """
Y0=[1.8, 7.4]';
TSPAN=[0,5];
ODEFUN='Ex1p1closedloop';
[TOUT,YOUT] = ode23(@Ex1p1closedloop,TSPAN,YO');
"""
CORRECTED = """
Y0=[1.8, 7.4]';
TSPAN=[0,5];
[TOUT,YOUT] = ode23(@Ex1p1closedloop,TSPAN,Y0);
"""


def _run_matlab(code):
    """Run the four-line MATLAB snippet as Python: transposes, handles, [A,B] = ...

    Ex1p1closedloop is the closed loop (4.29)-(4.30) with the corrected (4.33) and ode23 a
    Bogacki-Shampine solver (scipy's RK23 at MATLAB's default tolerances). Returns YOUT, or
    None when the snippet stops with an error (an undefined name).
    """
    py = []
    for line in code.strip().splitlines():
        line = re.sub(r"\[([\d., ]+)\]'", r"np.array([\1])", line)  # column literal
        line = re.sub(r"(\w+)'\)", r"\1)", line)  # transpose of a vector argument
        line = re.sub(r"@(\w+)", r"\1", line)  # function handle
        line = re.sub(r"^\[(\w+),(\w+)\] =", r"\1, \2 =", line)
        py.append(line.rstrip(";"))

    def ode23(fun, tspan, y0):
        if isinstance(fun, str):
            raise TypeError("ode23 needs a function")
        sol = solve_ivp(fun, tspan, np.asarray(y0, float), method="RK23", rtol=1e-3, atol=1e-6,
                        t_eval=T_EVAL)  # fmt: skip
        return sol.t, sol.y

    env = {"np": np, "ode23": ode23, "Ex1p1closedloop": closed_loop}
    try:
        exec("\n".join(py), env)  # noqa: S102 - our own four lines, translated above
    except NameError:
        return None
    return env["YOUT"]


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_6_1_matlab():  # the printed snippet runs and simulates figure 7
    yout = _run_matlab(PRINTED)
    return yout is not None and bool(np.max(np.abs(yout - exact(T_EVAL))) < 1.0)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_6_1_matlab():
    yout = _run_matlab(CORRECTED)
    return yout is not None and bool(np.max(np.abs(yout - exact(T_EVAL))) < 1.0)


def test_erratum_e4_6_1_matlab_y0():
    assert printed_4_6_1_matlab() is False and corrected_4_6_1_matlab() is True
    assert _undefined_names(PRINTED) == ["YO"]
    assert _undefined_names(CORRECTED) == []
    assert _undefined_names("a=1;\nb=c'+a;") == ["c"]


def test_beyond_e4_6_2_f0():
    f = sp.cos(xi)
    phi_g = -f - k1 * xi
    z = eta - phi_g
    xidot = f + eta
    law = -xi + sp.diff(phi_g, xi) * xidot - k2 * z
    at_origin = {xi: 0, eta: 0}
    # the origin is not an equilibrium of the closed loop ...
    assert xidot.subs(at_origin) == 1
    # ... V is not zero there, so it is not positive definite about 0 ...
    V = (xi**2 + z**2) / 2
    assert V.subs(at_origin) == sp.Rational(1, 2)
    # ... and (0, -f(0)) is the equilibrium, where V = 0
    eq = {xi: 0, eta: -f.subs(xi, 0)}
    assert xidot.subs(eq) == 0 and sp.simplify(law.subs(eq)) == 0 and V.subs(eq) == 0
    # the notes' statement holds in (xi, z): there V is positive definite about 0 and
    # Vdot = -k1 xi^2 - k2 z^2
    zs = sp.Symbol("z", real=True)
    xid = zs - k1 * xi
    zd = (nu - sp.diff(phi_g, xi) * xidot).subs(nu, law).subs(eta, zs + phi_g)
    vd = sp.simplify(xi * xid + zs * zd)
    assert sp.simplify(vd - (-k1 * xi**2 - k2 * zs**2)) == 0
    # with f(0) = 0 (the 4.6.1 example) the origin is the equilibrium
    assert (xi**4 + sp.sin(xi)).subs(xi, 0) == 0


CLAIMS = {
    "4.6.1-closed-loop": [(printed_4_6_1_loop, corrected_4_6_1_loop)],
    "4.6.1-v1dot": [(printed_4_6_1_v1dot, corrected_4_6_1_v1dot)],
    "4.6.1-nu": [(printed_4_6_1_nu, corrected_4_6_1_nu)],
    "4.6.1-matlab-y0": [(printed_4_6_1_matlab, corrected_4_6_1_matlab)],
    "4.6.2-phidot-sign": [(printed_4_6_2_sign, corrected_4_6_2_sign)],
}
