"""Qualitative analysis of autonomous systems: equilibria, their type, LaSalle's invariance.

* :func:`equilibria` - every equilibrium in a box: ``sympy.solve`` under a time limit
  where it finishes, Newton's method from a grid of starting points otherwise (and for
  periodic right-hand sides, whose symbolic solutions cover one period only);
  deduplicated.
* :func:`classify` - Lyapunov's indirect method at one equilibrium: hyperbolic or not,
  the type in the plane (node, focus, saddle, centre-or-inconclusive), the
  eigenvalues, and the theorem that gives the conclusion.
* :func:`lasalle` - the set ``{Vdot = 0}`` and the largest invariant set in it, by
  repeated Lie derivatives restricted to the set (the steps are kept), with the
  conditions under which LaSalle's theorem applies.

Systems are a :class:`nlctrl_helpers.core.systems.SymbolicSystem` or an ``(f, states)``
pair; parameters take the system's defaults unless ``params`` gives them, and inputs are
held at ``u_eq`` (zeros by default).

Examples
--------
>>> import sympy as sp
>>> x = sp.Symbol("x")
>>> classify((-(x**3), [x]), [0.0]).stability
'inconclusive'
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core._validate import positive
from nlctrl_helpers.core.lyapunov import (
    check_definite,
    jacobian_at,
    lie_derivative,
    numeric_setup,
    parse_region,
)
from nlctrl_helpers.core.symbolic import run_bounded

__all__ = [
    "Equilibria",
    "equilibria",
    "Classification",
    "classify",
    "LaSalleResult",
    "lasalle",
]

_PERIODIC = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)


_WARM = []


def _warm_solver() -> None:
    """Run a tiny ``sympy.solve`` once in this process.

    sympy loads and caches much of its solver machinery on the first call (~0.3 s); the
    bounded solves run in forked children, which start from this process's memory, so
    without this every one of them would pay that cost again.
    """
    if not _WARM:
        z = sp.Symbol("z")
        sp.solve([sp.sin(z), sp.Symbol("w") - z**2], dict=True, check=False)
        _WARM.append(True)


def _solve_once(equations, unknowns):
    """Yield sympy's solutions (``check=False``: the callers verify them, much faster)."""
    yield "solve", sp.solve(equations, unknowns, dict=True, check=False)


def _rationalise(expr):
    """Replace every Float by the Rational of its decimal form (cheap, unlike nsimplify)."""
    return expr.xreplace({a: sp.Rational(str(a)) for a in expr.atoms(sp.Float)})


# --------------------------------------------------------------------------- regions
def box_bounds(region, states) -> tuple[np.ndarray, np.ndarray, str]:
    """``(low, high, text)`` from a radius, a ``{state: (lo, hi)}`` mapping or pairs in order."""
    if region is None:
        region = 10.0
    if isinstance(region, Sequence) and not isinstance(region, str):
        pairs = list(region)
        if len(pairs) != len(states) or not all(np.ndim(p) == 1 and len(p) == 2 for p in pairs):
            raise ValueError(
                f"region must be a radius, a mapping {{state: (low, high)}} or {len(states)} "
                f"(low, high) pairs in state order, got {region!r}"
            )
        region = dict(zip(states, pairs, strict=True))
    reg = parse_region(region, states)
    return reg.low.copy(), reg.high.copy(), reg.text.replace("ball ||x|| <=", "box |x_i| <=")


def _inside(points, low, high, slack=1e-9) -> np.ndarray:
    span = np.maximum(high - low, 1.0)
    return np.all(
        (points >= (low - slack * span)[:, None]) & (points <= (high + slack * span)[:, None]),
        axis=0,
    )


# --------------------------------------------------------------------------- Newton from a grid
def _grid(low, high, n_grid: int) -> np.ndarray:
    axes = [np.linspace(lo, hi, n_grid) for lo, hi in zip(low, high, strict=True)]
    # a small irrational offset keeps starting points off symmetry lines (where J is singular)
    mesh = np.array(np.meshgrid(*axes, indexing="ij")).reshape(len(low), -1)
    shift = 0.0137 * (high - low)[:, None] / max(n_grid - 1, 1)
    return mesh + shift


