"""Self-checks for the notebook exercises.

A student types an answer - a sympy expression, a number, a matrix, a Python
function or the choice in a concept question - and calls a check. The check
returns a :class:`CheckResult` that says clearly whether the answer is right
and, if not, gives a hint. **A check never shows the expected answer**: not in
its message, its hint, its ``repr`` or a traceback of the check itself. An
answer still left as the placeholder ``...`` (or ``None``) gives a friendly
"not answered yet" result, and a wrong kind of answer (text that is no formula,
a list instead of a number, a function that raises) gives a failed result
explaining what is wrong - never an exception.

Course helper modules define each exercise's check once with a ``make_*_check``
factory, so the expected answers live in the helper module, not the notebook::

    check_phi = make_expression_check(-k * x1 - x2**3, symbols=(k, x1, x2))

and the notebook cell is just ``check_phi(my_phi)``.

How answers are compared
------------------------
Expressions are compared numerically at ten random test points with a fixed
seed (symbols are sampled as real numbers in ``[-3, 3]``, or in ``[0.2, 3]``
for positive symbols; points where an expression is singular are skipped),
at 30 significant digits. Only when too few points are usable is the
difference simplified symbolically, under a time bound. Numbers, matrices and
function outputs are compared with ``|a - e| <= atol + rtol * max(|a|, |e|)``.

Examples
--------
>>> import sympy as sp
>>> from nlctrl_helpers.grading.checks import make_expression_check
>>> x = sp.Symbol("x", real=True)
>>> check_derivative = make_expression_check(2 * x * sp.cos(x**2), symbols=[x])
>>> print(check_derivative(sp.diff(sp.sin(x**2), x)))
✓ Your answer is correct.
>>> print(check_derivative(-2 * x * sp.cos(x**2)))
✗ Your answer is not right yet.
Hint: Check the sign: your answer has the opposite sign of the right one.
"""

from __future__ import annotations

import copy
import html
import traceback
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy
from sympy.core.function import AppliedUndef

from nlctrl_helpers.core._validate import finite_scalar, positive
from nlctrl_helpers.core.symbolic import call_bounded
from nlctrl_helpers.grading._check_answers import (
    Reject,
    as_entries,
    as_expression,
    as_number,
    is_placeholder,
    kind_of,
    parse_formula,
    sentence,
    unify_symbols,
)
from nlctrl_helpers.grading._check_values import (
    AGREE,
    MIN_POINTS,
    UNDECIDED,
    agrees,
    entry_codes,
    expression_values,
    grid_values,
    pattern_hint,
    symbolic_zero,
    verdict,
)

__all__ = [
    "AnswerCheck",
    "CheckResult",
    "check_choice",
    "check_expression",
    "check_function",
    "check_matrix",
    "check_number",
    "make_choice_check",
    "make_expression_check",
    "make_function_check",
    "make_matrix_check",
    "make_number_check",
]

# --------------------------------------------------------------------------- results

# status -> (symbol, label, border colour, background, text colour); WCAG AA contrast
_STYLES = {
    "correct": ("✓", "Correct", "#1a7f37", "#dafbe1", "#0a3622"),
    "wrong": ("✗", "Not yet", "#cf222e", "#ffebe9", "#67060c"),
    "unanswered": ("…", "Not answered yet", "#0969da", "#ddf4ff", "#0a3069"),
}


@dataclass(frozen=True)
class CheckResult:
    """Outcome of checking one answer.

    ``bool(result)`` is ``result.passed``. In a notebook the result shows as a
    green (correct), red (not yet) or blue (not answered) box; the status is
    also written out in words, so it does not rely on colour. Text-only
    frontends show ``str(result)``; ``repr`` is the plain dataclass form.

    Parameters
    ----------
    passed : bool
        Whether the answer is right.
    message : str
        What the check found, in one or two sentences.
    hint : str or None, optional
        A hint towards the right answer (never the answer itself).
    answered : bool, optional
        ``False`` if the answer is still the placeholder ``...`` or ``None``.

    Examples
    --------
    >>> result = CheckResult(False, "Your answer is not right yet.", hint="Check the sign.")
    >>> bool(result)
    False
    >>> print(result)
    ✗ Your answer is not right yet.
    Hint: Check the sign.
    """

    passed: bool
    message: str
    hint: str | None = None
    answered: bool = True

    def __bool__(self) -> bool:
        return bool(self.passed)

    @property
    def _status(self) -> str:
        if self.passed:
            return "correct"
        return "wrong" if self.answered else "unanswered"

    def __str__(self) -> str:
        text = f"{_STYLES[self._status][0]} {self.message}"
        return f"{text}\nHint: {self.hint}" if self.hint else text

    def _repr_pretty_(self, printer, cycle) -> None:
        printer.text(str(self))  # text-only frontends (IPython terminal) show str(result)

    def _repr_html_(self) -> str:
        symbol, label, border, background, colour = _STYLES[self._status]
        message = self.message
        lead = "You have not answered yet: "
        if self._status == "unanswered" and message.startswith(lead):
            # the label already says it: "Not answered yet: Replace the `...` ..."
            message = message[len(lead)].upper() + message[len(lead) + 1 :]
        hint = (
            f'<div style="margin-top:0.3em"><strong>Hint:</strong> {html.escape(self.hint)}</div>'
            if self.hint
            else ""
        )
        return (
            f'<div role="status" style="border-left:6px solid {border}; background:{background}; '
            f'color:{colour}; padding:0.5em 0.8em; margin:0.3em 0; border-radius:3px">'
            f'<span aria-hidden="true" style="font-weight:bold; margin-right:0.3em">{symbol}</span>'
            f"<strong>{label}:</strong> {html.escape(message)}{hint}</div>"
        )


class AnswerCheck:
    """A ready-made check for one exercise: call it with the student's answer.

    Built by the ``make_*_check`` factories; it holds the expected answer
    privately and its ``repr`` does not show it.

    Parameters
    ----------
    judge : callable
        ``judge(answer) -> CheckResult``.
    name : str, optional
        How the answer is referred to, e.g. ``"your Jacobian"``.
    description : str, optional
        Shown in the ``repr``, e.g. the options of a multiple-choice question.

    Examples
    --------
    >>> check = AnswerCheck(lambda a: CheckResult(a == 42, "The answer is checked."))
    >>> check(42).passed
    True
    >>> check
    <AnswerCheck for your answer: call it with your answer>
    """

    __slots__ = ("_judge", "description", "name")

    def __init__(self, judge: Callable, *, name: str = "your answer", description: str = ""):
        if not callable(judge):
            raise ValueError(f"judge must be callable, got {kind_of(judge)}")
        self._judge = judge
        self.name = _check_name(name)
        self.description = str(description)

    def __call__(self, answer) -> CheckResult:
        """Check ``answer`` and return the :class:`CheckResult`."""
        return self._judge(answer)

    def __repr__(self) -> str:
        text = f"<AnswerCheck for {self.name}: call it with your answer"
        return f"{text}; {self.description}>" if self.description else f"{text}>"

    def _repr_markdown_(self) -> str:
        """Show the check itself in a notebook: what to pass, and the options if any."""
        asks = getattr(self._judge, "asks_for", "")
        text = f"**Exercise check** for {self.name}: call it with your answer"
        text += f" ({asks})." if asks else "."
        options = getattr(self._judge, "options", None)
        labels = getattr(self._judge, "labels", None)
        if options and labels:
            items = "\n".join(
                f"- **{lab})** {opt}" for lab, opt in zip(labels, options, strict=True)
            )
            return f"{text} The options:\n\n{items}"
        return f"{text} {self.description}" if self.description else text


