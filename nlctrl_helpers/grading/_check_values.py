"""Numeric machinery behind :mod:`nlctrl_helpers.grading.checks`.

Answers are compared by their *values*: a sympy expression is evaluated at a
fixed set of random test points (one value per point), a number or a numeric
matrix is its own single "point". All values are complex ``numpy`` arrays of
shape ``(points, *entry_shape)``; NaN marks a point where an expression is not
defined (a singularity), and such points are skipped.

This module also holds the time bound used around anything sympy does with a
student's answer, because ``sympy`` can take arbitrarily long on some inputs.
Nothing here ever formats an expected value into a message.
"""

from __future__ import annotations

import signal
import threading
import zlib
from functools import lru_cache

import numpy as np
import sympy

N_POINTS = 10
"""Number of random test points at which expressions are compared."""

MIN_POINTS = 4
"""Fewest usable (non-singular) test points needed for a numeric decision."""

DIGITS = 30
"""Working precision (decimal digits) of the evaluations."""

_SEED = 20_240_917

AGREE, DIFFER, UNDECIDED = 1, 0, -1


# --------------------------------------------------------------------------- test points


@lru_cache(maxsize=1024)
def sample_values(symbol: sympy.Symbol) -> tuple:
    """Return the ``N_POINTS`` test values of ``symbol`` (fixed seed, respects assumptions).

    The values depend only on the symbol's name and sign/integer assumptions, so
    the expected answer and a student's answer are always evaluated at the same
    points, whatever symbols the student used.
    """
    kind = _sign_kind(symbol)
    integer = bool(symbol.is_integer)
    tag = f"{symbol.name}:{kind}:{integer}".encode()
    rng = np.random.default_rng([_SEED, zlib.crc32(tag)])
    if integer:
        low, high = {
            "positive": (1, 6),
            "negative": (-5, 0),
            "nonnegative": (0, 6),
            "nonpositive": (-5, 1),
            "real": (-4, 5),
        }[kind]
        return tuple(sympy.Integer(int(v)) for v in rng.integers(low, high, size=N_POINTS))
    low, high = {
        "positive": (0.2, 3.0),
        "negative": (-3.0, -0.2),
        "nonnegative": (0.0, 3.0),
        "nonpositive": (-3.0, 0.0),
        "real": (-3.0, 3.0),
    }[kind]
    return tuple(sympy.Float(float(v), DIGITS) for v in rng.uniform(low, high, size=N_POINTS))


def _sign_kind(symbol) -> str:
    if symbol.is_positive:
        return "positive"
    if symbol.is_negative:
        return "negative"
    if symbol.is_nonnegative:
        return "nonnegative"
    if symbol.is_nonpositive:
        return "nonpositive"
    return "real"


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
    points); callers run it under :func:`run_bounded` since sympy can be slow.
    """
    for simplify in (sympy.expand, sympy.cancel, sympy.trigsimp, sympy.simplify):
        difference = simplify(difference)
        if difference == 0:
            return True
    return None


# --------------------------------------------------------------------------- time bound


class CheckTimeout(BaseException):
    """Raised inside a time-bounded evaluation when its time is up.

    It derives from ``BaseException`` so that ``except Exception`` blocks in the
    evaluated code (sympy has some) cannot swallow it.
    """


def run_bounded(func, timeout: float):
    """Return ``func()``, or raise :class:`CheckTimeout` after about ``timeout`` seconds.

    In the main thread of a POSIX system (a Jupyter kernel, pytest) an interval
    timer interrupts ``func`` itself. Elsewhere (Windows, other threads, or when
    a ``SIGALRM`` timer is already in use) ``func`` runs in a daemon thread that
    is abandoned when the time is up.
    """
    if _alarm_available():
        return _run_with_alarm(func, timeout)
    return run_in_thread(func, timeout)


def _alarm_available() -> bool:
    return (
        hasattr(signal, "setitimer")
        and threading.current_thread() is threading.main_thread()
        and signal.getsignal(signal.SIGALRM) in (signal.SIG_DFL, signal.SIG_IGN)
        and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    )


def _run_with_alarm(func, timeout: float):
    state = {"active": True}

    def on_alarm(signum, frame):
        if state["active"]:
            raise CheckTimeout

    previous = signal.signal(signal.SIGALRM, on_alarm)
    try:
        # keep firing every 50 ms in case some code swallows the first interrupt
        signal.setitimer(signal.ITIMER_REAL, timeout, 0.05)
        return func()
    finally:
        state["active"] = False
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def run_in_thread(func, timeout: float):
    """Run ``func`` in a daemon thread; raise :class:`CheckTimeout` if it is not done in time."""
    box = {}

    def target():
        try:
            box["value"] = func()
        except BaseException as exc:  # handed to the calling thread below
            box["error"] = exc

    worker = threading.Thread(target=target, name="nlctrl-check", daemon=True)
    worker.start()
    worker.join(timeout)
    if worker.is_alive():
        raise CheckTimeout
    if "error" in box:
        raise box["error"]
    return box["value"]