def _newton(fn, jac, X, low, high, n_iter: int = 60):
    """Damped Gauss-Newton on every column of ``X`` at once; returns the final columns."""
    span = (high - low)[:, None]
    with np.errstate(all="ignore"):
        for _ in range(n_iter):
            F = np.asarray(fn(X), dtype=float)  # (k, m)
            J = np.asarray(jac(X), dtype=float)  # (k, n, m)
            Jm = np.moveaxis(J, -1, 0)  # (m, k, n)
            try:
                if Jm.shape[1] != Jm.shape[2]:
                    raise np.linalg.LinAlgError
                step = np.linalg.solve(Jm, F.T[:, :, None])[:, :, 0].T
            except np.linalg.LinAlgError:
                step = np.einsum("mnk,km->nm", np.linalg.pinv(Jm), F)
            step = np.where(np.isfinite(step), step, 0.0)
            # at most a quarter of the box per iteration, so starts stay near their basin
            scale = np.maximum(1.0, np.max(np.abs(step) / (0.25 * span), axis=0))
            X = X - step / scale
            if np.all(~np.isfinite(F) | (np.abs(step) <= 1e-14 * (1 + np.abs(X)))):
                break
    return X


def _vectorised(states, exprs):
    """``g(X)`` for ``X`` of shape (n, m), returning shape (len(exprs), m) (broadcast)."""
    raw = lambdify(list(states), list(exprs), modules="numpy")

    def g(X):
        m = X.shape[1]
        return np.array([np.broadcast_to(np.asarray(v, dtype=float), (m,)) for v in raw(*X)])

    return g


def _numeric_zeros(exprs, states, low, high, n_grid: int, tol: float):
    """Return the common zeros of ``exprs`` in the box (Newton from a grid), shape (n, k)."""
    n = len(states)
    fn = _vectorised(states, exprs)
    jac_exprs = sp.Matrix(exprs).jacobian(sp.Matrix(states))
    jflat = _vectorised(states, list(jac_exprs))

    def jac(X):
        return jflat(X).reshape(len(exprs), n, X.shape[1])

    X = _newton(fn, jac, _grid(low, high, n_grid), low, high)
    with np.errstate(all="ignore"):
        F = np.asarray(fn(X), dtype=float)
    scale = 1.0 + np.max(np.abs(X), axis=0)
    ok = np.all(np.isfinite(X), axis=0) & (np.max(np.abs(F), axis=0) <= tol * scale)
    ok &= _inside(X, low, high)
    return X[:, ok]


def _dedupe(points: np.ndarray, span: float, exact: list) -> tuple[np.ndarray, list]:
    keep, kept_exact = [], []
    tol = 1e-6 * max(span, 1.0)
    for j in range(points.shape[1]):
        p = points[:, j]
        if all(np.max(np.abs(p - q)) > tol for q in keep):
            keep.append(p)
            kept_exact.append(exact[j])
    if not keep:
        return np.zeros((points.shape[0], 0)), []
    order = np.lexsort(np.array(keep).T[::-1])
    return np.array(keep).T[:, order], [kept_exact[i] for i in order]


# --------------------------------------------------------------------------- equilibria
@dataclass(frozen=True)
class Equilibria:
    """Outcome of :func:`equilibria`; iterating gives the points (arrays of shape (n,)).

    Attributes
    ----------
    points : numpy.ndarray, shape (n, k)
        The isolated equilibria found in the box, one per column, sorted.
    exact : list
        Per point, the exact sympy values (a tuple) when ``sympy.solve`` found it, else None.
    continua : list of dict
        Non-isolated solution families ``{state: expression}`` from ``sympy.solve`` (a
        curve or surface of equilibria); not in ``points``.
    complete : bool
        True when the list is proved complete in the box: a polynomial (or rational)
        system that ``sympy.solve`` solved within the time limit.
    method : str
        ``"symbolic"``, ``"symbolic+numeric"`` or ``"numeric"``.
    region : str
        The box searched.
    message : str
        What was done.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> eq = equilibria(([y, x - x**3], [x, y]), 3)
    >>> eq.points[0].tolist(), eq.complete
    ([-1.0, 0.0, 1.0], True)
    """

    points: np.ndarray
    exact: list
    continua: list
    complete: bool
    method: str
    region: str
    message: str

    def __len__(self) -> int:
        return self.points.shape[1]

    def __iter__(self):
        return iter(self.points.T)

    def __getitem__(self, i) -> np.ndarray:
        return self.points[:, i]

    def __str__(self) -> str:
        return self.message


def _is_rational_system(f, states) -> bool:
    return all(sp.together(e).as_numer_denom()[0].is_polynomial(*states) for e in f) and all(
        sp.together(e).as_numer_denom()[1].is_polynomial(*states) for e in f
    )


