"""Tests for nlctrl_helpers.grading.checks: right answers pass, wrong ones get the intended hint,
and no failed check ever shows the expected answer."""

from __future__ import annotations

import doctest
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import sympy as sp

import nlctrl_helpers.grading.checks as checks
from nlctrl_helpers.grading import _check_values
from nlctrl_helpers.grading.checks import (
    AnswerCheck,
    CheckResult,
    check_choice,
    check_expression,
    check_function,
    check_matrix,
    check_number,
    make_choice_check,
    make_expression_check,
    make_function_check,
    make_matrix_check,
    make_number_check,
)

x, y = sp.symbols("x y", real=True)
x1, x2 = sp.symbols("x1 x2", real=True)
k = sp.Symbol("k", positive=True)

SIGN = "Check the sign"
FACTOR = "constant factor"
MISSING_TERM = "A term is missing"


def everything_shown(result: CheckResult) -> str:
    """All text a student can see of a result."""
    return "\n".join(
        [result.message, result.hint or "", repr(result), str(result), result._repr_html_()]
    )


# ----------------------------------------------------------------------------- CheckResult


class TestCheckResult:
    def test_bool_follows_passed(self):
        assert bool(CheckResult(True, "ok"))
        assert not bool(CheckResult(False, "no"))

    def test_str_shows_message_and_hint(self):
        text = str(CheckResult(False, "Not right.", hint="Check the sign."))
        assert text == "✗ Not right.\nHint: Check the sign."
        assert str(CheckResult(True, "Right.")) == "✓ Right."

    def test_repr_is_plain(self):
        r = repr(CheckResult(False, "Not right.", hint="h"))
        assert r == "CheckResult(passed=False, message='Not right.', hint='h', answered=True)"

    @pytest.mark.parametrize(
        ("result", "label", "colour"),
        [
            (CheckResult(True, "m"), "Correct:", "#1a7f37"),
            (CheckResult(False, "m"), "Not yet:", "#cf222e"),
            (CheckResult(False, "m", answered=False), "Not answered yet:", "#0969da"),
        ],
    )
    def test_html_states_status_in_words_and_colour(self, result, label, colour):
        html = result._repr_html_()
        assert 'role="status"' in html
        assert f"<strong>{label}</strong>" in html
        assert colour in html
        assert 'aria-hidden="true"' in html  # the tick/cross itself is decoration

    def test_ipython_text_display_is_the_readable_form(self):
        from IPython.lib.pretty import pretty

        result = CheckResult(False, "Not right.", hint="Check the sign.")
        assert pretty(result) == "✗ Not right.\nHint: Check the sign."

    def test_html_escapes_text(self):
        html = CheckResult(False, "a < b", hint="<script>alert(1)</script>")._repr_html_()
        assert "<script>" not in html
        assert "a &lt; b" in html
        assert "&lt;script&gt;" in html

    def test_html_has_hint_only_when_given(self):
        assert "Hint:" not in CheckResult(False, "m")._repr_html_()
        assert "Hint:" in CheckResult(False, "m", hint="h")._repr_html_()


# ----------------------------------------------------------------------------- placeholders

FACTORIES = {
    "expression": lambda: make_expression_check(x**2 + 1),
    "number": lambda: make_number_check(2.5),
    "matrix": lambda: make_matrix_check([[1, 2], [3, 4]]),
    "function": lambda: make_function_check(lambda t: t**2, [1.0, 2.0]),
    "choice": lambda: make_choice_check("b", ["yes", "no"]),
}


@pytest.mark.parametrize("kind", FACTORIES)
@pytest.mark.parametrize("placeholder", [..., None])
def test_placeholder_is_not_answered_yet(kind, placeholder):
    result = FACTORIES[kind]()(placeholder)
    assert not result.passed
    assert result.answered is False
    assert result.message.startswith("You have not answered yet")
    assert ("`...`" if placeholder is ... else "`None`") in result.message
    # the blue box says "not answered" once: its label, then what to do
    shown = result._repr_html_()
    assert shown.lower().count("not answered yet") == 1
    assert "<strong>Not answered yet:</strong> Replace the `" in shown.replace("&#x27;", "'")


@pytest.mark.parametrize("kind", FACTORIES)
def test_every_kind_turns_an_internal_error_into_a_result(kind, monkeypatch):
    # one safety net for all kinds: a comparison that breaks never shows a traceback
    check = FACTORIES[kind]()

    def broken(answer):
        raise KeyError("the secret expected answer")

    monkeypatch.setattr(check._judge, "_judge", broken)
    result = check("b" if kind == "choice" else 1.0)
    assert not result.passed and result.answered
    assert result.message.endswith("could not be checked (KeyError).")
    assert "secret" not in everything_shown(result)


@pytest.mark.parametrize(
    ("make", "wrong", "what"),
    [
        (lambda h: make_expression_check(x**2 + 1, hints=h), (1 + x**2), "the expected answer"),
        (lambda h: make_number_check(2.5, hints=h), 2.5 + 1e-9, "the expected answer"),
        (lambda h: make_matrix_check([[1, 2], [3, 4]], hints=h), [[1, 2], [3, 4]], "the expected"),
        (
            lambda h: make_function_check(lambda t: t**2, [1.0, 2.0], hints=h),
            lambda t: t * t,
            "the reference function",
        ),
    ],
)
def test_every_kind_rejects_a_hint_that_is_the_answer(make, wrong, what):
    with pytest.raises(ValueError, match=rf"hints\[0\] is equivalent to {what}"):
        make([(wrong, "a hint")])


