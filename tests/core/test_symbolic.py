"""Tests for nlctrl_helpers.core.symbolic: bounded simplification, identities, coordinates."""

import threading
import time

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.symbolic import (
    CoordinateChange,
    IdentityCheck,
    SimplifyTimeout,
    bounded_simplify,
    call_bounded,
    change_of_variables,
    check_identity,
    sample_values,
)

x, y, z, t = sp.symbols("x y z t")

# expand() alone runs for more than a minute on this (measured: > 60 s on the
# development machine), so any sub-second timeout is hit whatever the hardware.
_TRIG_SUM = sp.sin(x) + sp.cos(y) + sp.tan(z)
NASTY = _TRIG_SUM**12 / (1 + sp.sin(x + y + z)) ** 5 - sp.sec(x * y) ** 3


# --------------------------------------------------------------------------- bounded_simplify
def test_bounded_simplify_cheap_and_full_paths():
    assert bounded_simplify((x**2 - 1) / (x - 1) - x) == 1
    assert bounded_simplify(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1) == 0
    # expand/cancel/trigsimp leave a gamma ratio alone: only sympy.simplify reduces it
    assert bounded_simplify(sp.gamma(x + 1) / sp.gamma(x)) == x


def test_bounded_simplify_matrix_entrywise():
    out = bounded_simplify(sp.Matrix([sp.sin(x) ** 2 + sp.cos(x) ** 2, (x**2 - y**2) / (x - y)]))
    assert out == sp.Matrix([1, x + y])


def test_bounded_simplify_timeout_raises_with_best_form():
    with pytest.raises(SimplifyTimeout, match="did not finish within 0.3 s") as info:
        bounded_simplify(NASTY, timeout=0.3)
    err = info.value
    assert isinstance(err, TimeoutError)
    assert err.timeout == 0.3
    assert err.stage == "none"  # even expand did not finish
    assert err.best == NASTY


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "soon"])
def test_bounded_simplify_rejects_bad_timeout(bad):
    with pytest.raises(ValueError, match="timeout"):
        bounded_simplify(x, timeout=bad)


# --------------------------------------------------------------------------- check_identity
def test_identity_that_holds_is_symbolic_and_spot_checked():
    res = check_identity(sp.cos(x + y), sp.cos(x) * sp.cos(y) - sp.sin(x) * sp.sin(y))
    assert isinstance(res, IdentityCheck)
    assert res.holds and bool(res)
    assert res.method == "symbolic"
    assert res.residual == 0
    assert res.counterexample is None
    assert res.n_points == 200 and res.n_skipped == 0
    assert res.max_deviation < 1e-12
    assert "holds" in str(res) and "symbolic" in repr(res)


def test_identity_that_fails_gives_a_real_counterexample():
    lhs, rhs = (x + y) ** 2, x**2 + y**2
    res = check_identity(lhs, rhs)
    assert not res.holds and not bool(res)
    assert res.method == "numeric"
    assert set(res.counterexample) == {x, y}
    gap = float((lhs - rhs).subs(res.counterexample))
    assert abs(gap) > 1e-3
    assert "FAILS" in str(res)


def test_near_miss_identity_is_caught():
    # a tiny extra term, far below what a plot would show
    res = check_identity((x + y) ** 2, x**2 + 2 * x * y + y**2 + sp.Rational(1, 10**6) * x * y)
    assert not res.holds
    assert res.counterexample is not None
    assert 0 < res.max_deviation < 1e-4


def test_rounding_noise_is_not_a_counterexample():
    # with zero tolerances every float evaluation of sin^2 + cos^2 - 1 "fails";
    # the 30-digit confirmation must reject those points
    res = check_identity(sp.sin(x) ** 2 + sp.cos(x) ** 2, 1, rtol=0.0, atol=0.0)
    assert res.holds
    assert res.counterexample is None


def test_timeout_falls_back_to_numeric_verdict():
    same = NASTY * (sp.sin(x) ** 2 + sp.cos(x) ** 2)
    res = check_identity(NASTY, same, timeout=0.3)
    assert res.holds
    assert res.method == "numeric"
    assert res.timed_out
    assert "timed out" in res.message
    assert res.n_points > 0

    off = check_identity(NASTY, same + x / 10**3, timeout=0.3)
    assert not off.holds and off.counterexample is not None
    # a confirmed counterexample decides: no simplification was started for it
    assert off.simplified is None and not off.timed_out


