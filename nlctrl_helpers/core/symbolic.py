"""Time-bounded symbolic checks that return evidence, not just a yes/no.

``sympy.simplify`` can run for minutes on an innocent-looking expression, so a
notebook cell that calls it may appear to hang. The functions here bound the
wall-clock time of simplification by running it in a separate process that is
killed when time is up, and they back every symbolic verdict with a numeric
spot check at random points.

* :func:`call_bounded` - run any function with a computing-time limit (the one
  time bound of the package; the exercise checks use it too).
* :func:`bounded_simplify` - simplify with a time limit.
* :func:`check_identity` - is ``expr == expected``? Returns an
  :class:`IdentityCheck` with the method used, the residual and a
  counterexample when the identity fails.
* :func:`sample_values` - the deterministic random test values of a symbol (the
  one sampler behind :func:`check_identity` and the exercise checks).
* :class:`CoordinateChange` / :func:`change_of_variables` - rewrite expressions
  and vector fields in new coordinates (e.g. backstepping ``z = eta - phi(xi)``).

Examples
--------
>>> import sympy as sp
>>> x = sp.Symbol("x")
>>> check_identity(sp.sin(x) ** 2 + sp.cos(x) ** 2, 1).holds
True
"""

from __future__ import annotations

import multiprocessing
import pickle
import signal
import time
import warnings
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.functions.elementary.hyperbolic import HyperbolicFunction
from sympy.functions.elementary.trigonometric import TrigonometricFunction

from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core._validate import finite_scalar, positive

__all__ = [
    "call_bounded",
    "sample_values",
    "SimplifyTimeout",
    "bounded_simplify",
    "IdentityCheck",
    "check_identity",
    "CoordinateChange",
    "change_of_variables",
]

#: Default sampling interval for a symbol without a ``region`` entry.
DEFAULT_RANGE = (-3.0, 3.0)


# --------------------------------------------------------------------------- bounded execution
class SimplifyTimeout(TimeoutError):
    """Raised by :func:`bounded_simplify` when the time limit is reached.

    Attributes
    ----------
    timeout : float
        The time limit in seconds.
    best : sympy expression
        The simplest form obtained before the limit (the input if none).
    stage : str
        The last stage that finished (``"none"``, ``"expand"``, ``"cancel"``,
        ``"trigsimp"``).

    Examples
    --------
    >>> err = SimplifyTimeout(0.1, sp.Symbol("x"), "expand")
    >>> err.best
    x
    """

    def __init__(self, timeout: float, best, stage: str):
        self.timeout = timeout
        self.best = best
        self.stage = stage
        text = str(best)
        if len(text) > 80:
            text = text[:77] + "..."
        super().__init__(
            f"simplification did not finish within {timeout:g} s "
            f"(last finished stage: {stage}); best form so far: {text}"
        )


def _apply(func, expr):
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(func)
    return func(expr)


def _is_zero(expr) -> bool:
    if isinstance(expr, sp.MatrixBase):
        return all(e == 0 for e in expr)
    return expr == 0


def _is_number(expr) -> bool:
    if isinstance(expr, sp.MatrixBase):
        return all(getattr(e, "is_Number", False) for e in expr)
    return bool(getattr(expr, "is_Number", False))


_CHEAP_STAGES = (
    ("expand", sp.expand),
    ("cancel", sp.cancel),
    ("trigsimp", sp.trigsimp),
)


def _simplify_stages(expr):
    """Yield ``(stage, expr)``: cheap canonical forms first, ``simplify`` last."""
    current = expr
    has_trig = expr.has(TrigonometricFunction, HyperbolicFunction)
    for name, func in _CHEAP_STAGES:
        if name == "trigsimp" and not has_trig:
            continue
        current = _apply(func, current)
        yield name, current
        if _is_zero(current) or _is_number(current):
            return
    yield "simplify", _apply(sp.simplify, expr)


def _solve_once(equations, unknowns):
    yield "solve", sp.solve(equations, unknowns, dict=True)


def _call_once(func, args):
    yield "value", func(*args)


def _worker(generator, args, conn, cpu_limit):  # pragma: no cover - runs in the child
    if cpu_limit is not None:
        # the bound counts this process's computing time, not the wall clock, so a busy
        # machine does not stop the work earlier: the kernel ends the child (SIGPROF's
        # default action) once it has used cpu_limit seconds of CPU, even inside C code
        signal.signal(signal.SIGPROF, signal.SIG_DFL)
        signal.setitimer(signal.ITIMER_PROF, cpu_limit)
    try:
        for item in generator(*args):
            conn.send(("item", item))
        conn.send(("done", None))
    except BaseException as exc:  # noqa: BLE001 - report anything to the parent
        try:
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
        except BaseException:  # noqa: BLE001
            pass
    finally:
        conn.close()


#: with a CPU-time bound, the wall clock only catches a child that stopped computing
#: (blocked, sleeping, starved): it waits this many times the bound, plus a margin
_WALL_FACTOR, _WALL_MARGIN = 10.0, 5.0


#: POSIX (Linux, macOS) children get a CPU-time bound; elsewhere (Windows) the wall clock
_CPU_TIMER = hasattr(signal, "setitimer") and hasattr(signal, "SIGPROF")


def _context():
    # 'fork' starts in milliseconds and needs no pickling of the function; it
    # is unavailable on Windows, where 'spawn' is used (slower, re-imports).
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def _run_inline(generator, args):
    try:
        return list(generator(*args)), True, None
    except Exception as exc:  # noqa: BLE001 - same contract as the child
        return [], False, f"{type(exc).__name__}: {exc}"


