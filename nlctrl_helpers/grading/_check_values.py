"""Numeric machinery behind :mod:`nlctrl_helpers.grading.checks`.

Answers are compared by their *values*: a sympy expression is evaluated at a
fixed set of random test points (one value per point), a number or a numeric
matrix is its own single "point". All values are complex ``numpy`` arrays of
shape ``(points, *entry_shape)``; NaN marks a point where an expression is not
defined (a singularity), and such points are skipped.

The test points come from :func:`nlctrl_helpers.core.symbolic.sample_values`
(the package's one sampler) with this module's settings; the time bound around
a check is :func:`nlctrl_helpers.core.symbolic.call_bounded`. Nothing here ever
formats an expected value into a message.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy

from nlctrl_helpers.core.symbolic import sample_values as _core_sample_values

N_POINTS = 10
"""Number of random test points at which expressions are compared."""

MIN_POINTS = 4
"""Fewest usable (non-singular) test points needed for a numeric decision."""

DIGITS = 30
"""Working precision (decimal digits) of the evaluations."""

_SEED = 20_240_917
_MARGIN = 0.2
"""Smallest magnitude of a test value of a positive or negative symbol."""

AGREE, DIFFER, UNDECIDED = 1, 0, -1


# --------------------------------------------------------------------------- test points


@lru_cache(maxsize=1024)
def sample_values(symbol: sympy.Symbol) -> tuple:
    """Return the ``N_POINTS`` test values of ``symbol`` (fixed seed, respects assumptions).

    The values depend only on the symbol's name and sign/integer assumptions, so
    the expected answer and a student's answer are always evaluated at the same
    points, whatever symbols the student used.
    """
    values = _core_sample_values(symbol, N_POINTS, seed=_SEED, margin=_MARGIN)
    if symbol.is_integer:
        return tuple(sympy.Integer(int(v)) for v in values)
    return tuple(sympy.Float(float(v), DIGITS) for v in values)


def expression_values(expr: sympy.Expr) -> np.ndarray:
    """Return the complex values of ``expr`` at the test points, shape ``(N_POINTS,)``.

    Points where ``expr`` is undefined, infinite or cannot be evaluated to a
    number (e.g. an undefined function) give NaN.
    """
    free = sorted(expr.free_symbols, key=lambda s: s.name)
    if not all(isinstance(s, sympy.Symbol) for s in free):
        return np.full(N_POINTS, np.nan, dtype=complex)
    if not free:
        return np.full(N_POINTS, _number(expr, None), dtype=complex)
    columns = [sample_values(s) for s in free]
    return np.array(
        [
            _number(expr, {s: col[i] for s, col in zip(free, columns, strict=True)})
            for i in range(N_POINTS)
        ],
        dtype=complex,
    )


def grid_values(entries: np.ndarray) -> np.ndarray:
    """Return values of an object array of expressions, shape ``(N_POINTS, *entries.shape)``."""
    out = np.empty((N_POINTS, *entries.shape), dtype=complex)
    for index in np.ndindex(entries.shape):
        out[(slice(None), *index)] = expression_values(entries[index])
    return out


def _number(expr, subs) -> complex:
    try:
        value = complex(expr.evalf(DIGITS, subs=subs) if subs else expr.evalf(DIGITS))
    except Exception:  # singular point, undefined function, ...: skip this point
        return complex(np.nan, np.nan)
    return value if np.isfinite(value) else complex(np.nan, np.nan)


# --------------------------------------------------------------------------- comparison


def entry_codes(answer, expected, rtol: float, atol: float, min_points: int) -> np.ndarray:
    """Compare value arrays point by point; return one code per entry.

    Parameters
    ----------
    answer, expected : array_like of complex
        Values of shape ``(points, *shape)`` (broadcastable against each other).
    rtol, atol : float
        Tolerances: ``|a - e| <= atol + rtol * max(|a|, |e|)``.
    min_points : int
        Usable points (expected value finite) an entry needs to count as equal.

    Returns
    -------
    numpy.ndarray
        ``AGREE``, ``DIFFER`` or ``UNDECIDED`` for every entry, shape ``shape``.
        An entry differs if, at some point where the expected value is finite,
        the answer is not finite or not close to it.
    """
    a, e = np.broadcast_arrays(
        np.asarray(answer, dtype=complex), np.asarray(expected, dtype=complex)
    )
    usable = np.isfinite(e)
    with np.errstate(all="ignore"):
        close = np.isfinite(a) & (np.abs(a - e) <= atol + rtol * np.maximum(np.abs(a), np.abs(e)))
    differs = np.any(usable & ~close, axis=0)
    enough = np.sum(usable, axis=0) >= min_points
    return np.where(differs, DIFFER, np.where(enough, AGREE, UNDECIDED))


def verdict(codes) -> bool | None:
    """Reduce entry codes to ``True`` (all agree), ``False`` (some differ) or ``None``."""
    codes = np.asarray(codes)
    if np.all(codes == AGREE):
        return True
    if np.any(codes == DIFFER):
        return False
    return None


def agrees(answer, expected, rtol: float, atol: float, min_points: int = 1) -> bool:
    """Return whether two value arrays agree everywhere (and enough points are usable)."""
    return verdict(entry_codes(answer, expected, rtol, atol, min_points)) is True


def pattern_hint(answer, expected, rtol: float, atol: float, *, offsets: bool = False):
    """Return a hint for a typical systematic error between two value arrays, or ``None``.

    Detected, in this order: answer is zero, close but not exact (a rounded
    number), overall sign flipped, off by a constant factor, and (if
    ``offsets``) off by an additive constant. The
    factor and offset tests need an expected value that is not constant, since
    any two constants differ by a factor. No value is ever put into the hint.
    """
    a, e = np.broadcast_arrays(
        np.asarray(answer, dtype=complex), np.asarray(expected, dtype=complex)
    )
    usable = np.isfinite(a) & np.isfinite(e)
    if not usable.any():
        return None
    av, ev = a[usable], e[usable]
    if agrees(av, 0, rtol, atol) and not agrees(ev, 0, rtol, atol):
        return "Your answer is zero, but the right answer is not."
    if agrees(av, ev, max(rtol, 1e-3), atol):
        return (
            "Your answer is close, but not exact: did you round a number? Use exact values "
            "(e.g. sympy.Rational(1, 3), sympy.pi) or more digits."
        )
    if agrees(av, -ev, rtol, atol):
        return "Check the sign: your answer has the opposite sign of the right one."
    scale = np.max(np.abs(ev))
    if np.ptp(ev.real) + np.ptp(ev.imag) <= 1e3 * rtol * scale + atol:
        return None  # a constant expected value: factor/offset tests are meaningless
    factor = np.vdot(ev, av) / np.vdot(ev, ev)
    if (
        abs(factor - 1) > 1e3 * rtol
        and abs(factor) > 1e3 * rtol
        and agrees(av, factor * ev, 1e3 * rtol, atol)
    ):
        return (
            "Your answer is off by a constant factor: check numerical factors "
            "such as 2 or 1/2 and constants you may have dropped."
        )
    if offsets:
        offset = np.mean(av - ev)
        if agrees(av, ev + offset, 1e3 * rtol, atol):
            return "Your answer differs from the right one by a constant: check the constant term."
    return None


# --------------------------------------------------------------------------- symbolic fallback


def symbolic_zero(difference: sympy.Expr) -> bool | None:
    """Return ``True`` if cheap simplifications reduce ``difference`` to 0, else ``None``.

    Used only when the numeric test points cannot decide (too many singular
    points); the check around it runs under
    :func:`~nlctrl_helpers.core.symbolic.call_bounded` since sympy can be slow.
    """
    for simplify in (sympy.expand, sympy.cancel, sympy.trigsimp, sympy.simplify):
        difference = simplify(difference)
        if difference == 0:
            return True
    return None