def test_simplify_not_reaching_zero_gives_numeric_evidence():
    # atan2(sin x, cos x) = x only on (-pi, pi]; sympy does not simplify it
    res = check_identity(sp.atan2(sp.sin(x), sp.cos(x)), x, region={x: (-3, 3)})
    assert res.holds and res.method == "numeric"
    assert "not a proof" in res.message
    wide = check_identity(sp.atan2(sp.sin(x), sp.cos(x)), x, region={x: (-6, 6)})
    assert not wide.holds
    assert abs(wide.counterexample[x]) > np.pi


def test_assumptions_change_the_verdict_and_the_sampling():
    xp = sp.Symbol("x", positive=True)
    assert check_identity(sp.sqrt(xp**2), xp).method == "symbolic"
    res = check_identity(sp.sqrt(x**2), x)
    assert not res.holds and res.counterexample[x] < 0


def test_complex_branches_are_not_skipped():
    # log(x**2)/2 == log(x) only for x > 0; for x < 0 they differ by i*pi
    res = check_identity(sp.log(x**2) / 2, sp.log(x))
    assert not res.holds
    assert res.counterexample[x] < 0


def test_non_finite_points_are_skipped_and_counted():
    big = sp.exp(sp.exp(x))  # overflows for x > log(709) ~ 6.56
    res = check_identity(big, big * (sp.sin(x) ** 2 + sp.cos(x) ** 2), region={x: (5, 8)})
    assert res.holds
    assert res.n_skipped > 0 and res.n_points > 0
    assert res.n_points + res.n_skipped == 200
    assert "skipped" in res.message


def test_applied_functions_are_sampled_like_symbols():
    f = sp.Function("f")
    lhs = sp.diff(f(t) ** 2, t)
    assert check_identity(lhs, 2 * f(t) * sp.diff(f(t), t)).holds
    bad = check_identity(lhs, 3 * f(t) * sp.diff(f(t), t))
    assert not bad.holds
    assert f(t) in bad.counterexample and sp.Derivative(f(t), t) in bad.counterexample


def test_matrix_identity_and_shape_mismatch():
    lhs = sp.Matrix([[x + y, x * y], [0, sp.sin(2 * x)]])
    rhs = sp.Matrix([[y + x, y * x], [0, 2 * sp.sin(x) * sp.cos(x)]])
    assert check_identity(lhs, rhs).holds
    assert not check_identity(lhs, rhs + sp.Matrix([[0, 0], [0, x]])).holds
    with pytest.raises(ValueError, match="same shape"):
        check_identity(sp.Matrix([x, y]), sp.Matrix([x, y, z]))


def test_symbols_must_cover_free_symbols():
    with pytest.raises(ValueError, match="missing"):
        check_identity(x + y, y + x, symbols=[x])


def test_region_validation():
    with pytest.raises(ValueError, match="low < high"):
        check_identity(x, x + 0 * y + y - y, region={x: (1, 1)})


def test_sampling_is_deterministic():
    a = check_identity((x + y) ** 2, x**2 + y**2, seed=3)
    b = check_identity((x + y) ** 2, x**2 + y**2, seed=3)
    assert a.counterexample == b.counterexample


# --------------------------------------------------------------------------- coordinates
xi, eta, k1, k2, nu = sp.symbols("xi eta k1 k2 nu")
PHI = -(xi**4) - sp.sin(xi) - k1 * xi  # virtual control of the backstepping example


def test_backstepping_change_of_variables():
    cc = CoordinateChange({z: eta - PHI}, [eta])
    assert check_identity(cc.inverse[eta], z + PHI).method == "symbolic"
    new_states, rhs = cc.transform_field([xi**4 + sp.sin(xi) + eta, nu], (xi, eta))
    assert new_states == (xi, z)
    assert check_identity(rhs[0], z - k1 * xi).holds
    zdot = (4 * xi**3 + sp.cos(xi) + k1) * (z - k1 * xi) + nu
    assert check_identity(rhs[1], zdot).method == "symbolic"
    # the control law that makes Vdot = -k1 xi^2 - k2 z^2
    law = -xi - (4 * xi**3 + sp.cos(xi) + k1) * (z - k1 * xi) - k2 * z
    vdot = xi * rhs[0] + z * rhs[1].subs(nu, law)
    assert check_identity(vdot, -k1 * xi**2 - k2 * z**2).method == "symbolic"