# ----------------------------------------------------------------------------- expressions


class TestExpressionAccepts:
    @pytest.mark.parametrize(
        ("answer", "expected"),
        [
            (sp.sin(x) ** 2 + sp.cos(x) ** 2, 1),
            (2 * (x + 1), 2 * x + 2),
            (0.5 * x**2, x**2 / 2),
            ((x**2 - 1) / (x - 1), x + 1),  # removable singularity at x = 1
            (sp.sqrt(x**2), sp.Abs(x)),  # x is real
            (sp.sqrt(k**2), k),  # k is positive
            (sp.exp(sp.log(k) * 2), k**2),
            (sp.tan(x) * sp.cos(x), sp.sin(x)),
            (-k * x1 - x2**3, -(x2**3 + k * x1)),
            (3, 3.0),
            (sp.Rational(1, 3), 1 / 3),
        ],
    )
    def test_equivalent_forms(self, answer, expected):
        assert check_expression(answer, expected).passed

    @pytest.mark.parametrize("text", ["x^2/2", "x**2/2", "0.5*x*x", " x ** 2 / 2 "])
    def test_formula_text(self, text):
        assert check_expression(text, x**2 / 2).passed

    def test_text_uses_the_exercise_symbols(self):
        # "k" in the text must become the exercise's positive k, or sqrt(k**2) != k
        assert check_expression("sqrt(k**2)", k).passed

    def test_symbols_matched_by_name_whatever_their_assumptions(self):
        plain_x = sp.Symbol("x")
        assert check_expression(plain_x**2 + 1, x**2 + 1).passed

    def test_float_tolerance(self):
        assert not check_expression(0.3333 * x, x / 3).passed
        assert check_expression(0.3333 * x, x / 3, rtol=1e-3).passed


class TestExpressionRejects:
    def test_not_equivalent_despite_same_square(self):
        result = check_expression(sp.sqrt(x**2), x)  # wrong for x < 0
        assert not result.passed

    def test_sign_error(self):
        result = check_expression(-2 * x - 2, 2 * x + 2)
        assert not result.passed
        assert result.hint.startswith(SIGN)

    def test_factor_two(self):
        result = check_expression(4 * x + 4, 2 * x + 2)
        assert not result.passed
        assert FACTOR in result.hint

    def test_missing_term(self):
        result = check_expression(-k * x1, -k * x1 - x2**3)
        assert result.hint == "A term is missing from your answer."

    def test_one_term_with_wrong_sign(self):
        result = check_expression(-k * x1 + x2**3, -k * x1 - x2**3)
        assert result.hint == "One term of your answer has the wrong sign."

    def test_one_term_with_wrong_factor(self):
        result = check_expression(x**2 + 2 * sp.sin(x), x**2 + sp.sin(x))
        assert result.hint == "One term of your answer has a wrong factor (for example 2 or 1/2)."

    def test_constant_offset(self):
        result = check_expression(x**2 + sp.sin(x) + 3, x**2 + sp.sin(x))
        assert result.hint == (
            "Your answer differs from the right one by a constant: check the constant term."
        )

    def test_symbol_that_should_not_appear(self):
        result = check_expression(2 * x + 2 + y, 2 * x + 2)
        assert result.hint == "Your answer contains y, which should not appear in it."

    def test_symbols_list_allows_extra_symbols(self):
        result = check_expression(2 * y + 2, 2 * x + 2, symbols=[x, y])
        assert result.hint == "Your answer does not depend on x, but the right answer does."

    def test_missing_symbol(self):
        result = check_expression(-x1, -k * x1)
        assert result.hint == "Your answer does not depend on k, but the right answer does."

    def test_zero_answer(self):
        assert check_expression(0, x**2).hint == "Your answer is zero, but the right answer is not."

    def test_rounded_number(self):
        assert "did you round" in check_expression(0.3333 * x, x / 3).hint

    def test_author_hint_wins_over_automatic_hint(self):
        result = check_expression(
            -2 * x - 2, 2 * x + 2, hints=[(-2 * x - 2, "Mind the minus in V'(x).")]
        )
        assert result.hint == "Mind the minus in V'(x)."

    def test_author_hints_as_mapping(self):
        result = check_expression(x**3, x**2, hints={x**3: "Differentiate, do not integrate."})
        assert result.hint == "Differentiate, do not integrate."

    def test_fallback_hint_when_nothing_specific_applies(self):
        result = check_expression(sp.sin(x), x, hint="Use the small-angle approximation.")
        assert result.hint == "Use the small-angle approximation."

    def test_no_hint_when_nothing_applies(self):
        result = check_expression(sp.sin(x), x)
        assert not result.passed
        assert result.hint is None

    def test_undefined_function(self):
        result = check_expression(sp.Function("f")(x), x)
        assert not result.passed
        assert result.hint == "Your answer contains the undefined function(s) f."


