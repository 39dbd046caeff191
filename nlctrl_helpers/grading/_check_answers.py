"""Turning a student's answer into something :mod:`nlctrl_helpers.grading.checks` can compare.

A wrong *kind* of answer (text that is not a formula, a list where one number
is wanted, ...) is not an error of the program: it raises :class:`Reject`,
which the checks turn into a failed result with a friendly message. Messages
here only ever describe the student's own answer.
"""

from __future__ import annotations

import keyword
import numbers
import tokenize
from io import StringIO

import numpy as np
import sympy
from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations


class Reject(Exception):
    """The answer cannot be accepted; ``message`` and ``hint`` say why."""

    def __init__(self, message: str, hint: str | None = None, *, answered: bool = True):
        super().__init__(message)
        self.message = message
        self.hint = hint
        self.answered = answered


def is_placeholder(answer) -> bool:
    """Return whether ``answer`` is still the notebook's placeholder ``...`` or ``None``."""
    return answer is Ellipsis or answer is None


def sentence(name: str) -> str:
    """Return ``name`` with a capital first letter, to start a sentence."""
    return name[:1].upper() + name[1:]


def kind_of(value) -> str:
    """Return a short, value-free description of the type of ``value``."""
    if isinstance(value, bool | np.bool_):
        return "True/False"
    if isinstance(value, str):
        return "text"
    if isinstance(value, sympy.MatrixBase | np.ndarray):
        return f"an array of shape {tuple(value.shape)}"
    if isinstance(value, list | tuple):
        return f"a {type(value).__name__} of {len(value)} items"
    if isinstance(value, dict):
        return "a dict"
    if isinstance(value, sympy.Basic):
        return "a sympy expression"
    if callable(value):
        return "a function"
    kind = type(value).__name__
    return f"{'an' if kind[:1].lower() in 'aeiou' else 'a'} {kind}"


# --------------------------------------------------------------------------- formulas as text

_FUNCTIONS = (
    "sin cos tan cot sec csc asin acos atan atan2 acot sinh cosh tanh coth asinh acosh atanh "
    "exp log ln sqrt cbrt root Abs sign Heaviside Min Max floor ceiling re im conjugate"
).split()
_CONSTANTS = ("pi", "E", "I", "oo")
_OPERATORS = frozenset({"+", "-", "*", "/", "**", "^", "(", ")", ","})
_RELATIONS = frozenset({"=", "==", "!=", "<", ">", "<=", ">="})
_MAX_LENGTH = 2000
_SKIPPED_TOKENS = {tokenize.NEWLINE, tokenize.NL, tokenize.ENDMARKER, tokenize.INDENT}
_TRANSFORMATIONS = (*standard_transformations, convert_xor)
_FORMULA_HINT = (
    "Write a formula with numbers, symbols, + - * / ** ( ) and functions such as "
    "sin, exp, sqrt; write every product with * (2*x, not 2x)."
)


def _formula_globals() -> dict:
    names = {name: getattr(sympy, name) for name in (*_FUNCTIONS, *_CONSTANTS)}
    names.update(abs=sympy.Abs, min=sympy.Min, max=sympy.Max)
    # the names sympy's parser itself generates (auto_symbol, auto_number)
    for name in ("Integer", "Float", "Rational", "Symbol", "Function"):
        names[name] = getattr(sympy, name)
    names["__builtins__"] = {}  # no builtins: eval sees only the names above
    return names


def _formula_problem(text: str) -> str | None:
    """Return why ``text`` is not an allowed formula, or ``None`` if it is."""
    if len(text) > _MAX_LENGTH:
        return f"it is longer than {_MAX_LENGTH} characters"
    try:
        tokens = list(tokenize.generate_tokens(StringIO(text).readline))
    except (tokenize.TokenError, SyntaxError):
        return "its brackets do not match"
    for tok in tokens:
        if tok.type in _SKIPPED_TOKENS or (
            tok.type == tokenize.ERRORTOKEN and not tok.string.strip()
        ):
            continue
        if tok.type == tokenize.NUMBER:
            continue
        if tok.type == tokenize.NAME:
            if keyword.iskeyword(tok.string) or tok.string.startswith("_"):
                return f"`{tok.string}` cannot be used in a formula"
            continue
        if tok.type == tokenize.OP and tok.string in _OPERATORS:
            continue
        if tok.type == tokenize.OP and tok.string in _RELATIONS:
            return "it contains `=` or a comparison; write only the expression itself"
        return f"`{tok.string}` is not allowed in a formula"
    return None