def test_change_of_variables_shorthand_and_to_old():
    out = change_of_variables(xi**4 + sp.sin(xi) + eta, {z: eta - PHI}, [eta])
    assert sp.expand(out - (z - k1 * xi)) == 0
    cc = CoordinateChange({z: eta - PHI}, [eta])
    assert sp.expand(cc.to_old(z**2) - (eta - PHI) ** 2) == 0


def test_polar_coordinates_with_given_inverse():
    xc, yc, th, u1, ut = sp.symbols("x_c y_c theta u_1 u_t", real=True)
    z1 = sp.Symbol("z1", positive=True)
    z2, z3 = sp.symbols("z2 z3", real=True)
    cc = CoordinateChange(
        {z1: sp.sqrt(xc**2 + yc**2), z2: sp.atan2(yc, xc), z3: sp.atan2(yc, xc) - th},
        inverse={xc: z1 * sp.cos(z2), yc: z1 * sp.sin(z2), th: z2 - z3},
    )
    field = ([u1 * sp.cos(th), u1 * sp.sin(th), ut], (xc, yc, th))
    states, rhs = cc.transform_field(*field)
    assert states == (z1, z2, z3)
    expected = sp.Matrix([u1 * sp.cos(z3), -u1 * sp.sin(z3) / z1, -u1 * sp.sin(z3) / z1 - ut])
    # the default targeted simplification reaches the short form itself (no general simplify)
    assert rhs == expected
    targeted = rhs
    _, raw = cc.transform_field(*field, simplify=False)
    assert raw != targeted and raw[1].has(sp.sin(z2))  # substituted, not simplified
    assert check_identity(raw, targeted).holds
    _, full = cc.transform_field(*field, simplify="full")
    assert sp.simplify(full - targeted) == sp.zeros(3, 1)
    with pytest.raises(ValueError, match="simplify must be"):
        cc.transform_field(*field, simplify="fast")


def test_targeted_simplify_keeps_the_shorter_form():
    from nlctrl_helpers.core.symbolic import _targeted_simplify

    x = sp.Symbol("x", real=True)
    # expand_trig would lengthen sin(2x): the unexpanded form is kept
    assert _targeted_simplify(sp.sin(2 * x)) == sp.sin(2 * x)
    assert _targeted_simplify((x**2 - 1) / (x - 1)) == x + 1
    assert _targeted_simplify(sp.sin(x) ** 2 + sp.cos(x) ** 2) == 1


def test_error_coordinates_of_mrac():
    xs, xm, k, e1, kt, a, am = sp.symbols("x x_m k e_1 ktilde a a_m")
    cc = CoordinateChange({e1: xs - xm, kt: k - (a + am)}, [xs, k])
    # e1_dot = (a - k) x + am xm = -am e1 - ktilde x   (x = e1 + xm)
    e1dot = cc.to_new((a - k) * xs + am * xm)
    assert check_identity(e1dot, -am * e1 - kt * (e1 + xm)).method == "symbolic"
    # the notes' version with "- a_m x_m" is a sign error: it is not the same
    assert not check_identity(cc.to_new((a - k) * xs - am * xm), -am * e1 - kt * (e1 + xm))


def test_coordinate_change_errors():
    with pytest.raises(ValueError, match="eliminate is required"):
        CoordinateChange({z: eta - PHI})
    with pytest.raises(ValueError, match="inverse"):
        CoordinateChange({z: x**2}, [x])  # two square roots
    with pytest.raises(ValueError, match="does not invert"):
        CoordinateChange({z: x + y}, [x], inverse={x: z + y})
    with pytest.raises(ValueError, match="distinct old variable"):
        CoordinateChange({z: x + y}, [x, y])
    with pytest.raises(ValueError, match="old variables only"):
        CoordinateChange({z: x + z}, [x])
    cc = CoordinateChange({z: x + y}, [x])
    with pytest.raises(ValueError, match="one entry per state"):
        cc.transform_field([x], (x, y))
    with pytest.raises(ValueError, match="eliminated"):
        cc.transform_field([y], (y,))


