"""Proofs of the section 4.1-4.5 errata (Lyapunov stability), and of the rows that go beyond.

Each erratum registers in ``CLAIMS`` pairs ``(printed, corrected)`` of callables, each True
iff its claim holds on the row's concrete case; the row's test and the swap meta-test of
``test_errata.py`` require ``printed() is False`` and ``corrected() is True``.
"""

from functools import cache

import numpy as np
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.simulation import iterate_map, simulate
from nlctrl_helpers.course.nb04_lyapunov.comparison_functions import (
    check_class_K_infinity,
    check_class_KL,
)
from nlctrl_helpers.course.nb04_lyapunov.discrete_stability import check_norm_argument, power_norms
from nlctrl_helpers.course.nb04_lyapunov.stability_examples import saturating_map, vinograd


def test_beyond_e4_1_everywhere():
    # For any C1 V and any f with f(0) = 0, Vdot(0) = grad V(0) . f(0) = 0.
    x1, x2 = sp.symbols("x1 x2", real=True)
    V = sp.Function("V")(x1, x2)
    f = [sp.Function("f1")(x1, x2), sp.Function("f2")(x1, x2)]
    vdot = sp.diff(V, x1) * f[0] + sp.diff(V, x2) * f[1]
    at0 = vdot.subs({x1: 0, x2: 0}).subs({f[0].subs({x1: 0, x2: 0}): 0})
    at0 = at0.subs({f[1].subs({x1: 0, x2: 0}): 0})
    assert sp.simplify(at0) == 0
    # and a merely semidefinite Vdot: pendulum energy, Vdot = -b x2^2 = 0 on the x1 axis
    a, b = sp.symbols("a b", positive=True)
    E = a * (1 - sp.cos(x1)) + x2**2 / 2
    vdot_e = sp.diff(E, x1) * x2 + sp.diff(E, x2) * (-a * sp.sin(x1) - b * x2)
    assert sp.simplify(vdot_e + b * x2**2) == 0
    assert vdot_e.subs(x2, 0) == 0


def _pnorm_formula(p):
    return (sp.Integer(3) ** p + sp.Integer(4) ** p + 1) ** (1 / p)  # x = (3, -4, 1)


def printed_4_2_2():  # the sum formula, at p = infinity, is ||x||_inf = max |x_i| = 4
    return _pnorm_formula(sp.oo) == 4


def corrected_4_2_2():  # ||x||_inf = max |x_i| is the formula's limit as p -> infinity
    p = sp.Symbol("p", positive=True)
    return sp.limit(_pnorm_formula(p), p, sp.oo) == 4 == max(abs(v) for v in (3, -4, 1))


def test_erratum_e4_2_2_pnorm_inf():
    assert printed_4_2_2() is False and corrected_4_2_2() is True
    x = np.array([3.0, -4.0, 1.0])
    for p in (1, 2, 3.5):
        assert np.isclose(np.sum(np.abs(x) ** p) ** (1 / p), np.linalg.norm(x, p))
    # the p-norms tend to max |x_i| = 4 ...
    p = sp.Symbol("p", positive=True)
    expr = (3**p + 4**p + 1) ** (1 / p)
    assert sp.limit(expr, p, sp.oo) == 4
    assert np.isclose(np.sum(np.abs(x) ** 400) ** (1 / 400), 4.0, rtol=1e-3)
    # ... while the literal formula at p = inf is inf**0 = 1, not 4
    with np.errstate(over="ignore"):
        literal = np.sum(np.abs(x) ** np.inf) ** (1 / np.inf)
    assert literal == 1.0 and np.linalg.norm(x, np.inf) == 4.0


def _l_part_holds(s_values):
    """beta(s, t) = s exp(-t): beta(s, .) strictly decreasing for every s in s_values."""
    t = sp.Symbol("t", nonnegative=True)
    return all(
        sp.ask(sp.Q.negative(sp.diff(sv * sp.exp(-t), t)), sp.Q.nonnegative(t)) is True
        for sv in s_values
    )


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_2_3():  # s exp(-t) is of class KL when beta(s, .) must be in L for each s >= 0
    return _l_part_holds([sp.Integer(0), sp.Symbol("s", positive=True)])


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_2_3():  # ... for each s > 0
    return _l_part_holds([sp.Symbol("s", positive=True)])


def test_erratum_e4_2_3_kl_s0():
    assert printed_4_2_3() is False and corrected_4_2_3() is True
    s, t = sp.symbols("s t", nonnegative=True)
    candidates = [s * sp.exp(-t), s / (1 + s * t), s**2 / (1 + t)]
    for beta in candidates:
        # K in s for each t forces beta(0, t) = 0 for all t: constant, not strictly decreasing
        assert sp.simplify(beta.subs(s, 0)) == 0
        assert check_class_KL(beta).holds  # corrected definition (s > 0)
        literal = check_class_KL(beta, include_zero_s=True)  # the notes' s >= 0
        assert not literal.holds and literal.failed == "beta(s, .): strictly decreasing"
        assert literal.witness[1] == ("s", 0.0)


def _def8_example():
    """x' = -x/(1+t): (uniformly stable, attractive, uniformly attractive)."""
    t, t0, x0, T = sp.symbols("t t0 x0 T", positive=True)
    sol = x0 * (1 + t0) / (1 + t)
    assert sp.simplify(sp.diff(sol, t) + sol / (1 + t)) == 0 and sol.subs(t, t0) == x0
    uniformly_stable = bool(sp.simplify(sol.subs(t, t0 + T) / x0 - 1).is_negative)  # |s|<|x0|
    attractive = sp.limit(sol, t, sp.oo) == 0
    worst = sp.limit(sol.subs(t, t0 + T) / x0, t0, sp.oo)  # sup over t0 of |s(t0 + T)|/|x0|
    uniformly_attractive = sp.limit(worst, T, sp.oo) == 0
    return uniformly_stable, attractive, uniformly_attractive