def expected_forms(check: AnswerCheck) -> tuple[str, ...]:
    """Return the expected answer of ``check`` in the printed forms it accepts (tests only).

    Tests use these strings to assert that a notebook does not give an answer away
    before the exercise asks for it; a notebook must never show them. Expressions:
    ``str`` (also with ``^`` for ``**``), LaTeX, and the expanded and factored forms;
    numbers: the value rounded to 2, 3 and 4 significant figures; matrices: the
    matrix (and each symbolic entry of 5 or more characters); functions: the
    reference function's ``return`` expressions (from its source); choices: the text
    of each correct option.

    Parameters
    ----------
    check : AnswerCheck
        A check built by one of the ``make_*_check`` factories (other checks have
        no known answer and give ``()``).

    Returns
    -------
    tuple of str
        Distinct, non-empty forms.

    Examples
    --------
    >>> expected_forms(make_number_check(0.7317))
    ('0.73', '0.732', '0.7317')
    >>> expected_forms(make_choice_check("b", ["stable", "unstable"]))
    ('unstable',)
    """
    if not isinstance(check, AnswerCheck):
        raise ValueError(f"check must be an AnswerCheck, got {kind_of(check)}")
    forms = getattr(check._judge, "expected_forms", None)
    if forms is None:
        return ()
    return tuple(dict.fromkeys(f.strip() for f in forms() if f and f.strip()))


def _printed_forms(expr) -> list[str]:
    """``str``, ``str`` with ``^`` and LaTeX of ``expr`` and of its expanded and factored forms."""
    forms = []
    for variant in (lambda e: e, sympy.expand, sympy.factor):
        try:
            e = variant(expr)
        except Exception:  # factor refuses some expressions (e.g. with Piecewise)
            continue
        forms += [str(e), str(e).replace("**", "^"), sympy.latex(e)]
    return forms


# --------------------------------------------------------------------------- validation


def _check_name(name) -> str:
    if not isinstance(name, str) or not name.strip():
        raise ValueError("name must be a non-empty string")
    return name.strip()


def _fallback_hint(hint) -> str | None:
    if hint is not None and (not isinstance(hint, str) or not hint.strip()):
        raise ValueError("hint must be None or a non-empty string")
    return hint


def _tolerances(rtol, atol) -> tuple[float, float]:
    return positive(rtol, "rtol"), finite_scalar(atol, "atol", low=0.0)


def _hint_pairs(hints) -> list[tuple[object, str]]:
    if hints is None:
        return []
    items = list(hints.items()) if isinstance(hints, Mapping) else list(hints)
    for i, item in enumerate(items):
        if not (
            isinstance(item, tuple | list)
            and len(item) == 2
            and isinstance(item[1], str)
            and item[1].strip()
        ):
            raise ValueError(
                f"hints[{i}] must be a (wrong_answer, hint_text) pair with non-empty hint text"
            )
    return [(wrong, text) for wrong, text in items]


def _symbol_tuple(symbols) -> tuple[sympy.Symbol, ...]:
    if symbols is None:
        return ()
    if isinstance(symbols, sympy.Symbol):
        symbols = (symbols,)
    symbols = tuple(symbols)
    for s in symbols:
        if not isinstance(s, sympy.Symbol):
            raise ValueError(f"symbols must contain sympy Symbols only, got {kind_of(s)}")
    return symbols


def _author_expression(value, namespace: dict, what: str) -> sympy.Expr:
    """Convert an expected answer (or a hint's wrong answer) to a sympy expression.

    Error messages never contain the value: they could reveal the answer.
    """
    try:
        expr = (
            parse_formula(value, namespace, what)
            if isinstance(value, str)
            else sympy.sympify(value, strict=True)
        )
    except (Reject, sympy.SympifyError, TypeError, ValueError):
        raise ValueError(f"{what} must be a sympy expression or a number") from None
    if not isinstance(expr, sympy.Expr) or expr.has(sympy.nan, sympy.zoo, sympy.oo, -sympy.oo):
        raise ValueError(f"{what} must be a finite sympy expression (no nan, oo, zoo)")
    return unify_symbols(expr, namespace)


def _names(symbols) -> str:
    return ", ".join(sorted(s.name for s in symbols))


def _check_listed(free, given, symbols) -> None:
    """Raise if ``symbols`` was given but misses a symbol of the expected answer."""
    unlisted = {s.name for s in free} - {s.name for s in given}
    if symbols is not None and unlisted:
        raise ValueError(
            f"symbols must list every symbol of expected; missing: {', '.join(sorted(unlisted))}"
        )


# --------------------------------------------------------------------------- exercises