class TestExpressionWrongKindOfAnswer:
    @pytest.mark.parametrize(
        ("answer", "fragment"),
        [
            (sp.Eq(y, x), "is an equation or inequality"),
            ([x], "is a list of 1 items, but a single expression is asked for"),
            (sp.Matrix([x]), "is an array of shape (1, 1)"),
            (lambda t: t, "is a function, but an expression is asked for"),
            (True, "is True/False"),
            (sp.zoo * x, "contains nan, oo or zoo"),
            ({"x": 1}, "a single expression is asked for"),
            (object(), "is an object, which is not a sympy expression"),
        ],
    )
    def test_clear_message(self, answer, fragment):
        result = check_expression(answer, x)
        assert not result.passed
        assert result.answered
        assert fragment in result.message

    @pytest.mark.parametrize(
        ("text", "fragment"),
        [
            ("x.diff(x)", "`.` is not allowed"),
            ("__import__('os')", "`__import__` cannot be used"),
            ("'x'", "`'x'` is not allowed"),
            ("lambda: 1", "`lambda` cannot be used"),
            ("x[0]", "`[` is not allowed"),
            ("x = 2", "write only the expression itself"),
            ("x > 0", "write only the expression itself"),
            ("(x + 1", "its brackets do not match"),
            ("2x", "SyntaxError"),
            ("", "is empty text"),
            ("x" * 3000, "longer than"),
        ],
    )
    def test_text_that_is_not_a_formula(self, text, fragment):
        result = check_expression(text, x)
        assert not result.passed
        assert fragment in result.message
        assert "every product with *" in result.hint

    def test_text_is_not_executed(self, capsys):
        result = check_expression("print(x)", x)
        assert capsys.readouterr().out == ""
        assert result.hint == "Your answer contains the undefined function(s) print."


class TestExpressionDecision:
    def test_symbolic_fallback_when_test_points_cannot_decide(self):
        f = sp.Function("f")
        # undefined functions cannot be evaluated numerically: only algebra can decide
        assert check_expression(f(x) * x + f(x), f(x) * (x + 1)).passed

    def test_undecidable_answer_is_reported(self):
        f = sp.Function("f")
        result = check_expression(f(x) * x, f(x) * (x + 1))
        assert not result.passed
        assert "could not be checked" in result.message

    def test_timeout_gives_a_failed_result(self, monkeypatch, quick_wall_clock):
        check = make_expression_check(x**2, timeout=0.2)

        def slow(expr):
            time.sleep(60)
            return np.zeros(_check_values.N_POINTS, dtype=complex)

        monkeypatch.setattr(checks, "expression_values", slow)
        result = check(x**2)
        assert not result.passed
        assert result.message == (
            "Checking your answer took longer than 0.2 s, so it could not be decided."
        )

    def test_slow_symbolic_fallback_is_stopped(self, monkeypatch, quick_wall_clock):
        f = sp.Function("f")
        check = make_expression_check(f(x) * (x + 1), timeout=0.3)

        def slow_simplify(difference):
            time.sleep(60)
            return True

        # undefined functions cannot be evaluated: the (now slow) symbolic path decides
        monkeypatch.setattr(checks, "symbolic_zero", slow_simplify)
        result = check(f(x) * x + f(x))
        assert not result.passed and result.answered
        assert result.message == (
            "Checking your answer took longer than 0.3 s, so it could not be decided."
        )
        assert result.hint == "Simplify your answer (e.g. with sympy.simplify) and check again."

    def test_check_leaves_no_signal_handler_or_timer(self):
        before = signal.getsignal(signal.SIGALRM)
        assert check_expression(x**2, x**2).passed
        assert signal.getsignal(signal.SIGALRM) is before
        assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)

    def test_timeout_outside_the_main_thread(self, monkeypatch, quick_wall_clock):
        release = threading.Event()
        check = make_expression_check(x**2, timeout=0.2)

        def blocked(expr):
            release.wait(60)
            return np.zeros(_check_values.N_POINTS, dtype=complex)

        monkeypatch.setattr(checks, "expression_values", blocked)
        results = []
        worker = threading.Thread(target=lambda: results.append(check(x**2)))
        worker.start()
        worker.join(30)
        release.set()
        assert results and "took longer" in results[0].message

    def test_internal_error_is_a_failed_result_without_details(self, monkeypatch):
        expected = -k * x1 - x2**3
        check = make_expression_check(expected)

        def broken(expr):
            raise RuntimeError(f"cannot compare with {expected}")

        monkeypatch.setattr(checks, "expression_values", broken)
        result = check(x1)
        assert result.message == "Your answer could not be checked (RuntimeError)."
        assert str(expected) not in everything_shown(result)

    def test_same_answer_same_result(self):
        check = make_expression_check(sp.exp(-x) * sp.sin(3 * x))
        assert check(sp.exp(-x) * sp.cos(3 * x)) == check(sp.exp(-x) * sp.cos(3 * x))

    def test_test_points_respect_assumptions(self):
        n = sp.Symbol("n", integer=True, positive=True)
        assert all(v > 0 for v in _check_values.sample_values(k))
        assert all(v.is_Integer and v > 0 for v in _check_values.sample_values(n))
        assert all(-3 <= v <= 3 for v in _check_values.sample_values(x))
        # fixed seed: the same values when drawn afresh
        assert _check_values.sample_values.__wrapped__(x) == _check_values.sample_values(x)