def test_identity_of_constants_needs_no_symbols():
    assert check_identity(sp.S.Zero, 0).holds
    assert not check_identity(sp.Integer(2), 3).holds
    assert check_identity(sp.sin(sp.pi / 6), sp.Rational(1, 2)).holds


# --------------------------------------------------------------------------- call_bounded
def _slow_simplify(expr):
    time.sleep(60)
    return sp.simplify(expr)


def _raises(text):
    raise ArithmeticError(text)


def test_call_bounded_returns_the_value():
    assert call_bounded(sp.expand, ((x + 1) ** 2,), timeout=30) == x**2 + 2 * x + 1


def test_call_bounded_stops_a_slow_simplify_with_a_clear_message(quick_wall_clock):
    with pytest.raises(TimeoutError, match=r"^the computation did not finish within 0.3 s$"):
        call_bounded(_slow_simplify, (sp.sin(x) ** 2 + sp.cos(x) ** 2,), timeout=0.3)


def test_call_bounded_reports_the_error_of_the_call():
    with pytest.raises(RuntimeError, match="failed: ArithmeticError: no way"):
        call_bounded(_raises, ("no way",), timeout=30)


def test_call_bounded_works_outside_the_main_thread(quick_wall_clock):
    caught = []

    def run():
        try:
            call_bounded(_slow_simplify, (x,), timeout=0.3)
        except TimeoutError as exc:
            caught.append(str(exc))

    worker = threading.Thread(target=run)
    worker.start()
    worker.join(60)
    assert caught == ["the computation did not finish within 0.3 s"]


@pytest.mark.parametrize(
    ("kwargs", "fragment"), [({"timeout": 0}, "timeout"), ({"func": 3}, "func")]
)
def test_call_bounded_rejects_bad_arguments(kwargs, fragment):
    args = {"func": sp.expand, "args": (x,), "timeout": 1.0} | kwargs
    with pytest.raises(ValueError, match=fragment):
        call_bounded(**args)


# --------------------------------------------------------------------------- sample_values
def test_sample_values_respect_assumptions_and_interval():
    k = sp.Symbol("k", positive=True)
    n = sp.Symbol("n", integer=True, negative=True)
    assert np.all(sample_values(k, 50, seed=0, margin=0.2) >= 0.2)
    assert np.all(sample_values(k, 50, seed=0, interval=(1.0, 2.0)) >= 1.0)
    ints = sample_values(n, 50, seed=0)
    assert np.all(ints < 0) and np.array_equal(ints, np.round(ints))
    v = sample_values(x, 50, seed=0, interval=(-1.0, 1.0))
    assert np.all(np.abs(v) <= 1.0)


def test_sample_values_depend_on_seed_and_name_only():
    a = sample_values(x, 8, seed=3)
    assert np.array_equal(a, sample_values(sp.Symbol("x", real=True), 8, seed=3))
    assert not np.array_equal(a, sample_values(x, 8, seed=4))
    assert not np.array_equal(a, sample_values(y, 8, seed=3))


def test_sample_values_rejects_an_empty_interval():
    with pytest.raises(ValueError, match="leaves no values for the positive symbol k"):
        sample_values(sp.Symbol("k", positive=True), 3, seed=0, interval=(-2.0, -1.0))


def test_check_identity_expand_first_is_a_proof_with_a_real_spot_check():
    res = check_identity((x + y) ** 2, x**2 + 2 * x * y + y**2, expand_first=True)
    assert res.holds and res.method == "symbolic" and res.n_points == 200
    wrong = check_identity((x + y) ** 2, x**2 + y**2, expand_first=True)
    assert not wrong.holds and wrong.method == "numeric" and wrong.counterexample


@pytest.mark.skipif(not hasattr(__import__("signal"), "setitimer"), reason="POSIX CPU timer")
def test_call_bounded_counts_computing_time_not_the_wall_clock():
    import itertools
    import time as _time

    from nlctrl_helpers.core.symbolic import call_bounded

    # waiting costs no computing time: a 0.6 s sleep fits a 0.3 s bound (a busy machine,
    # which slows the child's clock, gives the same verdict as a quiet one)
    assert call_bounded(_time.sleep, (0.6,), timeout=0.3) is None
    with pytest.raises(TimeoutError, match="did not finish within 0.3 s"):
        call_bounded(sum, (itertools.count(),), timeout=0.3)  # computing: stopped