def equilibria(
    system,
    region=None,
    *,
    params: Mapping | None = None,
    u_eq=None,
    timeout: float = 5.0,
    n_grid: int | None = None,
    tol: float = 1e-9,
) -> Equilibria:
    """Find the equilibria ``f(x) = 0`` of a continuous-time system in a box.

    First ``sympy.solve`` runs in a child process for at most ``timeout`` seconds.
    For a polynomial or rational system that finishes, its real isolated solutions are
    the complete answer. Otherwise (it timed out, or ``f`` has periodic terms such as
    ``sin``, for which ``solve`` returns one period only), damped Newton iterations run
    from a grid of starting points in the box, and the roots are merged with the
    symbolic ones and deduplicated.

    Parameters
    ----------
    system : SymbolicSystem or (f, states) pair
        A continuous-time system.
    region : float, mapping or sequence of pairs, optional
        The box: a half-width ``r`` (``|x_i| <= r``, default 10), ``{state: (low,
        high)}``, or one ``(low, high)`` pair per state in order.
    params : mapping, optional
        Parameter values by name (a system's defaults fill the rest).
    u_eq : array_like, optional
        Constant input of a system with inputs (zeros by default).
    timeout : float, optional
        Time limit of ``sympy.solve`` in seconds.
    n_grid : int, optional
        Starting points per axis of the Newton grid (default ``max(3, 600**(1/n))``).
    tol : float, optional
        Largest accepted ``|f(x)|`` of a numeric root, relative to ``1 + |x|``.

    Returns
    -------
    Equilibria
        The points (shape (n, k)), whether the list is proved complete, and how found.

    Raises
    ------
    ValueError
        For a discrete-time system, a bad region, or a parameter without a value.

    Examples
    --------
    Khalil, Example 2.1 (pendulum with friction, ``k/m = 0.5``): equilibria at
    ``(n pi, 0)``.

    >>> import sympy as sp
    >>> x1, x2 = sp.symbols("x1 x2")
    >>> eq = equilibria(([x2, -sp.sin(x1) - 0.5 * x2], [x1, x2]), [(-7, 7), (-2, 2)])
    >>> [round(float(v / sp.pi.evalf()), 6) for v in eq.points[0]]
    [-2.0, -1.0, 0.0, 1.0, 2.0]
    """
    f, states, kind, _ = numeric_setup(system, params, u_eq, 0.0)
    if kind != "continuous":
        raise ValueError("equilibria needs a continuous-time system (x' = f(x))")
    n = len(states)
    low, high, text = box_bounds(region, states)
    timeout = positive(timeout, "timeout")
    tol = positive(tol, "tol")
    if n_grid is None:
        n_grid = max(3, int(round(600 ** (1.0 / n))))
    n_grid = int(n_grid)
    if n_grid < 2:
        raise ValueError(f"n_grid must be >= 2, got {n_grid}")
    # exact rationals where the numbers are floats that are really integers / simple ratios
    f_exact = sp.Matrix([_rationalise(e) for e in f])
    rational = _is_rational_system(f_exact, states)
    periodic = any(e.has(*_PERIODIC) for e in f_exact)

    _warm_solver()
    items, finished, error = run_bounded(_solve_once, (list(f_exact), list(states)), timeout)
    sym_points, sym_exact, continua = [], [], []
    if finished and error is None and items:
        for sol in items[0][1]:
            values = [sol.get(s, s) for s in states]
            if any(sp.sympify(v).free_symbols & set(states) for v in values):
                continua.append({s: sol.get(s, s) for s in states})
                continue
            num = [complex(sp.N(v, 30)) for v in values]
            at = dict(zip(states, values, strict=True))
            try:
                gap = max(abs(complex(sp.N(e.xreplace(at), 30))) for e in f_exact)
            except (TypeError, ValueError, ZeroDivisionError):
                continue  # e.g. a zero denominator: not a solution
            if not gap <= 1e-20 * (1 + max(abs(c) for c in num)):
                continue
            if all(abs(c.imag) <= 1e-12 * max(1.0, abs(c)) for c in num):
                sym_points.append([c.real for c in num])
                sym_exact.append(tuple(values))
    symbolic_ok = finished and error is None
    pts = np.array(sym_points, dtype=float).T.reshape(n, -1)
    inside = _inside(pts, low, high)
    pts = pts[:, inside]
    exact = [e for e, ok in zip(sym_exact, inside, strict=True) if ok]
    # Newton always runs: sympy.solve can return fewer roots than there are (periodic
    # terms: one period; some high-degree polynomial systems: none at all)
    span = float(np.max(high - low))
    num = _numeric_zeros(list(f), states, low, high, n_grid, tol)
    num = _dedupe(num, span, [None] * num.shape[1])[0]
    extra = [
        j
        for j in range(num.shape[1])
        if all(np.max(np.abs(num[:, j] - q)) > 1e-6 * max(span, 1.0) for q in pts.T)
    ]
    complete = bool(symbolic_ok and rational and not continua and not extra)
    pts = np.hstack([pts, num[:, extra]])
    exact = exact + [None] * len(extra)
    if complete:
        method = "symbolic"
        how = (
            "sympy.solve (polynomial/rational system: the list is complete), confirmed by "
            f"Newton's method from a {n_grid}^{n} grid"
        )
    else:
        method = (
            "symbolic+numeric"
            if symbolic_ok and exact and any(e is not None for e in exact)
            else "numeric"
        )
        if not symbolic_ok:
            reason = f"sympy.solve did not finish in {timeout:g} s" if error is None else error
        elif continua:
            reason = "sympy.solve found non-isolated equilibria"
        elif periodic:
            reason = "sympy.solve covers one period of the periodic terms"
        elif rational:
            reason = f"sympy.solve missed {len(extra)} root(s) that Newton's method found"
        else:
            reason = "the system is not polynomial"
        how = (
            f"{reason}; Newton's method from a {n_grid}^{n} grid (evidence, not a proof that "
            "none is missed)"
        )
    pts, exact = _dedupe(pts, float(np.max(high - low)), exact)
    listed = ", ".join("(" + ", ".join(f"{v:.6g}" for v in p) + ")" for p in pts.T) or "none"
    message = f"{pts.shape[1]} equilibria in the {text}: {listed}; by {how}"
    if continua:
        message += f"; non-isolated families: {continua}"
    return Equilibria(pts, exact, continua, complete, method, text, message)