def run_bounded(generator, args, timeout: float):
    """Run ``generator(*args)`` in a child process for at most ``timeout`` seconds.

    Returns ``(items, finished, error)``: the ``(label, value)`` pairs the
    generator yielded before the deadline, whether it ran to the end, and an
    error message if it raised.

    On Linux and macOS the bound is the child's computing (CPU) time, so how busy
    the machine is does not change the result; the wall clock then only catches a
    child that stopped computing (``_WALL_FACTOR`` times the bound plus a margin).
    On Windows the bound is the wall clock.

    A child process is the one time bound that works everywhere: in any thread
    (a ``SIGALRM`` timer only works in the main thread of a POSIX system), on
    Windows (``spawn``), and it really stops the work (an abandoned thread would
    keep computing). Where no child can be started - inside a daemonic worker
    process, or under ``spawn`` when the work cannot be pickled - the work runs
    inline, without the bound.
    """
    if multiprocessing.current_process().daemon:
        # daemonic processes (e.g. multiprocessing.Pool workers) may not start children
        return _run_inline(generator, args)
    ctx = _context()
    receiver, sender = ctx.Pipe(duplex=False)
    with warnings.catch_warnings():
        # Python >= 3.12 warns that fork() in a multi-threaded process (e.g. a
        # Jupyter kernel) may deadlock the child; the child here only computes
        # and is killed at the deadline, so a deadlock would only turn into a
        # timeout.
        warnings.filterwarnings("ignore", category=DeprecationWarning, message=".*fork.*")
        cpu_limit = timeout if _CPU_TIMER else None
        proc = ctx.Process(target=_worker, args=(generator, args, sender, cpu_limit), daemon=True)
        try:
            proc.start()
        except (pickle.PicklingError, AttributeError, TypeError):
            # spawn pickles the work; e.g. a function defined in a notebook cannot be
            receiver.close()
            sender.close()
            return _run_inline(generator, args)
    sender.close()
    items, finished, error = [], False, None
    wall = timeout * _WALL_FACTOR + _WALL_MARGIN if cpu_limit is not None else timeout
    deadline = time.monotonic() + wall
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not receiver.poll(remaining):
                break
            try:
                tag, payload = receiver.recv()
            except EOFError:
                proc.join(1.0)
                if cpu_limit is None or proc.exitcode != -signal.SIGPROF:
                    error = "the worker process ended unexpectedly"
                break  # (ended by its CPU-time bound: not finished)
            if tag == "item":
                items.append(payload)
            elif tag == "done":
                finished = True
                break
            else:
                error = payload
                break
    finally:
        receiver.close()
        if proc.is_alive():
            proc.kill()
        proc.join()
    return items, finished, error


def call_bounded(func, args: Sequence = (), timeout: float = 5.0):
    """Return ``func(*args)``, computed with a time limit.

    The call runs in a child process (``fork`` where available, else
    ``spawn``) that is ended when it has computed for ``timeout`` seconds (its CPU
    time on Linux and macOS, so a busy machine gives the same verdict; the wall
    clock on Windows), so a runaway computation (``sympy.simplify`` on an unlucky expression) stops
    and frees the CPU. It works in any thread and on every platform. Inside a
    daemonic worker process, or under ``spawn`` when ``func`` or ``args``
    cannot be pickled, the call runs inline without the bound. The result must
    be picklable (it is sent back from the child).

    Parameters
    ----------
    func : callable
        What to run.
    args : sequence, optional
        Its positional arguments.
    timeout : float, optional
        Time limit in seconds (> 0), including the process start (a few ms
        with ``fork``, about a second with ``spawn``).

    Returns
    -------
    object
        ``func(*args)``.

    Raises
    ------
    TimeoutError
        When the time limit is reached; the message names the limit.
    RuntimeError
        If ``func`` raised; the message has the exception's type and text.
    ValueError
        If ``timeout`` is not a positive number.

    Examples
    --------
    >>> import math
    >>> call_bounded(math.factorial, (5,), timeout=10)
    120
    >>> import itertools
    >>> call_bounded(sum, (itertools.count(),), timeout=0.2)  # never ends: stopped
    Traceback (most recent call last):
    ...
    TimeoutError: the computation did not finish within 0.2 s
    """
    timeout = positive(timeout, "timeout")
    if not callable(func):
        raise ValueError(f"func must be callable, got {type(func).__name__}")
    items, finished, error = run_bounded(_call_once, (func, tuple(args)), timeout)
    if error is not None:
        raise RuntimeError(f"the computation failed: {error}")
    if not finished:
        raise TimeoutError(f"the computation did not finish within {timeout:g} s")
    return items[-1][1]


