"""Checkers for the comparison functions of class K, K-infinity, L and KL (notes 4.2.3).

A function is given as a sympy expression in one variable (two for KL, in the
order ``(s, t)``) or as a vectorised Python callable. Every checker returns a
:class:`ClassCheck` that names the first condition that fails and a witness
point, so a non-example teaches *why* it is not in the class.

How the verdict is reached
--------------------------
* ``phi(0) = 0``, non-negativity and strict monotonicity are tested on a grid
  that is dense near 0 (log-spaced) and uniform up to ``r_max``.
* Continuity: the largest jumps between grid neighbours are bisected; a
  jump that does not shrink with the interval is a discontinuity.
* The limits (``phi -> inf`` for K-infinity, ``phi -> 0`` for L) are taken
  by ``sympy.limit`` for an expression (``method="symbolic"``). For a
  callable they are judged from the values at ``10**k`` (``method="sampling"``):
  a sampled verdict, not a proof.

KL follows the corrected Definition 1 (erratum ``4.2.3-kl-s0``): ``beta(., t)``
is of class K for each ``t >= 0`` and ``beta(s, .)`` is of class L for each
``s > 0``. With ``include_zero_s=True`` the notes' literal ``s >= 0`` is used,
under which no function at all is of class KL (``beta(0, t) = 0`` is not
strictly decreasing).

Examples
--------
>>> import sympy as sp
>>> r = sp.Symbol("r", nonnegative=True)
>>> bool(check_class_K_infinity(r**2)), bool(check_class_K_infinity(r / (1 + r)))
(True, False)
>>> check_class_K_infinity(r / (1 + r)).failed
'unbounded'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core._validate import finite_scalar

__all__ = [
    "ClassCheck",
    "check_class_K",
    "check_class_K_infinity",
    "check_class_L",
    "check_class_KL",
    "classify",
]

_DECADES = np.logspace(0, 12, 13)


@dataclass(frozen=True)
class ClassCheck:
    """Outcome of a comparison-function check; ``bool(check)`` is ``check.holds``.

    Attributes
    ----------
    holds : bool
        Verdict.
    function_class : str
        ``"K"``, ``"K_infinity"``, ``"L"`` or ``"KL"``.
    failed : str or None
        The first condition that fails: ``"finite"``, ``"non-negative"``,
        ``"zero at 0"``, ``"continuous"``, ``"strictly increasing"``,
        ``"strictly decreasing"``, ``"unbounded"`` or ``"tends to 0"``
        (prefixed by ``"beta(., t): "`` or ``"beta(s, .): "`` for KL).
    witness : tuple or None
        Where it fails (e.g. two grid points ``(r1, r2)`` with
        ``phi(r1) >= phi(r2)``), or None.
    method : str
        ``"symbolic"`` when the limits came from sympy, else ``"sampling"``.
    message : str
        One-sentence explanation.

    Examples
    --------
    >>> res = check_class_K(lambda r: np.minimum(r, 1.0))
    >>> res.holds, res.failed
    (False, 'strictly increasing')
    """

    holds: bool
    function_class: str
    failed: str | None
    witness: tuple | None
    method: str
    message: str

    def __bool__(self) -> bool:
        return self.holds


def _as_function(phi, n_args: int, name: str):
    """Return (vectorised numpy callable, sympy expression or None, symbols)."""
    if isinstance(phi, sp.Basic):
        free = sorted(phi.free_symbols, key=lambda s: s.name)
        if len(free) > n_args:
            raise ValueError(
                f"{name} must be an expression in at most {n_args} variable(s), "
                f"got free symbols {free}"
            )
        symbols = list(free) + [sp.Dummy(f"d{i}") for i in range(n_args - len(free))]
        return _vectorised(lambdify(symbols, phi, modules="numpy")), phi, symbols
    if callable(phi):
        return _vectorised(phi), None, None
    raise ValueError(f"{name} must be a sympy expression or a callable, got {type(phi).__name__}")


def _vectorised(fn):
    """``fn`` as a float array function of the broadcast shape of its arguments (no warnings)."""

    def vec(*args):
        with np.errstate(all="ignore"):
            out = fn(*args)
        return np.broadcast_to(np.asarray(out, dtype=float), np.broadcast(*args).shape)

    return vec


def _grid(r_max: float, n: int) -> np.ndarray:
    small = np.logspace(-6, np.log10(r_max), n // 2)
    return np.unique(np.concatenate([[0.0], small, np.linspace(0.0, r_max, n - n // 2)]))


def _fail(cls, failed, witness, method, message):
    return ClassCheck(False, cls, failed, witness, method, message)


def _holds(cls, method, message):
    return ClassCheck(True, cls, None, None, method, message)


def _tail(expr, symbols, index: int, target, sampled) -> tuple[bool, str, object]:
    """Decide whether the function tends to ``target`` as variable ``index`` -> oo.

    Returns ``(verdict, method, limit)``.

    From sympy's limit when ``expr`` is given and sympy finds one (method
    ``"symbolic"``), else ``sampled()`` (method ``"sampling"``, limit None).
    """
    lim = _limit(expr, symbols, index) if expr is not None else None
    if lim is not None:
        return bool(lim == target), "symbolic", lim
    return sampled(), "sampling", None


def _jump(fn, a: float, b: float, tol: float) -> float | None:
    """Bisect [a, b] towards the larger change; return the jump location if it persists."""
    fa, fb = float(fn(np.array(a))), float(fn(np.array(b)))
    for _ in range(60):
        m = 0.5 * (a + b)
        fm = float(fn(np.array(m)))
        if abs(fm - fa) >= abs(fb - fm):
            b, fb = m, fm
        else:
            a, fa = m, fm
        if b - a < 1e-13 * max(1.0, abs(a)):
            break
    return 0.5 * (a + b) if abs(fb - fa) > tol else None


def _check_1d(fn, kind: str, r_max: float, n: int, prefix: str = "", var: str = "r"):
    """Check finite, non-negative, continuous, monotone: (failed, witness, why) or None."""
    r = _grid(r_max, n)
    v = fn(r)
    if not np.all(np.isfinite(v)):
        i = int(np.argmin(np.isfinite(v)))
        return prefix + "finite", (float(r[i]),), f"it is not finite at {var} = {r[i]:.3g}"
    if np.any(v < 0):
        i = int(np.argmin(v))
        return prefix + "non-negative", (float(r[i]),), f"it is negative at {var} = {r[i]:.3g}"
    if kind == "K" and abs(v[0]) > 1e-12:
        return prefix + "zero at 0", (0.0,), f"its value at 0 is {v[0]:.3g}, not 0"
    dv = np.diff(v)
    bad = dv <= 0 if kind == "K" else dv >= 0
    if np.any(bad):
        i = int(np.argmax(bad))
        word = "increasing" if kind == "K" else "decreasing"
        return (
            prefix + f"strictly {word}",
            (float(r[i]), float(r[i + 1])),
            f"it is not strictly {word}: the values at {var} = {r[i]:.4g} and {r[i + 1]:.4g} "
            f"are {v[i]:.8g} and {v[i + 1]:.8g}",
        )
    scale = max(float(np.max(np.abs(v))), 1e-300)
    for i in np.argsort(-np.abs(dv))[:5]:
        loc = _jump(fn, float(r[i]), float(r[i + 1]), 1e-6 * scale)
        if loc is not None:
            return prefix + "continuous", (loc,), f"it jumps near {var} = {loc:.6g}"
    return None


def _slice_failure(slice_of, values, kind: str, r_max: float, n: int, fixed: str):
    """Return the failed KL check of the first slice ``slice_of(v)`` not of ``kind``, or None.

    ``slice_of(v)`` is ``beta`` with the variable ``fixed`` set to ``v``; the
    result names the failed condition and the slice.
    """
    label = "beta(., t)" if fixed == "t" else "beta(s, .)"
    var = "s" if fixed == "t" else "t"
    for v in values:
        bad = _check_1d(slice_of(v), kind, r_max, n, f"{label}: ", var)
        if bad:
            failed, witness, why = bad
            return _fail(
                "KL",
                failed,
                (witness, (fixed, float(v))),
                "sampling",
                f"Not of class KL: for {fixed} = {v:.3g}, {label} {why[3:]}.",
            )
    return None


def _limit(expr, symbols, index: int):
    """Return the limit as the ``index``-th variable -> oo (others positive), or None."""
    var = symbols[index]
    subs = {s: sp.Symbol(f"_v{j}", positive=True) for j, s in enumerate(symbols)}
    e = expr.subs(subs)
    try:
        lim = sp.limit(e, subs[var], sp.oo)
    except (NotImplementedError, ValueError, TypeError):
        return None
    if lim.free_symbols:
        return None
    return lim


def _unbounded_sampled(fn) -> bool:
    v = fn(_DECADES)
    inc = np.diff(v)
    return bool(np.all(np.isfinite(v)) and inc[-1] > 0 and inc[-1] >= 0.5 * inc[-2])


def _to_zero_sampled(fn, v0: float) -> bool:
    v = fn(_DECADES)
    return bool(np.all(np.isfinite(v)) and v[-1] <= 1e-3 * max(v0, 1e-300))


def _check_range(r_max, n_samples):
    r_max = finite_scalar(r_max, "r_max", low=0, low_open=True)
    n = finite_scalar(n_samples, "n_samples", low=20)
    return r_max, int(n)


def check_class_K(phi, *, r_max: float = 10.0, n_samples: int = 400) -> ClassCheck:
    """Check that ``phi`` is of class K: continuous, strictly increasing, ``phi(0) = 0``.

    Parameters
    ----------
    phi : sympy expression in one variable, or callable
        The function on ``[0, inf)``; a callable must accept numpy arrays.
    r_max : float, optional
        Upper end of the sampled interval ``[0, r_max]``.
    n_samples : int, optional
        Number of grid points (at least 20).

    Returns
    -------
    ClassCheck
        The verdict and, for a non-example, the failing condition and a witness.

    Raises
    ------
    ValueError
        For ``phi`` that is neither, or ``r_max <= 0``.

    Examples
    --------
    >>> import sympy as sp
    >>> r = sp.Symbol("r")
    >>> bool(check_class_K(sp.atan(r))), check_class_K(sp.cos(r) - 1).failed
    (True, 'non-negative')
    """
    r_max, n = _check_range(r_max, n_samples)
    fn, _, _ = _as_function(phi, 1, "phi")
    bad = _check_1d(fn, "K", r_max, n)
    if bad:
        failed, witness, why = bad
        return _fail("K", failed, witness, "sampling", f"Not of class K: {why}.")
    return _holds(
        "K",
        "sampling",
        f"Class K on the samples of [0, {r_max:g}]: zero at 0, continuous, strictly increasing.",
    )


def check_class_K_infinity(phi, *, r_max: float = 10.0, n_samples: int = 400) -> ClassCheck:
    """Check that ``phi`` is of class K-infinity: class K and unbounded.

    Parameters
    ----------
    phi, r_max, n_samples
        As in :func:`check_class_K`.

    Returns
    -------
    ClassCheck
        ``method`` is ``"symbolic"`` when ``phi -> inf`` was decided by sympy.

    Examples
    --------
    >>> import sympy as sp
    >>> r = sp.Symbol("r")
    >>> res = check_class_K_infinity(sp.log(1 + r))
    >>> res.holds, res.method
    (True, 'symbolic')
    """
    base = check_class_K(phi, r_max=r_max, n_samples=n_samples)
    if not base:
        return ClassCheck(
            False,
            "K_infinity",
            base.failed,
            base.witness,
            base.method,
            base.message.replace("class K", "class K-infinity"),
        )
    fn, expr, symbols = _as_function(phi, 1, "phi")
    unbounded, method, lim = _tail(expr, symbols, 0, sp.oo, lambda: _unbounded_sampled(fn))
    if not unbounded:
        detail = (
            f"its limit as r -> inf is {lim}"
            if method == "symbolic"
            else "its growth over the decades up to r = 1e12 levels off"
        )
        return _fail(
            "K_infinity", "unbounded", None, method, f"Class K but not K-infinity: {detail}."
        )
    return _holds("K_infinity", method, "Class K-infinity: class K on the samples, and unbounded.")


def check_class_L(phi, *, r_max: float = 10.0, n_samples: int = 400) -> ClassCheck:
    """Check that ``phi`` is of class L: continuous, strictly decreasing, tending to 0.

    Parameters
    ----------
    phi, r_max, n_samples
        As in :func:`check_class_K`.

    Returns
    -------
    ClassCheck

    Examples
    --------
    >>> import sympy as sp
    >>> r = sp.Symbol("r")
    >>> bool(check_class_L(sp.exp(-r))), check_class_L(1 + sp.exp(-r)).failed
    (True, 'tends to 0')
    """
    r_max, n = _check_range(r_max, n_samples)
    fn, expr, symbols = _as_function(phi, 1, "phi")
    bad = _check_1d(fn, "L", r_max, n)
    if bad:
        failed, witness, why = bad
        return _fail("L", failed, witness, "sampling", f"Not of class L: {why}.")
    to_zero, method, lim = _tail(
        expr, symbols, 0, 0, lambda: _to_zero_sampled(fn, float(fn(np.array(0.0))))
    )
    if not to_zero:
        detail = (
            f"its limit is {lim}" if method == "symbolic" else "its value at r = 1e12 is not small"
        )
        return _fail("L", "tends to 0", None, method, f"Not of class L: {detail}, not 0.")
    return _holds(
        "L", method, "Class L: continuous, strictly decreasing on the samples, tends to 0."
    )


def check_class_KL(
    beta,
    *,
    s_max: float = 10.0,
    t_max: float = 10.0,
    n_slices: int = 12,
    n_samples: int = 200,
    include_zero_s: bool = False,
) -> ClassCheck:
    """Check that ``beta(s, t)`` is of class KL.

    ``beta(., t)`` must be of class K for each ``t >= 0`` and ``beta(s, .)``
    of class L for each ``s > 0`` (the corrected Definition 1, see erratum
    ``4.2.3-kl-s0``); the slices ``t`` and ``s`` are sampled.

    Parameters
    ----------
    beta : sympy expression in (s, t) or callable ``beta(s, t)``
        For an expression the variables are taken in alphabetical order of
        their names (name them e.g. ``s`` and ``t``).
    s_max, t_max : float, optional
        Sampled ranges ``[0, s_max]`` and ``[0, t_max]``.
    n_slices : int, optional
        Number of fixed ``t`` (and fixed ``s``) slices checked, at least 2.
    n_samples : int, optional
        Grid points per slice.
    include_zero_s : bool, optional
        Also require ``beta(0, .)`` to be of class L, as the notes' literal
        "for each ``s >= 0``" does. No function passes then.

    Returns
    -------
    ClassCheck

    Examples
    --------
    >>> import sympy as sp
    >>> s, t = sp.symbols("s t", nonnegative=True)
    >>> bool(check_class_KL(s * sp.exp(-t))), check_class_KL(s * sp.exp(-s * t)).failed
    (True, 'beta(., t): strictly increasing')
    >>> check_class_KL(s * sp.exp(-t), include_zero_s=True).failed
    'beta(s, .): strictly decreasing'
    """
    s_max = finite_scalar(s_max, "s_max", low=0, low_open=True)
    t_max = finite_scalar(t_max, "t_max", low=0, low_open=True)
    n_slices = int(finite_scalar(n_slices, "n_slices", low=2))
    fn, expr, symbols = _as_function(beta, 2, "beta")
    t_slices = np.concatenate([[0.0], np.geomspace(1e-3, t_max, n_slices - 1)])
    s_slices = np.geomspace(1e-3, s_max, n_slices)
    if include_zero_s:
        s_slices = np.concatenate([[0.0], s_slices])
    failure = _slice_failure(lambda tv: lambda r: fn(r, tv), t_slices, "K", s_max, n_samples, "t")
    if failure is None:  # (a failed ClassCheck is falsy: compare with None)
        failure = _slice_failure(
            lambda sv: lambda r: fn(sv, r), s_slices, "L", t_max, n_samples, "s"
        )
    if failure is not None:
        return failure
    late = []  # sampling: the first slice beta(s, .) that does not tend to 0

    def sampled() -> bool:
        late.extend(
            sv
            for sv in s_slices[s_slices > 0]
            if not _to_zero_sampled(lambda r, sv=sv: fn(sv, r), float(fn(sv, 0.0)))
        )
        return not late

    to_zero, method, lim = _tail(expr, symbols, 1, 0, sampled)
    if not to_zero:
        witness, message = (
            (None, f"beta(s, t) tends to {lim} as t -> inf")
            if method == "symbolic"
            else ((("s", float(late[0])),), f"beta({late[0]:.3g}, t) does not tend to 0")
        )
        return _fail(
            "KL", "beta(s, .): tends to 0", witness, method, f"Not of class KL: {message}."
        )
    return _holds(
        "KL", method, "Class KL on the sampled slices: K in s for each t, L in t for each s > 0."
    )


def classify(phi: Callable | sp.Basic, **kwargs) -> dict[str, bool]:
    """Return which of the classes K, K-infinity and L a one-variable ``phi`` belongs to.

    Parameters
    ----------
    phi : sympy expression or callable
        As in :func:`check_class_K`.
    **kwargs
        Passed to the checkers (``r_max``, ``n_samples``).

    Returns
    -------
    dict
        ``{"K": bool, "K_infinity": bool, "L": bool}``.

    Examples
    --------
    >>> import sympy as sp
    >>> r = sp.Symbol("r")
    >>> classify(1 / (1 + r))
    {'K': False, 'K_infinity': False, 'L': True}
    """
    return {
        "K": check_class_K(phi, **kwargs).holds,
        "K_infinity": check_class_K_infinity(phi, **kwargs).holds,
        "L": check_class_L(phi, **kwargs).holds,
    }
