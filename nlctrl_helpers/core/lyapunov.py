"""Lyapunov analysis: derivatives along a system, definiteness, Lyapunov equations.

* :func:`lie_derivative` (continuous time, ``Vdot = grad V . f``) and
  :func:`difference` (discrete time, ``Delta V = V(f(x)) - V(x)``).
* :func:`check_definite` - is an expression (semi-)definite? Returns a
  :class:`DefinitenessCheck` with a symbolic certificate where one is found,
  otherwise a sampling verdict and the worst sample point.
* :func:`solve_continuous_lyapunov` (``A'P + PA = -Q``) and
  :func:`solve_discrete_lyapunov` (``A'PA - P = -Q``), validated, and
  :func:`quadratic_lyapunov` which also builds ``V = x'Px``.
* :func:`jacobian_at` and :func:`decrease_region_estimate` for the
  linearisation-based region where a quadratic ``V`` keeps decreasing: an estimate
  of the region of attraction (also exported as
  ``nlctrl_helpers.region_of_attraction_estimate``).

Systems are duck-typed: anything with ``.states``, ``.rhs`` and ``.kind``
(such as :class:`nlctrl_helpers.core.systems.SymbolicSystem`), or an explicit
``(f, states)`` pair.

Examples
--------
>>> import sympy as sp
>>> x = sp.Symbol("x")
>>> lie_derivative(x**2 / 2, (-(x**3), [x]))
-x**4
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive, square_matrix
from nlctrl_helpers.core.symbolic import (
    SimplifyTimeout,
    bounded_simplify,
    high_precision,
    lambdify_batch,
)

__all__ = [
    "lie_derivative",
    "difference",
    "DefinitenessCheck",
    "check_definite",
    "solve_continuous_lyapunov",
    "solve_discrete_lyapunov",
    "QuadraticLyapunov",
    "quadratic_lyapunov",
    "jacobian_at",
    "RegionEstimate",
    "decrease_region_estimate",
]


# --------------------------------------------------------------------------- systems
def _is_system(obj) -> bool:
    return hasattr(obj, "rhs") and hasattr(obj, "states")


def _looks_like_states(obj) -> bool:
    if isinstance(obj, sp.Symbol):
        return True
    if isinstance(obj, list | tuple | sp.MatrixBase):
        return len(obj) > 0 and all(isinstance(s, sp.Symbol) for s in obj)
    return False


def _state_tuple(states) -> tuple:
    if isinstance(states, sp.Symbol):
        states = (states,)
    states = tuple(states)
    if not states or not all(isinstance(s, sp.Symbol) for s in states):
        raise ValueError(f"states must be a non-empty sequence of sympy Symbols, got {states!r}")
    if len(set(states)) != len(states):
        raise ValueError(f"states contain duplicates: {states}")
    return states


def _column(f) -> sp.Matrix:
    if isinstance(f, sp.MatrixBase):
        return sp.Matrix(list(f))
    if isinstance(f, list | tuple):
        return sp.Matrix([sp.sympify(e) for e in f])
    return sp.Matrix([sp.sympify(f)])


def _resolve_field(system_or_field, states, want: str, caller: str):
    """Return ``(f, states, time, system_or_None)`` from a system or an explicit field."""
    if _is_system(system_or_field):
        system = system_or_field
        if states is not None:
            raise ValueError(
                f"{caller}: states must not be given with a system (it has states {system.states})"
            )
        kind = getattr(system, "kind", "continuous")
        if kind != want:
            other = "difference" if want == "continuous" else "lie_derivative"
            raise ValueError(
                f"{caller} needs a {want}-time system, got a {kind}-time one; "
                f"use {other}(V, system) for {kind} time"
            )
        return (
            _column(system.rhs),
            _state_tuple(system.states),
            getattr(system, "time", None),
            (system),
        )
    f = system_or_field
    if states is None:
        if isinstance(f, tuple) and len(f) == 2 and _looks_like_states(f[1]):
            f, states = f
        else:
            raise ValueError(
                f"{caller}: pass a system, an (f, states) pair, or f together with states="
            )
    states = _state_tuple(states)
    f = _column(f)
    if f.shape[0] != len(states):
        raise ValueError(
            f"{caller}: the field f must have one entry per state ({len(states)}), got {f.shape[0]}"
        )
    return f, states, None, None


def _scalar(V, name: str = "V"):
    if isinstance(V, sp.MatrixBase | list | tuple):
        raise ValueError(f"{name} must be a scalar sympy expression, got {type(V).__name__}")
    return sp.sympify(V)


def lie_derivative(V, system_or_field, states: Sequence | None = None, *, time=None):
    """Time derivative of ``V`` along a continuous-time system: ``Vdot = grad V . f``.

    Parameters
    ----------
    V : sympy expression
        The (candidate) Lyapunov function of the states (and possibly time).
    system_or_field : SymbolicSystem, (f, states) pair, or f
        A continuous-time system (anything with ``.states``, ``.rhs``,
        ``.kind``), an explicit pair ``(f, states)``, or the field ``f`` with
        ``states`` given separately. Inputs and parameters in ``f`` stay symbolic.
    states : sequence of sympy.Symbol, optional
        Needed only when ``system_or_field`` is a bare field.
    time : sympy.Symbol, optional
        Time symbol; if ``V`` depends on it, ``dV/dt`` is added. A system's own
        ``.time`` is used by default.

    Returns
    -------
    sympy expression
        ``sum_i dV/dx_i f_i`` (+ ``dV/dt``), not simplified: compare it with
        :func:`nlctrl_helpers.core.symbolic.check_identity`.

    Raises
    ------
    ValueError
        For a discrete-time system (use :func:`difference`), or when the field
        and states do not match.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> lie_derivative(x**2 / 2, -(x**3), [x])
    -x**4
    """
    V = _scalar(V)
    f, states, sys_time, _ = _resolve_field(system_or_field, states, "continuous", "lie_derivative")
    t = time if time is not None else sys_time
    vdot = sum((sp.diff(V, s) * fi for s, fi in zip(states, f, strict=True)), sp.S.Zero)
    if t is not None and V.has(t):
        vdot += sp.diff(V, t)
    return vdot


def difference(V, system_or_map, states: Sequence | None = None, *, time=None):
    """One-step change of ``V`` along a discrete-time system: ``V(f(x)) - V(x)``.

    Parameters
    ----------
    V : sympy expression
        Function of the states (and possibly the time index).
    system_or_map : SymbolicSystem, (f, states) pair, or f
        A discrete-time system ``x[k+1] = f(k, x, u, p)``, an explicit pair
        ``(f, states)``, or the map ``f`` with ``states`` given separately.
    states : sequence of sympy.Symbol, optional
        Needed only when ``system_or_map`` is a bare map.
    time : sympy.Symbol, optional
        Time index; if ``V`` depends on it, ``k`` becomes ``k + 1`` in
        ``V(f(x))``. A system's own ``.time`` is used by default.

    Returns
    -------
    sympy expression
        ``Delta V`` (not simplified).

    Raises
    ------
    ValueError
        For a continuous-time system (use :func:`lie_derivative`), or when the
        map and states do not match.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> sp.expand(difference(x**2, (x / 2, [x])))
    -3*x**2/4
    """
    V = _scalar(V)
    f, states, sys_time, _ = _resolve_field(system_or_map, states, "discrete", "difference")
    k = time if time is not None else sys_time
    mapping = dict(zip(states, f, strict=True))
    if k is not None and V.has(k):
        mapping[k] = k + 1
    return V.xreplace(mapping) - V


# --------------------------------------------------------------------------- definiteness
_DEFINITE_KINDS = {
    "positive": (1, True),
    "negative": (-1, True),
    "positive_semi": (1, False),
    "negative_semi": (-1, False),
}
_KIND_TEXT = {
    "positive": "positive definite",
    "negative": "negative definite",
    "positive_semi": "positive semi-definite",
    "negative_semi": "negative semi-definite",
}


@dataclass(frozen=True)
class _Region:
    """A ball ``||x|| <= radius`` or a box ``low <= x <= high``."""

    radius: float | None
    low: np.ndarray
    high: np.ndarray
    text: str

    @property
    def is_ball(self) -> bool:
        return self.radius is not None

    @property
    def size(self) -> float:
        if self.is_ball:
            return self.radius
        return float(np.max(np.maximum(np.abs(self.low), np.abs(self.high))))

    @property
    def has_origin(self) -> bool:
        return self.is_ball or bool(np.all((self.low <= 0) & (self.high >= 0)))

    def contains(self, p) -> bool:
        p = np.asarray(p, dtype=float)
        if self.is_ball:
            return float(np.linalg.norm(p)) <= self.radius * (1 + 1e-12)
        return bool(np.all(p >= self.low - 1e-12) and np.all(p <= self.high + 1e-12))

    def reach(self, d) -> float:
        """Largest ``t`` with ``t * d`` in the region (the origin must be inside)."""
        d = np.asarray(d, dtype=float)
        if self.is_ball:
            return self.radius / float(np.linalg.norm(d))
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(d > 0, self.high / d, np.where(d < 0, self.low / d, np.inf))
        return float(np.min(t))


def parse_region(region, states) -> _Region:
    n = len(states)
    if region is None:
        region = 1.0
    if isinstance(region, Mapping):
        by_name = {}
        for key, bounds in region.items():
            name = getattr(key, "name", None) or str(key)
            by_name[name] = bounds
        unknown = set(by_name) - {s.name for s in states}
        if unknown:
            raise ValueError(f"region has entries for non-states {sorted(unknown)}")
        low, high = np.empty(n), np.empty(n)
        for i, s in enumerate(states):
            if s.name not in by_name:
                raise ValueError(f"region must give (low, high) for every state; missing {s}")
            bounds = finite_array(by_name[s.name], f"region[{s}]", shape=(2,))
            if not bounds[0] < bounds[1]:
                raise ValueError(f"region[{s}] must be (low, high) with low < high, got {bounds}")
            low[i], high[i] = bounds
        text = "box " + ", ".join(
            f"{s} in [{lo:g}, {hi:g}]" for s, lo, hi in zip(states, low, high, strict=True)
        )
        return _Region(None, low, high, text)
    r = positive(region, "region (radius)")
    return _Region(r, -r * np.ones(n), r * np.ones(n), f"ball ||x|| <= {r:g}")


def _unit_directions(rng, m: int, n: int) -> np.ndarray:
    d = rng.standard_normal((m, n))
    norms = np.linalg.norm(d, axis=1, keepdims=True)
    norms[norms == 0] = 1.0
    return d / norms


def _region_points(reg: _Region, n_samples: int, rng) -> np.ndarray:
    """Uniform, near-origin (log-spaced radii), boundary and on-axis sample points."""
    n = reg.low.size
    n_uniform = max(n_samples // 2, 1)
    n_special = max(n_samples // 5, 1)
    radii = np.logspace(-6, 0, 13)
    chunks = []
    if reg.is_ball:
        r = reg.radius
        d = _unit_directions(rng, n_uniform, n)
        chunks.append(d * r * rng.random((n_uniform, 1)) ** (1.0 / n))
        chunks.append(_unit_directions(rng, n_special, n) * r)
    else:
        chunks.append(reg.low + (reg.high - reg.low) * rng.random((n_uniform, n)))
        bnd = reg.low + (reg.high - reg.low) * rng.random((n_special, n))
        coord = rng.integers(0, n, n_special)
        side = rng.integers(0, 2, n_special)
        bnd[np.arange(n_special), coord] = np.where(side == 1, reg.high[coord], reg.low[coord])
        chunks.append(bnd)
        if n <= 8:
            corners = np.array(np.meshgrid(*zip(reg.low, reg.high, strict=True))).reshape(n, -1)
            chunks.append(corners.T)
    if reg.has_origin:
        n_dir = max(n_special // radii.size, 1)
        for d in _unit_directions(rng, n_dir, n):
            chunks.append(np.outer(radii * reg.reach(d), d))
        for i in range(n):
            for sign in (1.0, -1.0):
                e = np.zeros(n)
                e[i] = sign
                reach = reg.reach(e)
                if reach > 0:
                    chunks.append(np.outer(radii * reach, e))
    pts = np.vstack(chunks)
    return pts[np.linalg.norm(pts, axis=1) > 0]


@dataclass(frozen=True)
class DefinitenessCheck:
    """Outcome of :func:`check_definite`; ``bool(result)`` is ``result.holds``.

    Attributes
    ----------
    holds : bool
        Verdict.
    kind : str
        ``"positive"``, ``"negative"``, ``"positive_semi"`` or ``"negative_semi"``.
    method : {"symbolic", "sampling"}
        ``"symbolic"`` when the verdict is proved (a certificate, or an exact
        counterexample such as a null vector of the quadratic form);
        ``"sampling"`` when it rests on sample points.
    certificate : str
        What the verdict rests on.
    worst_point : dict or None
        State -> value of the sample with the worst value (a counterexample when
        the check fails); None when no sampling was possible.
    worst_value : float or None
        The expression's value there.
    value_at_origin : sympy expression
        Value at the origin (must be 0).
    region : str
        The region sampled.
    n_points, n_skipped : int
        Sample points used, and skipped because the value was not finite/real.
    message : str
        Human-readable explanation.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> res = check_definite(x**2 + y**2, [x, y])
    >>> bool(res), res.method
    (True, 'symbolic')
    """

    holds: bool
    kind: str
    method: str
    certificate: str
    worst_point: dict | None
    worst_value: float | None
    value_at_origin: object
    region: str
    n_points: int
    n_skipped: int
    message: str

    def __bool__(self) -> bool:
        return self.holds

    def __str__(self) -> str:
        verdict = "holds" if self.holds else "FAILS"
        return f"{_KIND_TEXT[self.kind]}: {verdict} ({self.method}): {self.message}"

    def __repr__(self) -> str:
        return (
            f"DefinitenessCheck(holds={self.holds}, kind={self.kind!r}, "
            f"method={self.method!r}): {self.message}"
        )


def _values_by_name(params) -> dict[str, float]:
    out = {}
    for key, value in dict(params or {}).items():
        name = getattr(key, "name", None) or str(key)
        out[name] = finite_scalar(value, f"params[{name!r}]")
    return out


def _substitute_params(expr, values: dict[str, float]):
    mapping = {s: values[s.name] for s in expr.free_symbols if s.name in values}
    return expr.xreplace({s: sp.Float(v) for s, v in mapping.items()})


def _point_dict(states, p) -> dict:
    return {s: float(v) for s, v in zip(states, p, strict=True)}


def _fmt_point(point: dict) -> str:
    return "(" + ", ".join(f"{k}={v:.4g}" for k, v in point.items()) + ")"


def _quadratic_matrix(poly: sp.Poly, n: int):
    """Symmetric ``M`` with ``poly == x'Mx`` if ``poly`` is a quadratic form, else None."""
    M = sp.zeros(n, n)
    for monom, coeff in poly.terms():
        if sum(monom) != 2:
            return None
        idx = [i for i, e in enumerate(monom) for _ in range(e)]
        i, j = idx
        if i == j:
            M[i, i] = coeff
        else:
            M[i, j] = M[j, i] = coeff / 2
    return M