# x' = -x/(1+t) is the textbook asymptotically stable system that is not *uniformly* so
# (halving takes 1 + t0 seconds): a definition of UAS must reject it.
@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_2_4_def8():  # UAS := uniformly stable and attractive; rejects it
    us, att, _ = _def8_example()
    return us and not (us and att)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_2_4_def8():  # UAS := uniformly stable and uniformly attractive; rejects it
    us, _, uatt = _def8_example()
    return us and not (us and uatt)


def test_erratum_e4_2_4_def8_uniform():
    assert printed_4_2_4_def8() is False and corrected_4_2_4_def8() is True
    t, t0, x0 = sp.symbols("t t0 x0", positive=True)
    sol = x0 * (1 + t0) / (1 + t)
    assert sp.simplify(sp.diff(sol, t) + sol / (1 + t)) == 0  # solves xdot = -x/(1+t)
    assert sol.subs(t, t0) == x0
    assert sp.limit(sol, t, sp.oo) == 0  # attractive
    assert sp.simplify(sol / x0 - 1 + (t - t0) / (1 + t)) == 0  # |x| <= |x0|: uniformly stable
    # time T(t0) until |x| = |x0|/2 is 1 + t0: unbounded, so not uniformly attractive
    T = sp.solve(sp.Eq(sol.subs(t, t0 + sp.Symbol("T")), x0 / 2), sp.Symbol("T"))
    assert len(T) == 1 and sp.simplify(T[0] - (1 + t0)) == 0


_t, _t0, _x0, _ca, _cb, _tau = sp.symbols("t t0 x0 a b tau", positive=True)
_SOL_DECAY = _x0 * sp.exp(-(_t - _t0))  # x' = -x


def printed_4_2_4_def9():
    """x' = -x is exponentially stable by the printed bound a|x0|exp(-b t), some a, b > 0.

    Symbolically in a, b > 0: at t = t0 = ln(a)/b + 1 the solution over the bound is e^b > 1.
    """
    t0v = sp.log(_ca) / _cb + 1
    ratio = (_SOL_DECAY / (_ca * _x0 * sp.exp(-_cb * _t))).subs({_t: t0v, _t0: t0v})
    # e^b > 1 because b > 0 and exp is increasing
    return not (sp.simplify(ratio - sp.exp(_cb)) == 0 and _cb.is_positive)


def corrected_4_2_4_def9():  # ... by a|x0|exp(-b(t - t0)): a = 1, b = 1/2 hold for all t >= t0
    ratio = (_SOL_DECAY / (_x0 * sp.exp(-(_t - _t0) / 2))).subs(_t, _t0 + _tau)
    return sp.simplify(ratio - sp.exp(-_tau / 2)) == 0 and (-_tau / 2).is_nonpositive  # <= 1


def test_erratum_e4_2_4_def9_t0():
    assert printed_4_2_4_def9() is False and corrected_4_2_4_def9() is True
    assert sp.simplify(sp.diff(_SOL_DECAY, _t) + _SOL_DECAY) == 0
    assert _SOL_DECAY.subs(_t, _t0) == _x0


# ------------------------------------------------------------------ 4.2.4 change of variables
_xb = sp.Symbol("xbar", real=True)
_tt = sp.Symbol("t", real=True)


def _shift_claim(rhs_of_xbar):
    """x' = 1 - x^2, x0 = 1: does xbar = x - 1 obey xbar' = rhs(xbar), with rhs(0) = 0?

    Checked on the solution x = tanh(t) (so xbar = tanh(t) - 1) and at the equilibrium.
    """
    xbar_t = sp.tanh(_tt) - 1
    along = sp.simplify(sp.diff(xbar_t, _tt) - rhs_of_xbar(xbar_t)) == 0
    return along and rhs_of_xbar(sp.Integer(0)) == 0


def printed_4_2_4_shift():  # xbar' = f(t, xbar)
    return _shift_claim(lambda v: 1 - v**2)


def corrected_4_2_4_shift():  # xbar' = f(t, xbar + x0)
    return _shift_claim(lambda v: 1 - (v + 1) ** 2)


def test_erratum_e4_2_4_change_of_variables():
    assert printed_4_2_4_shift() is False and corrected_4_2_4_shift() is True
    assert sp.simplify(sp.diff(sp.tanh(_tt), _tt) - (1 - sp.tanh(_tt) ** 2)) == 0
    assert sp.expand(1 - (_xb + 1) ** 2) == -2 * _xb - _xb**2  # the row's fbar


# ------------------------------------------------------------------ 4.2.4 Definition 6, delta > 0
def _implication_holds(delta, eps):
    """For x' = x from t0 = 0: ||x0|| < delta implies |x0 e^t| < eps for all t >= 0?

    Decided exactly: the premise set {x0 : |x0| < delta} is empty iff delta <= 0; otherwise
    x0 = delta/2 reaches |x| = e (delta/2 + eps) > eps at t = ln(1 + 2 eps/delta) + 1 > 0.
    """
    x0 = sp.Symbol("x0", real=True)
    premise = sp.solveset(sp.Abs(x0) < delta, x0, sp.S.Reals)
    if premise is sp.S.EmptySet:
        return True
    t_hit = sp.log(1 + 2 * eps / delta) + 1
    reached = sp.simplify(delta / 2 * sp.exp(t_hit))
    assert sp.simplify(reached - sp.E * (delta / 2 + eps)) == 0 and t_hit.is_positive
    return not (reached - eps).is_positive


def printed_4_2_4_def6():  # under the printed Definition 6 (any delta), x' = x is unstable
    # stable iff for each eps > 0 some delta works; delta = 0 works for every eps tried
    return not all(_implication_holds(sp.Integer(0), eps) for eps in (sp.Rational(1, 10), 1, 10))


def corrected_4_2_4_def6():  # with delta > 0 it is unstable: eps = 1 defeats every delta > 0
    delta = sp.Symbol("delta", positive=True)
    return not _implication_holds(delta, sp.Integer(1))


def test_erratum_e4_2_4_def6_delta():
    assert printed_4_2_4_def6() is False and corrected_4_2_4_def6() is True
    for dv in (sp.Rational(1, 1000), sp.Integer(1), sp.Integer(50)):  # and concretely
        assert not _implication_holds(dv, sp.Integer(1))