def bounded_simplify(expr, timeout: float = 5.0):
    """Simplify ``expr`` with a time limit (see :func:`call_bounded`).

    The work runs in a child process (``fork`` where available, else
    ``spawn``; inside a daemonic worker process, which may not start children,
    it runs inline without the bound): first the
    cheap canonical forms ``expand``, ``cancel`` and ``trigsimp``, stopping as
    soon as one of them is ``0`` (or another plain number); only then
    ``sympy.simplify``. The child is killed when ``timeout`` seconds have
    passed.

    Parameters
    ----------
    expr : sympy expression or sympy.Matrix
        What to simplify (matrices are simplified entry by entry).
    timeout : float, optional
        Time limit in seconds (> 0), including the process start (a few ms).

    Returns
    -------
    sympy expression or sympy.Matrix
        The simplified expression: ``0`` (or a number) from the first cheap
        stage that reaches it, otherwise the result of ``sympy.simplify``.

    Raises
    ------
    SimplifyTimeout
        When the time limit is reached. Its ``best`` attribute holds the
        simplest form found so far (the input if no stage finished), so callers
        can fall back to it.
    ValueError
        If ``timeout`` is not a positive number.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> bounded_simplify((x**2 - 1) / (x - 1) - x)
    1
    >>> bounded_simplify(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1)
    0
    """
    timeout = positive(timeout, "timeout")
    expr = sp.Matrix(expr) if isinstance(expr, sp.MatrixBase) else sp.sympify(expr)
    if _is_zero(expr) or _is_number(expr):
        return expr
    items, finished, error = run_bounded(_simplify_stages, (expr,), timeout)
    if error is not None:
        raise RuntimeError(f"simplification failed: {error}")
    if finished and items:
        return items[-1][1]
    best, stage = expr, "none"
    for name, value in items:
        if _size(value) <= _size(best):
            best, stage = value, name
    raise SimplifyTimeout(timeout, best, stage)


def _size(expr) -> int:
    if isinstance(expr, sp.MatrixBase):
        return sum(sp.count_ops(e) for e in expr)
    return sp.count_ops(expr)


# --------------------------------------------------------------------------- numeric sampling
def _as_entries(expr) -> list:
    if isinstance(expr, sp.MatrixBase):
        return list(expr)
    return [sp.sympify(expr)]


def _dummify(exprs):
    """Replace applied functions ``x(t)`` and their derivatives by dummy symbols.

    Returns the new expressions and a dict dummy -> original object.
    """
    found = set()
    for e in exprs:
        found |= e.atoms(sp.Derivative)
        found |= e.atoms(AppliedUndef)
    # Derivatives first: they contain the applied functions.
    ordered = sorted(
        found, key=lambda a: (not isinstance(a, sp.Derivative), sp.default_sort_key(a))
    )
    mapping, back = {}, {}
    for atom in ordered:
        d = sp.Dummy(str(atom).replace(" ", ""), real=True)
        mapping[atom] = d
        back[d] = atom
    if not mapping:
        return list(exprs), {}
    return [e.subs(mapping) for e in exprs], back


_INTEGER_RANGES = {  # [low, high) for integer symbols, by sign assumption
    "positive": (1, 6),
    "negative": (-5, 0),
    "nonnegative": (0, 6),
    "nonpositive": (-5, 1),
    "real": (-4, 5),
}


def _sign_kind(symbol) -> str:
    for kind in ("positive", "negative", "nonnegative", "nonpositive"):
        if getattr(symbol, f"is_{kind}"):
            return kind
    return "real"


def sample_values(
    symbol, n: int, *, seed: int, interval=DEFAULT_RANGE, margin: float = 0.05
) -> np.ndarray:
    """Return ``n`` random test values of ``symbol``, deterministic and assumption-aware.

    The one random-point sampler of the package: :func:`check_identity` and the
    exercise checks (:mod:`nlctrl_helpers.grading`) both draw their points here,
    each with its own explicit settings. The values depend only on ``seed``,
    the symbol's name and its sign/integer assumptions (not on which other
    symbols are drawn), so two expressions in the same symbols are always
    evaluated at the same points. Agreement at such points is numeric
    evidence, never a proof.

    Parameters
    ----------
    symbol : sympy.Symbol
        The symbol. A positive symbol is drawn in ``(max(low, margin), high)``,
        a negative one in ``(low, min(high, -margin))``, a nonnegative
        (nonpositive) one with the interval clipped at 0; an integer symbol
        gets integers (``1..5`` if positive, ``-5..-1`` if negative, ``0..5``,
        ``-5..0``, else ``-4..4``).
    n : int
        Number of values (>= 1).
    seed : int
        Seed (>= 0).
    interval : (float, float), optional
        ``(low, high)`` with ``low < high`` for real symbols.
    margin : float, optional
        Smallest magnitude (>= 0) of a value of a positive or negative symbol,
        to keep away from singularities at 0.

    Returns
    -------
    numpy.ndarray
        Shape ``(n,)``: floats, or integers for an integer symbol.

    Raises
    ------
    ValueError
        If ``interval`` is empty (also after clipping to the symbol's sign), or
        ``n``, ``seed`` or ``margin`` is invalid.

    Examples
    --------
    >>> import sympy as sp
    >>> k = sp.Symbol("k", positive=True)
    >>> v = sample_values(k, 5, seed=1)
    >>> bool(v.min() > 0.05), bool(v.max() < 3), v.shape
    (True, True, (5,))
    >>> bool(np.array_equal(v, sample_values(k, 5, seed=1)))
    True
    """
    n = int(finite_scalar(n, "n", low=1))
    seed = int(finite_scalar(seed, "seed", low=0))
    margin = finite_scalar(margin, "margin", low=0.0)
    kind = _sign_kind(symbol)
    integer = bool(symbol.is_integer)
    tag = f"{symbol.name}:{kind}:{integer}".encode()
    rng = np.random.default_rng([seed, zlib.crc32(tag)])
    if integer:
        low, high = _INTEGER_RANGES[kind]
        return rng.integers(low, high, size=n)
    low, high = (finite_scalar(v, "interval") for v in interval)
    if kind == "positive":
        low = max(low, margin)
    elif kind == "negative":
        high = min(high, -margin)
    elif kind == "nonnegative":
        low = max(low, 0.0)
    elif kind == "nonpositive":
        high = min(high, 0.0)
    if not low < high:
        raise ValueError(
            f"interval {tuple(interval)} leaves no values for the {kind} symbol {symbol}"
        )
    return rng.uniform(low, high, size=n)