def _scaled_into(reg: _Region, v) -> np.ndarray | None:
    """Return ``t * v`` (or ``-t * v``) at half the region's reach, or None."""
    v = np.asarray(v, dtype=float)
    if not reg.has_origin or not np.any(v):
        return None
    for d in (v, -v):
        reach = reg.reach(d)
        if reach > 0 and np.isfinite(reach):
            return 0.5 * reach * d
    return None


def _symbolic_decision(expr, states, sign: int, strict: bool, reg: _Region):
    """Try to prove or refute definiteness exactly.

    Returns ``(decision, certificate, point)`` with decision True/False/None.
    """
    n = len(states)
    e = sp.expand(sign * expr) if expr.is_polynomial(*states) else sign * expr
    if strict:
        missing = [s for s in states if not expr.has(s)]
        if missing:
            axis = np.array([1.0 if s == missing[0] else 0.0 for s in states])
            p = _scaled_into(reg, axis)
            if p is not None:
                return (
                    False,
                    f"the expression does not depend on {missing[0]}, so it is 0 along that axis",
                    p,
                )
    if e.is_polynomial(*states):
        poly = sp.Poly(e, *states)
        M = _quadratic_matrix(poly, n)
        if M is not None:
            decision = _quadratic_decision(M, sign, strict, reg)
            if decision[0] is not None:
                return decision
        terms = poly.terms()
        if terms and all(
            all(k % 2 == 0 for k in monom) and sp.sympify(c).is_positive for monom, c in terms
        ):
            pure = all(
                any(monom[i] > 0 and sum(monom) == monom[i] for monom, _ in terms) for i in range(n)
            )
            if not strict:
                return True, "a sum of even monomials with positive coefficients", None
            if pure:
                return (
                    True,
                    "a sum of even monomials with positive coefficients, with a pure power "
                    "of every state",
                    None,
                )
    real = {s: sp.Dummy(s.name, real=True) for s in states}
    if not strict and e.xreplace(real).is_nonnegative:
        return True, "sympy's assumptions show it is >= 0 for all real states", None
    if strict and n == 1:
        nonzero = {states[0]: sp.Dummy(states[0].name, real=True, nonzero=True)}
        if e.xreplace(nonzero).is_positive:
            return True, "sympy's assumptions show it is > 0 for every real nonzero state", None
    return None, "", None


