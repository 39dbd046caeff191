import subprocess
import sys

import pytest
import sympy as sp

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.course.nb05_backstepping import exercises as nb05
from nlctrl_helpers.course.nb05_backstepping.backstepping import (
    backstep_chain,
    design_backstepping,
    toy_design,
)

xi = sp.Symbol("xi", real=True)
eta = sp.Symbol("eta", real=True)
k1, k2 = sp.symbols("k1 k2", positive=True)
F = xi**3 + xi**2

ALL_CHECKS = [
    nb05.check_escape_time,
    nb05.check_virtual_control,
    nb05.check_control_law,
    nb05.check_initial_effort,
    nb05.check_equilibrium,
    nb05.check_decay_rate,
]


@pytest.mark.parametrize("check", ALL_CHECKS, ids=lambda c: c.__name__)
def test_unanswered_is_reported_not_failed(check):
    result = check(...)
    assert not result.passed and not result.answered
    assert "not answered yet" in result.message


def test_escape_time_right_answer_is_the_simulated_escape():
    assert nb05.ESCAPE_X0 == (1.0, 0.0)
    design = toy_design()
    tr = simulate(design.open_loop(), list(nb05.ESCAPE_X0), 5.0)
    assert tr.status == "escaped"
    assert nb05.check_escape_time(tr.t_escape).passed
    assert not nb05.check_escape_time(1.0 / 3.0).passed
    assert "xi' = xi^4 alone" in nb05.check_escape_time(1.0 / 3.0).hint


def test_virtual_control_from_the_general_design():
    right = design_backstepping(F, xi).phi
    assert nb05.check_virtual_control(right).passed
    assert nb05.check_virtual_control("-xi^3 - xi^2 - k1*xi").passed
    wrong = nb05.check_virtual_control(-F)
    assert not wrong.passed and "stabilising term" in wrong.hint


def test_control_law_from_the_general_design_and_the_notes_sign():
    d = design_backstepping(F, xi)
    assert nb05.check_control_law(d.law).passed
    phi = -F - k1 * xi
    phidot = sp.diff(phi, xi) * (F + eta)
    printed = -xi - phidot - k2 * (eta - phi)
    result = nb05.check_control_law(printed)
    assert not result.passed and "sign of the phi-dot term" in result.hint
    # an answer in z (not allowed: the law must be given in xi, eta) is not accepted
    assert not nb05.check_control_law(d.law_z).passed


def test_initial_effort_matches_the_simulation():
    d = toy_design()
    assert nb05.EFFORT_GAINS == (1.0, 2.0)
    tr = simulate(d.closed_loop(), [1.8, 7.4], 1.0, {"k1": 1.0, "k2": 2.0})
    assert nb05.check_initial_effort(float(tr["nu"][0])).passed
    assert not nb05.check_initial_effort(-float(tr["nu"][0])).passed


def test_equilibrium_is_where_the_simulation_settles():
    d = design_backstepping(sp.cos(xi), xi)
    tr = simulate(d.closed_loop(), [0.5, 0.5], 10.0, {"k1": 2.0, "k2": 2.0})
    assert abs(tr.x[0, -1]) < 1e-6 and abs(tr.x[1, -1] + 1) < 1e-6
    assert nb05.check_equilibrium("(0, -1)").passed
    assert nb05.check_equilibrium("b").passed
    origin = nb05.check_equilibrium("(0, 0)")
    assert not origin.passed and "origin" in origin.hint


def test_decay_rate_bound_holds_and_is_tight():
    x1, x2, x3, u = sp.symbols("x1 x2 x3 u", real=True)
    c = backstep_chain([x1**2, 0, 0], [x1, x2, x3], u, gains=[1, 2, 3])
    zs = c.z_symbols
    V = c.V
    # Vdot + 2 V = -(k1 - 1) z1^2 - ... <= 0, with equality along z1: rate 2 is the best bound
    slack = sp.expand(c.Vdot + 2 * V)
    assert slack == -(zs[1] ** 2) - 2 * zs[2] ** 2
    assert nb05.check_decay_rate(2).passed
    assert "rate of |z|" in nb05.check_decay_rate(1).hint


def test_answers_never_appear_in_messages():
    expected = ["0.248", "0.249", "497.9", "498"]  # the escape time and nu(0), rounded
    for check, answer in [(nb05.check_escape_time, 1.0), (nb05.check_initial_effort, 0.0)]:
        result = check(answer)
        text = str(result) + repr(check)
        assert not any(e in text for e in expected)
    assert "(0, -1)" not in (nb05.check_equilibrium("(0, 0)").hint or "")


def test_import_is_cheap():
    code = (
        "import sys, nlctrl_helpers.course.nb05_backstepping.exercises\n"
        "print('scipy.integrate' in sys.modules,"
        " 'nlctrl_helpers.course.nb05_backstepping.backstepping' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_escape_answer_value():
    # an independent value: mpmath at 30 digits, quad(1/(x^4 + sin x), [1, inf])
    import mpmath

    mpmath.mp.dps = 30
    value = float(mpmath.quad(lambda x: 1 / (x**4 + mpmath.sin(x)), [1, 2, 10, mpmath.inf]))
    assert nb05.check_escape_time(value).passed
    assert not nb05.check_escape_time(value * 1.01).passed


def test_pasting_the_worked_example_gets_its_own_hint():
    # the likeliest mistake in exercises 2 and 3: the toy plant's phi and law, copied over
    toy = toy_design()
    res = nb05.check_virtual_control(toy.phi)
    assert not res.passed and "worked example" in res.hint and "xi^3 + xi^2" in res.hint
    res = nb05.check_control_law(toy.law)
    assert not res.passed and "worked example" in res.hint