def _region_interval(sym, region):
    if region is None or sym not in region:
        return DEFAULT_RANGE
    low, high = region[sym]
    low = finite_scalar(low, f"region[{sym}] low")
    high = finite_scalar(high, f"region[{sym}] high")
    if not low < high:
        raise ValueError(f"region[{sym}] must be (low, high) with low < high, got {region[sym]}")
    return low, high


def lambdify_batch(symbols, exprs, *, complex_inputs: bool = False):
    """Return ``g(points) -> (m, len(exprs))`` evaluating every expression at every point.

    Used by :func:`check_identity` and by :mod:`.lyapunov`.

    ``points`` has shape ``(m, len(symbols))``; the result is complex. With
    ``complex_inputs`` the points are passed as complex numbers, so that e.g.
    ``log`` and ``sqrt`` of negative numbers follow sympy's principal branches
    instead of giving NaN (functions numpy only has for reals, such as
    ``arctan2``, then fall back to real inputs). If vectorised evaluation fails,
    each point is evaluated separately and points that raise give NaN.
    Floating-point warnings are silenced: invalid values become NaN/inf, which
    the callers skip.

    Examples
    --------
    >>> x = sp.Symbol("x")
    >>> g = lambdify_batch([x], [x**2, sp.sqrt(x)], complex_inputs=True)
    >>> values = g(np.array([[4.0], [-1.0]]))
    >>> values.shape, values[0].real.tolist(), complex(values[1, 1])
    ((2, 2), [16.0, 2.0], 1j)
    """
    symbols = tuple(symbols)
    fn = lambdify(symbols, list(exprs), modules="numpy")
    n_out = len(exprs)
    dtypes = (complex, float) if complex_inputs else (float,)

    def g(points):
        points = np.asarray(points, dtype=float)
        m = points.shape[0] if points.ndim >= 1 else 1
        points = points.reshape(m, len(symbols))  # explicit m: works with no symbols too
        out = np.empty((m, n_out), dtype=complex)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            for dtype in dtypes:
                try:
                    vals = fn(*points.astype(dtype).T) if symbols else fn()
                    for j, v in enumerate(vals):
                        out[:, j] = np.broadcast_to(np.asarray(v, dtype=complex), (m,))
                    return out
                except Exception:  # noqa: BLE001 - try the next way of evaluating
                    continue
            for i in range(m):
                try:
                    out[i] = [complex(v) for v in fn(*points[i])]
                except Exception:  # noqa: BLE001
                    out[i] = np.nan
        return out

    return g


def high_precision(exprs, symbols, point, digits: int = 30):
    """Evaluate ``exprs`` at ``point`` exactly-substituted, to ``digits`` digits.

    Returns a complex array, or None if an expression does not evaluate to a number.

    Examples
    --------
    >>> x = sp.Symbol("x")
    >>> high_precision([x**2 - 2], [x], [1.5])
    array([0.25+0.j])
    """
    subs = {s: sp.Rational(float(v)) for s, v in zip(symbols, point, strict=True)}
    out = []
    for e in exprs:
        try:
            value = complex(sp.N(e.subs(subs), digits))
        except (TypeError, ValueError):
            return None
        out.append(value)
    return np.array(out)


# --------------------------------------------------------------------------- identity check
@dataclass(frozen=True)
class IdentityCheck:
    """Outcome of :func:`check_identity`; ``bool(result)`` is ``result.holds``.

    Attributes
    ----------
    holds : bool
        Verdict.
    method : {"symbolic", "numeric"}
        ``"symbolic"`` when the simplified difference is exactly 0 (a proof)
        and the numeric spot check agrees; ``"numeric"`` when the verdict rests
        on the sample points (simplification timed out or did not reach 0, or
        a counterexample was found).
    residual : sympy expression or float
        The simplified difference for ``"symbolic"``; the largest absolute
        deviation over the sample points for ``"numeric"``.
    counterexample : dict or None
        Symbol -> value where the two sides differ (confirmed at 30 digits).
    max_deviation : float
        Largest ``|expr - expected|`` over the sample points (NaN if none).
    n_points, n_skipped : int
        Sample points used, and skipped because an evaluation was not finite.
    simplified : sympy expression or None
        The simplified difference (the best partial form after a timeout).
    timed_out : bool
        Whether simplification hit the time limit.
    message : str
        Human-readable explanation of the verdict.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> res = check_identity((x + 1) ** 2, x**2 + 2 * x + 1)
    >>> bool(res), res.method
    (True, 'symbolic')
    """

    holds: bool
    method: str
    residual: object
    counterexample: dict | None
    max_deviation: float
    n_points: int
    n_skipped: int
    simplified: object
    timed_out: bool
    message: str

    def __bool__(self) -> bool:
        return self.holds

    def __str__(self) -> str:
        verdict = "holds" if self.holds else "FAILS"
        return f"identity {verdict} ({self.method}): {self.message}"

    def __repr__(self) -> str:
        return f"IdentityCheck(holds={self.holds}, method={self.method!r}): {self.message}"