class _Exercise:
    """One exercise: its expected answer, validated once and kept out of every message.

    The kinds of answer (expression, number, matrix, function, choice) differ
    only in how an answer is read and compared; this base does the rest the same way
    for all of them: the answer's name and fallback hint, the tolerances and time
    bound, the typical wrong answers of ``hints``, the "not answered yet" result for
    a placeholder, the time bound, the wrapping :class:`AnswerCheck`, and the safety
    net that turns any failure of a check into a :class:`CheckResult` (never a
    traceback, which could show the answer).

    A subclass sets ``asks_for`` (shown with the check) and implements
    ``_judge(answer) -> CheckResult`` (raising :class:`Reject` for an answer of the
    wrong form), ``_same(value, expected) -> bool`` (the comparison ``hints`` are
    matched with) and ``expected_forms()`` (tests only).
    """

    asks_for = "your answer"
    timeout: float | None = None  # seconds; None: judged inline (a fast kind of answer)

    def __init__(self, *, name, hint, rtol=None, atol=None, timeout=None):
        self.name = _check_name(name)
        if rtol is not None:
            self.rtol, self.atol = _tolerances(rtol, atol)
        if timeout is not None:
            self.timeout = positive(timeout, "timeout")
        self.fallback = _fallback_hint(hint)
        self.hints: list = []

    # ---- what a kind of answer provides
    def _judge(self, answer) -> CheckResult:
        raise NotImplementedError

    def _same(self, value, expected) -> bool:
        raise NotImplementedError

    def expected_forms(self) -> list[str]:
        raise NotImplementedError

    # ---- shared
    @property
    def description(self) -> str:
        """Shown in the check's ``repr`` (the options of a choice); never the answer."""
        return ""

    def as_check(self) -> AnswerCheck:
        """Return the :class:`AnswerCheck` a notebook calls (it shows no answer)."""
        return AnswerCheck(self, name=self.name, description=self.description)

    def _symbolic_expected(self, expected, symbols, read):
        """Read a symbolic expected answer with ``read(expected, namespace, "expected")``.

        Sets ``namespace`` (the exercise's symbols by name, which answers are matched
        to) and ``allowed`` (the symbols an answer may contain: ``symbols``, or those
        of ``expected``); returns what ``read`` returned (an expression or an array).
        """
        given = _symbol_tuple(symbols)
        self.namespace = {s.name: s for s in given}
        value = read(expected, self.namespace, "expected")
        entries = value.flat if isinstance(value, np.ndarray) else [value]
        free = frozenset().union(*(e.free_symbols for e in entries))
        _check_listed(free, given, symbols)
        for s in free:
            self.namespace.setdefault(s.name, s)
        self.allowed = frozenset(given) if symbols is not None else free
        return value

    def _wrong_answers(self, hints, convert, expected, *, what="the expected answer") -> list:
        """Return ``[(value, text)]`` of ``hints``, each wrong answer read by ``convert``.

        ``convert(wrong, "hints[i]")`` turns a wrong answer into what ``_same``
        compares; a "wrong" answer equal to ``expected`` is a bug in the exercise.
        """
        pairs = []
        for i, (wrong, text) in enumerate(_hint_pairs(hints)):
            value = convert(wrong, f"hints[{i}]")
            if self._same(value, expected):
                raise ValueError(f"hints[{i}] is equivalent to {what}")
            pairs.append((value, text))
        return pairs

    def _typical_hint(self, value) -> str | None:
        """Return the hint of the first typical wrong answer ``value`` matches, or None."""
        return next((text for wrong, text in self.hints if self._same(value, wrong)), None)

    def _correct(self) -> CheckResult:
        return CheckResult(True, f"{sentence(self.name)} is correct.")

    def _not_right(self, hint: str | None, detail: str = "") -> CheckResult:
        return CheckResult(False, f"{sentence(self.name)} is not right yet{detail}.", hint)

    def __call__(self, answer) -> CheckResult:
        """Judge ``answer`` (time-bounded by :func:`call_bounded` if ``timeout`` is set)."""
        if is_placeholder(answer):
            placeholder = "..." if answer is Ellipsis else "None"
            return CheckResult(
                False,
                f"You have not answered yet: replace the `{placeholder}` with {self.name} "
                "and run the cell again.",
                answered=False,
            )
        if self.timeout is None:
            return self._judged(answer)
        try:
            return call_bounded(self._judged, (answer,), self.timeout)
        except TimeoutError:
            return CheckResult(
                False,
                f"Checking {self.name} took longer than {self.timeout:g} s, "
                "so it could not be decided.",
                "Simplify your answer (e.g. with sympy.simplify) and check again.",
            )
        except RuntimeError as exc:  # the check itself broke; the text may hold the answer
            kind = str(exc).removeprefix("the computation failed: ").split(":")[0]
            return self._unchecked(kind)

    def _judged(self, answer) -> CheckResult:
        """Return ``self._judge(answer)``, every way it can fail turned into a result."""
        try:
            return self._judge(answer)
        except Reject as reject:
            return CheckResult(False, reject.message, reject.hint, answered=reject.answered)
        except Exception as exc:  # safety net: never show a traceback, it could hold the answer
            return self._unchecked(type(exc).__name__)

    def _unchecked(self, kind: str) -> CheckResult:
        return CheckResult(
            False,
            f"{sentence(self.name)} could not be checked ({kind}).",
            "Make sure your answer has the form the exercise asks for, then check again.",
        )


# --------------------------------------------------------------------------- expressions


class _ExpressionExercise(_Exercise):
    """Expected expression, its values at the test points, and its hints."""

    asks_for = "a sympy expression"

    def __init__(self, expected, symbols, hints, *, name, hint, rtol, atol, timeout):
        super().__init__(name=name, hint=hint, rtol=rtol, atol=atol, timeout=timeout)
        self.expected = self._symbolic_expected(expected, symbols, _author_expression)
        self.values = expression_values(self.expected)
        self.hints = self._wrong_answers(
            hints,
            lambda wrong, what: expression_values(_author_expression(wrong, self.namespace, what)),
            self.values,
        )
        terms = list(dict.fromkeys(_terms(self.expected) + _terms(sympy.expand(self.expected))))
        self.terms = [(expression_values(t), not t.free_symbols) for t in terms[:12]]
        if len(terms) < 2:
            self.terms = []

    def _same(self, values, expected_values) -> bool:
        return agrees(values, expected_values, self.rtol, self.atol, MIN_POINTS)

    def expected_forms(self) -> list[str]:
        return _printed_forms(self.expected)

    def _judge(self, answer) -> CheckResult:
        expr = as_expression(answer, self.namespace, self.name)
        values = expression_values(expr)
        same = verdict(entry_codes(values, self.values, self.rtol, self.atol, MIN_POINTS))
        if same is None:
            same = symbolic_zero(expr - self.expected)
        if same:
            return self._correct()
        if same is None:
            raise Reject(
                f"{sentence(self.name)} could not be checked: it cannot be evaluated at the "
                "test points.",
                self._symbol_hint(expr)
                or "Simplify it and use only the exercise's symbols and standard functions.",
            )
        return self._not_right(self._hint(expr, values))

    def _symbol_hint(self, expr) -> str | None:
        extra = expr.free_symbols - self.allowed
        if extra:
            return f"Your answer contains {_names(extra)}, which should not appear in it."
        undefined = expr.atoms(AppliedUndef) - self.expected.atoms(AppliedUndef)
        if undefined:
            names = ", ".join(sorted({str(f.func) for f in undefined}))
            return f"Your answer contains the undefined function(s) {names}."
        return None

    def _hint(self, expr, values) -> str | None:
        hint = (
            self._typical_hint(values)
            or self._symbol_hint(expr)
            or pattern_hint(values, self.values, self.rtol, self.atol)
        )
        if hint:
            return hint
        e = self.values
        for t, constant in self.terms:
            if self._same(values, e - t):
                return "A term is missing from your answer."
            if self._same(values, e - 2 * t):
                return "One term of your answer has the wrong sign."
            if not constant and (self._same(values, e + t) or self._same(values, e - t / 2)):
                return "One term of your answer has a wrong factor (for example 2 or 1/2)."
        hint = pattern_hint(values, self.values, self.rtol, self.atol, offsets=True)
        if hint:
            return hint
        missing = self.expected.free_symbols - expr.free_symbols
        if missing:
            return f"Your answer does not depend on {_names(missing)}, but the right answer does."
        return self.fallback


def _terms(expr) -> list:
    return list(sympy.Add.make_args(expr))