class TestExpressionValidation:
    @pytest.mark.parametrize(
        ("kwargs", "fragment"),
        [
            ({"rtol": 0}, "rtol must be in (0, inf)"),
            ({"rtol": -1e-3}, "rtol must be in (0, inf)"),
            ({"atol": -1.0}, "atol must be in [0, inf)"),
            ({"timeout": 0}, "timeout must be in (0, inf)"),
            ({"name": ""}, "name must be a non-empty string"),
            ({"hint": ""}, "hint must be None or a non-empty string"),
            ({"symbols": ["x"]}, "symbols must contain sympy Symbols only"),
            ({"symbols": [x]}, "symbols must list every symbol of expected; missing: y"),
            ({"hints": [(x,)]}, "hints[0] must be a (wrong_answer, hint_text) pair"),
            ({"hints": [(x + y, "same")]}, "hints[0] is equivalent to the expected answer"),
        ],
    )
    def test_bad_exercise_definition_raises(self, kwargs, fragment):
        with pytest.raises(ValueError, match=re.escape(fragment)):
            make_expression_check(x + y, **kwargs)

    @pytest.mark.parametrize("expected", [[x], sp.nan, sp.Eq(x, 1), object()])
    def test_bad_expected_raises_without_showing_it(self, expected):
        with pytest.raises(ValueError, match="^expected must be a") as info:
            make_expression_check(expected)
        assert "object at" not in str(info.value)

    def test_expected_as_text(self):
        assert check_expression(x**2 / 2, "x^2/2", symbols=[x]).passed


# ----------------------------------------------------------------------------- numbers

DOTTIE = 0.7390851332151607  # the fixed point of cos


class TestNumber:
    @pytest.mark.parametrize(
        "answer",
        [DOTTIE, DOTTIE * (1 + 1e-8), np.float32(DOTTIE), np.array([DOTTIE]), np.array(DOTTIE)],
    )
    def test_accepts_within_tolerance(self, answer):
        assert check_number(answer, DOTTIE).passed

    @pytest.mark.parametrize("answer", [sp.sqrt(2) / 2, "sqrt(2)/2", 2**-0.5, 1 / np.sqrt(2)])
    def test_accepts_exact_and_text_forms(self, answer):
        assert check_number(answer, sp.sqrt(2) / 2).passed

    def test_tolerance_is_respected(self):
        assert not check_number(0.739, DOTTIE).passed
        assert check_number(0.739, DOTTIE, rtol=1e-3).passed
        assert check_number(1e-10, 0.0).passed  # atol decides near zero
        assert not check_number(1e-10, 0.0, atol=1e-12).passed

    def test_complex_numbers(self):
        assert check_number(complex(-1, 2), complex(-1, 2)).passed
        assert check_number(-1 + 2 * sp.I, complex(-1, 2)).passed

    def test_a_formula_for_a_number_says_to_finish_the_working(self):
        # notebook 07 ex. 3: the student gives the decrease -gamma (2 - gamma) itself
        gamma = sp.Symbol("gamma")
        result = check_number(-gamma * (2 - gamma), 1.0)
        assert not result.passed and "gamma" in result.message
        assert "find its optimum" in result.hint and "substitute" in result.hint

    @pytest.mark.parametrize(
        ("answer", "message"),
        [
            (float("nan"), "Your answer is NaN (not a number)."),
            (np.nan, "Your answer is NaN (not a number)."),
            (float("inf"), "Your answer is infinite."),
            (-np.inf, "Your answer is infinite."),
            ("abc(", "Your answer cannot be read as a formula: its brackets do not match."),
            ([1, 2], "Your answer is a list of 2 items, but a single number is asked for."),
            (True, "Your answer is True/False, but a number is asked for."),
            ("k", "Your answer still contains the symbol(s) k."),
            (object(), "Your answer is an object, which is not a number."),
        ],
    )
    def test_non_numbers_give_a_clear_message(self, answer, message):
        result = check_number(answer, DOTTIE)
        assert not result.passed
        assert result.message == message

    @pytest.mark.parametrize(
        ("answer", "hint"),
        [
            (0.8, "Your answer is too large."),
            (0.7, "Your answer is too small."),
            (-DOTTIE, "Check the sign of your answer."),
            (0.05, "Your answer is too small. It is off by more than a factor of 10"),
            (7.4, "Your answer is too large. It is off by more than a factor of 10"),
            (
                0.74j,
                "Your answer is complex (it has an imaginary part), but the right answer is real.",
            ),
        ],
    )
    def test_direction_hints(self, answer, hint):
        result = check_number(answer, DOTTIE)
        assert not result.passed
        assert result.hint.startswith(hint)

    def test_complex_expected_hints(self):
        assert check_number(1 + 1j, 1 - 1j).hint == (
            "Its magnitude is right, but its angle (phase) is not."
        )
        assert check_number(1.0, 1 - 1j).hint.startswith("The right answer is complex")

    def test_author_hint(self):
        result = check_number(2 * DOTTIE, DOTTIE, hints=[(2 * DOTTIE, "Did you double it?")])
        assert result.hint == "Did you double it?"

    def test_fallback_hint_is_appended(self):
        result = check_number(0.8, DOTTIE, hint="Iterate x = cos(x).")
        assert result.hint == "Your answer is too large. Iterate x = cos(x)."

    @pytest.mark.parametrize(
        ("args", "kwargs", "fragment"),
        [
            ((DOTTIE,), {"rtol": 0}, "rtol must be in (0, inf)"),
            ((DOTTIE,), {"atol": -1}, "atol must be in [0, inf)"),
            ((np.nan,), {}, "expected must be a finite number"),
            ((x,), {}, "expected must be a finite number"),
            ((DOTTIE,), {"hints": [(DOTTIE, "same")]}, "hints[0] is equivalent"),
        ],
    )
    def test_bad_exercise_definition_raises(self, args, kwargs, fragment):
        with pytest.raises(ValueError, match=re.escape(fragment)):
            make_number_check(*args, **kwargs)


# ----------------------------------------------------------------------------- matrices

A = np.array([[0.0, 1.0], [-2.0, -3.0]])
P = np.array([[2.0, 0.5], [0.5, 1.0]])