# ------------------------------------------------------------------ 4.2.3 Definition 4, delta > 0
_xc = sp.Symbol("x", real=True)


def _unit_step(v):
    return sp.Piecewise((1, v > 0), (0, True))


def _continuity_implication(f, delta, eps):
    """At x0 = 0: does |x| < delta imply |f(x) - f(0)| < eps for every real x?

    Decided exactly: the premise set is empty iff delta <= 0 (the implication is then vacuously
    true); otherwise it is the interval (-delta, delta), and the implication is the inclusion
    of that interval in the set where |f(x) - f(0)| < eps.
    """
    premise = sp.solveset(sp.Abs(_xc) < delta, _xc, sp.S.Reals)
    if premise is sp.S.EmptySet:
        return True
    conclusion = sp.solveset(sp.Abs(f(_xc) - f(0)) < eps, _xc, sp.S.Reals)
    return bool(premise.is_subset(conclusion))


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_2_3_def4():  # the printed Definition 4 (any delta) calls the unit step discontinuous
    # continuous iff for each eps some delta works; delta = 0 works for every eps tried
    eps_values = (sp.Rational(1, 10), sp.Rational(1, 2), sp.Integer(1))
    return not all(_continuity_implication(_unit_step, sp.Integer(0), e) for e in eps_values)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_2_3_def4():  # with delta > 0: eps = 1/2 defeats every delta > 0; x is continuous
    delta, eps = sp.Symbol("delta", positive=True), sp.Symbol("epsilon", positive=True)
    step_rejected = not _continuity_implication(_unit_step, delta, sp.Rational(1, 2))
    identity_accepted = _continuity_implication(lambda v: v, eps, eps)  # delta = eps
    return step_rejected and identity_accepted


def test_erratum_e4_2_3_def4_delta():
    assert printed_4_2_3_def4() is False and corrected_4_2_3_def4() is True
    # the witness of the jump, for concrete delta > 0: x = delta/2 is in the premise, jump 1
    for dv in (sp.Rational(1, 1000), sp.Integer(1), sp.Integer(50)):
        assert sp.Abs(dv / 2) < dv and _unit_step(dv / 2) - _unit_step(0) == 1
        assert not _continuity_implication(_unit_step, dv, sp.Rational(1, 2))
    # a continuous function at the same point passes with a suitable delta > 0, not any
    for ev in (sp.Rational(1, 10), sp.Integer(2)):
        assert _continuity_implication(lambda v: 3 * v, ev / 3, ev)  # delta = eps/3 for 3x
        assert not _continuity_implication(lambda v: 3 * v, ev, ev)  # a delta too large fails
        assert _continuity_implication(_unit_step, -ev, ev)  # delta < 0: vacuous, even the step


def test_beyond_e4_2_4_hierarchy():
    # stable, not attractive: harmonic oscillator keeps ||x|| constant
    t = np.linspace(0, 50, 501)
    x = np.vstack([np.cos(t), -np.sin(t)]) * 0.1
    assert np.allclose(np.linalg.norm(x, axis=0), 0.1)
    # attractive, not stable: Vinograd; from ||x0|| = 0.01 the excursion exceeds 0.9
    tr = simulate(vinograd(), 0.01 * np.array([np.cos(2.53), np.sin(2.53)]), 300.0)
    norms = np.linalg.norm(tr.x, axis=0)
    # over 300 s the pointwise path is not computable to rtol: "inaccurate", honestly
    assert tr.status in ("ok", "inaccurate") and norms.max() > 0.9 and norms[-1] < 0.01
    tr2 = simulate(vinograd(), 0.001 * np.array([np.cos(2.53), np.sin(2.53)]), 300.0)
    # the excursion does not shrink with delta
    assert tr2.status in ("ok", "inaccurate") and np.linalg.norm(tr2.x, axis=0).max() > 0.9
    # asymptotically, not exponentially: xdot = -x^3, x = x0/sqrt(1 + 2 x0^2 t)
    tt, x0, b = sp.symbols("t x0 b", positive=True)
    sol = x0 / sp.sqrt(1 + 2 * x0**2 * tt)
    assert sp.simplify(sp.diff(sol, tt) + sol**3) == 0
    assert sp.limit(sol * sp.exp(b * tt), tt, sp.oo) == sp.oo  # beats every exp(-b t)


# Theorem 4.1 as a quantified statement: (quantifier, variable) prefix and the variables of
# its matrix "||s(t, t0, x0)|| <= phi(||x0||) with x0 in B_r".
_THM41_MATRIX_VARS = {"t", "t0", "x0", "r", "phi"}


def _closed_without_shadowing(prefix):
    """Every variable of the matrix is bound, and no quantifier rebinds a bound variable."""
    bound = [v for _, v in prefix]
    return len(bound) == len(set(bound)) and _THM41_MATRIX_VARS <= set(bound)


def printed_4_2_4_thm41():  # for each t >= t0 there exist r(t0), phi_t0 ... for all t >= t0, x0
    return _closed_without_shadowing(
        [("all", "t"), ("exists", "r"), ("exists", "phi"), ("all", "t"), ("all", "x0")]
    )


def corrected_4_2_4_thm41():  # for each t0 >= 0 there exist r(t0), phi_t0 ... for all t, x0
    return _closed_without_shadowing(
        [("all", "t0"), ("exists", "r"), ("exists", "phi"), ("all", "t"), ("all", "x0")]
    )


def test_erratum_e4_2_4_thm41_t0():
    assert printed_4_2_4_thm41() is False and corrected_4_2_4_thm41() is True
    # phi must be allowed to depend on t0 (stable, not uniformly): x' = (6 t sin t - 2 t) x,
    # Khalil Example 4.19, x(t) = x0 exp(F(t) - F(t0)). The gain sup_{t >= t0} exp(F(t) - F(t0))
    # is finite for each t0 (the -t^2 wins) and at least exp(F(2 pi n + pi) - F(2 pi n)) from
    # t0 = 2 pi n: that lower bound grows without limit in n, so no phi serves every t0.
    tt, n = sp.Symbol("t", real=True), sp.Symbol("n", positive=True, integer=True)
    F = 6 * sp.sin(tt) - 6 * tt * sp.cos(tt) - tt**2
    assert sp.simplify(sp.diff(F, tt) - (6 * tt * sp.sin(tt) - 2 * tt)) == 0
    lower = sp.simplify(F.subs(tt, 2 * sp.pi * n + sp.pi) - F.subs(tt, 2 * sp.pi * n))
    assert sp.expand(lower - (4 * sp.pi * (6 - sp.pi) * n + 6 * sp.pi - sp.pi**2)) == 0
    assert sp.limit(lower, n, sp.oo) == sp.oo and 6 - sp.pi > 0
    assert sp.limit(F, tt, sp.oo) == -sp.oo  # each t0 has a finite gain