def make_expression_check(
    expected,
    symbols=None,
    hints=(),
    *,
    name: str = "your answer",
    hint: str | None = None,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    timeout: float = 5.0,
) -> AnswerCheck:
    """Return a check that compares a student's expression with ``expected``.

    Parameters are those of :func:`check_expression` (without ``answer``). The
    expected answer is validated and evaluated once, here, so a broken exercise
    fails when the helper module is imported rather than in a student's cell.

    Returns
    -------
    AnswerCheck
        Call it with the student's answer to get a :class:`CheckResult`.

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2 = sp.symbols("x1 x2", real=True)
    >>> check_vdot = make_expression_check(
    ...     -2 * x1**2 - 2 * x2**4,
    ...     symbols=(x1, x2),
    ...     hints=[(2 * x1**2 - 2 * x2**4, "Check the sign of the x1 term.")],
    ... )
    >>> check_vdot(-2 * (x1**2 + x2**4)).passed
    True
    >>> check_vdot(2 * x1**2 - 2 * x2**4).hint
    'Check the sign of the x1 term.'
    """
    return _ExpressionExercise(
        expected, symbols, hints, name=name, hint=hint, rtol=rtol, atol=atol, timeout=timeout
    ).as_check()


def check_expression(
    answer,
    expected,
    symbols=None,
    hints=(),
    *,
    name: str = "your answer",
    hint: str | None = None,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    timeout: float = 5.0,
) -> CheckResult:
    """Check a symbolic answer against the expected expression.

    The answer is right if it equals ``expected`` at random real test points
    (fixed seed, singular points skipped); equivalent forms such as
    ``sin(x)**2 + cos(x)**2`` for ``1`` are accepted. If too few points can be
    used, the difference is simplified symbolically, within ``timeout``.

    Parameters
    ----------
    answer : sympy expression, number or str
        The student's answer. Text is parsed safely as a formula
        (``"x^2/2"`` and ``"x**2/2"`` both work). Symbols are matched to the
        exercise's symbols by name, whatever their assumptions.
    expected : sympy expression, number or str
        The right answer (kept out of every message).
    symbols : sequence of sympy.Symbol, optional
        Symbols the answer may contain; default: those of ``expected``. Their
        assumptions (``positive=True``, ...) choose where test points lie.
    hints : sequence of (wrong_answer, str) pairs or mapping, optional
        Typical wrong answers and the hint each one gets, e.g.
        ``[(-expected_term, "Check the sign of ...")]``, matched like answers.
    name : str, optional
        How the answer is referred to in messages.
    hint : str, optional
        Hint for a wrong answer when no specific hint applies.
    rtol, atol : float, optional
        Tolerances of the numeric comparison (``rtol > 0``, ``atol >= 0``).
    timeout : float, optional
        Seconds (``> 0``) a check may take before it gives up.

    Returns
    -------
    CheckResult
        Automatic hints for wrong answers: typical wrong answers from
        ``hints``, symbols that should not appear, a zero answer, a sign
        error, a constant factor, a missing term or a term with a wrong sign
        or factor, a constant offset, and symbols the answer misses.

    Raises
    ------
    ValueError
        If ``expected``, ``symbols``, ``hints`` or a tolerance is invalid (a
        wrong *answer* never raises).

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> check_expression(2 * (x + 1), 2 * x + 2).passed
    True
    >>> check_expression("2*x", 2 * x + 2).hint
    'A term is missing from your answer.'
    >>> check_expression(..., 2 * x + 2).message
    'You have not answered yet: replace the `...` with your answer and run the cell again.'
    """
    check = make_expression_check(
        expected, symbols, hints, name=name, hint=hint, rtol=rtol, atol=atol, timeout=timeout
    )
    return check(answer)


# --------------------------------------------------------------------------- numbers


def _author_number(value, what: str) -> complex:
    try:
        z = as_number(value, what)
    except Reject:
        raise ValueError(f"{what} must be a finite number (real or complex)") from None
    return z


class _NumberExercise(_Exercise):
    """Expected number and typical wrong numbers."""

    asks_for = "a number"

    def __init__(self, expected, hints, *, name, hint, rtol, atol):
        super().__init__(name=name, hint=hint, rtol=rtol, atol=atol)
        self.expected = _author_number(expected, "expected")
        self.hints = self._wrong_answers(hints, _author_number, self.expected)

    def _same(self, a: complex, e: complex) -> bool:
        return abs(a - e) <= self.atol + self.rtol * max(abs(a), abs(e))

    def expected_forms(self) -> list[str]:
        e = self.expected
        if not self._is_real(e):
            return [f"{e:.{digits}g}" for digits in (2, 3, 4)]
        return [  # positional, as prose writes it: 764.3 -> 760, 764, 764.3
            np.format_float_positional(float(f"{e.real:.{digits}g}"), trim="-")
            for digits in (2, 3, 4)
        ]

    def _judge(self, answer) -> CheckResult:
        a = as_number(answer, self.name)
        if self._same(a, self.expected):
            return self._correct()
        typical = self._typical_hint(a)
        if typical:
            return self._not_right(typical)
        hint = self._direction_hint(a)
        if self.fallback:
            hint = f"{hint} {self.fallback}"
        return self._not_right(hint)

    def _is_real(self, z: complex) -> bool:
        return abs(z.imag) <= self.atol + self.rtol * abs(z)

    def _direction_hint(self, a: complex) -> str:
        e = self.expected
        if self._is_real(e) and not self._is_real(a):
            return (
                "Your answer is complex (it has an imaginary part), but the right answer is real."
            )
        if self._is_real(a) and not self._is_real(e):
            return "The right answer is complex: check whether it should have an imaginary part."
        if self._is_real(e):
            if a.real * e.real < 0:
                return "Check the sign of your answer."
            text = "Your answer is too large." if a.real > e.real else "Your answer is too small."
        elif self._same(abs(a), abs(e)):
            return "Its magnitude is right, but its angle (phase) is not."
        else:
            size = "large" if abs(a) > abs(e) else "small"
            text = f"The magnitude of your answer is too {size}."
        if a != 0 and e != 0 and (abs(a) > 10 * abs(e) or 10 * abs(a) < abs(e)):
            text += " It is off by more than a factor of 10: check units and powers of ten."
        return text


def make_number_check(
    expected,
    hints=(),
    *,
    name: str = "your answer",
    hint: str | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
) -> AnswerCheck:
    """Return a check that compares a student's number with ``expected``.

    Parameters are those of :func:`check_number` (without ``answer``).

    Returns
    -------
    AnswerCheck
        Call it with the student's answer to get a :class:`CheckResult`.

    Examples
    --------
    >>> check_gain = make_number_check(2.5, name="your gain k")
    >>> check_gain(2.5000001).passed
    True
    >>> check_gain(3.0).hint
    'Your answer is too large.'
    """
    return _NumberExercise(expected, hints, name=name, hint=hint, rtol=rtol, atol=atol).as_check()