# --------------------------------------------------------------------------- classification
_INDIRECT = "Lyapunov's indirect method (Khalil, Theorem 4.7)"
_HARTMAN = (
    "Hartman-Grobman (Khalil, Section 2.3): near a hyperbolic equilibrium the portrait is "
    "that of the linearisation"
)


@dataclass(frozen=True)
class Classification:
    """Outcome of :func:`classify`.

    Attributes
    ----------
    point : numpy.ndarray, shape (n,)
    A : numpy.ndarray, shape (n, n)
        The Jacobian there.
    eigenvalues : numpy.ndarray
        Eigenvalues of ``A``, sorted by real part.
    hyperbolic : bool
        No eigenvalue on the imaginary axis (within ``tol``).
    type : str
        In the plane: ``"stable node"``, ``"unstable node"``, ``"stable focus"``,
        ``"unstable focus"``, ``"saddle"``, ``"centre or inconclusive"`` or
        ``"non-hyperbolic"``; in higher dimension ``"sink"``, ``"source"``,
        ``"saddle"`` or ``"non-hyperbolic"``.
    stability : {"asymptotically stable", "unstable", "inconclusive"}
        What the linearisation proves about the nonlinear system.
    theorem : str
        The result the conclusion rests on.
    message : str

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> c = classify((x**3, [x]), [0.0])
    >>> c.hyperbolic, c.type
    (False, 'non-hyperbolic')
    """

    point: np.ndarray
    A: np.ndarray
    eigenvalues: np.ndarray
    hyperbolic: bool
    type: str
    stability: str
    theorem: str
    message: str

    def __str__(self) -> str:
        return self.message


def _fmt_eigs(ev) -> str:
    out = []
    for v in ev:
        if abs(v.imag) <= 1e-12 * max(1.0, abs(v)):
            out.append(f"{v.real:.4g}")
        else:
            out.append(f"{v.real:.4g}{v.imag:+.4g}j")
    return "[" + ", ".join(out) + "]"