# ------------------------------------------------------------------ 4.3 Theorem 4.2
_xr = sp.Symbol("x", real=True)
_V42, _VDOT42 = _xr**2 / 2, sp.diff(_xr**2 / 2, _xr) * (-_xr)  # x' = -x, V = x^2/2


def printed_4_3_thm42():  # the printed hypothesis Vdot < 0 on all of B_r holds (r = 1)
    return sp.solveset(_VDOT42 >= 0, _xr, sp.Interval(-1, 1)) is sp.S.EmptySet


def corrected_4_3_thm42():  # Vdot <= 0 on B_r holds; Vdot < 0 exactly on B_r minus {0}
    bad = sp.solveset(_VDOT42 > 0, _xr, sp.Interval(-1, 1))
    zero = sp.solveset(sp.Eq(_VDOT42, 0), _xr, sp.Interval(-1, 1))
    return bad is sp.S.EmptySet and zero == sp.FiniteSet(0)


def test_erratum_e4_3_thm42_strict():
    assert printed_4_3_thm42() is False and corrected_4_3_thm42() is True
    # and the printed hypothesis fails for every C1 lpdf V(t, x) and every f with f(t, 0) = 0:
    # V(t, 0) = 0 for all t gives V_t(t, 0) = 0, so Vdot(t, 0) = V_t + V_x f = 0
    t, x1, x2 = sp.symbols("t x1 x2", real=True)
    V = sp.Function("V")(t, x1, x2)
    f = [sp.Function("f1")(t, x1, x2), sp.Function("f2")(t, x1, x2)]
    vdot = sp.diff(V, t) + sp.diff(V, x1) * f[0] + sp.diff(V, x2) * f[1]
    at0 = vdot.subs({x1: 0, x2: 0}).doit()
    at0 = at0.subs({f[0].subs({x1: 0, x2: 0}): 0, f[1].subs({x1: 0, x2: 0}): 0})
    Vt0 = sp.Function("V")(t, 0, 0)
    assert sp.simplify(at0.subs(sp.Derivative(Vt0, t), 0)) == 0


# ------------------------------------------------------------------ 4.3 Theorem 4.3 (Massera)
# g(t) = exp(-t) + sum_{n >= 1} exp(-16^n (t - n)^2): peaks g(n) >= 1 at every integer, and
# rigorous closed-form bounds (each Gaussian term <= 1; at most one is within 1/2 of t):
#   sup g <= 1 + 1 + sum_n exp(-16^n / 4) < 3,
#   int_0^oo g^2 <= 2 int exp(-2t) + 2 sum_n 2^n int exp(-2 16^n s^2) ds = 1 + 2 sqrt(pi/2),
# the last by Cauchy-Schwarz with weights 2^-n. With c = 4 > 1 + 2 sqrt(pi/2) = 3.51,
# V = x^2/g^2 (c - int_0^t g^2) >= x^2 (c - 3.51)/9: positive definite, radially unbounded.
_C_MASSERA = 4
_INT_G2_BOUND = 1 + 2 * sp.sqrt(sp.pi / 2)
_SUP_G_BOUND = 3


def _massera_g(tv, n_terms=60):
    n = np.arange(1, n_terms + 1)
    return np.exp(-tv) + np.sum(np.exp(-(16.0**n) * (tv - n) ** 2))


def _massera_hypotheses_hold():
    t, x, c = sp.symbols("t x c", real=True)
    g, G = sp.Function("g")(t), sp.Function("G")(t)  # G' = g^2
    V = x**2 / g**2 * (c - G)
    vdot = sp.diff(V, t).subs(sp.Derivative(G, t), g**2) + sp.diff(V, x) * sp.diff(g, t) / g * x
    ndf = sp.simplify(vdot + x**2) == 0  # Vdot = -x^2 for every g > 0
    tail = sum(sp.exp(-(sp.Integer(16) ** m) / 4) for m in range(1, 40))
    sup_ok = bool(2 + tail + sp.exp(-(sp.Integer(16) ** 40) / 4) * 2 < _SUP_G_BOUND)
    gauss = [sp.integrate(sp.exp(-2 * sp.Integer(16) ** m * t**2), (t, -sp.oo, sp.oo))
             for m in (1, 2)]  # fmt: skip
    cs_ok = all(
        sp.simplify(gi - sp.sqrt(sp.pi / 2) / 4**m) == 0
        for gi, m in zip(gauss, (1, 2), strict=True)
    )
    pdf = (
        bool(_C_MASSERA > _INT_G2_BOUND)
        and check_class_K_infinity(
            (_C_MASSERA - _INT_G2_BOUND) / _SUP_G_BOUND**2 * sp.Symbol("r") ** 2
        ).holds
    )
    return ndf and sup_ok and cs_ok and pdf


def _massera_attractive():
    """x(n) = x0 g(n)/g(0) with g(n) >= 1 and g(0) <= 1 + sum exp(-16^n n^2) < 1.001."""
    g0_bound = 1 + sum(sp.exp(-(sp.Integer(16) ** m) * m**2) for m in range(1, 30))
    return not bool(1 / g0_bound > sp.Rational(999, 1000))  # |x(n)| > 0.999 |x0| for all n


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_3_thm43():  # the printed Theorem 4.3 (time-varying V) holds on Massera's system
    return (not _massera_hypotheses_hold()) or _massera_attractive()