class TestMatrix:
    @pytest.mark.parametrize(
        "answer", [A, A.tolist(), sp.Matrix(A), A + 1e-9, A.astype(np.float32), A.astype(int)]
    )
    def test_accepts(self, answer):
        assert check_matrix(answer, A).passed

    def test_tolerance(self):
        assert not check_matrix(A + 1e-3, A).passed
        assert check_matrix(A + 1e-3, A, rtol=1e-2, atol=1e-2).passed

    def test_wrong_shape(self):
        result = check_matrix(np.ones((2, 3)), A)
        assert result.message == "Your matrix has shape (2, 3), but shape (2, 2) is asked for."
        assert result.hint == "Check the number of rows and columns."

    @pytest.mark.parametrize(
        ("answer", "expected", "hint"),
        [
            ([1, 2], [[1], [2]], "A column vector is asked for"),
            ([[1, 2]], [1, 2], "A flat (1-D) vector is asked for"),
            ([1, 2], [[1, 2]], "A row vector is asked for"),
            (np.ones((3, 2)), np.ones((2, 3)), "Rows and columns seem to be swapped"),
        ],
    )
    def test_vector_shape_hints(self, answer, expected, hint):
        result = check_matrix(answer, expected)
        assert "shape" in result.message
        assert result.hint.startswith(hint)

    def test_wrong_entries_are_listed_by_position(self):
        wrong = A.copy()
        wrong[1, 1] = 3.0
        result = check_matrix(wrong, A)
        assert result.message == (
            "Your matrix is not right yet: 1 of 4 entries is wrong ([1, 1], counting from 0)."
        )

    def test_transposed(self):
        result = check_matrix(A.T, A)
        assert result.hint == "Rows and columns are swapped: you may have transposed the matrix."

    def test_symmetric_expected(self):
        result = check_matrix([[2.0, 0.5], [0.0, 1.0]], P)
        assert result.hint == (
            "The right matrix is symmetric (equal to its transpose), but yours is not."
        )

    def test_sign_and_factor(self):
        assert check_matrix(-A, A).hint.startswith(SIGN)
        assert FACTOR in check_matrix(2 * A, A).hint

    def test_nan_entry(self):
        wrong = A.copy()
        wrong[0, 1] = np.nan
        result = check_matrix(wrong, A)
        assert result.message == "Your matrix contains NaN or inf at entry [0, 1]."

    def test_nan_in_sympy_matrix(self):
        result = check_matrix(sp.Matrix([[0, sp.nan], [1, 2]]), A)
        assert result.message == "Your matrix contains NaN or inf at [0, 1]."

    @pytest.mark.parametrize(
        ("answer", "message"),
        [
            ([[0, 1], [2]], "Your matrix is not a proper matrix: its rows have different lengths."),
            ("A", "Your matrix is text, but a matrix or vector is asked for."),
            (
                [[0, 1], ["a", 2]],
                "Your matrix has text at entry [1, 0], but numbers are asked for.",
            ),
            (
                sp.Matrix([[0, 1], [-k, -3]]),
                "Your matrix still contains the symbol(s) k, but numbers are asked for.",
            ),
        ],
    )
    def test_wrong_kind_of_answer(self, answer, message):
        assert check_matrix(answer, A).message == message

    def test_author_hint(self):
        result = check_matrix([[0, 1], [2, -3]], A, hints=[([[0, 1], [2, -3]], "Sign of k.")])
        assert result.hint == "Sign of k."

    def test_bad_exercise_definition_raises(self):
        with pytest.raises(ValueError, match="expected must be a non-empty vector or matrix"):
            make_matrix_check(np.ones((2, 2, 2)))
        with pytest.raises(ValueError, match=r"hints\[0\] must have the same shape as expected"):
            make_matrix_check(A, hints=[([1, 2], "wrong")])
        with pytest.raises(ValueError, match=r"rtol must be in \(0, inf\)"):
            make_matrix_check(A, rtol=-1)


class TestSymbolicMatrix:
    J = sp.Matrix([[0, 1], [-k * sp.cos(x1), -1]])

    def test_accepts_equivalent_jacobian(self):
        f = sp.Matrix([x2, -k * sp.sin(x1) - x2])
        assert check_matrix(f.jacobian([x1, x2]), self.J).passed
        assert check_matrix([[0, 1], [-k * sp.cos(-x1), -1 + 0 * x2]], self.J).passed

    def test_wrong_entry(self):
        result = check_matrix(sp.Matrix([[0, 1], [-k * sp.sin(x1), -1]]), self.J)
        assert not result.passed
        assert "1 of 4 entries is wrong ([1, 0]" in result.message

    def test_numbers_where_a_symbolic_entry_is_expected(self):
        result = check_matrix(np.array([[0, 1], [-1, -1]]), self.J)
        assert not result.passed
        assert "[1, 0]" in result.message

    def test_symbol_that_should_not_appear(self):
        result = check_matrix(sp.Matrix([[0, 1], [-k * sp.cos(x1), -y]]), self.J)
        assert result.hint == "Your answer contains y, which should not appear in it."


# ----------------------------------------------------------------------------- functions


def pendulum(t, x):
    return np.array([x[1], -np.sin(x[0]) - 0.5 * x[1]])


SAMPLES = [(0.0, np.array([0.1, 0.2])), (1.0, np.array([1.0, -1.0])), (2.0, np.array([-2.0, 0.5]))]