def classify(
    system, point, *, params: Mapping | None = None, u_eq=None, tol: float = 1e-9
) -> Classification:
    """Classify an equilibrium by its linearisation (Lyapunov's indirect method).

    The Jacobian ``A`` at ``point`` is computed after checking that ``point`` is an
    equilibrium. All eigenvalues with negative real part: asymptotically stable; one
    with positive real part: unstable (Khalil, Theorem 4.7). An eigenvalue on the
    imaginary axis (``|Re| <= tol * max(1, |lambda|)``) leaves the question open: the
    linearisation cannot decide (``x' = -x^3`` and ``x' = x^3`` both give ``A = 0``) and a
    Lyapunov function or centre-manifold argument is needed. In the plane the type
    follows Khalil, Section 2.1 (node, focus, saddle, centre).

    Parameters
    ----------
    system : SymbolicSystem or (f, states) pair
        A continuous-time system.
    point : array_like, shape (n,)
        The equilibrium.
    params : mapping, optional
        Parameter values by name.
    u_eq : array_like, optional
        Constant input (zeros by default).
    tol : float, optional
        Relative tolerance for an eigenvalue to count as on the imaginary axis, and of
        the equilibrium check.

    Returns
    -------
    Classification

    Raises
    ------
    ValueError
        When ``point`` is not an equilibrium, has the wrong shape, or a parameter has
        no value.

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2 = sp.symbols("x1 x2")
    >>> pend = ([x2, -sp.sin(x1) - 0.5 * x2], [x1, x2])
    >>> classify(pend, [0, 0]).type, classify(pend, [float(sp.pi), 0]).type
    ('stable focus', 'saddle')
    """
    tol = positive(tol, "tol")
    A = jacobian_at(system, point, params, u_eq=u_eq, tol=max(tol, 1e-8))
    point = np.asarray(point, dtype=float)
    ev = np.linalg.eigvals(A)
    ev = ev[np.lexsort((ev.imag, ev.real))]
    n = A.shape[0]
    size = max(1.0, float(np.max(np.abs(ev))) if ev.size else 1.0)
    on_axis = np.abs(ev.real) <= tol * size
    neg, pos = (ev.real < 0) & ~on_axis, (ev.real > 0) & ~on_axis
    hyperbolic = not bool(np.any(on_axis))
    complex_pair = bool(np.any(np.abs(ev.imag) > tol * size))
    if np.any(pos):
        stability = "unstable"
    elif hyperbolic:
        stability = "asymptotically stable"
    else:
        stability = "inconclusive"
    if not hyperbolic:
        if n == 2 and np.all(on_axis) and complex_pair:
            kind = "centre or inconclusive"
        else:
            kind = "non-hyperbolic"
    elif n == 2:
        if np.any(neg) and np.any(pos):
            kind = "saddle"
        else:
            side = "stable" if np.all(neg) else "unstable"
            kind = f"{side} {'focus' if complex_pair else 'node'}"
    else:
        kind = "sink" if np.all(neg) else ("source" if np.all(pos) else "saddle")
    if stability == "inconclusive":
        theorem = (
            f"{_INDIRECT}: an eigenvalue on the imaginary axis, so the linearisation is "
            "inconclusive; use a Lyapunov function (direct method) or the centre manifold"
        )
        if kind == "centre or inconclusive":
            theorem += "; a linear centre may be a centre, a stable or an unstable focus"
    elif stability == "unstable":
        theorem = f"{_INDIRECT}: an eigenvalue with positive real part"
        if not hyperbolic:
            theorem += " (unstable although not hyperbolic)"
    else:
        theorem = f"{_INDIRECT}: every eigenvalue has negative real part"
    if hyperbolic and n == 2:
        theorem += f"; the type by {_HARTMAN}"
    where = "(" + ", ".join(f"{v:.4g}" for v in point) + ")"
    message = f"{where}: {kind}, {stability}; eigenvalues {_fmt_eigs(ev)}; {theorem}"
    return Classification(point, A, ev, hyperbolic, kind, stability, theorem, message)


# --------------------------------------------------------------------------- LaSalle
@dataclass(frozen=True)
class LaSalleResult:
    """Outcome of :func:`lasalle`.

    Attributes
    ----------
    vdot : sympy expression
        ``Vdot`` along the system, simplified.
    semidefinite : DefinitenessCheck
        The check that ``Vdot <= 0`` on the region.
    zero_set : list of sympy expressions
        Equations whose common zeros form ``E = {Vdot = 0}`` (the factors of ``Vdot``
        that can vanish).
    invariant_equations : list of sympy expressions or None
        Equations whose common zeros form the largest invariant set ``M`` in ``E``
        (None when the symbolic search did not finish).
    points : numpy.ndarray, shape (n, k)
        The isolated points of ``M`` in the region (numeric).
    only_origin : bool or None
        ``M`` inside the region is the origin alone (None if not decided).
    level : float or None
        A level ``c`` with ``{V <= c}`` (the component of the origin) inside the region:
        sampled minimum of ``V`` on the region's boundary; ``{V < c}`` is then bounded
        and positively invariant (as ``Vdot <= 0``).
    applies : bool
        Autonomous system, ``Vdot <= 0`` on the region, and a level ``c > 0`` found.
    steps : list of str
        The derivation, one line per step.
    simulation : str
        The numeric check (simulations from the level set, their final distance to M).
    conclusion : str

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2 = sp.symbols("x1 x2")
    >>> res = lasalle((1 - sp.cos(x1)) + x2**2 / 2, ([x2, -sp.sin(x1) - x2], [x1, x2]),
    ...               [(-3, 3), (-3, 3)])
    >>> res.only_origin, res.applies
    (True, True)
    """

    vdot: object
    semidefinite: object
    zero_set: list
    invariant_equations: list | None
    points: np.ndarray
    only_origin: bool | None
    level: float | None
    applies: bool
    steps: list = field(default_factory=list)
    simulation: str = ""
    conclusion: str = ""

    def __str__(self) -> str:
        return "\n".join([*self.steps, self.conclusion])


