import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.course.nb04_lyapunov.comparison_functions import (
    check_class_K,
    check_class_K_infinity,
    check_class_KL,
    check_class_L,
    classify,
)

r = sp.Symbol("r", nonnegative=True)
s, t = sp.symbols("s t", nonnegative=True)


@pytest.mark.parametrize(
    ("phi", "expected"),
    [
        (r**2, {"K": True, "K_infinity": True, "L": False}),
        (sp.sqrt(r), {"K": True, "K_infinity": True, "L": False}),
        (r / (1 + r), {"K": True, "K_infinity": False, "L": False}),
        (sp.atan(r), {"K": True, "K_infinity": False, "L": False}),
        (sp.exp(-r), {"K": False, "K_infinity": False, "L": True}),
        (1 / (1 + r) ** 2, {"K": False, "K_infinity": False, "L": True}),
        (sp.sin(r), {"K": False, "K_infinity": False, "L": False}),
        (r * sp.exp(-r), {"K": False, "K_infinity": False, "L": False}),
    ],
)
def test_classify_examples_and_non_examples(phi, expected):
    assert classify(phi) == expected


def test_failed_condition_and_witness_are_right():
    flat = check_class_K(sp.Min(r, 1))
    assert flat.failed == "strictly increasing"
    r1, r2 = flat.witness
    assert 1.0 <= r1 < r2  # the flat part starts at 1
    assert check_class_K(r + 1).failed == "zero at 0"
    assert check_class_K(sp.cos(r) - 1).failed == "non-negative"
    jump = check_class_K(lambda x: x + (x > 2.0))
    assert jump.failed == "continuous" and abs(jump.witness[0] - 2.0) < 1e-6
    assert check_class_L(1 + sp.exp(-r)).failed == "tends to 0"
    assert check_class_L(r).failed == "strictly decreasing"


def test_limits_symbolic_for_expressions_sampled_for_callables():
    sym = check_class_K_infinity(sp.log(1 + r))
    num = check_class_K_infinity(np.log1p)
    assert sym.holds and sym.method == "symbolic"
    assert num.holds and num.method == "sampling"
    bounded = check_class_K_infinity(lambda x: x / (1 + x))
    assert not bounded.holds and bounded.failed == "unbounded"
    assert check_class_L(lambda x: np.exp(-x)).method == "sampling"


def test_kl_examples_and_the_notes_literal_definition():
    assert check_class_KL(s * sp.exp(-t)).holds
    assert check_class_KL(s / (1 + s * t)).holds  # from xdot = -x^2
    assert check_class_KL(lambda a, b: a**2 / (1 + b)).holds
    not_k = check_class_KL(s * sp.exp(-s * t))
    assert not not_k.holds and not_k.failed.startswith("beta(., t)")
    growing = check_class_KL(s * (1 + t))
    assert growing.failed == "beta(s, .): strictly decreasing"
    no_decay = check_class_KL(s * (1 + sp.exp(-t)))
    assert no_decay.failed == "beta(s, .): tends to 0"
    literal = check_class_KL(s * sp.exp(-t), include_zero_s=True)
    assert not literal.holds and literal.witness[1] == ("s", 0.0)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="phi must be a sympy expression or a callable"):
        check_class_K(3.0)
    with pytest.raises(ValueError, match="r_max must be in"):
        check_class_K(r, r_max=0)
    with pytest.raises(ValueError, match="at most 1 variable"):
        check_class_K(s * t)