def _quadratic_decision(M: sp.Matrix, sign: int, strict: bool, reg: _Region):
    """Decide definiteness of ``x'Mx`` given ``sign * M`` (sign-adjusted to "positive")."""
    want = ("positive" if sign > 0 else "negative") + (" definite" if strict else " semi-definite")
    original = sign * M
    if M.free_symbols:
        ok = M.is_positive_definite if strict else M.is_positive_semidefinite
        if ok:
            return True, f"a quadratic form x'Mx with M = {original.tolist()} {want} (sympy)", None
        return None, "", None
    lam, vecs = np.linalg.eigh(np.array(M.evalf(), dtype=float))
    tol = 1e-12 * max(1.0, float(np.max(np.abs(lam))))
    exact = all(entry.is_Rational for entry in M)
    shown = np.sort(sign * lam)
    text = f"a quadratic form x'Mx, eigenvalues of M {np.array2string(shown, precision=4)}"
    if exact:
        is_pd, is_psd = bool(M.is_positive_definite), bool(M.is_positive_semidefinite)
    else:
        is_pd, is_psd = bool(lam[0] > tol), bool(lam[0] >= -tol)
    if (strict and is_pd) or (not strict and is_psd):
        return True, f"{text}: M is {want}", None
    if not is_psd:
        bad = "a negative" if sign > 0 else "a positive"
        return False, f"{text}: M has {bad} eigenvalue", _scaled_into(reg, vecs[:, 0])
    # semi-definite but singular, and strict was asked
    null = M.nullspace() if exact else []
    v = np.array(null[0], dtype=float).ravel() if null else vecs[:, 0]
    return False, f"{text}: M is singular, x'Mx = 0 along {np.round(v, 6)}", _scaled_into(reg, v)


def _refine_on_shells(num_fn, pts, sv, reg: _Region, rng):
    """Minimise the value on spheres through the lowest samples; return (point, value, scale)."""
    from scipy.optimize import minimize

    norms = np.linalg.norm(pts, axis=1)
    far = norms >= 0.25 * reg.size
    if not np.any(far):
        return None
    order = np.argsort(np.where(far, sv, np.inf))[:3]
    n = pts.shape[1]
    best = None
    for idx in order:
        if not np.isfinite(sv[idx]):
            continue
        rho = norms[idx]

        def on_shell(u, rho=rho):
            x = rho * u / max(np.linalg.norm(u), 1e-300)
            return x if reg.is_ball else np.clip(x, reg.low, reg.high)

        shell = np.array([on_shell(u) for u in _unit_directions(rng, 128, n)])
        shell_vals = num_fn(shell)
        scale = float(np.nanmax(np.abs(shell_vals))) if np.any(np.isfinite(shell_vals)) else 0.0

        def objective(u, on_shell=on_shell):
            value = num_fn(on_shell(u)[None, :])[0]
            return value if np.isfinite(value) else 1e300

        res = minimize(
            objective,
            pts[idx] / rho,
            method="Nelder-Mead",
            options={"xatol": 1e-12, "fatol": 1e-300, "maxiter": 400 * n},
        )
        x = on_shell(res.x)
        if best is None or res.fun / max(scale, 1e-300) < best[1] / max(best[2], 1e-300):
            best = (x, float(res.fun), scale)
    return best