def _factors_that_vanish(expr, states) -> list:
    """Return the factors of ``expr`` that can be 0 (no nonzero constants, no powers)."""
    expr = sp.factor(sp.simplify(expr))
    out = []
    for fac in sp.Mul.make_args(expr):
        base = fac.base if fac.is_Pow and fac.exp.is_positive else fac
        if not base.free_symbols & set(states):
            continue
        if base.is_positive or (
            base.xreplace({s: sp.Dummy(real=True) for s in states}).is_positive
        ):
            continue
        out.append(base)
    return out


def _normalise(expr, states):
    """``expr`` without constant factors and repeated powers, with a positive sign."""
    kept = []
    for fac in sp.Mul.make_args(sp.factor(expr)):
        base = fac.base if fac.is_Pow and fac.exp.is_positive else fac
        if base.free_symbols & set(states):
            kept.append(base)
    out = sp.Mul(*kept)
    return -out if out.could_extract_minus_sign() else out


def _restricted(expr, sol):
    return sp.simplify(expr.xreplace(sol)) if sol else sp.simplify(expr)


def _lasalle_branches(equations, f, states, timeout, steps, max_rounds):
    """Grow ``equations`` by Lie derivatives until the set is invariant; returns them or None."""
    eqs = list(equations)
    for round_ in range(max_rounds):
        items, finished, error = run_bounded(_solve_once, (eqs, list(states)), timeout)
        if not finished or error is not None or not items:
            steps.append(f"step {round_ + 2}: sympy.solve did not finish ({error or 'time limit'})")
            return None
        branches = items[0][1]
        new = []
        for sol in branches:
            for g in eqs:
                dg = _restricted(
                    sum(sp.diff(g, s) * fi for s, fi in zip(states, f, strict=True)), sol
                )
                if dg != 0 and all(sp.simplify(_normalise(dg, states) - h) != 0 for h in new + eqs):
                    new.append(_normalise(dg, states))
        shown = "; ".join(str(b) for b in branches) or "empty"
        if not new:
            steps.append(
                f"step {round_ + 2}: on {{{', '.join(f'{g} = 0' for g in eqs)}}} (solutions "
                f"{shown}) every d/dt of the equations vanishes: the set is invariant"
            )
            return eqs
        steps.append(
            f"step {round_ + 2}: staying in {{{', '.join(f'{g} = 0' for g in eqs)}}} (solutions "
            f"{shown}) needs also {', '.join(f'{h} = 0' for h in new)}"
        )
        eqs = eqs + new
    steps.append(f"stopped after {max_rounds} rounds without an invariant set")
    return None


def _origin_level_set(Vnum, low, high, rng):
    """``(c, in_component)``: c = sampled min of V on the box boundary; a membership test.

    ``in_component(X)`` tells which columns of ``X`` lie in the connected component of
    ``{V < c}`` that contains the origin, found by labelling a grid (n <= 3); for larger
    n it tests ``V < c`` only.
    """
    from scipy import ndimage

    n = low.size
    m = 4000
    bnd = low[:, None] + (high - low)[:, None] * rng.random((n, m))
    face, side = rng.integers(0, n, m), rng.integers(0, 2, m)
    bnd[face, np.arange(m)] = np.where(side == 1, high[face], low[face])
    with np.errstate(all="ignore"):
        c = float(np.nanmin(Vnum(bnd)[0]))
    if not (np.isfinite(c) and c > 0) or np.any(low > 0) or np.any(high < 0):
        return None, lambda X: np.zeros(X.shape[1], bool)
    if n > 3:
        return c, lambda X: Vnum(X)[0] < c
    k = {1: 4001, 2: 401, 3: 81}[n]
    axes = [np.linspace(lo, hi, k) for lo, hi in zip(low, high, strict=True)]
    mesh = np.array(np.meshgrid(*axes, indexing="ij")).reshape(n, -1)
    with np.errstate(all="ignore"):
        below = (Vnum(mesh)[0] < c).reshape((k,) * n)
    labels, _ = ndimage.label(below)

    def cell(X):
        idx = np.rint((X - low[:, None]) / (high - low)[:, None] * (k - 1)).astype(int)
        return tuple(np.clip(idx, 0, k - 1))

    origin_label = labels[cell(np.zeros((n, 1)))][0]

    def in_component(X):
        if origin_label == 0:
            return np.zeros(X.shape[1], bool)
        return (labels[cell(X)] == origin_label) & (Vnum(X)[0] < c)

    return c, in_component