def check_number(
    answer,
    expected,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    hints=(),
    *,
    name: str = "your answer",
    hint: str | None = None,
) -> CheckResult:
    """Check a numeric answer (real or complex) against the expected number.

    Parameters
    ----------
    answer : number, sympy number, size-1 array or str
        The student's answer. NaN, inf, text that is not a formula, lists and
        other non-numbers give a failed result with a clear message.
    expected : number or sympy number
        The right answer (kept out of every message).
    rtol, atol : float, optional
        Accept if ``|a - e| <= atol + rtol * max(|a|, |e|)``; ``rtol > 0``,
        ``atol >= 0``.
    hints : sequence of (wrong_number, str) pairs or mapping, optional
        Typical wrong values and their hints, matched with the same tolerance.
    name : str, optional
        How the answer is referred to in messages.
    hint : str, optional
        Extra hint appended to the automatic one for wrong answers.

    Returns
    -------
    CheckResult
        For a wrong answer the automatic hint says whether it is too large or
        too small (or has the wrong sign, is complex where a real number is
        wanted, or is off by more than a factor 10) - never the value.

    Raises
    ------
    ValueError
        If ``expected``, ``hints`` or a tolerance is invalid.

    Examples
    --------
    >>> check_number(0.70710678, 2**-0.5).passed
    True
    >>> check_number(float("nan"), 2**-0.5).message
    'Your answer is NaN (not a number).'
    >>> check_number(0.5, 2**-0.5).hint
    'Your answer is too small.'
    """
    check = make_number_check(expected, hints, name=name, hint=hint, rtol=rtol, atol=atol)
    return check(answer)


# --------------------------------------------------------------------------- matrices


def _author_entries(value, namespace: dict, what: str) -> np.ndarray:
    try:
        arr = np.array(
            value.tolist() if isinstance(value, sympy.MatrixBase) else value, dtype=object
        )
    except ValueError:
        raise ValueError(f"{what} must be a vector or matrix with rows of equal length") from None
    if arr.ndim not in (1, 2) or arr.size == 0:
        raise ValueError(f"{what} must be a non-empty vector or matrix (1-D or 2-D)")
    out = np.empty(arr.shape, dtype=object)
    for index in np.ndindex(arr.shape):
        out[index] = _author_expression(arr[index], namespace, what)
    return out


def _index_text(index) -> str:
    return "[" + ", ".join(str(i) for i in index) + "]"


def _shape_hint(got: tuple, want: tuple) -> str:
    if len(got) == len(want) == 2 and got == want[::-1]:
        return "Rows and columns seem to be swapped: check the layout (or transpose it)."
    if int(np.prod(got)) == int(np.prod(want)):
        if len(want) == 1:
            return "A flat (1-D) vector is asked for, e.g. np.array([a, b]) or M.ravel()."
        if want[1] == 1:
            return "A column vector is asked for, e.g. np.array([[a], [b]]) or v.reshape(-1, 1)."
        if want[0] == 1:
            return "A row vector is asked for, e.g. np.array([[a, b]]) or v.reshape(1, -1)."
        return f"It has the right number of entries: reshape it to {want}."
    return "Check the number of rows and columns."


class _MatrixExercise(_Exercise):
    """Expected vector or matrix (numeric or symbolic), its values and hints."""

    asks_for = "a vector or matrix"

    def __init__(self, expected, symbols, hints, *, name, hint, rtol, atol, timeout):
        super().__init__(name=name, hint=hint, rtol=rtol, atol=atol, timeout=timeout)
        self.entries = self._symbolic_expected(expected, symbols, _author_entries)
        self.shape = self.entries.shape
        free = set().union(*(e.free_symbols for e in self.entries.flat))
        self.symbolic = bool(free)
        self.min_points = MIN_POINTS if self.symbolic else 1
        self.values = self._values(self.entries)
        if not np.all(np.isfinite(self.values)) and not self.symbolic:
            raise ValueError("expected must contain finite numbers only")
        self.hints = self._wrong_answers(hints, self._wrong_values, self.values)
        self.square = len(self.shape) == 2 and self.shape[0] == self.shape[1]
        self.symmetric = self.square and self._same(self.values, _transpose(self.values))

    def _wrong_values(self, wrong, what: str) -> np.ndarray:
        entries = _author_entries(wrong, self.namespace, what)
        if entries.shape != self.shape:
            raise ValueError(f"{what} must have the same shape as expected")
        return self._values(entries)

    def _values(self, entries: np.ndarray) -> np.ndarray:
        if any(e.free_symbols for e in entries.flat):
            return grid_values(entries)
        return grid_values(entries)[:1]  # constant: one point is enough

    def _same(self, values, expected_values) -> bool:
        return agrees(values, expected_values, self.rtol, self.atol, self.min_points)

    def expected_forms(self) -> list[str]:
        matrix = sympy.Matrix(self.entries.tolist())
        if self.symbolic:  # the whole matrix, and each entry that is more than a symbol
            entries = [e for e in self.entries.flat if len(str(e)) >= 5]
            return [str(matrix), sympy.latex(matrix), str(self.entries.tolist())] + [
                form for e in entries for form in _printed_forms(e)[:3]
            ]
        values = self.values[0].real if np.all(self.values[0].imag == 0) else self.values[0]
        return [str(values.tolist()), np.array2string(values, separator=", ")]

    def _judge(self, answer) -> CheckResult:
        raw = as_entries(answer, self.name)
        if raw.shape != self.shape:
            raise Reject(
                f"{sentence(self.name)} has shape {raw.shape}, "
                f"but shape {self.shape} is asked for.",
                _shape_hint(raw.shape, self.shape),
            )
        entries = np.empty(self.shape, dtype=object)
        for index in np.ndindex(self.shape):
            entries[index] = unify_symbols(sympy.sympify(raw[index]), self.namespace)
        free = set().union(*(e.free_symbols for e in entries.flat))
        if free and not self.symbolic:
            raise Reject(
                f"{sentence(self.name)} still contains the symbol(s) {_names(free)}, "
                "but numbers are asked for.",
                "Substitute the given values, e.g. with M.subs({...}), or use numpy.",
            )
        values = self._values(entries)
        if not free:
            bad = [_index_text(i) for i in np.ndindex(self.shape) if not np.isfinite(values[0][i])]
            if bad:
                raise Reject(
                    f"{sentence(self.name)} contains NaN or inf at {', '.join(bad)}.",
                    "NaN and inf usually come from 0/0 or a division by zero; check how "
                    "these entries are computed.",
                )
        codes = entry_codes(values, self.values, self.rtol, self.atol, self.min_points)
        for index in np.ndindex(self.shape):
            if codes[index] == UNDECIDED and symbolic_zero(entries[index] - self.entries[index]):
                codes[index] = AGREE
        if np.all(codes == AGREE):
            return self._correct()
        wrong = [_index_text(i) for i in np.ndindex(self.shape) if codes[i] != AGREE]
        shown = ", ".join(wrong[:6]) + (", ..." if len(wrong) > 6 else "")
        verb = "is" if len(wrong) == 1 else "are"
        detail = f": {len(wrong)} of {codes.size} entries {verb} wrong ({shown}, counting from 0)"
        return self._not_right(self._hint(values, free), detail)

    def _hint(self, values, free) -> str | None:
        typical = self._typical_hint(values)
        if typical:
            return typical
        extra = free - self.allowed
        if extra:
            return f"Your answer contains {_names(extra)}, which should not appear in it."
        if self.square and not self.symmetric:
            if self._same(values, _transpose(self.values)):
                return "Rows and columns are swapped: you may have transposed the matrix."
        if self.symmetric and not self._same(values, _transpose(values)):
            return "The right matrix is symmetric (equal to its transpose), but yours is not."
        return pattern_hint(values, self.values, self.rtol, self.atol) or self.fallback