def check_definite(
    expr,
    states: Sequence,
    kind: str = "positive",
    *,
    region=None,
    params: Mapping | None = None,
    n_samples: int = 2000,
    seed: int = 0,
) -> DefinitenessCheck:
    """Check that an expression is (semi-)definite in the states, with evidence.

    Definite means: 0 at the origin and of strict sign at every other point of
    the region (semi-definite: of weak sign). The value at the origin is
    checked exactly. Then a symbolic certificate is sought (valid on all of
    ``R^n``): a quadratic form decided through the eigenvalues of its matrix
    (exactly for rational entries), a sum of even monomials with positive
    coefficients, a state the expression does not depend on (which rules out
    strict definiteness), or sympy's assumptions. Otherwise the verdict comes
    from sampling the region: uniform points, points near the origin on
    log-spaced radii, points on the region's boundary and on the axes, and for
    the strict kinds a local minimisation on spheres through the lowest
    samples (to find zero sets such as ``x = y`` of ``(x - y)**2``) and a local
    minimisation in the region from the lowest samples (to find isolated zeros
    such as ``(2 pi, 0)`` of the pendulum's energy, and sign changes). Suspected
    violations are confirmed at 30 digits, so rounding noise is not reported
    as a counterexample; a zero found numerically is also tested exactly at the
    nearby multiple of ``pi`` or rational. A non-polynomial input is simplified
    first (with a time limit), so cancelling terms such as the raw output of
    :func:`lie_derivative` are recognised.

    Parameters
    ----------
    expr : sympy expression
        Scalar function of the states (and parameters).
    states : sequence of sympy.Symbol, or a system
        The variables; every other free symbol is a parameter. A system (anything
        with ``.states``, as :func:`lie_derivative` accepts) gives its states, and its
        parameters' defaults fill ``params``.
    kind : {"positive", "negative", "positive_semi", "negative_semi"}
        Which property to check.
    region : float or mapping, optional
        A radius (the ball ``||x|| <= r``; default 1.0) or a box
        ``{state: (low, high)}`` giving every state.
    params : mapping, optional
        Numeric values of the parameters (by name or symbol), needed for
        sampling. A parameter without a value but with a sign assumption
        (``positive=True`` etc.) is sampled too, at 0.1, 1 and 10 (with its sign):
        the verdict then holds for those values only.
    n_samples : int, optional
        Approximate number of sample points.
    seed : int, optional
        Seed of the sampling (deterministic by default).

    Returns
    -------
    DefinitenessCheck
        Verdict with evidence; ``bool(result)`` is the verdict.

    Raises
    ------
    ValueError
        For an unknown ``kind``, a bad region, or when sampling is needed but
        parameters have no numeric values.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> check_definite(x**2 + y**2, [x, y]).method
    'symbolic'
    >>> bad = check_definite(x**2 - y**2, [x, y])
    >>> bad.holds, bad.worst_value < 0
    (False, True)
    >>> check_definite((x - y) ** 2, [x, y], "positive_semi").holds
    True
    >>> pend = 1 - sp.cos(x) + y**2 / 2
    >>> res = check_definite(pend, [x, y], region={x: (-7, 7), y: (-1, 1)})
    >>> res.holds, round(res.worst_point[x], 6)
    (False, 6.283185)
    """
    if kind not in _DEFINITE_KINDS:
        raise ValueError(f"kind must be one of {sorted(_DEFINITE_KINDS)}, got {kind!r}")
    sign, strict = _DEFINITE_KINDS[kind]
    expr = _scalar(expr, "expr")
    if _is_system(states):
        defaults = dict(getattr(states, "param_defaults", {}) or {})
        params = {**defaults, **_values_by_name(params)}
        states = states.states
    states = _state_tuple(states)
    if not expr.is_polynomial(*states):
        expr = _simplified(expr)
    n_samples = int(finite_scalar(n_samples, "n_samples", low=10))
    reg = parse_region(region, states)
    values = _values_by_name(params)
    numeric = _substitute_params(expr, values)
    leftover = numeric.free_symbols - set(states)
    sampleable = not leftover

    def result(holds, method, message, *, certificate, point=None, value=None, counts=(0, 0)):
        return DefinitenessCheck(
            holds=bool(holds),
            kind=kind,
            method=method,
            certificate=certificate,
            worst_point=None if point is None else _point_dict(states, point),
            worst_value=None if value is None else float(value),
            value_at_origin=v0,
            region=reg.text,
            n_points=counts[0],
            n_skipped=counts[1],
            message=message,
        )

    # ---- the origin
    v0 = expr.xreplace(dict.fromkeys(states, sp.S.Zero))
    v0_num = _substitute_params(v0, values)
    zero_at_origin = v0 == 0 or v0_num == 0
    if not zero_at_origin and not v0.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        try:
            zero_at_origin = bounded_simplify(v0_num, 5.0) == 0
        except (SimplifyTimeout, RuntimeError):
            zero_at_origin = False
    if not zero_at_origin:
        value = complex(v0_num).real if v0_num.is_number and v0_num.is_finite else None
        return result(
            False,
            "symbolic",
            f"the value at the origin is {v0}, not 0",
            certificate="value at the origin",
            point=np.zeros(len(states)),
            value=value,
        )

    # ---- symbolic certificates: with symbolic parameters first, then numeric values
    decision, certificate, point = _symbolic_decision(expr, states, sign, strict, reg)
    if decision is None and sampleable and numeric != expr:
        decision, certificate, point = _symbolic_decision(numeric, states, sign, strict, reg)
    if decision is False:
        at = numeric.xreplace(_point_dict(states, point))
        value = complex(at).real if at.is_number else None
        shown = "" if value is None else f"; value {value:.3g}"
        return result(
            False,
            "symbolic",
            f"not {_KIND_TEXT[kind]}: {certificate}{shown} at "
            f"{_fmt_point(_point_dict(states, point))}",
            certificate=certificate,
            point=point,
            value=value,
        )
    if not sampleable:
        if decision:
            return result(
                True,
                "symbolic",
                f"{_KIND_TEXT[kind]}: {certificate} (holds on all of R^n); sampling skipped: "
                f"no numeric values for {sorted(map(str, leftover))}",
                certificate=certificate,
            )
        bare = sorted(str(p) for p in leftover if _sign_values(p) is None)
        if bare:
            raise ValueError(
                f"no symbolic proof found, and sampling needs numeric values for {bare}: "
                "pass params={...}, or declare them with a sign (e.g. positive=True) to "
                "sample them"
            )
        return _over_parameter_draws(expr, states, kind, region, values, leftover, n_samples, seed)

    # ---- sampling
    rng = np.random.default_rng(seed)
    pts = _region_points(reg, n_samples, rng)
    magnitude = sum((sp.Abs(a) for a in sp.Add.make_args(numeric)), sp.S.Zero)
    batch = lambdify_batch(states, [sign * numeric, magnitude])
    raw = batch(pts)
    ok = np.all(np.isfinite(raw), axis=1) & (np.abs(raw[:, 0].imag) <= 1e-12 * np.abs(raw[:, 1]))
    sv = np.where(ok, raw[:, 0].real, np.nan)
    mag = np.where(ok, raw[:, 1].real, np.nan)
    counts = (int(ok.sum()), int((~ok).sum()))
    if counts[0] == 0:
        return result(
            bool(decision),
            "symbolic" if decision else "sampling",
            "no sample point gave a finite real value",
            certificate=certificate,
            counts=counts,
        )
    how = (
        f"{counts[0]} sample points in the {reg.text} (uniform, near the origin, on the "
        "boundary and the axes)"
    )
    if counts[1]:
        how += f", {counts[1]} skipped (not finite or not real)"
    violation = _confirmed_violation(sign * numeric, magnitude, states, pts, sv, mag, strict)
    if violation is None and strict and not decision:
        violation = _violation_on_shells(batch, sign * numeric, states, pts, sv, reg, rng)
        how += "; refined by minimising on spheres through the lowest samples"
    if violation is None and not decision:
        violation = _violation_by_local_min(batch, sign * numeric, states, pts, sv, reg, strict)
        how += " and by local minimisation from the lowest samples"
    if violation is not None:
        near_zero = abs(violation[1]) <= 1e-9 * max(1.0, float(np.nanmax(np.abs(sv))))
        exact = _exact_zero(numeric, states, violation[0]) if strict and near_zero else None
        if exact is not None:
            where = _fmt_point(_point_dict(states, violation[0]))
            return result(
                False,
                "symbolic",
                f"not {_KIND_TEXT[kind]}: it is exactly 0 at {exact} ~ {where}, not the "
                "origin (an isolated zero found by local minimisation)",
                certificate=f"exact zero at {exact}",
                point=violation[0],
                value=0.0,
                counts=counts,
            )

    if violation is not None:
        p, value = violation
        where = _fmt_point(_point_dict(states, p))
        if decision:
            message = (
                f"conflict: the certificate ({certificate}) says {_KIND_TEXT[kind]}, but the "
                f"value is {sign * value:.3g} at {where}"
            )
        else:
            message = f"not {_KIND_TEXT[kind]}: value {sign * value:.3g} at {where} ({how})"
        return result(
            False, "sampling", message, certificate=how, point=p, value=sign * value, counts=counts
        )
    # "worst" = closest to violating the sign, relative to the distance from the origin
    worst_idx = int(np.nanargmin(sv / np.sum(pts**2, axis=1)))
    worst_pt, worst_value = pts[worst_idx], sign * sv[worst_idx]
    worst = f"worst value {worst_value:.3g} at {_fmt_point(_point_dict(states, worst_pt))}"
    if decision:
        message = (
            f"{_KIND_TEXT[kind]}: {certificate} (holds on all of R^n); sampling agrees, {worst}"
        )
        method = "symbolic"
    else:
        message = f"no counterexample among {how}; {worst}. Evidence on this region, not a proof"
        method, certificate = "sampling", how
    return result(
        True,
        method,
        message,
        certificate=certificate,
        point=worst_pt,
        value=worst_value,
        counts=counts,
    )


def _confirmed_violation(signed, magnitude, states, pts, sv, mag, strict):
    """First of the (up to 5) worst samples whose violation survives a 30-digit evaluation."""
    noise = 1e-12 * mag
    with np.errstate(invalid="ignore"):
        suspect = (sv <= noise) if strict else (sv < -noise)
    suspect &= np.isfinite(sv)
    for idx in np.argsort(np.where(suspect, sv, np.inf))[:5]:
        if not suspect[idx]:
            break
        hp = high_precision([signed, magnitude], states, pts[idx])
        if hp is None:
            continue
        value, size = hp[0].real, abs(hp[1])
        if (value <= 1e-15 * size) if strict else (value < -1e-15 * size):
            return pts[idx], value
    return None