def lasalle(
    V,
    system,
    region=None,
    *,
    params: Mapping | None = None,
    timeout: float = 5.0,
    t_final: float = 40.0,
    n_sim: int = 24,
    seed: int = 0,
) -> LaSalleResult:
    """LaSalle's invariance principle for ``V`` along an autonomous system.

    Steps (Khalil, Theorem 4.4 and Corollary 4.1): (1) ``Vdot`` is simplified and
    checked to be negative semi-definite on the region; (2) ``E = {Vdot = 0}`` is
    written as the factors of ``Vdot`` that can vanish; (3) a trajectory staying in
    ``E`` must keep every equation at 0, so the time derivatives of the equations,
    restricted to their solution set (``sympy.solve`` under a time limit), are added
    until nothing new appears: the result is the largest invariant set ``M`` in ``E``;
    (4) its points in the region are found numerically (Newton from a grid, so periodic
    copies such as ``x1 = 2 pi`` appear); (5) a level ``c`` with ``{V <= c}`` inside the
    region gives the compact positively invariant set the theorem needs; (6)
    trajectories from that set are simulated as a numeric check.

    Parameters
    ----------
    V : sympy expression
        The function, of the states.
    system : SymbolicSystem or (f, states) pair
        An autonomous continuous-time system (inputs held at 0).
    region : float, mapping or sequence of pairs, optional
        The box analysed (as in :func:`equilibria`; default half-width 10).
    params : mapping, optional
        Parameter values by name (a system's defaults fill the rest).
    timeout : float, optional
        Time limit per ``sympy.solve`` call.
    t_final : float, optional
        Horizon of the numeric check.
    n_sim : int, optional
        Number of simulated trajectories (0 skips the check).
    seed : int, optional
        Seed of the sampling.

    Returns
    -------
    LaSalleResult

    Raises
    ------
    ValueError
        For a discrete-time system or a parameter without a value.

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2 = sp.symbols("x1 x2")
    >>> res = lasalle(x1**2 + x2**2, ([x2, -x1 - x2**3], [x1, x2]), 2)
    >>> [str(e) for e in res.invariant_equations], res.only_origin
    (['x2', 'x1'], True)
    """
    from nlctrl_helpers.core.simulation import simulate_batch
    from nlctrl_helpers.core.systems import SymbolicSystem

    f, states, kind, _ = numeric_setup(system, params, None, 0.0)
    if kind != "continuous":
        raise ValueError("lasalle needs a continuous-time system")
    f = sp.Matrix([_rationalise(e) for e in f])
    V = sp.sympify(V)
    if V.free_symbols - set(states):
        raise ValueError(
            f"V must depend on the states only, it also has {V.free_symbols - set(states)}"
        )
    low, high, text = box_bounds(region, states)
    time_sym = getattr(system, "time", None)
    autonomous = time_sym is None or not any(e.has(time_sym) for e in getattr(system, "rhs", f))
    steps = []
    vdot = sp.simplify(lie_derivative(V, (f, list(states))))
    steps.append(f"step 1: Vdot = {vdot}")  # step k is line k - 1 below
    region_map = {s: (lo, hi) for s, lo, hi in zip(states, low, high, strict=True)}
    semi = check_definite(vdot, states, "negative_semi", region=region_map)
    steps.append(f"        Vdot <= 0 on the {text}: {'yes' if semi else 'NO'} ({semi.method})")
    zero_set = _factors_that_vanish(vdot, states)
    steps.append(
        "        E = {Vdot = 0} = {" + " or ".join(f"{g} = 0" for g in zero_set) + "}"
        if zero_set
        else "        E = {Vdot = 0} is the whole space"
    )
    invariant = None
    if len(zero_set) == 1:
        invariant = _lasalle_branches(zero_set, f, states, timeout, steps, len(states) + 2)
    elif zero_set:
        steps.append("        several factors: each branch is analysed together")
        invariant = _lasalle_branches(
            [sp.Mul(*zero_set)], f, states, timeout, steps, len(states) + 2
        )
    points = np.zeros((len(states), 0))
    families = False
    if invariant is not None:
        n_grid = max(3, int(round(600 ** (1.0 / len(states)))))
        pts = _numeric_zeros(invariant, states, low, high, n_grid, 1e-9)
        points, _ = _dedupe(pts, float(np.max(high - low)), [None] * pts.shape[1])
        sols = run_bounded(_solve_once, (invariant, list(states)), timeout)[0]
        families = any(
            any(sp.sympify(v).free_symbols & set(states) for v in sol.values())
            or len(sol) < len(states)
            for sol in (sols[0][1] if sols else [])
        )
        listed = ", ".join("(" + ", ".join(f"{v:.4g}" for v in p) + ")" for p in points.T)
        steps.append(
            f"step {len(steps) - 1}: M in the {text}: points {listed or 'none'}"
            + (" (and non-isolated families)" if families else "")
        )
    # compact positively invariant set: {V < c} inside the box, c = min V on its boundary
    rng = np.random.default_rng(seed)
    Vnum = _vectorised(states, [V])
    level, in_component = _origin_level_set(Vnum, low, high, rng)
    only_origin = None
    if level is not None and invariant is not None and not families:
        inside = in_component(points) if points.shape[1] else np.zeros(0, bool)
        near0 = np.max(np.abs(points), axis=0) <= 1e-6 * max(1.0, float(np.max(high - low)))
        only_origin = bool(np.all(near0[inside]) and np.any(near0 & inside))
        points_in = points[:, inside]
    else:
        points_in = points
    if level is not None:
        steps.append(
            f"step {len(steps) - 1}: Omega = the component of {{V < {level:.4g}}} containing "
            f"the origin stays inside the {text} (c = sampled minimum of V on the boundary; "
            "component found on a grid): bounded, and positively invariant as Vdot <= 0"
        )
    applies = bool(autonomous and semi.holds and level is not None)
    simulation = ""
    if n_sim and level is not None:
        sysm = SymbolicSystem(list(states), list(f))
        cand = low[:, None] + (high - low)[:, None] * rng.random((len(states), 50 * n_sim))
        keep = (Vnum(cand)[0] < 0.95 * level) & in_component(cand)
        cand = cand[:, keep][:, :n_sim]
        if cand.shape[1] and points_in.shape[1]:
            tr = simulate_batch(sysm, cand, t_final, method="DP45", n_points=2)
            end = tr.x[:, :, -1]
            gaps = np.linalg.norm(end[:, :, None] - points_in[:, None, :], axis=0)
            simulation = (
                f"{cand.shape[1]} simulations from Omega end within "
                f"{float(np.nanmax(np.min(gaps, axis=1))):.2g} of M at t = {t_final:g}"
            )
            steps.append("check: " + simulation)
    if not autonomous:
        conclusion = (
            "LaSalle's theorem does not apply: the system is not autonomous (use Barbalat's lemma)"
        )
    elif not semi.holds:
        conclusion = (
            f"LaSalle's theorem does not apply: Vdot is not <= 0 on the {text} ({semi.message})"
        )
    elif level is None:
        conclusion = (
            "no bounded level set of V inside the region was found: LaSalle needs a compact "
            "positively invariant set"
        )
    elif only_origin:
        conclusion = (
            f"M in Omega is the origin alone: every solution starting in Omega (the component of "
            f"{{V < {level:.4g}}} containing the origin) tends to the origin, which is "
            "asymptotically stable (Khalil, Corollary 4.1)"
        )
    elif invariant is None:
        conclusion = "the largest invariant set was not found symbolically; see the numeric check"
    else:
        conclusion = (
            f"every solution starting in Omega (the component of {{V < {level:.4g}}} containing "
            f"the origin) approaches M = {{{', '.join(f'{g} = 0' for g in invariant)}}} "
            "(Khalil, Theorem 4.4)"
        )
    return LaSalleResult(
        vdot,
        semi,
        zero_set,
        invariant,
        points,
        only_origin,
        level,
        applies,
        steps,
        simulation,
        conclusion,
    )