def _transpose(values: np.ndarray) -> np.ndarray:
    return np.swapaxes(values, -1, -2)


def make_matrix_check(
    expected,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    *,
    symbols=None,
    hints=(),
    name: str = "your matrix",
    hint: str | None = None,
    timeout: float = 5.0,
) -> AnswerCheck:
    """Return a check that compares a student's vector or matrix with ``expected``.

    Parameters are those of :func:`check_matrix` (without ``answer``).

    Returns
    -------
    AnswerCheck
        Call it with the student's answer to get a :class:`CheckResult`.

    Examples
    --------
    >>> check_A = make_matrix_check([[0, 1], [-2, -3]], name="your matrix A")
    >>> check_A([[0, 1], [-2, -3]]).passed
    True
    >>> check_A([[0, -2], [1, -3]]).hint
    'Rows and columns are swapped: you may have transposed the matrix.'
    """
    return _MatrixExercise(
        expected, symbols, hints, name=name, hint=hint, rtol=rtol, atol=atol, timeout=timeout
    ).as_check()


def check_matrix(
    answer,
    expected,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    *,
    symbols=None,
    hints=(),
    name: str = "your matrix",
    hint: str | None = None,
    timeout: float = 5.0,
) -> CheckResult:
    """Check a vector or matrix answer (numeric or symbolic) entry by entry.

    Parameters
    ----------
    answer : array_like or sympy.Matrix
        The student's answer: numpy array, nested list or sympy matrix.
    expected : array_like or sympy.Matrix
        The right answer, 1-D or 2-D; entries may be sympy expressions (e.g. a
        Jacobian in terms of the state), which are compared at test points as
        in :func:`check_expression`.
    rtol, atol : float, optional
        Entry-wise tolerances (``rtol > 0``, ``atol >= 0``).
    symbols : sequence of sympy.Symbol, optional
        Symbols a symbolic answer may contain; default: those of ``expected``.
    hints : sequence of (wrong_matrix, str) pairs, optional
        Typical wrong answers and their hints.
    name : str, optional
        How the answer is referred to in messages.
    hint : str, optional
        Hint for a wrong answer when no specific hint applies.
    timeout : float, optional
        Seconds (``> 0``) a check may take before it gives up.

    Returns
    -------
    CheckResult
        A wrong shape, NaN/inf entries or leftover symbols give a clear
        message. Otherwise the message lists which entries are wrong (by
        position only), and the hint points out a transposed matrix, a
        symmetric matrix answered by a non-symmetric one, a sign error or a
        constant factor.

    Raises
    ------
    ValueError
        If ``expected``, ``hints``, ``symbols`` or a tolerance is invalid.

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[2.0, 0.5], [0.5, 1.0]])
    >>> check_matrix(P + 1e-9, P).passed
    True
    >>> result = check_matrix([[2.0, 0.5], [0.0, 1.0]], P)
    >>> result.message
    'Your matrix is not right yet: 1 of 4 entries is wrong ([1, 0], counting from 0).'
    >>> result.hint
    'The right matrix is symmetric (equal to its transpose), but yours is not.'
    """
    check = make_matrix_check(
        expected,
        rtol,
        atol,
        symbols=symbols,
        hints=hints,
        name=name,
        hint=hint,
        timeout=timeout,
    )
    return check(answer)


# --------------------------------------------------------------------------- functions

_EXCEPTION_HINTS = {
    "TypeError": "Check the number, order and types of your function's arguments: "
    "it is called as {call}.",
    "NameError": "A name in your function is not defined: did you run the cell that "
    "defines it, and is it spelled the same way?",
    "ZeroDivisionError": "Your function divides by zero for this input.",
    "IndexError": "An index is out of range: remember that Python counts from 0.",
}


def _short(value) -> str:
    if isinstance(value, np.ndarray) and value.ndim == 1 and value.size <= 8:
        text = "[" + ", ".join(_short(v) for v in value.tolist()) + "]"
    elif isinstance(value, np.ndarray):
        text = np.array2string(value, precision=4, separator=", ", threshold=8)
    elif isinstance(value, float | np.floating):
        text = repr(float(value)) if len(repr(float(value))) <= 12 else f"{value:.4g}"
    elif isinstance(value, complex | np.complexfloating):
        text = f"{complex(value):.4g}"
    else:
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _samples(samples) -> list[tuple]:
    if isinstance(samples, str | bytes) or not isinstance(samples, Iterable):
        raise ValueError("samples must be a sequence of sample inputs")
    out = [tuple(s) if isinstance(s, tuple) else (s,) for s in samples]
    if not out:
        raise ValueError("samples must contain at least one sample input")
    return out


def _output_array(value) -> np.ndarray | None:
    try:
        return np.asarray(value, dtype=complex)
    except (TypeError, ValueError):
        return None