@functools.lru_cache(maxsize=64)
def _simplified(expr):
    """``bounded_simplify`` with a 1 s limit (its best form on time-out), cached."""
    try:
        return bounded_simplify(expr, 1.0)
    except SimplifyTimeout as exc:
        return exc.best
    except RuntimeError:
        return expr


def _sign_values(p):
    """Sample values of a parameter from its sign assumption, or None without one."""
    if p.is_positive:
        return (0.1, 1.0, 10.0)
    if p.is_negative:
        return (-0.1, -1.0, -10.0)
    if p.is_nonnegative:
        return (0.0, 1.0, 10.0)
    if p.is_nonpositive:
        return (0.0, -1.0, -10.0)
    return None


def _over_parameter_draws(expr, states, kind, region, values, leftover, n_samples, seed):
    """Check at every combination of sign-consistent values of the parameters in ``leftover``."""
    import itertools

    free = sorted(leftover, key=str)
    combos = list(itertools.product(*(_sign_values(p) for p in free)))
    if len(combos) > 27:
        pick = np.random.default_rng(seed).choice(len(combos), 27, replace=False)
        combos = [combos[i] for i in sorted(pick)]
    per = max(200, n_samples // len(combos))
    last = None
    for combo in combos:
        draw = {**values, **{p.name: v for p, v in zip(free, combo, strict=True)}}
        res = check_definite(
            expr, states, kind, region=region, params=draw, n_samples=per, seed=seed
        )
        shown = ", ".join(f"{p}={v:g}" for p, v in zip(free, combo, strict=True))
        if not res.holds:
            return replace(res, message=f"with {shown}: {res.message}")
        last = res
    names = ", ".join(map(str, free))
    return replace(
        last,
        method="sampling" if last.method == "sampling" or combos else last.method,
        message=(
            f"holds for each of {len(combos)} sampled values of {names} (0.1, 1, 10 with their "
            f"declared signs); last: {last.message}. Evidence for these values, not a proof"
        ),
    )


def _simple_number(v: float, size: float):
    """``v`` as 0, ``p/q`` or ``p/q * pi`` with ``q <= 12`` (within 1e-7), else None."""
    if abs(v) <= 1e-6 * size:
        return sp.S.Zero
    for unit in (sp.S.One, sp.pi):
        ratio = sp.Rational(v / float(unit)).limit_denominator(12)
        if abs(float(ratio * unit) - v) <= 1e-7 * max(1.0, abs(v)):
            return ratio * unit
    return None


def _exact_zero(expr, states, x):
    """Return the simple exact point (a tuple) near ``x`` where ``expr`` is 0, or None."""
    size = max(1.0, float(np.max(np.abs(x))))
    exact = tuple(_simple_number(float(v), size) for v in x)
    if any(v is None for v in exact) or not any(exact):
        return None
    # exact arithmetic: a Float coefficient would absorb a small residue
    at = expr.xreplace({a: sp.Rational(str(a)) for a in expr.atoms(sp.Float)}).xreplace(
        dict(zip(states, exact, strict=True))
    )
    if at == 0:
        return exact
    try:
        return exact if bounded_simplify(at, 2.0) == 0 else None
    except (SimplifyTimeout, RuntimeError):
        return None


def _violation_by_local_min(batch, signed, states, pts, sv, reg, strict):
    """Minimise the (sign-adjusted) value in the region from the lowest samples.

    Returns ``(point, value)`` of a confirmed zero away from the origin (strict kinds)
    or a confirmed negative value, else None.
    """
    from scipy.optimize import minimize

    def num_fn(x):
        out = batch(x)[:, 0]
        return np.where(np.isfinite(out) & (np.abs(out.imag) < 1e-12), out.real, np.nan)

    norms = np.linalg.norm(pts, axis=1)
    away = norms >= 0.05 * reg.size
    if not np.any(away):
        return None
    finite = np.isfinite(sv) & away
    scale = float(np.nanmax(np.abs(sv[finite]))) if np.any(finite) else 0.0
    if not scale > 0:
        return None
    by_value = np.argsort(np.where(finite, sv, np.inf))[:3]
    by_ratio = np.argsort(np.where(finite, sv / np.maximum(norms, 1e-300) ** 2, np.inf))[:3]

    def project(x):
        if reg.is_ball:
            r = np.linalg.norm(x)
            return x if r <= reg.radius else x * (reg.radius / r)
        return np.clip(x, reg.low, reg.high)

    def objective(x):
        value = num_fn(project(x)[None, :])[0]
        return value if np.isfinite(value) else 1e300

    n = pts.shape[1]
    for idx in dict.fromkeys([*by_value.tolist(), *by_ratio.tolist()]):
        if not finite[idx]:
            continue
        res = minimize(
            objective,
            pts[idx],
            method="Nelder-Mead",
            options={"xatol": 1e-11, "fatol": 1e-300, "maxiter": 100 * n},
        )
        x = project(res.x)
        if np.linalg.norm(x) < 0.02 * reg.size:
            continue  # slid to the origin's own zero
        bad = res.fun <= 1e-12 * scale if strict else res.fun < -1e-12 * scale
        if not bad:
            continue
        hp = high_precision([signed], states, x)
        if hp is None:
            continue
        value = hp[0].real
        if (value <= 1e-12 * scale) if strict else (value < -1e-12 * scale):
            return x, value
    return None


def _violation_on_shells(batch, signed, states, pts, sv, reg, rng):
    """Look for a nonzero point where the (sign-adjusted) value is numerically 0 or below."""

    def num_fn(x):
        out = batch(x)[:, 0]
        return np.where(np.isfinite(out) & (np.abs(out.imag) < 1e-12), out.real, np.nan)

    refined = _refine_on_shells(num_fn, pts, sv, reg, rng)
    if refined is None:
        return None
    x, fx, scale = refined
    if not (scale > 0 and fx <= 1e-12 * scale):
        return None
    hp = high_precision([signed], states, x)
    if hp is not None and hp[0].real <= 1e-12 * scale:
        return x, hp[0].real
    return None


# --------------------------------------------------------------------------- Lyapunov equations
def _fmt_eig(ev: complex) -> str:
    ev = complex(ev)
    if abs(ev.imag) <= 1e-12 * max(1.0, abs(ev)):
        return f"{ev.real:.6g}"
    return f"{ev.real:.6g}{ev.imag:+.6g}j"


def _validated_pair(A, Q, name_stable: str, require_stable: bool):
    A = square_matrix(A, "A")
    Q = finite_array(Q, "Q", ndim=2)
    if Q.shape != A.shape:
        raise ValueError(f"Q must have the same shape as A {A.shape}, got {Q.shape}")
    scale = max(1.0, float(np.max(np.abs(Q))))
    asym = float(np.max(np.abs(Q - Q.T)))
    if asym > 1e-10 * scale:
        raise ValueError(f"Q must be symmetric; the largest |Q - Q.T| entry is {asym:.3g}")
    Q = (Q + Q.T) / 2
    q_min = float(np.linalg.eigvalsh(Q)[0])
    if q_min <= 1e-14 * scale:
        raise ValueError(
            f"Q must be positive definite; its smallest eigenvalue is {q_min:.3g} (needs > 0)"
        )
    if require_stable:
        eig = np.linalg.eigvals(A)
        if name_stable == "Hurwitz":
            i = int(np.argmax(eig.real))
            re = float(eig[i].real)
            if re >= -1e-12 * max(1.0, abs(eig[i])):
                relation = ">= 0" if re >= 0 else "= 0 up to rounding"
                raise ValueError(
                    f"A is not Hurwitz (every eigenvalue needs real part < 0): eigenvalue "
                    f"{_fmt_eig(eig[i])} has real part {re:.3g} {relation}"
                )
        else:
            i = int(np.argmax(np.abs(eig)))
            mag = float(np.abs(eig[i]))
            if mag >= 1 - 1e-12:
                relation = ">= 1" if mag >= 1 else "= 1 up to rounding"
                raise ValueError(
                    f"A is not Schur stable (every eigenvalue needs magnitude < 1): eigenvalue "
                    f"{_fmt_eig(eig[i])} has magnitude {mag:.6g} {relation}"
                )
    return A, Q


def _finish(P, terms, Q, rtol, equation):
    """Symmetrise ``P`` and check the residual ``sum(terms(P))``.

    The residual is measured relative to the sizes of the terms (a normwise
    backward error), so a large but accurate ``P`` of an ill-conditioned
    (strongly non-normal) ``A`` is not rejected.
    """
    if not np.all(np.isfinite(P)):
        raise ValueError(f"the solver returned non-finite values for {equation}")
    P = (P + P.T) / 2
    parts = terms(P) + [Q]
    rel = float(np.linalg.norm(sum(parts)) / sum(np.linalg.norm(m) for m in parts))
    if rel > rtol:
        raise ValueError(
            f"inaccurate solution of {equation}: relative residual {rel:.3g} > rtol={rtol:g} "
            "(A is probably close to losing stability, or the equation has no unique solution)"
        )
    return P


def _solve(func, a, q, equation):
    with warnings.catch_warnings():
        # scipy warns (and perturbs the problem) when the solution is not unique
        warnings.simplefilter("error", scipy.linalg.LinAlgWarning)
        warnings.simplefilter("error", RuntimeWarning)
        try:
            return func(a, q)
        except (scipy.linalg.LinAlgError, Warning, ValueError) as exc:
            raise ValueError(
                f"{equation} has no unique solution for this A (eigenvalues that add to 0, "
                f"or multiply to 1 in discrete time): {exc}"
            ) from None


def solve_continuous_lyapunov(A, Q, *, require_stable: bool = True, rtol: float = 1e-8):
    """Solve the continuous-time Lyapunov equation ``A'P + PA = -Q`` for ``P``.

    ``scipy.linalg.solve_continuous_lyapunov(a, q)`` solves ``a X + X a^H = q``
    instead, so it is called with ``a = A.T`` and ``q = -Q``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        System matrix of ``xdot = A x``; must be Hurwitz (all eigenvalues in the
        open left half-plane) unless ``require_stable=False``.
    Q : array_like, shape (n, n)
        Symmetric positive definite right-hand side.
    require_stable : bool, optional
        Check that ``A`` is Hurwitz (default). With ``False`` an unstable ``A``
        is solved anyway, if the solution is unique, and ``P`` is then not
        positive definite - useful for showing why stability matters.
    rtol : float, optional
        Largest accepted relative residual
        ``||A'P + PA + Q|| / (||A'P|| + ||PA|| + ||Q||)`` (Frobenius norms).

    Returns
    -------
    numpy.ndarray, shape (n, n)
        The symmetric solution ``P`` (positive definite when ``A`` is Hurwitz).

    Raises
    ------
    ValueError
        Non-square or non-finite ``A``, ``Q`` of another shape, not symmetric or
        not positive definite; ``A`` not Hurwitz (the message names the
        offending eigenvalue); an inaccurate or non-unique solution.

    Examples
    --------
    >>> P = solve_continuous_lyapunov([[-1.0, 0.0], [0.0, -2.0]], np.eye(2))
    >>> P
    array([[0.5 , 0.  ],
           [0.  , 0.25]])
    """
    rtol = positive(rtol, "rtol")
    A, Q = _validated_pair(A, Q, "Hurwitz", require_stable)
    equation = "A'P + PA = -Q"
    P = _solve(scipy.linalg.solve_continuous_lyapunov, A.T, -Q, equation)
    return _finish(P, lambda X: [A.T @ X, X @ A], Q, rtol, equation)


def solve_discrete_lyapunov(A, Q, *, require_stable: bool = True, rtol: float = 1e-8):
    """Solve the discrete-time Lyapunov equation ``A'PA - P = -Q`` for ``P``.

    ``scipy.linalg.solve_discrete_lyapunov(a, q)`` solves ``a X a^H - X + q = 0``,
    so it is called with ``a = A.T`` and ``q = +Q`` (note the sign convention
    differs from scipy's continuous-time solver).

    Parameters
    ----------
    A : array_like, shape (n, n)
        System matrix of ``x[k+1] = A x[k]``; must be Schur stable (all
        eigenvalues inside the unit circle) unless ``require_stable=False``.
    Q : array_like, shape (n, n)
        Symmetric positive definite right-hand side.
    require_stable : bool, optional
        Check that ``A`` is Schur stable (default).
    rtol : float, optional
        Largest accepted relative residual
        ``||A'PA - P + Q|| / (||A'PA|| + ||P|| + ||Q||)`` (Frobenius norms).

    Returns
    -------
    numpy.ndarray, shape (n, n)
        The symmetric solution ``P``.

    Raises
    ------
    ValueError
        As :func:`solve_continuous_lyapunov`, with "not Schur stable" naming the
        eigenvalue of magnitude >= 1.

    Examples
    --------
    >>> solve_discrete_lyapunov([[0.5]], [[0.75]])
    array([[1.]])
    """
    rtol = positive(rtol, "rtol")
    A, Q = _validated_pair(A, Q, "Schur", require_stable)
    equation = "A'PA - P = -Q"
    P = _solve(scipy.linalg.solve_discrete_lyapunov, A.T, Q, equation)
    return _finish(P, lambda X: [A.T @ X @ A, -X], Q, rtol, equation)


@dataclass(frozen=True)
class QuadraticLyapunov:
    """Quadratic Lyapunov function ``V = x'Px`` of a linear system (see :func:`quadratic_lyapunov`).

    Attributes
    ----------
    A, Q, P : numpy.ndarray
        System matrix, chosen decrease matrix, and the Lyapunov solution.
    states : tuple of sympy.Symbol
        Symbols of ``x``.
    V : sympy expression
        ``x'Px``.
    Vdot : sympy expression
        ``-x'Qx``: the derivative along ``xdot = A x`` (continuous) or the
        one-step difference along ``x[k+1] = A x`` (discrete), verified against
        the Lie derivative / difference of ``V``.
    discrete : bool
        Which time domain.
    residual : float
        Relative residual of the Lyapunov equation.

    Examples
    --------
    >>> quadratic_lyapunov([[-1.0]]).P
    array([[0.5]])
    """

    A: np.ndarray
    Q: np.ndarray
    P: np.ndarray
    states: tuple
    V: sp.Expr
    Vdot: sp.Expr
    discrete: bool
    residual: float = field(default=0.0)

    def __repr__(self) -> str:
        domain = "discrete" if self.discrete else "continuous"
        return f"QuadraticLyapunov({domain}, P={self.P.tolist()}, V={self.V})"


def quadratic_lyapunov(
    A, Q=None, *, discrete: bool = False, states: Sequence | None = None, require_stable=True
) -> QuadraticLyapunov:
    """Quadratic Lyapunov function ``V = x'Px`` for ``xdot = A x`` (or ``x[k+1] = A x``).

    Solves the Lyapunov equation for ``P`` and checks that the derivative (the
    difference, in discrete time) of ``V`` along the linear system equals
    ``-x'Qx``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        System matrix (Hurwitz, or Schur when ``discrete``).
    Q : array_like, shape (n, n), optional
        Symmetric positive definite decrease matrix; identity by default.
    discrete : bool, optional
        Discrete-time system.
    states : sequence of sympy.Symbol, optional
        Names for ``x``; ``x1 ... xn`` (real) by default.
    require_stable : bool, optional
        Passed to the solver.

    Returns
    -------
    QuadraticLyapunov
        ``P``, ``V`` and ``Vdot`` (see the class).

    Raises
    ------
    ValueError
        As the solvers; also for ``states`` of the wrong length.

    Examples
    --------
    >>> res = quadratic_lyapunov([[0.0, 1.0], [-2.0, -3.0]])
    >>> res.Vdot
    -x1**2 - x2**2
    """
    A = square_matrix(A, "A")
    n = A.shape[0]
    Q = np.eye(n) if Q is None else Q
    if states is None:
        states = sp.symbols(f"x1:{n + 1}", real=True)
    states = _state_tuple(states)
    if len(states) != n:
        raise ValueError(f"states must have {n} entries (one per row of A), got {len(states)}")
    solver = solve_discrete_lyapunov if discrete else solve_continuous_lyapunov
    P = solver(A, Q, require_stable=require_stable)
    Q = (np.asarray(Q, dtype=float) + np.asarray(Q, dtype=float).T) / 2
    x = sp.Matrix(states)
    V = sp.expand((x.T * sp.Matrix(P) * x)[0])
    Vdot = sp.expand(-(x.T * sp.Matrix(_nice(Q)) * x)[0])
    field_ = (sp.Matrix(A) * x, states)
    derived = difference(V, field_) if discrete else lie_derivative(V, field_)
    H = np.array(sp.hessian(sp.expand(derived), states), dtype=float) / 2
    rel = float(np.linalg.norm(H + Q) / np.linalg.norm(Q))
    if rel > 1e-7:
        raise ValueError(f"the derivative of V along A x is not -x'Qx (relative error {rel:.3g})")
    return QuadraticLyapunov(A, Q, P, states, V, Vdot, bool(discrete), rel)


def _nice(M: np.ndarray) -> sp.Matrix:
    """Integers stay integers (so ``-x'Ix`` prints as ``-x1**2 - x2**2``)."""
    return sp.Matrix(
        [[int(v) if float(v).is_integer() else float(v) for v in row] for row in M.tolist()]
    )


# --------------------------------------------------------------------------- linearisation
def numeric_setup(system, params, u_eq, t):
    """Return ``(f, states, kind, subs)`` with every non-state symbol given a number."""
    if _is_system(system):
        f, states = _column(system.rhs), _state_tuple(system.states)
        kind = getattr(system, "kind", "continuous")
        inputs = tuple(getattr(system, "inputs", ()))
        sys_time = getattr(system, "time", None)
        declared = tuple(getattr(system, "params", ()))
    else:
        if not (isinstance(system, tuple) and len(system) == 2 and _looks_like_states(system[1])):
            raise ValueError("system must be a system object or an (f, states) pair")
        f, states = _column(system[0]), _state_tuple(system[1])
        if f.shape[0] != len(states):
            raise ValueError(f"f must have one entry per state ({len(states)}), got {f.shape[0]}")
        kind, inputs, sys_time, declared = "continuous", (), None, ()
    values = {}
    for p in declared:
        values[getattr(p, "name", str(p))] = float(getattr(p, "default", np.nan))
    given = _values_by_name(params)
    if hasattr(system, "resolve_params"):
        resolved = system.resolve_params(given)  # checks names and ranges
        values.update({p.name: v for p, v in zip(declared, resolved, strict=True)})
    else:
        values.update(given)
    subs = {s: sp.Float(values[s.name]) for s in f.free_symbols if s.name in values}
    if inputs:
        u = np.zeros(len(inputs)) if u_eq is None else u_eq
        u = finite_array(u, "u_eq", shape=(len(inputs),))
        subs.update({ui: sp.Float(v) for ui, v in zip(inputs, u, strict=True)})
    if sys_time is not None:
        subs[sys_time] = sp.Float(finite_scalar(t, "t"))
    subs = {k: v for k, v in subs.items() if k not in states}
    leftover = f.xreplace(subs).free_symbols - set(states)
    if leftover:
        raise ValueError(
            f"no numeric value for {sorted(map(str, leftover))}: pass params={{name: value}}"
        )
    return f.xreplace(subs), states, kind, subs


def _check_equilibrium(f, states, kind, x_eq, tol):
    at = {s: sp.Float(v) for s, v in zip(states, x_eq, strict=True)}
    f_eq = np.array(f.xreplace(at).evalf(), dtype=complex).ravel()
    gap = f_eq - x_eq if kind == "discrete" else f_eq
    if not np.all(np.isfinite(gap)) or np.max(np.abs(gap)) > tol * max(
        1.0, float(np.max(np.abs(x_eq)))
    ):
        what = "f(x_eq) - x_eq" if kind == "discrete" else "f(x_eq)"
        raise ValueError(f"x_eq = {x_eq} is not an equilibrium: {what} = {gap.real}")


def jacobian_at(
    system, x_eq, params: Mapping | None = None, *, u_eq=None, t: float = 0.0, tol: float = 1e-8
) -> np.ndarray:
    """Numeric Jacobian ``A = df/dx`` at an equilibrium.

    Parameters
    ----------
    system : SymbolicSystem or (f, states) pair
        Continuous (``f(x_eq) = 0``) or discrete (``f(x_eq) = x_eq``) system;
        an explicit pair is taken as continuous-time.
    x_eq : array_like, shape (n,)
        The equilibrium.
    params : mapping, optional
        Parameter values by name (a system's defaults fill the rest).
    u_eq : array_like, optional
        Constant input for a system with inputs (zeros by default).
    t : float, optional
        Time at which a time-varying system is linearised.
    tol : float, optional
        Largest accepted ``|f(x_eq)|`` (``|f(x_eq) - x_eq|`` in discrete time),
        relative to ``max(1, |x_eq|)``.

    Returns
    -------
    numpy.ndarray, shape (n, n)
        The Jacobian.

    Raises
    ------
    ValueError
        When ``x_eq`` has the wrong shape, is not an equilibrium, or a
        parameter has no value.

    Examples
    --------
    >>> import sympy as sp
    >>> th, w = sp.symbols("theta omega")
    >>> jacobian_at(([w, -sp.sin(th) - w], [th, w]), [0.0, 0.0])
    array([[ 0.,  1.],
           [-1., -1.]])
    """
    f, states, kind, _ = numeric_setup(system, params, u_eq, t)
    x_eq = finite_array(x_eq, "x_eq", shape=(len(states),))
    at = {s: sp.Float(v) for s, v in zip(states, x_eq, strict=True)}
    _check_equilibrium(f, states, kind, x_eq, tol)
    J = f.jacobian(sp.Matrix(states)).xreplace(at)
    return np.array(J.evalf(), dtype=float)


@dataclass(frozen=True)
class RegionEstimate:
    """Sampled estimate of a level set ``{x : (x - x_eq)'P(x - x_eq) <= c}`` where V decreases.

    Attributes
    ----------
    c : float
        The level: on every sampled point with ``0 < V <= c`` the nonlinear
        ``Vdot`` (``Delta V`` in discrete time) is negative.
    P : numpy.ndarray
        The quadratic form.
    x_eq : numpy.ndarray
        Centre (the equilibrium).
    states : tuple of sympy.Symbol
        State symbols.
    c_max : float
        The search bound (the set then lies in ``||x - x_eq|| <= radius``).
    limited_by : {"violation", "search bound"}
        Whether a point with ``Vdot >= 0`` (or not finite) stopped the search.
    violation_point : numpy.ndarray or None
        Such a point just outside the estimate.
    n_directions : int
        Number of rays sampled.
    message : str
        Explanation.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> est = decrease_region_estimate((-x + x**3, [x]), [[1.0]])
    >>> round(est.c, 6)
    1.0
    """

    c: float
    P: np.ndarray
    x_eq: np.ndarray
    states: tuple
    c_max: float
    limited_by: str
    violation_point: np.ndarray | None
    n_directions: int
    message: str

    def __repr__(self) -> str:
        return f"RegionEstimate(c={self.c:.6g}, limited_by={self.limited_by!r}): {self.message}"

    def contains(self, x) -> np.ndarray:
        """Whether points ``x`` (shape ``(n,)`` or ``(n, m)``) lie in the estimate.

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x")
        >>> est = decrease_region_estimate((-x + x**3, [x]), [[1.0]])
        >>> est.contains([[0.5, 1.5]])
        array([ True, False])
        """
        x = np.asarray(x, dtype=float)
        d = x - (self.x_eq if x.ndim == 1 else self.x_eq[:, None])
        v = np.einsum("i...,ij,j...->...", d, self.P, d)
        return v <= self.c

    def boundary(self, n_points: int = 200) -> np.ndarray:
        """Points on the boundary ``V = c`` of a 2-state estimate, shape ``(2, n_points)``.

        Examples
        --------
        >>> import sympy as sp
        >>> x, y = sp.symbols("x y")
        >>> est = decrease_region_estimate(([-x, -y], [x, y]), np.eye(2), radius=2.0)
        >>> est.boundary(4).shape
        (2, 4)
        """
        if self.P.shape != (2, 2):
            raise ValueError(f"boundary() needs 2 states, the estimate has {self.P.shape[0]}")
        n_points = int(finite_scalar(n_points, "n_points", low=3))
        theta = np.linspace(0, 2 * np.pi, n_points)
        u = np.vstack([np.cos(theta), np.sin(theta)])
        L = np.linalg.cholesky(self.P)
        return self.x_eq[:, None] + np.sqrt(self.c) * scipy.linalg.solve_triangular(
            L.T, u, lower=False
        )


def decrease_region_estimate(
    system,
    P,
    params: Mapping | None = None,
    *,
    x_eq=None,
    u_eq=None,
    radius: float = 10.0,
    n_directions: int = 400,
    n_steps: int = 200,
    seed: int = 0,
) -> RegionEstimate:
    """Largest sampled level set of ``V = (x - x_eq)'P(x - x_eq)`` on which ``V`` decreases.

    Along each of ``n_directions`` rays from ``x_eq`` (random, plus the
    axes) the nonlinear ``Vdot = 2 (x - x_eq)'P f(x)`` (``Delta V`` for a
    discrete system) is evaluated on the level-set boundaries ``V = c`` for a
    grid of ``c``; the first ``c`` where it is not negative (or not finite) is
    refined by bisection, and the estimate is the smallest such ``c`` over all
    rays. This is a **sampled estimate, not a proof**: a thin region where
    ``Vdot >= 0`` between rays or grid levels can be missed.

    Parameters
    ----------
    system : SymbolicSystem or (f, states) pair
        The closed-loop nonlinear system (inputs are held at ``u_eq``, time at
        0); an explicit pair is taken as continuous-time.
    P : array_like, shape (n, n)
        Symmetric positive definite matrix, e.g. from
        :func:`solve_continuous_lyapunov` for the linearisation.
    params : mapping, optional
        Parameter values by name.
    x_eq : array_like, optional
        Equilibrium (origin by default).
    u_eq : array_like, optional
        Constant input values (zeros by default).
    radius : float, optional
        Search bound: ``c`` stays below ``lambda_min(P) * radius**2``, so the
        set stays within ``||x - x_eq|| <= radius``.
    n_directions : int, optional
        Number of random rays (the 2n axis directions are added).
    n_steps : int, optional
        Grid levels per ray before bisection.
    seed : int, optional
        Seed of the random directions.

    Returns
    -------
    RegionEstimate
        The level ``c`` and how it was limited.

    Raises
    ------
    ValueError
        For a ``P`` that is not symmetric positive definite or of the wrong size,
        or when ``x_eq`` is not an equilibrium.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> est = decrease_region_estimate((-x + x**3, [x]), [[1.0]])
    >>> est.limited_by, round(est.c, 6)
    ('violation', 1.0)
    """
    f, states, kind, _ = numeric_setup(system, params, u_eq, 0.0)
    n = len(states)
    P = square_matrix(P, "P")
    if P.shape != (n, n):
        raise ValueError(f"P must have shape ({n}, {n}) to match the states, got {P.shape}")
    if np.max(np.abs(P - P.T)) > 1e-10 * max(1.0, float(np.max(np.abs(P)))):
        raise ValueError("P must be symmetric")
    P = (P + P.T) / 2
    lam_min = float(np.linalg.eigvalsh(P)[0])
    if lam_min <= 0:
        raise ValueError(f"P must be positive definite; its smallest eigenvalue is {lam_min:.3g}")
    x_eq = np.zeros(n) if x_eq is None else finite_array(x_eq, "x_eq", shape=(n,))
    radius = positive(radius, "radius")
    n_directions = int(finite_scalar(n_directions, "n_directions", low=1))
    n_steps = int(finite_scalar(n_steps, "n_steps", low=2))
    _check_equilibrium(f, states, kind, x_eq, 1e-8)

    f_num = lambdify_batch(states, list(f))

    def decrease(X):  # X: (m, n) -> (m,), NaN where not finite
        F = f_num(X)
        F = np.where(np.abs(F.imag) <= 1e-12 * np.abs(F.real) + 1e-300, F.real, np.nan)
        D = X - x_eq
        with np.errstate(all="ignore"):
            if kind == "discrete":
                E = F - x_eq
                return np.einsum("mi,ij,mj->m", E, P, E) - np.einsum("mi,ij,mj->m", D, P, D)
            return 2 * np.einsum("mi,ij,mj->m", D, P, F)

    rng = np.random.default_rng(seed)
    eye = np.eye(n)
    dirs = np.vstack([_unit_directions(rng, n_directions, n), eye, -eye])
    L = np.linalg.cholesky(P)
    rays = scipy.linalg.solve_triangular(L.T, dirs.T, lower=False).T  # V(x_eq + t ray) = t^2
    c_max = lam_min * radius**2
    t_max = np.sqrt(c_max)
    near = np.logspace(-4, -np.log10(n_steps), 8, endpoint=False)
    grid = t_max * np.concatenate([near, np.arange(1, n_steps + 1) / n_steps])
    pts = x_eq + grid[None, :, None] * rays[:, None, :]
    vals = decrease(pts.reshape(-1, n)).reshape(len(dirs), grid.size)
    bad = ~(vals < 0)
    first = np.where(bad.any(axis=1), bad.argmax(axis=1), -1)
    hit = first >= 0
    t_lo = np.where(hit & (first > 0), grid[np.maximum(first - 1, 0)], 0.0)
    t_lo = np.where(hit, t_lo, t_max)
    t_hi = np.where(hit, grid[np.maximum(first, 0)], t_max)
    for _ in range(40):
        if not hit.any():
            break
        mid = (t_lo + t_hi) / 2
        ok = decrease(x_eq + mid[:, None] * rays) < 0
        t_lo = np.where(hit & ok, mid, t_lo)
        t_hi = np.where(hit & ~ok, mid, t_hi)
    i = int(np.argmin(t_lo))
    c = float(t_lo[i] ** 2)
    if hit[i]:
        point = x_eq + t_hi[i] * rays[i]
        what = "Delta V" if kind == "discrete" else "Vdot"
        message = (
            f"{what} < 0 on every sampled point with 0 < V <= {c:.6g}; {what} >= 0 (or not "
            f"finite) at {np.array2string(point, precision=4)}, just outside. Sampled estimate "
            f"on {len(dirs)} rays, not a proof"
        )
        if c < 1e-12 * c_max:
            message += "; V does not decrease near x_eq at all (is P a Lyapunov matrix?)"
        return RegionEstimate(c, P, x_eq, states, c_max, "violation", point, len(dirs), message)
    message = (
        f"no violation found up to the search bound c_max = {c_max:.6g} (||x - x_eq|| <= "
        f"{radius:g}); the true region may be larger. Sampled estimate, not a proof"
    )
    return RegionEstimate(c, P, x_eq, states, c_max, "search bound", None, len(dirs), message)