def _massera_decrescent():
    """V(t, x)/x^2 >= (c - 3.51)/g(t)^2 is unbounded: g(n + 1/2) -> 0 (about e^-(n + 1/2))."""
    ratios = [(_C_MASSERA - float(_INT_G2_BOUND)) / _massera_g(k + 0.5) ** 2 for k in (5, 10, 15)]
    return not (ratios[-1] > 1e12 and ratios[0] < ratios[1] < ratios[2])


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_3_thm43():  # the corrected theorem (decrescent V) is not contradicted by it
    return (not (_massera_hypotheses_hold() and _massera_decrescent())) or _massera_attractive()


def test_erratum_e4_3_thm43_decrescent():
    assert printed_4_3_thm43() is False and corrected_4_3_thm43() is True
    assert _massera_hypotheses_hold() and not _massera_attractive() and not _massera_decrescent()
    # the background at a midpoint is the e^-t term: the Gaussians add less than 1e-12 there
    assert abs(_massera_g(10.5) - np.exp(-10.5)) < 1e-12


# ------------------------------------------------------------------ 4.4 Lyapunov equation
_A44 = sp.Matrix([[0, 1], [-2, -3]])  # Hurwitz: eigenvalues -1, -2
_P44 = sp.Matrix(2, 2, sp.symbols("p11 p12 p21 p22"))


def _unique_solution_is_spd(equation):
    sol = sp.solve(list(equation(_A44, _P44) + sp.eye(2)), list(_P44), dict=True)
    assert len(sol) == 1  # unique
    P = _P44.subs(sol[0])
    return P == P.T and all(ev > 0 for ev in P.eigenvals())


def printed_4_4():  # AP + A'P = -Q (Q = I) has an SPD solution for this Hurwitz A
    return _unique_solution_is_spd(lambda A, P: A * P + A.T * P)


def corrected_4_4():  # A'P + PA = -Q does
    return _unique_solution_is_spd(lambda A, P: A.T * P + P * A)


def test_erratum_e4_4_lyap_eq():
    assert printed_4_4() is False and corrected_4_4() is True
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    Q = np.eye(2)
    # correct equation A'P + PA = -Q, solved by scipy as a X + X a^H = q with a = A'
    P = scipy.linalg.solve_continuous_lyapunov(A.T, -Q)
    assert np.allclose(A.T @ P + P @ A, -Q)
    assert np.all(np.linalg.eigvalsh(P) > 0)
    # Vdot = x'(A'P + PA)x = -x'Qx along xdot = Ax, for random x
    rng = np.random.default_rng(0)
    for xv in rng.normal(size=(5, 2)):
        vdot = (A @ xv) @ P @ xv + xv @ P @ (A @ xv)
        assert np.isclose(vdot, -xv @ Q @ xv)
    # the printed AP + A'P is not symmetric, so it cannot equal -Q
    printed = A @ P + A.T @ P
    assert not np.allclose(printed, printed.T)


_xs = sp.Symbol("x", real=True)


def _has_linearisation(f):
    """Some A makes (4.15) hold at 0: the two one-sided limits of (f - A x)/|x| both vanish."""
    a = sp.Symbol("a", real=True)
    one_sided = [sp.limit((f - a * _xs) / sp.Abs(_xs), _xs, 0, d) for d in "+-"]
    return sp.solve(one_sided, a) != []


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_4_1_setup():  # (4.15) is continuity: the continuous |x| (f(0) = 0) satisfies it
    return _has_linearisation(sp.Abs(_xs))


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_4_1_setup():  # (4.15) is differentiability: C1 sin x does, with A = f'(0)
    return _has_linearisation(sp.sin(_xs)) and sp.limit((sp.sin(_xs) - _xs) / _xs, _xs, 0) == 0


def test_erratum_e4_4_1_setup():
    assert printed_4_4_1_setup() is False and corrected_4_4_1_setup() is True
    # |x| is continuous with f(0) = 0, but (|x| - a x)/|x| -> 1 - a (x -> 0+) and 1 + a (x -> 0-)
    x, a = sp.symbols("x a", real=True)
    right = sp.limit((sp.Abs(x) - a * x) / sp.Abs(x), x, 0, "+")
    left = sp.limit((sp.Abs(x) - a * x) / sp.Abs(x), x, 0, "-")
    assert sp.simplify(right - (1 - a)) == 0 and sp.simplify(left - (1 + a)) == 0
    assert sp.solve([right, left], a) == []  # no A makes both vanish
    # for a C1 f, A = df/dx at 0 gives (4.15): f = sin(x), f1 = sin x - x
    assert sp.limit((sp.sin(x) - x) / x, x, 0) == 0
    # time-varying: Markus-Yamabe, frozen eigenvalues -1/4 +- i sqrt(7)/4, growing solution
    t = sp.Symbol("t", real=True)
    c, s = sp.cos(t), sp.sin(t)
    A = sp.Matrix([[-1 + sp.Rational(3, 2) * c**2, 1 - sp.Rational(3, 2) * s * c],
                   [-1 - sp.Rational(3, 2) * s * c, -1 + sp.Rational(3, 2) * s**2]])  # fmt: skip
    assert sp.simplify(A.trace() + sp.Rational(1, 2)) == 0
    assert sp.simplify(A.det() - sp.Rational(1, 2)) == 0  # lambda^2 + lambda/2 + 1/2 = 0
    lam = sp.solve(sp.Symbol("l") ** 2 + sp.Symbol("l") / 2 + sp.Rational(1, 2), sp.Symbol("l"))
    assert all(sp.re(v) == sp.Rational(-1, 4) for v in lam)
    xs = sp.exp(t / 2) * sp.Matrix([c, -s])
    assert sp.simplify(xs.diff(t) - A * xs) == sp.zeros(2, 1)


_xp = sp.Symbol("x", positive=True)
_F1 = _xp * sp.sqrt(_xp)  # f1 = x |x|^(1/2) satisfies (4.15)


def printed_4_4_1_bound():  # (4.15) gives r > 0 with ||f1|| <= (2 rho/beta) x'x on B_r
    return sp.limit(_F1 / _xp**2, _xp, 0) != sp.oo  # the ratio must stay bounded near 0