def check_identity(
    expr,
    expected=0,
    symbols: Sequence | None = None,
    *,
    region: Mapping | None = None,
    timeout: float = 5.0,
    n_samples: int = 200,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    seed: int = 0,
    expand_first: bool = False,
) -> IdentityCheck:
    """Check ``expr == expected`` symbolically (time-bounded) and at random points.

    Both sides are evaluated at ``n_samples`` random points drawn by
    :func:`sample_values` (fixed ``seed``);
    points where either side is not finite (singularities, square roots of
    negative numbers) are skipped and counted. A point counts as a mismatch
    when ``|lhs - rhs| > atol + rtol * max(|lhs|, |rhs|)`` and the mismatch is
    confirmed by a 30-digit evaluation (so floating-point cancellation is not
    mistaken for a counterexample). A confirmed counterexample decides at once;
    otherwise the difference is simplified with :func:`bounded_simplify` (with
    ``expand_first``, a difference that ``sympy.expand`` reduces to 0 in this
    process needs no child process), and a 0 is the proof.

    Parameters
    ----------
    expr, expected : sympy expression or sympy.Matrix
        The two sides (matrices are compared entry by entry).
    symbols : sequence of sympy.Symbol, optional
        The variables; by default every free symbol. Applied functions such as
        ``x(t)`` and their derivatives are sampled like symbols.
    region : mapping, optional
        Symbol -> ``(low, high)`` sampling interval. Symbols without an entry
        are sampled in ``(-3, 3)``, or ``(0.05, 3)`` if declared positive
        (``(-3, -0.05)`` if negative).
    timeout : float, optional
        Time limit for the symbolic part, in seconds.
    n_samples : int, optional
        Number of random points.
    rtol, atol : float, optional
        Tolerances of the numeric comparison.
    seed : int, optional
        Seed of the random points (deterministic by default).
    expand_first : bool, optional
        Expand the difference in this process first, and take a 0 as the
        proof. Fast (milliseconds instead of tens) for the small polynomial
        identities of a design, but not time-bounded: only for expressions
        known to be small.

    Returns
    -------
    IdentityCheck
        Verdict with evidence; ``bool(result)`` is the verdict.

    Raises
    ------
    ValueError
        On mismatched matrix shapes, symbols missing from ``symbols``, or
        invalid numeric settings.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> check_identity(sp.cos(x + y), sp.cos(x) * sp.cos(y) - sp.sin(x) * sp.sin(y)).holds
    True
    >>> bad = check_identity((x + y) ** 2, x**2 + y**2)
    >>> bad.holds, bad.method, sorted(map(str, bad.counterexample))
    (False, 'numeric', ['x', 'y'])
    """
    timeout = positive(timeout, "timeout")
    rtol = finite_scalar(rtol, "rtol", low=0.0)
    atol = finite_scalar(atol, "atol", low=0.0)
    n_samples = int(finite_scalar(n_samples, "n_samples", low=1))
    lhs, rhs = _as_pair(expr, expected)
    diff = lhs - rhs

    # ---- numeric part
    left, right = _as_entries(lhs), _as_entries(rhs)
    (all_exprs, back) = _dummify(left + right)
    left, right = all_exprs[: len(left)], all_exprs[len(left) :]
    free = set().union(*(e.free_symbols for e in all_exprs))
    if symbols is None:
        syms = sorted(free, key=sp.default_sort_key)
    else:
        syms = list(symbols)
        given = set(syms) | set(back)
        missing = free - given
        if missing:
            raise ValueError(
                f"symbols must list every free symbol; missing {sorted(map(str, missing))}"
            )
    m = n_samples if syms else 1
    points = np.empty((m, len(syms)))
    for j, s in enumerate(syms):
        original = back.get(s, s)
        interval = _region_interval(original, region)
        points[:, j] = sample_values(s, m, seed=seed, interval=interval, margin=0.05)
    values = lambdify_batch(syms, left + right, complex_inputs=True)(points)
    lv, rv = values[:, : len(left)], values[:, len(left) :]
    finite = np.all(np.isfinite(lv), axis=1) & np.all(np.isfinite(rv), axis=1)
    n_points, n_skipped = int(finite.sum()), int((~finite).sum())
    with np.errstate(all="ignore"):
        dev = np.abs(lv - rv)
        allowed = atol + rtol * np.maximum(np.abs(lv), np.abs(rv))
        excess = np.where(finite[:, None], dev - allowed, -np.inf).max(axis=1)
    max_dev = float(dev[finite].max()) if n_points else float("nan")

    counterexample = None
    for idx in np.argsort(-excess)[:5]:
        if not excess[idx] > 0:
            break
        hp = high_precision(left + right, syms, points[idx])
        if hp is None:
            continue
        hl, hr = hp[: len(left)], hp[len(left) :]
        if np.any(np.abs(hl - hr) > atol + rtol * np.maximum(np.abs(hl), np.abs(hr))):
            counterexample = {
                back.get(s, s): float(v) for s, v in zip(syms, points[idx], strict=True)
            }
            break

    # ---- symbolic part: only when no confirmed counterexample has decided already
    # (simplifying a false identity can use the whole time limit for nothing)
    simplified, timed_out, proof = None, False, False
    if counterexample is None:
        expanded = _apply(sp.expand, diff) if expand_first else diff
        if _is_zero(expanded):
            simplified, proof = expanded, True
        else:
            try:
                simplified = bounded_simplify(diff, timeout)
                proof = _is_zero(simplified)
            except SimplifyTimeout as exc:
                simplified, timed_out = exc.best, True
            except RuntimeError:
                simplified = None

    # ---- verdict
    common = dict(
        max_deviation=max_dev,
        n_points=n_points,
        n_skipped=n_skipped,
        simplified=simplified,
        timed_out=timed_out,
    )
    used = f"{n_points}/{n_points + n_skipped} sample points"
    if n_skipped:
        used += f" ({n_skipped} skipped: not finite)"
    if counterexample is not None:
        point = ", ".join(f"{k}={v:.6g}" for k, v in counterexample.items())
        message = f"the two sides differ at {point} (max |difference| {max_dev:.3g} over {used})"
        return IdentityCheck(False, "numeric", max_dev, counterexample, message=message, **common)
    if proof:
        numeric = f"numeric spot check agrees at {used}"
        if n_points == 0 and free:
            numeric = "no finite sample point for the numeric spot check"
        message = f"the difference simplifies to 0; {numeric} (max |difference| {max_dev:.3g})"
        return IdentityCheck(True, "symbolic", simplified, None, message=message, **common)
    if timed_out:
        why = f"simplification timed out after {timeout:g} s, so this is the numeric verdict"
    elif simplified is None:
        why = "simplification failed, so this is the numeric verdict"
    else:
        why = "simplification did not reach 0, so this is the numeric verdict"
    if n_points == 0:
        message = f"{why}, but no sample point gave finite values: undecided"
        return IdentityCheck(False, "numeric", max_dev, None, message=message, **common)
    message = (
        f"{why}: the sides agree at {used} (max |difference| {max_dev:.3g}); evidence, not a proof"
    )
    return IdentityCheck(True, "numeric", max_dev, None, message=message, **common)