class TestFunction:
    def test_accepts_equivalent_function(self):
        def mine(t, x):
            return [x[1], -np.sin(x[0]) - x[1] / 2]

        assert check_function(mine, pendulum, SAMPLES).passed

    def test_accepts_scalar_function_on_plain_samples(self):
        assert check_function(lambda v: v**2 - 1, lambda v: (v - 1) * (v + 1), [0.5, 2.0]).passed

    def test_sign_error(self):
        result = check_function(lambda t, x: -pendulum(t, x), pendulum, SAMPLES)
        assert not result.passed
        assert result.hint.startswith(SIGN)

    def test_factor(self):
        result = check_function(lambda v: 2 * v**3, lambda v: v**3, [0.5, 1.5, -2.0])
        assert FACTOR in result.hint

    def test_wrong_result_message_names_an_input(self):
        def mine(t, x):
            return np.array([x[1], np.sin(x[0]) - 0.5 * x[1]])

        result = check_function(mine, pendulum, SAMPLES)
        assert result.message.startswith(
            "Your function is not right yet for 3 of 3 test inputs; "
            "for example mine(0.0, [0.1, 0.2]) returned"
        )

    def test_student_exception_is_reported(self):
        def mine(t, x):
            rate = x[2]
            return rate

        result = check_function(mine, pendulum, SAMPLES)
        assert not result.passed
        assert result.message.startswith(
            "Your function raised IndexError: index 2 is out of bounds"
        )
        assert "rate = x[2]" in result.message  # the failing line of the student's code
        assert result.hint == "An index is out of range: remember that Python counts from 0."

    def test_wrong_number_of_arguments(self):
        def mine(x):
            return x

        result = check_function(mine, pendulum, SAMPLES)
        assert "TypeError" in result.message
        assert result.hint.startswith("Check the number, order and types of your function's")

    def test_returning_none_is_not_answered(self):
        def mine(t, x):
            pass

        result = check_function(mine, pendulum, SAMPLES)
        assert not result.passed
        assert result.answered is False
        assert "returned None" in result.message

    def test_wrong_output_shape(self):
        result = check_function(lambda t, x: pendulum(t, x).reshape(-1, 1), pendulum, SAMPLES)
        assert "returned shape (2, 1)" in result.message
        assert "but shape (2,) is asked for" in result.message

    def test_nan_output_reports_the_warning(self):
        def mine(t, x):
            return np.array([np.log(-1.0), 0.0])

        result = check_function(mine, pendulum, SAMPLES)  # no warning escapes (-W error)
        assert "returned NaN or inf" in result.message
        assert "RuntimeWarning: invalid value encountered in log" in result.message

    def test_sympy_expression_output(self):
        result = check_function(lambda t, x: sp.sin(x1), pendulum, SAMPLES)
        assert "use numpy functions" in result.hint

    @pytest.mark.parametrize(
        ("answer", "fragment"),
        [(3, "Your function is an int, not a function."), (sp.sin(x), "a sympy expression")],
    )
    def test_not_a_function(self, answer, fragment):
        result = check_function(answer, pendulum, SAMPLES)
        assert fragment in result.message

    def test_student_gets_copies_of_the_samples(self):
        def mine(t, x):
            x *= 0  # mutates its argument
            return x

        samples = [(0.0, np.array([0.1, 0.2]))]
        check_function(mine, pendulum, samples)
        np.testing.assert_array_equal(samples[0][1], [0.1, 0.2])

    def test_author_hint(self):
        def forgot_damping(t, x):
            return np.array([x[1], -np.sin(x[0])])

        result = check_function(
            forgot_damping, pendulum, SAMPLES, hints=[(forgot_damping, "Add the damping term.")]
        )
        assert result.hint == "Add the damping term."

    def test_bad_exercise_definition_raises(self):
        with pytest.raises(ValueError, match="reference_fn must be callable"):
            make_function_check(3, SAMPLES)
        with pytest.raises(ValueError, match="samples must contain at least one sample input"):
            make_function_check(pendulum, [])
        with pytest.raises(ValueError, match=r"reference_fn must return finite numbers"):
            make_function_check(lambda v: 1 / v, [0])
        with pytest.raises(ValueError, match=r"hints\[0\] is equivalent"):
            make_function_check(pendulum, SAMPLES, hints=[(pendulum, "same")])


# ----------------------------------------------------------------------------- choices

OPTIONS = ["stable", "asymptotically stable", "exponentially stable", "unstable"]