def corrected_4_4_1_bound():  # it gives ||f1|| <= (rho/beta)||x|| on B_r, r = (rho/beta)^2
    k = sp.Symbol("k", positive=True)  # k = rho/beta
    ratio_at_r = (_F1 / _xp).subs(_xp, k**2)
    return sp.limit(_F1 / _xp, _xp, 0) == 0 and sp.simplify(ratio_at_r - k) == 0


def test_erratum_e4_4_1_proof_bound():
    assert printed_4_4_1_bound() is False and corrected_4_4_1_bound() is True
    # (4.15) does not give the printed quadratic bound: f1 = x|x|^(1/2) is o(|x|) but not O(x^2)
    x = sp.Symbol("x", positive=True)
    f1 = x * sp.sqrt(x)
    assert sp.limit(f1 / x, x, 0) == 0  # (4.15) holds
    assert sp.limit(f1 / x**2, x, 0) == sp.oo  # no r, rho, beta give |f1| <= (2 rho/beta) x^2
    # the corrected chain, checked numerically on B_r for f = Ax + f1 with a cubic f1
    A = np.array([[0.0, 1.0], [-1.0, -1.0]])
    P = scipy.linalg.solve_continuous_lyapunov(A.T, -np.eye(2))
    beta = np.linalg.eigvalsh(P).max()
    rho = 0.4

    def f1c(X):
        return np.vstack([np.zeros(X.shape[1]), -(X[0] ** 3)])

    r = np.sqrt(rho / beta)  # ||f1|| = |x1|^3 <= (rho/beta)||x|| holds for ||x||^2 <= rho/beta
    rng = np.random.default_rng(1)
    X = rng.normal(size=(2, 4000))
    X *= r * rng.uniform(0, 1, 4000) / np.linalg.norm(X, axis=0)
    nx = np.linalg.norm(X, axis=0)
    assert np.all(np.linalg.norm(f1c(X), axis=0) <= rho / beta * nx + 1e-15)
    cross = np.abs(2 * np.einsum("im,ij,jm->m", X, P, f1c(X)))
    assert np.all(cross <= 2 * rho * nx**2 + 1e-15)
    vdot = 2 * np.einsum("im,ij,jm->m", X, P, A @ X + f1c(X))
    assert np.all(vdot <= -(1 - 2 * rho) * nx**2 + 1e-15)  # negative definite, not positive
    # the printed second step loses beta: with x along P's top eigenvector and f1 parallel to x,
    # |2x'Pf1| = 2 beta ||x|| ||f1||, which exceeds (2 rho/beta) x'x when ||f1|| = rho ||x||/beta
    w, U = np.linalg.eigh(P)
    xv = 0.1 * U[:, -1]
    f1v = rho / beta * np.linalg.norm(xv) * U[:, -1]
    assert abs(2 * xv @ P @ f1v) > 2 * rho / beta * (xv @ xv)  # beta > 1 here
    assert beta > 1


# ------------------------------------------------------------------ 4.4.1 x'Px vs beta x'x
def _beta_inequality(strict):
    """For P of A'P + PA = -I, A = [[0, -1], [1, -1]] (exact): x'Px (<, <=) beta x'x, x != 0?"""
    A = sp.Matrix([[0, -1], [1, -1]])
    P = sp.Matrix(2, 2, sp.symbols("q11 q12 q21 q22"))
    P = P.subs(sp.solve(list(A.T * P + P * A + sp.eye(2)), list(P), dict=True)[0])
    beta = max(P.eigenvals(), key=lambda e: float(e))
    v = (P - beta * sp.eye(2)).nullspace()[0]  # top eigenvector: the extreme case
    gap = sp.simplify((v.T * P * v)[0] - beta * (v.T * v)[0])
    rayleigh_max = sp.simplify(beta - max(P.eigenvals(), key=lambda e: float(e)))  # = 0
    return bool(gap < 0) if strict else bool(gap <= 0) and rayleigh_max == 0


def printed_4_4_1_beta():
    return _beta_inequality(strict=True)


def corrected_4_4_1_beta():
    return _beta_inequality(strict=False)


def test_erratum_e4_4_1_beta_strict():
    assert printed_4_4_1_beta() is False and corrected_4_4_1_beta() is True
    P = np.array([[1.5, -0.5], [-0.5, 1.0]])  # the same P, numerically: x'Px <= beta x'x
    X = np.random.default_rng(4).normal(size=(2, 500))
    beta = np.linalg.eigvalsh(P).max()
    assert np.all(np.einsum("im,ij,jm->m", X, P, X) <= beta * np.sum(X**2, axis=0) * (1 + 1e-12))


def printed_4_5_def12():  # x_k -> 0 as k -> 0, for x_{k+1} = x_k/2, x_0 = 3
    k = sp.Symbol("k", integer=True, nonnegative=True)
    return sp.limit(3 * sp.Rational(1, 2) ** k, k, 0) == 0


def corrected_4_5_def12():  # as k -> infinity
    k = sp.Symbol("k", integer=True, nonnegative=True)
    return sp.limit(3 * sp.Rational(1, 2) ** k, k, sp.oo) == 0


def test_erratum_e4_5_def12_limit():
    assert printed_4_5_def12() is False and corrected_4_5_def12() is True