def _as_pair(expr, expected):
    is_mat = isinstance(expr, sp.MatrixBase | list | tuple) or isinstance(
        expected, sp.MatrixBase | list | tuple
    )
    if not is_mat:
        return sp.sympify(expr), sp.sympify(expected)
    lhs = sp.Matrix(expr) if not _scalar_like(expr) else None
    rhs = sp.Matrix(expected) if not _scalar_like(expected) else None
    if lhs is None:
        lhs = sp.ones(*rhs.shape) * sp.sympify(expr)
    if rhs is None:
        rhs = sp.ones(*lhs.shape) * sp.sympify(expected)
    if lhs.shape != rhs.shape:
        raise ValueError(
            f"expr and expected must have the same shape, got {lhs.shape} and {rhs.shape}"
        )
    return lhs, rhs


def _scalar_like(value) -> bool:
    return not isinstance(value, sp.MatrixBase | list | tuple)


# --------------------------------------------------------------------------- coordinates
class CoordinateChange:
    """An invertible change of coordinates ``new = g(old)``.

    Parameters
    ----------
    new_coords : mapping
        New symbol -> its expression in the old variables, e.g.
        ``{z: eta - phi(xi)}``.
    eliminate : sequence of sympy.Symbol, optional
        The old variables that the new ones replace, paired in order with the
        keys of ``new_coords`` (``[eta]`` above: ``xi`` is kept). May be omitted
        when the expressions use exactly as many old variables as there are new
        ones (every old variable is replaced).
    inverse : mapping, optional
        Old symbol -> expression in the new (and kept) variables. Solved with
        ``sympy.solve`` when omitted; give it when the solution is not unique
        (polar coordinates, for instance).
    verify : bool, optional
        Check ``g(inverse(new)) == new`` and ``inverse(g(old)) == old`` with
        :func:`check_identity` (a ``ValueError`` if either fails). Declare
        symbols ``positive=True`` where the inverse needs it.
    timeout : float, optional
        Time limit (s) for solving and for each simplification.

    Attributes
    ----------
    forward : dict
        New symbol -> expression in old variables.
    inverse : dict
        Eliminated old symbol -> expression in new and kept variables.

    Examples
    --------
    >>> import sympy as sp
    >>> xi, eta, z, k1 = sp.symbols("xi eta z k1")
    >>> cc = CoordinateChange({z: eta + xi**4 + sp.sin(xi) + k1 * xi}, [eta])
    >>> cc.inverse
    {eta: -k1*xi - xi**4 + z - sin(xi)}
    >>> cc.to_new(xi**4 + sp.sin(xi) + eta)
    -k1*xi + z
    """

    def __init__(
        self,
        new_coords: Mapping,
        eliminate: Sequence | None = None,
        *,
        inverse: Mapping | None = None,
        verify: bool = True,
        timeout: float = 5.0,
    ):
        self.timeout = positive(timeout, "timeout")
        forward = {}
        for key, value in dict(new_coords).items():
            if not isinstance(key, sp.Symbol):
                raise ValueError(f"new_coords keys must be sympy Symbols, got {key!r}")
            forward[key] = sp.sympify(value)
        if not forward:
            raise ValueError("new_coords must define at least one new coordinate")
        used = set().union(*(e.free_symbols for e in forward.values()))
        if used & set(forward):
            raise ValueError(
                "new_coords expressions must use old variables only, got new symbols "
                f"{sorted(map(str, used & set(forward)))} on the right-hand side"
            )
        if eliminate is None:
            if len(used) != len(forward):
                raise ValueError(
                    f"eliminate is required: the expressions use {len(used)} old variables "
                    f"{sorted(map(str, used))} for {len(forward)} new coordinate(s); "
                    "say which old variables the new coordinates replace"
                )
            eliminate = sorted(used, key=sp.default_sort_key)
            self._in_place = False
        else:
            self._in_place = True
        eliminate = tuple(eliminate)
        if len(eliminate) != len(forward) or len(set(eliminate)) != len(eliminate):
            raise ValueError(
                f"eliminate must list {len(forward)} distinct old variable(s), got {eliminate}"
            )
        self.forward = forward
        self.new = tuple(forward)
        self.eliminate = eliminate
        if inverse is None:
            self.inverse = self._solve_inverse()
        else:
            inverse = {k: sp.sympify(v) for k, v in dict(inverse).items()}
            if set(inverse) != set(eliminate):
                raise ValueError(
                    f"inverse must give exactly the eliminated variables {eliminate}, "
                    f"got {tuple(inverse)}"
                )
            self.inverse = inverse
        if verify:
            self._verify()

    def __repr__(self) -> str:
        pairs = ", ".join(f"{k} = {v}" for k, v in self.forward.items())
        return f"CoordinateChange({pairs})"

    def _solve_inverse(self) -> dict:
        equations = [sp.Eq(k, v) for k, v in self.forward.items()]
        items, finished, error = run_bounded(
            _solve_once, (equations, list(self.eliminate)), self.timeout
        )
        if not finished or error is not None or not items:
            reason = error or f"sympy.solve did not finish within {self.timeout:g} s"
            raise ValueError(f"could not invert the coordinate change ({reason}); pass inverse=")
        solutions = [s for s in items[-1][1] if set(s) == set(self.eliminate)]
        if len(solutions) != 1:
            shown = solutions or items[-1][1]
            raise ValueError(
                f"the coordinate change has {len(solutions)} inverse(s) {shown}, need exactly "
                "one; declare assumptions (e.g. positive=True) or pass inverse="
            )
        return solutions[0]

    def _verify(self):
        trips = (
            ("g(inverse(new)) != new", self.new, self.forward, self.inverse),
            ("inverse(g(old)) != old", self.eliminate, self.inverse, self.forward),
        )
        for label, targets, there, back in trips:
            # differences that the cheap targeted simplification already reduces to 0 are
            # proved; only the others go, once each, to check_identity (whose general
            # simplify takes seconds; polar coordinates leave atan2(r sin a, r cos a) - a twice)
            left = []
            for k in targets:
                diff = _targeted_simplify(there[k].xreplace(back) - k)
                if diff != 0 and diff not in left:
                    left.append(diff)
            if not left:
                continue
            res = check_identity(sp.Matrix(left), sp.zeros(len(left), 1), timeout=self.timeout)
            if not res.holds:
                raise ValueError(f"inverse does not invert new_coords: {label}: {res}")

    def to_new(self, expr, *, simplify: bool = True):
        """Express ``expr`` (in old variables) in the new coordinates.

        Parameters
        ----------
        expr : sympy expression or sympy.Matrix
            Expression in the old variables.
        simplify : bool, optional
            Simplify the result (time-bounded; after a timeout the best partial
            form is returned, which is equal but less tidy).

        Returns
        -------
        sympy expression or sympy.Matrix
            The same quantity as a function of the new (and kept) variables.

        Examples
        --------
        >>> import sympy as sp
        >>> x, xm, e1 = sp.symbols("x x_m e1")
        >>> CoordinateChange({e1: x - xm}, [x]).to_new(x**2 - xm**2)
        e1*(e1 + 2*x_m)
        """
        out = _apply(lambda e: sp.sympify(e).xreplace(self.inverse), _matrix_or_expr(expr))
        if not simplify:
            return out
        try:
            return bounded_simplify(out, self.timeout)
        except SimplifyTimeout as exc:
            return exc.best

    def to_old(self, expr):
        """Express ``expr`` (in new coordinates) in the old variables.

        Examples
        --------
        >>> import sympy as sp
        >>> x, xm, e1 = sp.symbols("x x_m e1")
        >>> CoordinateChange({e1: x - xm}, [x]).to_old(e1**2)
        (x - x_m)**2
        """
        return _apply(lambda e: sp.sympify(e).xreplace(self.forward), _matrix_or_expr(expr))

    def new_states(self, states: Sequence) -> tuple:
        """State tuple in the new coordinates.

        Each eliminated state is replaced in place by its new coordinate (when
        ``eliminate`` was omitted, the new coordinates in their given order).

        Examples
        --------
        >>> import sympy as sp
        >>> xi, eta, z = sp.symbols("xi eta z")
        >>> CoordinateChange({z: eta + xi}, [eta]).new_states((xi, eta))
        (xi, z)
        """
        states = tuple(states)
        missing = [s for s in self.eliminate if s not in states]
        if missing:
            raise ValueError(f"states must contain the eliminated variables; missing {missing}")
        if not self._in_place:
            kept = tuple(s for s in states if s not in self.eliminate)
            return kept + self.new
        pair = dict(zip(self.eliminate, self.new, strict=True))
        return tuple(pair.get(s, s) for s in states)

    def transform_field(self, rhs, states: Sequence, *, simplify: str | bool = "targeted"):
        """Rewrite ``xdot = f(x)`` in the new coordinates.

        The new coordinates evolve as ``d/dt g(x) = (dg/dx) f(x)``; kept states
        keep their equation. Everything is then expressed in the new variables
        with :meth:`to_new`. Time-invariant maps only (``g`` must not depend on
        time).

        Parameters
        ----------
        rhs : sequence or sympy.Matrix
            Right-hand side in the old coordinates, one entry per state.
        states : sequence of sympy.Symbol
            Old state vector.
        simplify : {"targeted", "full", False}, optional
            How each entry is tidied after the substitution. ``"targeted"`` (default): the
            shortest (by ``count_ops``) of ``cancel(e)`` and, when ``e`` has trigonometric
            functions, ``trigsimp(factor(expand_trig(e)))`` and its expansion; this handles
            the typical changes (error coordinates, polar coordinates) in well under a second,
            where a full ``simplify`` of the polar unicycle takes seconds. ``"full"``: the
            time-bounded :func:`bounded_simplify` of :meth:`to_new`. ``False``: substitute only.

        Returns
        -------
        new_states : tuple of sympy.Symbol
            See :meth:`new_states`.
        new_rhs : sympy.Matrix
            Column of time derivatives of ``new_states``.

        Examples
        --------
        >>> import sympy as sp
        >>> xi, eta, z, k1, nu = sp.symbols("xi eta z k1 nu")
        >>> cc = CoordinateChange({z: eta + xi**4 + sp.sin(xi) + k1 * xi}, [eta])
        >>> new_states, new_rhs = cc.transform_field([xi**4 + sp.sin(xi) + eta, nu], (xi, eta))
        >>> new_states, new_rhs[0]
        ((xi, z), -k1*xi + z)

        Polar coordinates of a unicycle (the inverse is given: ``atan2`` has no unique one):

        >>> x, y, th, u, w = sp.symbols("x y theta u w", real=True)
        >>> rho = sp.Symbol("rho", positive=True)
        >>> al, be = sp.symbols("alpha beta", real=True)
        >>> polar = CoordinateChange(
        ...     {rho: sp.sqrt(x**2 + y**2), al: sp.atan2(y, x), be: sp.atan2(y, x) - th},
        ...     inverse={x: rho * sp.cos(al), y: rho * sp.sin(al), th: al - be},
        ... )
        >>> polar.transform_field([u * sp.cos(th), u * sp.sin(th), w], (x, y, th))[1].T
        Matrix([[u*cos(beta), -u*sin(beta)/rho, -w - u*sin(beta)/rho]])
        """
        states = tuple(states)
        f = sp.Matrix(list(rhs) if not isinstance(rhs, sp.MatrixBase) else list(rhs))
        if f.shape[0] != len(states):
            raise ValueError(f"rhs must have one entry per state ({len(states)}), got {f.shape[0]}")
        new_states = self.new_states(states)
        grads = {
            k: sum((sp.diff(g, s) * fi for s, fi in zip(states, f, strict=True)), sp.S.Zero)
            for k, g in self.forward.items()
        }
        old_rate = dict(zip(states, f, strict=True))
        entries = sp.Matrix([grads[s] if s in grads else old_rate[s] for s in new_states])
        if simplify == "full":
            return new_states, self.to_new(entries)
        substituted = self.to_new(entries, simplify=False)
        if simplify is False:
            return new_states, substituted
        if simplify != "targeted":
            raise ValueError(f'simplify must be "targeted", "full" or False, got {simplify!r}')
        return new_states, substituted.applyfunc(_targeted_simplify)