class TestChoice:
    @pytest.mark.parametrize(
        "answer", ["asymptotically stable", " Asymptotically   STABLE ", "b", "B", "(b)", "b)"]
    )
    def test_accepts_text_or_letter(self, answer):
        assert check_choice(answer, "asymptotically stable", OPTIONS).passed

    def test_correct_given_by_letter(self):
        assert check_choice("asymptotically stable", "b", OPTIONS).passed

    def test_wrong_option_with_its_hint(self):
        result = check_choice(
            "stable", "b", OPTIONS, hints={"a": "Stable is true, but not the strongest notion."}
        )
        assert not result.passed
        assert result.message == "Your choice is not right yet."
        assert result.hint == "Stable is true, but not the strongest notion."

    def test_fallback_hint(self):
        result = check_choice("d", "b", OPTIONS, hint="Look at the definitions in Section 2.")
        assert result.hint == "Look at the definitions in Section 2."

    def test_unknown_option_lists_the_options(self):
        result = check_choice("maybe", "b", OPTIONS)
        assert result.message == (
            "'maybe' is not one of the options: a) stable; b) asymptotically stable; "
            "c) exponentially stable; d) unstable."
        )

    def test_several_options_for_a_single_choice(self):
        result = check_choice(["a", "b"], "b", OPTIONS)
        assert result.message == "Your choice has 2 options; choose exactly one."

    def test_choose_all_that_apply(self):
        correct = {"stable", "asymptotically stable"}
        assert check_choice(["b", "a"], correct, OPTIONS).passed
        assert check_choice(["a"], correct, OPTIONS).message == (
            "Your choice is not right yet: you have not chosen all correct options."
        )
        assert check_choice(["a", "b", "d"], correct, OPTIONS).message == (
            "Your choice is not right yet: 1 of your choices is wrong."
        )

    def test_feedback_does_not_depend_on_which_option_is_correct(self):
        for wrong in ["a", "d"]:
            assert check_choice(wrong, "b", OPTIONS) == check_choice(wrong, "c", OPTIONS)
        assert repr(make_choice_check("b", OPTIONS)) == repr(make_choice_check("c", OPTIONS))

    @pytest.mark.parametrize(
        ("args", "kwargs", "fragment"),
        [
            (("z", OPTIONS), {}, "correct must be one of the options"),
            (("a", ["only"]), {}, "options must have 2 to 26 entries"),
            (("a", ["x", " X "]), {}, "options must be different from each other"),
            (("a", OPTIONS), {"hints": {"nope": "h"}}, "hints keys must be options"),
            (("a", OPTIONS), {"hints": [("a", "h")]}, "hints must be a mapping"),
            (("a", "abc"), {}, "options must be a sequence of strings"),
        ],
    )
    def test_bad_exercise_definition_raises(self, args, kwargs, fragment):
        with pytest.raises(ValueError, match=re.escape(fragment)):
            make_choice_check(*args, **kwargs)


# ----------------------------------------------------------------------------- factories


class TestAnswerCheck:
    def test_factory_check_matches_direct_check(self):
        check = make_expression_check(2 * x + 2, hints=[(2 * x, "Add the constant.")])
        for answer in [2 * (x + 1), 2 * x, -2 * x - 2]:
            assert check(answer) == check_expression(
                answer, 2 * x + 2, hints=[(2 * x, "Add the constant.")]
            )

    def test_repr_does_not_show_the_expected_answer(self):
        expected = -k * x1 - x2**3
        check = make_expression_check(expected, name="your phi")
        assert repr(check) == "<AnswerCheck for your phi: call it with your answer>"
        assert check.name == "your phi"

    def test_custom_judge(self):
        check = AnswerCheck(lambda a: CheckResult(a == 42, "checked"), name="your number")
        assert check(42).passed
        with pytest.raises(ValueError, match="judge must be callable"):
            AnswerCheck(42)


# ----------------------------------------------------------------------------- never reveal

SECRET_EXPR = -k * x1 - x2**3 + sp.sin(x1) * x2 / 7
SECRET_NUMBER = DOTTIE
SECRET_MATRIX = np.array([[1.25, -3.5], [0.75, 2.125]])


def secret_fn(v):
    return v**3 - 2.5 * v


SECRET_SAMPLES = [1.5, -0.7, 2.2]

WEIRD_ANSWERS = [
    "x1 +",
    "sin(",
    "import os",
    "__class__",
    [],
    [[1, 2], [3]],
    {"a": 1},
    object(),
    float("nan"),
    sp.nan,
    True,
    lambda v: 1 / 0,
    type,
    b"bytes",
    sp.Symbol("q") < 1,
    np.array([[np.inf]]),
    -1e308 * 10,
]


def failing_results():
    """Failed results of every checker for typical and odd wrong answers."""
    expr_check = make_expression_check(
        SECRET_EXPR, hints=[(-SECRET_EXPR, "Sign.")], hint="Think again."
    )
    for answer in [
        -SECRET_EXPR,
        2 * SECRET_EXPR,
        -k * x1,
        SECRET_EXPR + y,
        SECRET_EXPR + 1,
        0.999 * SECRET_EXPR,
        0,
        x1,
        *WEIRD_ANSWERS,
    ]:
        yield SECRET_EXPR, expr_check(answer)
    number_check = make_number_check(SECRET_NUMBER, hints=[(-SECRET_NUMBER, "Sign.")])
    for answer in [0.5, 100.0, -SECRET_NUMBER, 1j, 0.0, *WEIRD_ANSWERS]:
        yield SECRET_NUMBER, number_check(answer)
    matrix_check = make_matrix_check(SECRET_MATRIX, hints=[(SECRET_MATRIX.T, "Transposed.")])
    for answer in [SECRET_MATRIX.T, -SECRET_MATRIX, 2 * SECRET_MATRIX, np.eye(2), *WEIRD_ANSWERS]:
        yield SECRET_MATRIX, matrix_check(answer)
    function_check = make_function_check(secret_fn, SECRET_SAMPLES)
    for answer in [lambda v: -secret_fn(v), lambda v: v**3, lambda v: v[0], *WEIRD_ANSWERS]:
        yield [secret_fn(v) for v in SECRET_SAMPLES], function_check(answer)


def secret_strings(expected) -> list[str]:
    if isinstance(expected, sp.Basic):
        return [str(expected), sp.latex(expected), str(sp.expand(expected))]
    values = np.ravel(expected).tolist()
    return [str(expected), *(f"{v:.4g}" for v in values), *(repr(v) for v in values)]