def test_beyond_e4_5_kl_decrease():
    A = np.array([[0.5, 4.0], [0.0, 0.5]])
    xs = [np.array([0.0, 1.0])]
    for _ in range(200):
        xs.append(A @ xs[-1])
    norms = np.linalg.norm(np.array(xs), axis=1)
    assert norms[1] > norms[0] and norms[1] > 4  # the state does not decrease at first
    # an exact KL bound: A^k = 0.5^k I + 4 k 0.5^(k-1) E12, so ||A^k|| <= 0.5^k (1 + 8k)
    # <= C 0.8^k with C = max_k 0.625^k (1 + 8k) = 17 * 0.625^2 (at k = 2: the ratio of
    # consecutive terms 0.625 (9 + 8k)/(1 + 8k) is < 1 exactly for k >= 2)
    kk = sp.Symbol("k", integer=True, nonnegative=True)
    Ak = sp.Matrix([[sp.Rational(1, 2) ** kk, 8 * kk * sp.Rational(1, 2) ** kk],
                    [0, sp.Rational(1, 2) ** kk]])  # fmt: skip
    assert all(Ak.subs(kk, j) == sp.Matrix(A).applyfunc(sp.nsimplify) ** j for j in range(6))
    ratio = sp.Rational(5, 8) * (9 + 8 * kk) / (1 + 8 * kk)
    assert ratio.subs(kk, 1) > 1 and all(ratio.subs(kk, j) < 1 for j in range(2, 50))
    assert sp.limit(ratio, kk, sp.oo) == sp.Rational(5, 8)
    C = 17 * 0.625**2
    k = np.arange(201)
    assert np.all(norms <= C * 0.8**k * norms[0] * (1 + 1e-12))  # the KL bound holds
    assert np.all(power_norms(A, 200) <= 0.5**k * (1 + 8 * k) * (1 + 1e-12))
    assert C > 1  # beta(s, 0) = C s > s: room for the transient growth


def test_beyond_e4_5_thm46_conclusion():
    # the hypotheses give x_k -> 0 from every x0: x+ = x/(1+x^2), V = |x|, a3 = r^3/(1+r^2)
    r = sp.Symbol("r", nonnegative=True)
    xsym = sp.Symbol("x", positive=True)
    dV = xsym / (1 + xsym**2) - xsym
    assert sp.simplify(dV + xsym**3 / (1 + xsym**2)) == 0
    assert check_class_K_infinity(r**3 / (1 + r**2)).holds
    tr = iterate_map(saturating_map(), [[10.0, -3.0, 0.5]], 4000)
    assert np.all(np.abs(tr.x[0, :, -1]) < 0.02)  # globally attractive, not merely stable
    a3_sum = np.sum(np.abs(tr.x[0, :, :-1]) ** 3 / (1 + tr.x[0, :, :-1] ** 2), axis=1)
    assert np.all(a3_sum <= np.abs(tr.x[0, :, 0]) + 1e-9)  # telescoped (4.27)
    # a rotation is stable with Delta V = 0, so no a3 in K satisfies (4.27)
    th = 0.7
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    X = np.random.default_rng(3).normal(size=(2, 50))
    dv = np.sum((R @ X) ** 2, axis=0) - np.sum(X**2, axis=0)
    assert np.allclose(dv, 0, atol=1e-12)


_X = sp.Matrix(sp.symbols("x1 x2"))  # the map's argument
_XK = sp.Matrix(sp.symbols("y1 y2"))  # a state x_k that is not the argument
_A47 = sp.Matrix(
    [[sp.Rational(9, 10), sp.Rational(3, 10)], [sp.Rational(-1, 5), sp.Rational(1, 2)]]
)


def printed_4_5_map():  # f(t, x) = A x_k is the linear map x -> A x (Jacobian A in x)
    return (_A47 * _XK).jacobian(_X) == _A47


def corrected_4_5_map():  # f(k, x) = A x is, and iterating it gives x_k = A^k x_0
    x0 = sp.Matrix([1, -2])
    xk = x0
    for _ in range(5):
        xk = (_A47 * _X).subs(dict(zip(_X, xk, strict=True)))
    return (_A47 * _X).jacobian(_X) == _A47 and xk == _A47**5 * x0


def test_erratum_e4_5_thm47_map():
    assert printed_4_5_map() is False and corrected_4_5_map() is True


_A_NN = sp.Matrix([[sp.Rational(1, 2), 4], [0, sp.Rational(1, 2)]])


def printed_4_5_norm():  # ||A x|| <= lambda_A ||x|| for all x (here at x = e2)
    e2 = sp.Matrix([0, 1])
    lam = max(abs(v) for v in _A_NN.eigenvals())
    return bool((_A_NN * e2).norm() <= lam * e2.norm())


def corrected_4_5_norm():  # V = x'Px with A'PA - P = -I decreases (P > 0 exists: lambda_A < 1)
    P = sp.Matrix(2, 2, sp.symbols("s11 s12 s21 s22"))
    P = P.subs(sp.solve(list(_A_NN.T * P * _A_NN - P + sp.eye(2)), list(P), dict=True)[0])
    return P == P.T and all(ev > 0 for ev in P.eigenvals())


def test_erratum_e4_5_thm47_norm():
    assert printed_4_5_norm() is False and corrected_4_5_norm() is True
    A = np.array([[0.5, 4.0], [0.0, 0.5]])
    res = check_norm_argument(A)
    assert np.isclose(res.spectral_radius, 0.5) and not res.normal
    assert not res.argument_holds and res.max_step_ratio > 4  # ~ ||A||_2 = 4.06 vs 0.5
    assert res.max_step_ratio <= res.induced_norm * (1 + 1e-12)
    assert np.isclose(res.induced_norm, np.linalg.norm(A, 2))
    x = np.array([0.0, 1.0])
    assert np.linalg.norm(A @ x) > 4 * np.linalg.norm(x)  # the printed bound fails badly
    # V = x'Px from the discrete Lyapunov equation decreases at every step
    P = scipy.linalg.solve_discrete_lyapunov(A.T, np.eye(2))  # A'PA - P = -I
    assert np.allclose(A.T @ P @ A - P, -np.eye(2))
    xs = [x]
    for _ in range(30):
        xs.append(A @ xs[-1])
    V = [xk @ P @ xk for xk in xs]
    assert np.all(np.diff(V) < 0)
    norms = [np.linalg.norm(xk) for xk in xs]
    assert norms[1] > norms[0]  # while ||x_k|| itself first grows
    assert res.quadratic_decreases
    # for a normal matrix (||A||_2 = lambda_A) the notes' argument is right
    assert check_norm_argument(np.diag([0.5, -0.3])).argument_holds