def _targeted_simplify(expr):
    """Shortest of a few cheap canonical forms of ``expr`` (no general ``simplify``)."""
    candidates = [sp.cancel(expr)]
    if expr.has(TrigonometricFunction, HyperbolicFunction):
        tidy = sp.trigsimp(sp.factor(sp.expand_trig(expr)))
        candidates += [tidy, sp.expand(tidy)]
    return min(candidates, key=sp.count_ops)


def _matrix_or_expr(expr):
    if isinstance(expr, sp.MatrixBase | list | tuple):
        return sp.Matrix(expr)
    return sp.sympify(expr)


def change_of_variables(
    expr,
    new_coords: Mapping,
    eliminate: Sequence | None = None,
    *,
    inverse: Mapping | None = None,
    simplify: bool = True,
    timeout: float = 5.0,
):
    """Express ``expr`` in new coordinates ``new = g(old)``.

    Shorthand for ``CoordinateChange(new_coords, eliminate, inverse=inverse).to_new(expr)``;
    see :class:`CoordinateChange` for the arguments and for transforming
    vector fields.

    Parameters
    ----------
    expr : sympy expression or sympy.Matrix
        Expression in the old variables.
    new_coords : mapping
        New symbol -> expression in the old variables.
    eliminate : sequence of sympy.Symbol, optional
        Old variables replaced by the new ones (in order).
    inverse : mapping, optional
        Known inverse map (old symbol -> expression in new variables).
    simplify : bool, optional
        Simplify the result (time-bounded).
    timeout : float, optional
        Time limit (s) for each symbolic step.

    Returns
    -------
    sympy expression or sympy.Matrix
        ``expr`` written in the new variables.

    Examples
    --------
    >>> import sympy as sp
    >>> xi, eta, z, k1 = sp.symbols("xi eta z k1")
    >>> phi = -xi**4 - sp.sin(xi) - k1 * xi
    >>> change_of_variables(xi**4 + sp.sin(xi) + eta, {z: eta - phi}, [eta])
    -k1*xi + z
    """
    change = CoordinateChange(new_coords, eliminate, inverse=inverse, timeout=timeout)
    return change.to_new(expr, simplify=simplify)