def test_failed_checks_never_show_the_expected_answer():
    count = 0
    for expected, result in failing_results():
        assert isinstance(result, CheckResult)
        assert not result.passed
        shown = everything_shown(result)
        for secret in secret_strings(expected):
            assert secret not in shown, f"{secret!r} leaked in {result!r}"
        count += 1
    assert count > 80  # the generator really produced the cases


def test_the_leak_scan_would_catch_a_leak():
    leaky = CheckResult(False, f"Expected {SECRET_EXPR}.")
    assert any(s in everything_shown(leaky) for s in secret_strings(SECRET_EXPR))


@pytest.mark.parametrize("answer", WEIRD_ANSWERS, ids=lambda a: type(a).__name__)
def test_choice_never_raises(answer):
    result = check_choice(answer, "b", OPTIONS)
    assert isinstance(result, CheckResult)
    assert not result.passed


# ----------------------------------------------------------------------------- module


def test_docstring_examples_run():
    outcome = doctest.testmod(checks, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert outcome.attempted > 20
    assert outcome.failed == 0


def test_importing_checks_does_not_import_control_or_ipython():
    code = (
        "import sys, nlctrl_helpers.grading.checks; "
        "print('control' in sys.modules, 'IPython' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


# ----------------------------------------------------------------------------- how a check shows


class TestCheckDisplay:
    def test_choice_check_lists_its_options_as_markdown_never_the_correct_one(self):
        shown = {c: make_choice_check(c, OPTIONS)._repr_markdown_() for c in "abc"}
        assert len(set(shown.values())) == 1  # the same whichever option is correct
        md = shown["a"]
        assert md.startswith("**Exercise check** for your choice: call it with your answer")
        for label, option in zip("abc", OPTIONS, strict=False):
            assert f"\n- **{label})** {option}" in md
        assert "<AnswerCheck" not in md

    def test_other_checks_show_one_line_saying_what_to_pass(self):
        cases = {
            make_expression_check(SECRET_EXPR, name="your phi"): "(a sympy expression).",
            make_number_check(SECRET_NUMBER): "(a number).",
            make_matrix_check(SECRET_MATRIX): "(a vector or matrix).",
            make_function_check(secret_fn, SECRET_SAMPLES): "(a Python function: pass",
        }
        for check, says in cases.items():
            md = check._repr_markdown_()
            assert "\n" not in md and says in md, md
            for form in checks.expected_forms(check):
                assert form not in md, (form, md)


class TestUnansweredFunction:
    def test_function_returning_the_placeholder_is_not_answered_yet(self):
        def mine(v):
            return ...

        result = make_function_check(secret_fn, SECRET_SAMPLES)(mine)
        assert not result.passed and not result.answered
        assert result.message.startswith("You have not answered yet")
        assert "Not answered yet" in result._repr_html_() and "#0969da" in result._repr_html_()

    def test_function_whose_body_is_only_the_placeholder_is_not_answered_yet(self):
        def mine(v): ...

        result = make_function_check(secret_fn, SECRET_SAMPLES)(mine)
        assert not result.passed and not result.answered

    def test_a_wrong_function_is_still_answered(self):
        result = make_function_check(secret_fn, SECRET_SAMPLES)(lambda v: v)
        assert not result.passed and result.answered


class TestExpectedForms:
    def test_expression_forms_are_the_printed_ones(self):
        forms = checks.expected_forms(make_expression_check(-k * x1 - x2**3))
        assert str(-k * x1 - x2**3) in forms and sp.latex(-k * x1 - x2**3) in forms
        assert str(sp.factor(-k * x1 - x2**3)) in forms

    def test_every_expression_form_is_accepted_by_the_check(self):
        check = make_expression_check(SECRET_EXPR)
        printed = [f for f in checks.expected_forms(check) if "\\" not in f]  # not LaTeX
        assert len(printed) >= 2 and all(check(f).passed for f in printed)

    def test_number_forms_are_two_to_four_significant_figures_as_prose_writes_them(self):
        assert checks.expected_forms(make_number_check(764.3)) == ("760", "764", "764.3")
        assert checks.expected_forms(make_number_check(-0.012345)) == (
            "-0.012",
            "-0.0123",
            "-0.01235",
        )

    def test_matrix_forms(self):
        forms = checks.expected_forms(make_matrix_check(SECRET_MATRIX))
        assert "[[1.25, -3.5], [0.75, 2.125]]" in forms
        symbolic = checks.expected_forms(make_matrix_check([[x1, 0], [0, k * x2]]))
        assert "Matrix([[x1, 0], [0, k*x2]])" in symbolic

    def test_function_forms_are_its_return_expressions(self):
        assert checks.expected_forms(make_function_check(secret_fn, SECRET_SAMPLES)) == (
            "v ** 3 - 2.5 * v",
        )

    def test_choice_forms_are_the_correct_options_only(self):
        assert checks.expected_forms(make_choice_check("b", OPTIONS)) == (OPTIONS[1],)
        both = checks.expected_forms(make_choice_check(["a", "c"], OPTIONS))
        assert both == (OPTIONS[0], OPTIONS[2])

    def test_a_check_without_a_known_answer_has_no_forms(self):
        assert checks.expected_forms(AnswerCheck(lambda a: CheckResult(True, "ok"))) == ()
        with pytest.raises(ValueError, match="check must be an AnswerCheck"):
            checks.expected_forms(lambda a: a)

    def test_forms_never_reach_a_student(self):
        check = make_number_check(764.3)
        shown = repr(check) + check._repr_markdown_() + everything_shown(check(1.0))
        assert not any(f in shown for f in checks.expected_forms(check))
