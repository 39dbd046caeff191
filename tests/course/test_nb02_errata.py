"""Proofs of the section-2 errata (MPC).

Each erratum registers in ``CLAIMS`` pairs ``(printed, corrected)`` of callables: each
returns True iff its claim holds on the row's concrete case. The row's test, and the
swap meta-test of ``test_errata.py``, require ``printed() is False`` and
``corrected() is True``.
"""

from functools import cache

import sympy as sp

# ------------------------------------------------------------------ 2.2 receding-horizon costs
T = 3
_xs = sp.symbols(f"x0:{T + 4}")
_us = sp.symbols(f"u0:{T + 4}")


def _g(x, u):
    return x**2 + u**2


def _shift(expr):
    """The same expression one step later: x_j -> x_{j+1}, u_j -> u_{j+1}."""
    return expr.subs(
        {
            **{_xs[j]: _xs[j + 1] for j in range(T + 3)},
            **{_us[j]: _us[j + 1] for j in range(T + 3)},
        },
        simultaneous=True,
    )


def _cost_at_k(k):  # the notes' cost at time k: sum_{l=1}^T g(x_{k+l}, u_{k+l})
    return sum(_g(_xs[k + ell], _us[k + ell]) for ell in range(1, T + 1))


def printed_2_2_horizon():  # sum_l g(x_{kbar+1}, u_{kbar+l}) is the time-k cost shifted by one
    kbar = 1
    printed = sum(_g(_xs[kbar + 1], _us[kbar + ell]) for ell in range(1, T + 1))
    return sp.expand(printed - _shift(_cost_at_k(0))) == 0


def corrected_2_2_horizon():  # sum_l g(x_{kbar+l}, u_{kbar+l}) is
    kbar = 1
    corrected = sum(_g(_xs[kbar + ell], _us[kbar + ell]) for ell in range(1, T + 1))
    return sp.expand(corrected - _shift(_cost_at_k(0))) == 0


def test_erratum_e2_2_horizon_index():
    assert printed_2_2_horizon() is False and corrected_2_2_horizon() is True


def _first_input(cost, inputs):
    """The minimiser's first input of a convex quadratic cost (stationary point)."""
    sol = sp.solve([sp.diff(cost, u) for u in inputs], inputs, dict=True)
    assert len(sol) == 1
    return sp.simplify(sol[0][inputs[0]])


def _rollout(a, b, x0, inputs):
    xs = [x0]
    for u in inputs:
        xs.append(a * xs[-1] + b * u)
    return xs


_a, _b, _r, _xk = sp.symbols("a b r x_k", positive=True)
_u4 = sp.symbols("u0:4", real=True)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_2_2_unweighted():  # printed cost over u_[k, k+T]: the input weight shapes u_k*
    xs = _rollout(_a, _b, _xk, _u4)
    printed = sum(xs[ell] ** 2 + _r * _u4[ell] ** 2 for ell in range(1, T + 1))
    return _r in _first_input(printed, list(_u4)).free_symbols


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_2_2_unweighted():  # corrected cost over u_[k, k+T-1]: it does
    xs = _rollout(_a, _b, _xk, _u4[:T])
    corrected = sum(xs[ell] ** 2 + _r * _u4[ell] ** 2 for ell in range(T))
    return _r in _first_input(corrected, list(_u4[:T])).free_symbols


def _two_forms(T2=2):
    vals = {_a: sp.Rational(6, 5), _b: sp.Rational(1, 2), _r: sp.Rational(3, 10), _xk: 1}
    us = list(_u4[:T2])
    xs = [x.subs(vals) for x in _rollout(_a, _b, _xk, us)]
    rv = vals[_r]
    corrected = sum(xs[ell] ** 2 + rv * us[ell] ** 2 for ell in range(T2))
    shifted = sum(xs[ell] ** 2 + rv * us[ell - 1] ** 2 for ell in range(1, T2 + 1))
    return corrected, shifted, xs, us


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_2_2_equivalent():  # the old row: "equivalently sum_{l=1}^T g(x_{k+l}, u_{k+l-1})"
    corrected, shifted, _, us = _two_forms()
    return _first_input(corrected, us) == _first_input(shifted, us)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_2_2_equivalent():  # shifted form = corrected + terminal q(x_{k+T}) - q(x_k)
    corrected, shifted, xs, _ = _two_forms()
    return sp.expand(shifted - (corrected + xs[-1] ** 2 - xs[0] ** 2)) == 0


def test_erratum_e2_2_applied_input_unweighted():
    assert printed_2_2_unweighted() is False and corrected_2_2_unweighted() is True
    assert printed_2_2_equivalent() is False and corrected_2_2_equivalent() is True
    corrected, shifted, _, us = _two_forms()
    u_c, u_s = _first_input(corrected, us), _first_input(shifted, us)
    assert u_c == sp.Rational(-12, 11) and round(float(u_c), 3) == -1.091  # the row's numbers
    assert round(float(u_s), 3) == -1.435
    # the printed problem is solved, with J = 0, by the dead-beat input, for every r
    xs = _rollout(_a, _b, _xk, _u4)
    printed = sum(xs[ell] ** 2 + _r * _u4[ell] ** 2 for ell in range(1, T + 1))
    assert sp.simplify(_first_input(printed, list(_u4)) + _a * _xk / _b) == 0


# ------------------------------------------------------------------ 2.2 "stabilising"
@cache
def _receding_pole(horizon, terminal=0):
    """Closed-loop pole of x+ = 2x + u under the receding-horizon law, by exact minimisation."""
    us = sp.symbols(f"v0:{horizon}", real=True)
    x = sp.Symbol("x", positive=True)
    xs = _rollout(2, 1, x, us)
    cost = sum(_g(xs[ell], us[ell]) for ell in range(horizon)) + terminal * xs[-1] ** 2
    u0 = _first_input(cost, list(us))
    gain = sp.simplify(u0 / x)
    assert x not in gain.free_symbols  # a linear law u = -K x
    return sp.nsimplify(sp.simplify(2 + gain)) if terminal == 0 else sp.simplify(2 + gain)


@cache  # evaluated once per process: the row test and the swap meta-test share it
def printed_2_2_stabilising():  # the notes' receding-horizon law stabilises for every horizon
    return all(abs(_receding_pole(h)) < 1 for h in (1, 2, 3))


@cache  # evaluated once per process: the row test and the swap meta-test share it
def corrected_2_2_stabilising():  # with the terminal cost P x^2 of the DARE every horizon does
    P = sp.Symbol("P", positive=True)
    p_inf = [p for p in sp.solve(sp.Eq(P, 1 + 4 * P - 4 * P**2 / (1 + P)), P) if p.is_positive]
    assert p_inf == [2 + sp.sqrt(5)]
    return all(bool(abs(_receding_pole(h, p_inf[0])) < 1) for h in (1, 2, 3))


def test_erratum_e2_2_stabilising():
    assert printed_2_2_stabilising() is False and corrected_2_2_stabilising() is True
    # the row's numbers: poles 2, 1, 1/2 for T = 1, 2, 3 (no terminal cost)
    assert [_receding_pole(h) for h in (1, 2, 3)] == [2, 1, sp.Rational(1, 2)]


CLAIMS = {
    "2.2-horizon-index": [(printed_2_2_horizon, corrected_2_2_horizon)],
    "2.2-applied-input-unweighted": [
        (printed_2_2_unweighted, corrected_2_2_unweighted),
        (printed_2_2_equivalent, corrected_2_2_equivalent),
    ],
    "2.2-stabilising": [(printed_2_2_stabilising, corrected_2_2_stabilising)],
}