def parse_formula(text: str, namespace: dict, name: str) -> sympy.Basic:
    """Parse a formula typed as text, safely, with ``namespace`` symbols.

    Only numbers, names, arithmetic operators, brackets and commas are allowed
    (no attribute access, strings, keywords, indexing or dunder names), and the
    text is evaluated with a namespace of sympy math functions and no Python
    builtins. Unknown names become plain symbols.

    Raises
    ------
    Reject
        If the text is not a formula.
    """
    text = " ".join(text.split())
    if not text:
        raise Reject(f"{sentence(name)} is empty text.", _FORMULA_HINT)
    problem = _formula_problem(text)
    if problem is not None:
        raise Reject(f"{sentence(name)} cannot be read as a formula: {problem}.", _FORMULA_HINT)
    try:
        return parse_expr(
            text,
            local_dict=dict(namespace),
            global_dict=_formula_globals(),
            transformations=_TRANSFORMATIONS,
        )
    except Exception as exc:
        raise Reject(
            f"{sentence(name)} cannot be read as a formula ({type(exc).__name__}: {exc}).",
            _FORMULA_HINT,
        ) from None


# --------------------------------------------------------------------------- expressions


def as_expression(answer, namespace: dict, name: str) -> sympy.Expr:
    """Return the student's answer as one sympy expression over the exercise's symbols.

    Accepts sympy expressions, plain numbers and formula text. Symbols are
    matched to the exercise's symbols by name, so a student's
    ``sympy.Symbol("x")`` counts as the exercise's ``x`` even if that one was
    declared ``real=True``.

    Raises
    ------
    Reject
        If the answer is not a single expression (a list, matrix, equation,
        function, True/False, ...).
    """
    if isinstance(answer, str):
        expr = parse_formula(answer, namespace, name)
    elif isinstance(answer, bool | np.bool_):
        raise Reject(f"{sentence(name)} is True/False, but a mathematical expression is asked for.")
    elif isinstance(answer, sympy.MatrixBase | np.ndarray | list | tuple | set | dict):
        if isinstance(answer, np.ndarray) and answer.ndim == 0:
            return as_expression(answer.item(), namespace, name)
        raise Reject(
            f"{sentence(name)} is {kind_of(answer)}, but a single expression is asked for.",
            "Give one sympy expression (for a matrix entry, pick it out, e.g. M[0, 1]).",
        )
    elif callable(answer) and not isinstance(answer, sympy.Basic):
        raise Reject(
            f"{sentence(name)} is a function, but an expression is asked for.",
            "Give the expression itself, e.g. x**2 rather than a function returning it.",
        )
    else:
        try:
            expr = sympy.sympify(answer, strict=True)
        except (sympy.SympifyError, TypeError, ValueError):
            raise Reject(
                f"{sentence(name)} is {kind_of(answer)}, which is not a sympy expression."
            ) from None
    if isinstance(expr, sympy.core.relational.Relational):
        raise Reject(
            f"{sentence(name)} is an equation or inequality, but an expression is asked for.",
            "Give only the expression, e.g. the right-hand side of the equation.",
        )
    if not isinstance(expr, sympy.Expr):
        raise Reject(f"{sentence(name)} is not a mathematical expression ({kind_of(expr)}).")
    if expr.has(sympy.nan, sympy.zoo, sympy.oo, -sympy.oo):
        raise Reject(
            f"{sentence(name)} contains nan, oo or zoo (an infinity).",
            "This usually comes from a division by zero or a limit; check your derivation.",
        )
    return unify_symbols(expr, namespace)


def unify_symbols(expr: sympy.Basic, namespace: dict) -> sympy.Basic:
    """Replace symbols in ``expr`` by the namespace's symbols of the same name."""
    swap = {
        s: namespace[s.name]
        for s in expr.free_symbols
        if isinstance(s, sympy.Symbol) and s.name in namespace and namespace[s.name] != s
    }
    return expr.xreplace(swap) if swap else expr