class _FunctionExercise(_Exercise):
    """Reference outputs at the sample inputs, and typical wrong functions."""

    asks_for = "a Python function: pass the function itself, e.g. `check(f)`, not `f(...)`"

    def __init__(self, reference_fn, samples, hints, *, name, hint, rtol, atol):
        super().__init__(name=name, hint=hint, rtol=rtol, atol=atol)
        self.reference_fn = reference_fn
        if not callable(reference_fn):
            raise ValueError(f"reference_fn must be callable, got {kind_of(reference_fn)}")
        self.samples = _samples(samples)
        self.expected = self._outputs(reference_fn, "reference_fn")
        self.hints = self._wrong_answers(
            hints, self._wrong_outputs, self.expected, what="the reference function"
        )

    def _wrong_outputs(self, wrong_fn, what: str) -> list[np.ndarray]:
        if not callable(wrong_fn):
            raise ValueError(f"{what} must pair a function with its hint text")
        return self._outputs(wrong_fn, what)

    def expected_forms(self) -> list[str]:
        """Return the ``return`` expressions of the reference function's source, if readable."""
        import ast
        import inspect
        import textwrap

        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(self.reference_fn)))
        except (OSError, TypeError, SyntaxError):  # a builtin, a lambda in an odd spot
            return []
        return [
            ast.unparse(node.value)
            for node in ast.walk(tree)
            if isinstance(node, ast.Return) and node.value is not None
        ]

    def _outputs(self, fn, what: str) -> list[np.ndarray]:
        """Evaluate an author's function; failures raise without showing its code."""
        outputs = []
        for i, args in enumerate(self.samples):
            try:
                out = _output_array(fn(*copy.deepcopy(args)))
            except Exception:
                out = None
            if out is None or not np.all(np.isfinite(out)):
                raise ValueError(
                    f"{what} must return finite numbers; it failed on samples[{i}] "
                    "(a bug in the exercise, not in the student's answer)"
                ) from None
            outputs.append(out)
        return outputs

    def _close(self, a: np.ndarray, e: np.ndarray) -> bool:
        return a.shape == e.shape and agrees(a[None], e[None], self.rtol, self.atol)

    def _same(self, outputs, expected) -> bool:
        return all(self._close(a, e) for a, e in zip(outputs, expected, strict=True))

    def _judge(self, fn) -> CheckResult:
        if not callable(fn) or isinstance(fn, sympy.Basic):
            hint = (
                "You gave an expression: wrap it in a function (def f(...): return ...) "
                "or convert it with sympy.lambdify."
                if isinstance(fn, sympy.Basic)
                else "Define it with def f(...): ... return ..., and pass f without calling it."
            )
            raise Reject(f"{sentence(self.name)} is {kind_of(fn)}, not a function.", hint)
        outputs, warned = [], []
        for args, expected in zip(self.samples, self.expected, strict=True):
            out, caught = self._call(fn, args)
            warned.extend(caught)
            outputs.append(self._output(fn, args, out, expected, caught))
        wrong = [
            i
            for i, (a, e) in enumerate(zip(outputs, self.expected, strict=True))
            if not self._close(a, e)
        ]
        if not wrong:
            return self._correct()
        first = wrong[0]
        detail = (
            f" for {len(wrong)} of {len(self.samples)} test inputs; for example "
            f"{_call_text(fn, self.samples[first])} returned {_short(_plain(outputs[first]))}"
        )
        hint = self._hint(outputs)
        if warned:
            note = f"(Your function also warned: {warned[0]}.)"
            hint = f"{hint} {note}" if hint else note
        return self._not_right(hint, detail)

    def _call(self, fn, args):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                out = fn(*copy.deepcopy(args))
            except Exception as exc:
                call = _call_text(fn, args)
                hint = _EXCEPTION_HINTS.get(
                    type(exc).__name__, "Fix the error in your function and check again."
                )
                raise Reject(
                    f"{sentence(self.name)} raised {_describe(exc, fn)} when called as {call}.",
                    hint.format(call=call),
                ) from None
        return out, [f"{w.category.__name__}: {w.message}" for w in caught]

    def _output(self, fn, args, out, expected, caught) -> np.ndarray:
        call = _call_text(fn, args)
        note = f" (it warned: {caught[0]})" if caught else ""
        if out is None:
            raise Reject(
                f"{sentence(self.name)} returned None when called as {call}.",
                "Is the function finished, and does it end with a `return` statement?",
                answered=False,
            )
        if out is Ellipsis:
            raise Reject(
                f"You have not answered yet: {self.name} still returns the placeholder `...` "
                f"(called as {call}).",
                "Replace the `...` in the function with your code and run the cell again.",
                answered=False,
            )
        arr = _output_array(out)
        if arr is None:
            hint = (
                "It returned a sympy expression: use numpy functions (np.sin, not sp.sin) "
                "inside the function, or build it with sympy.lambdify."
                if isinstance(out, sympy.Basic)
                else "It should return a number or an array of numbers."
            )
            raise Reject(
                f"{sentence(self.name)} returned {kind_of(out)} when called as {call}, "
                "which is not a number or an array of numbers.",
                hint,
            )
        if arr.size == expected.size == 1:
            arr = arr.reshape(expected.shape)
        if arr.shape != expected.shape:
            raise Reject(
                f"{sentence(self.name)} returned shape {arr.shape} when called as {call}, "
                f"but shape {expected.shape} is asked for.",
                _shape_hint(arr.shape, expected.shape) if expected.shape else None,
            )
        if not np.all(np.isfinite(arr)):
            raise Reject(
                f"{sentence(self.name)} returned NaN or inf when called as {call}{note}.",
                "NaN and inf usually come from 0/0, a division by zero or an overflow.",
            )
        return arr

    def _hint(self, outputs) -> str | None:
        typical = self._typical_hint(outputs)
        if typical:
            return typical
        a = np.concatenate([o.ravel() for o in outputs])[None]
        e = np.concatenate([o.ravel() for o in self.expected])[None]
        scalar = all(o.shape == () for o in self.expected)
        return pattern_hint(a, e, self.rtol, self.atol, offsets=scalar) or self.fallback


def _plain(arr: np.ndarray):
    """Return real arrays as real, for display."""
    if np.all(arr.imag == 0):
        arr = arr.real
    return arr.item() if arr.shape == () else arr


def _call_text(fn, args) -> str:
    name = getattr(fn, "__name__", "")
    name = name if name.isidentifier() else "f"
    return f"{name}({', '.join(_short(a) for a in args)})"


def _describe(exc: Exception, fn) -> str:
    text = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    code = getattr(fn, "__code__", None)
    if code is not None:
        own = [f for f in traceback.extract_tb(exc.__traceback__) if f.filename == code.co_filename]
        if own:
            line = (own[-1].line or "").strip()
            text += f" (line {own[-1].lineno}{': ' + line if line else ''})"
    return text


def make_function_check(
    reference_fn: Callable,
    samples: Sequence,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    *,
    hints=(),
    name: str = "your function",
    hint: str | None = None,
) -> AnswerCheck:
    """Return a check that compares a student's function with ``reference_fn``.

    Parameters are those of :func:`check_function` (without ``answer_fn``).
    The reference outputs are computed once, here.

    Returns
    -------
    AnswerCheck
        Call it with the student's function to get a :class:`CheckResult`.

    Examples
    --------
    >>> import numpy as np
    >>> def reference(x):
    ...     return np.array([x[1], -np.sin(x[0])])
    >>> samples = [np.array([0.1, 0.0]), np.array([1.0, -2.0])]
    >>> check_pendulum = make_function_check(reference, samples)
    >>> check_pendulum(lambda x: np.array([x[1], -np.sin(x[0])])).passed
    True
    >>> check_pendulum(lambda x: np.array([x[1], np.sin(x[0])])).passed
    False
    """
    return _FunctionExercise(
        reference_fn, samples, hints, name=name, hint=hint, rtol=rtol, atol=atol
    ).as_check()


def check_function(
    answer_fn,
    reference_fn: Callable,
    samples: Sequence,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    *,
    hints=(),
    name: str = "your function",
    hint: str | None = None,
) -> CheckResult:
    """Check a student's Python function by calling it on sample inputs.

    Parameters
    ----------
    answer_fn : callable
        The student's function. Exceptions it raises are caught and reported
        (type, text and line) as a failed check; returning ``None`` counts as
        not answered yet (an unfinished body or a missing ``return``).
    reference_fn : callable
        The right function; it must return finite numbers on every sample.
    samples : sequence
        Sample inputs. A tuple is a tuple of positional arguments
        (``(t, x)`` calls ``f(t, x)``); anything else is the single argument
        (an array ``x`` calls ``f(x)``). Each call gets a fresh copy.
    rtol, atol : float, optional
        Tolerances for the outputs (``rtol > 0``, ``atol >= 0``).
    hints : sequence of (wrong_function, str) pairs, optional
        Typical wrong functions and their hints.
    name : str, optional
        How the function is referred to in messages.
    hint : str, optional
        Hint for a wrong answer when no specific hint applies.

    Returns
    -------
    CheckResult
        For a wrong function the message names an input it gets wrong and
        what it returned there (not the right output); the hint points out a
        sign error or constant factor, and any warning the function gave.

    Raises
    ------
    ValueError
        If ``reference_fn``, ``samples``, ``hints`` or a tolerance is invalid.

    Examples
    --------
    >>> def reference(t, x):
    ...     return -x**3
    >>> def mine(t, x):
    ...     return -x / 0
    >>> result = check_function(mine, reference, [(0.0, 1.0), (0.0, -0.5)])
    >>> result.passed
    False
    >>> result.message.startswith("Your function raised ZeroDivisionError")
    True
    """
    check = make_function_check(
        reference_fn, samples, rtol, atol, hints=hints, name=name, hint=hint
    )
    return check(answer_fn)