# ------------------------------------------------------------------ 4.5 Theorem 4.7 via Theorem 4.6
def _thm46_hypotheses_hold_for_saturating_map():
    """x+ = x/(1+x^2), V = |x|, a1 = a2 = id, a3(r) = r^3/(1+r^2): (4.26), (4.27) exactly."""
    r = sp.Symbol("r", nonnegative=True)
    xp = sp.Symbol("x", positive=True)  # V and the map are odd/even in x: x > 0 suffices
    decrease = sp.simplify(xp / (1 + xp**2) - xp + xp**3 / (1 + xp**2)) == 0  # (4.27), equality
    return decrease and check_class_K_infinity(r**3 / (1 + r**2)).holds


def _saturating_map_is_exponentially_stable():
    """Exactly decided: no a, b > 0 give |x_k| <= a |x_0| e^{-bk} (here from 0 < x_0 <= 1).

    With y = 1/x^2 the map is y+ = y + 2 + 1/y, so y+ <= y + 3 while y >= 1 (and y grows, so
    it stays >= 1): |x_k| >= (1/x_0^2 + 3k)^{-1/2}. An exponential bound would then need
    e^{bk} / sqrt(1/x_0^2 + 3k) <= a x_0 for all k, but that quotient tends to infinity.
    """
    xp, y, k, b, c = sp.symbols("x y k b c", positive=True)
    y_next = 1 / (xp / (1 + xp**2)) ** 2
    recursion = sp.simplify(y_next - (1 / xp**2 + 2 + xp**2)) == 0
    step_bound = sp.simplify((y + 2 + 1 / y) - (y + 3) - (1 - y) / y) == 0  # <= 0 iff y >= 1
    grows = sp.simplify(y_next - 1 / xp**2 - 2 - xp**2) == 0  # y+ - y = 2 + x^2 > 0
    rate_beaten = sp.limit(sp.exp(b * k) / sp.sqrt(c + 3 * k), k, sp.oo) == sp.oo
    lower_bound_proved = recursion and step_bound and grows and rate_beaten
    return not lower_bound_proved


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_4_5_via_thm46():  # Theorem 4.6's hypotheses give exponential stability (this map)
    hyp = _thm46_hypotheses_hold_for_saturating_map()
    return bool(not hyp or _saturating_map_is_exponentially_stable())


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_4_5_via_thm46():  # one-power bounds give the rate 1 - c3/c2 (A = [[.5, 4], [0, .5]])
    P = sp.Matrix(2, 2, sp.symbols("s11 s12 s21 s22"))
    P = P.subs(sp.solve(list(_A_NN.T * P * _A_NN - P + sp.eye(2)), list(P), dict=True)[0])
    c1, c2 = sorted(P.eigenvals(), key=float)  # c1 ||x||^2 <= x'Px <= c2 ||x||^2; c3 = 1
    rho = 1 - 1 / c2
    # V(Ax) <= rho V(x) for all x  <=>  rho P - A'PA is positive semidefinite
    contraction = all(
        sp.simplify(ev).is_nonnegative for ev in (rho * P - _A_NN.T * P * _A_NN).eigenvals()
    )
    # the resulting bound ||x_k||^2 <= (c2/c1) rho^k ||x_0||^2 along the map, from e2
    A, x = np.array(_A_NN, dtype=float), np.array([0.0, 1.0])
    ratio, r = float(c2 / c1), float(rho)
    bound_holds = True
    for k in range(200):
        bound_holds &= bool(x @ x <= ratio * r**k * (1 + 1e-9))
        x = A @ x
    return bool(contraction and 0 < r < 1 and bound_holds)


def test_erratum_e4_5_thm47_via_thm46():
    assert printed_4_5_via_thm46() is False and corrected_4_5_via_thm46() is True
    # the lower bound |x_k| >= (1/x_0^2 + 3k)^(-1/2), along the iterates, from three x_0 in (0, 1]
    k = np.arange(20001)
    for x0 in (1.0, 0.5, 0.05):
        xs = np.empty(k.size)
        xs[0] = x0
        for i in range(1, k.size):
            xs[i] = xs[i - 1] / (1 + xs[i - 1] ** 2)
        assert np.all(xs * np.sqrt(1 / x0**2 + 3 * k) >= 1 - 1e-9)
        # no geometric rate: the one-step ratio tends to 1 (it is 1/(1 + x_k^2))
        assert xs[-1] / xs[-2] > 1 - 1e-4
    # and a rate that would hold early is broken later: |x_k| > 0.99^k x_0 eventually
    assert xs[-1] > 0.99 ** k[-1] * xs[0]


CLAIMS = {
    "4.2.2-pnorm-inf": [(printed_4_2_2, corrected_4_2_2)],
    "4.2.3-kl-s0": [(printed_4_2_3, corrected_4_2_3)],
    "4.2.4-def8-uniform": [(printed_4_2_4_def8, corrected_4_2_4_def8)],
    "4.2.4-def9-t0": [(printed_4_2_4_def9, corrected_4_2_4_def9)],
    "4.2.4-change-of-variables": [(printed_4_2_4_shift, corrected_4_2_4_shift)],
    "4.2.4-def6-delta": [(printed_4_2_4_def6, corrected_4_2_4_def6)],
    "4.2.4-thm41-t0": [(printed_4_2_4_thm41, corrected_4_2_4_thm41)],
    "4.3-thm42-strict": [(printed_4_3_thm42, corrected_4_3_thm42)],
    "4.3-thm43-decrescent": [(printed_4_3_thm43, corrected_4_3_thm43)],
    "4.4-lyap-eq": [(printed_4_4, corrected_4_4)],
    "4.4.1-setup": [(printed_4_4_1_setup, corrected_4_4_1_setup)],
    "4.4.1-proof-bound": [(printed_4_4_1_bound, corrected_4_4_1_bound)],
    "4.4.1-beta-strict": [(printed_4_4_1_beta, corrected_4_4_1_beta)],
    "4.5-def12-limit": [(printed_4_5_def12, corrected_4_5_def12)],
    "4.5-thm47-map": [(printed_4_5_map, corrected_4_5_map)],
    "4.5-thm47-norm": [(printed_4_5_norm, corrected_4_5_norm)],
    "4.5-thm47-via-thm46": [(printed_4_5_via_thm46, corrected_4_5_via_thm46)],
    "4.2.3-def4-delta": [(printed_4_2_3_def4, corrected_4_2_3_def4)],
}