# --------------------------------------------------------------------------- numbers


def as_number(answer, name: str) -> complex:
    """Return the student's answer as one (finite) complex number.

    Accepts Python and numpy numbers, size-1 arrays, sympy numbers such as
    ``sqrt(2)/2`` and formula text without symbols.

    Raises
    ------
    Reject
        If the answer is not a number, or is NaN or infinite.
    """
    value = answer
    if isinstance(value, str):
        value = parse_formula(value, {}, name)
    if isinstance(value, bool | np.bool_):
        raise Reject(f"{sentence(name)} is True/False, but a number is asked for.")
    if isinstance(value, np.ndarray | list | tuple | sympy.MatrixBase):
        try:
            arr = np.asarray(value, dtype=object)
        except ValueError:
            arr = None
        if arr is None or arr.size != 1:
            raise Reject(
                f"{sentence(name)} is {kind_of(value)}, but a single number is asked for.",
                "If you computed several values, pick the one the exercise asks for.",
            )
        value = arr.reshape(-1)[0]
    if isinstance(value, sympy.Basic):
        if value.free_symbols:
            names = ", ".join(sorted(s.name for s in value.free_symbols))
            raise Reject(
                f"{sentence(name)} still contains the symbol(s) {names}.",
                # not only "substitute": the formula may be the one to solve or optimise
                "A number is asked for, not a formula: finish the working (solve it, find "
                "its optimum, or substitute the given values with expr.subs(...)).",
            )
        try:
            value = complex(value.evalf(30))
        except Exception:
            raise Reject(f"{sentence(name)} cannot be evaluated to a number.") from None
    elif not isinstance(value, numbers.Number):
        try:
            value = complex(value)
        except (TypeError, ValueError):
            raise Reject(f"{sentence(name)} is {kind_of(answer)}, which is not a number.") from None
    value = complex(value)
    if np.isnan(value.real) or np.isnan(value.imag):
        raise Reject(
            f"{sentence(name)} is NaN (not a number).",
            "NaN usually comes from 0/0, inf - inf or a computation that failed; "
            "check the steps that lead to it.",
        )
    if not np.isfinite(value):
        raise Reject(
            f"{sentence(name)} is infinite.",
            "An infinite value usually comes from a division by zero or an overflow.",
        )
    return value


# --------------------------------------------------------------------------- arrays


def as_entries(answer, name: str) -> np.ndarray:
    """Return the student's answer as an object array of numbers or sympy expressions.

    Raises
    ------
    Reject
        If the answer is text, a function, has rows of different lengths, or
        has entries that are neither numbers nor sympy expressions.
    """
    if isinstance(answer, str) or (callable(answer) and not isinstance(answer, sympy.Basic)):
        raise Reject(f"{sentence(name)} is {kind_of(answer)}, but a matrix or vector is asked for.")
    try:
        arr = np.array(
            answer.tolist() if isinstance(answer, sympy.MatrixBase) else answer, dtype=object
        )
    except ValueError:
        arr = None
    if arr is None or any(isinstance(v, list | tuple | np.ndarray) for v in arr.flat):
        raise Reject(
            f"{sentence(name)} is not a proper matrix: its rows have different lengths.",
            "Every row needs the same number of entries, e.g. [[a, b], [c, d]].",
        )
    out = np.empty(arr.shape, dtype=object)
    for index in np.ndindex(arr.shape):
        out[index] = _entry(arr[index], index, name)
    return out


def _entry(value, index, name):
    where = f"entry {list(index)}" if index else "its value"
    if isinstance(value, bool | np.bool_) or not isinstance(
        value, numbers.Number | sympy.Basic | np.number
    ):
        raise Reject(
            f"{sentence(name)} has {kind_of(value)} at {where}, but numbers are asked for."
        )
    if isinstance(value, sympy.Basic):
        if not isinstance(value, sympy.Expr):
            raise Reject(f"{sentence(name)} has a non-expression at {where}.")
        return value
    value = complex(value)
    if not np.isfinite(value):
        raise Reject(
            f"{sentence(name)} contains NaN or inf at {where}.",
            "NaN and inf usually come from 0/0 or a division by zero; "
            "check how this entry is computed.",
        )
    return value