# --------------------------------------------------------------------------- choices


def _normal(text: str) -> str:
    return " ".join(text.split()).casefold()


class _ChoiceExercise(_Exercise):
    """Options of a multiple-choice question, the correct one(s) and per-option hints.

    Its ``hints`` map an option's index to its hint (a chosen option is matched
    exactly, so the base's typical wrong answers are not used).
    """

    @property
    def asks_for(self) -> str:
        if self.multiple:
            return "a list of the letters (or texts) of all correct options"
        return 'the letter of one option, e.g. `"a"`, or its text'

    def __init__(self, correct, options, hints, *, name, hint):
        super().__init__(name=name, hint=hint)
        if isinstance(options, str) or not isinstance(options, Iterable):
            raise ValueError("options must be a sequence of strings")
        self.options = list(options)
        if not 2 <= len(self.options) <= 26:
            raise ValueError(f"options must have 2 to 26 entries, got {len(self.options)}")
        if not all(isinstance(o, str) and o.strip() for o in self.options):
            raise ValueError("options must be non-empty strings")
        if len({_normal(o) for o in self.options}) != len(self.options):
            raise ValueError("options must be different from each other")
        self.labels = [chr(ord("a") + i) for i in range(len(self.options))]
        self.multiple = not isinstance(correct, str)
        items = list(correct) if self.multiple else [correct]
        if not items or not all(isinstance(c, str) for c in items):
            raise ValueError("correct must be an option (or a collection of options)")
        found = [self._find(c) for c in items]
        if None in found:
            raise ValueError("correct must be one of the options (its text or its letter)")
        self.correct = frozenset(found)
        if hints is not None and not isinstance(hints, Mapping):
            raise ValueError("hints must be a mapping from an option to its hint text")
        self.hints = {}
        for key, text in (hints or {}).items():
            index = self._find(key) if isinstance(key, str) else None
            if index is None:
                raise ValueError("hints keys must be options (their text or letter)")
            if not isinstance(text, str) or not text.strip():
                raise ValueError("hints values must be non-empty strings")
            self.hints[index] = text

    @property
    def description(self) -> str:
        return f"options: {self.listing}"

    @property
    def listing(self) -> str:
        return "; ".join(
            f"{lab}) {opt}" for lab, opt in zip(self.labels, self.options, strict=True)
        )

    def expected_forms(self) -> list[str]:
        return [self.options[i] for i in sorted(self.correct)]

    def _find(self, text: str) -> int | None:
        key = _normal(text)
        for i, option in enumerate(self.options):
            if _normal(option) == key:
                return i
        key = key.strip("()").rstrip(".)")
        return self.labels.index(key) if key in self.labels else None

    def _picked(self, answer) -> set[int]:
        many = isinstance(answer, list | tuple | set | frozenset)
        items = list(answer) if many else [answer]
        if not self.multiple and len(items) != 1:
            raise Reject(f"{sentence(self.name)} has {len(items)} options; choose exactly one.")
        picked = set()
        for item in items:
            index = self._find(item) if isinstance(item, str) else None
            if index is None:
                raise Reject(
                    f"{_short(item)} is not one of the options: {self.listing}.",
                    "Give an option's letter (e.g. 'a') or copy its text.",
                )
            picked.add(index)
        return picked

    def _judge(self, answer) -> CheckResult:
        picked = self._picked(answer)
        if picked == self.correct:
            return self._correct()
        wrong = sorted(picked - self.correct)
        hint = next((self.hints[i] for i in wrong if i in self.hints), self.fallback)
        if not self.multiple:
            return self._not_right(hint)
        parts = []
        if wrong:
            parts.append(f"{len(wrong)} of your choices {'is' if len(wrong) == 1 else 'are'} wrong")
        if self.correct - picked:
            parts.append("you have not chosen all correct options")
        return self._not_right(hint, ": " + " and ".join(parts))


def make_choice_check(
    correct,
    options: Sequence[str],
    *,
    hints: Mapping[str, str] | None = None,
    name: str = "your choice",
    hint: str | None = None,
) -> AnswerCheck:
    """Return a check for a multiple-choice concept question.

    Parameters are those of :func:`check_choice` (without ``answer``). The
    ``repr`` of the returned check lists the options (not the correct one).

    Returns
    -------
    AnswerCheck
        Call it with the student's choice to get a :class:`CheckResult`.

    Examples
    --------
    >>> check_q1 = make_choice_check(
    ...     "asymptotically stable",
    ...     ["stable", "asymptotically stable", "exponentially stable"],
    ...     hints={"exponentially stable": "Is there an exponential bound on |x(t)|?"},
    ... )
    >>> check_q1
    <AnswerCheck for your choice: call it with your answer; options: a) stable; b) asymptotically stable; c) exponentially stable>
    >>> check_q1("b").passed
    True
    >>> check_q1("Exponentially stable").hint
    'Is there an exponential bound on |x(t)|?'
    """  # noqa: E501
    return _ChoiceExercise(correct, options, hints, name=name, hint=hint).as_check()


def check_choice(
    answer,
    correct,
    options: Sequence[str],
    *,
    hints: Mapping[str, str] | None = None,
    name: str = "your choice",
    hint: str | None = None,
) -> CheckResult:
    """Check the answer to a multiple-choice concept question.

    Parameters
    ----------
    answer : str or collection of str
        The student's choice: an option's text (case and spacing do not
        matter) or its letter ``"a"``, ``"b"``, ...; several of them if
        ``correct`` is a collection.
    correct : str or collection of str
        The correct option (text or letter), or all correct options for a
        "choose all that apply" question.
    options : sequence of str
        The options, 2 to 26, labelled ``a)``, ``b)``, ... in order.
    hints : mapping, optional
        Option (text or letter) -> hint shown when that wrong option is chosen.
    name : str, optional
        How the answer is referred to in messages.
    hint : str, optional
        Hint for a wrong answer when no option-specific hint applies.

    Returns
    -------
    CheckResult
        An answer that is not an option gives a failed result listing the
        options.

    Raises
    ------
    ValueError
        If ``options``, ``correct`` or ``hints`` are invalid.

    Examples
    --------
    >>> options = ["stable", "asymptotically stable", "unstable"]
    >>> check_choice("stable", "asymptotically stable", options).passed
    False
    >>> check_choice("maybe", "asymptotically stable", options).message
    "'maybe' is not one of the options: a) stable; b) asymptotically stable; c) unstable."
    """
    check = make_choice_check(correct, options, hints=hints, name=name, hint=hint)
    return check(answer)
