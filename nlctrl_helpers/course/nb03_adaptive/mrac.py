"""Lyapunov-designed model reference adaptive control (MRAC).

* :func:`first_order_mrac` - the example of notes 3.2.4: plant ``xdot = a x + u``
  with unknown ``a``, reference model ``xm_dot = -a_m xm`` and the law
  ``kdot = gamma (x - xm) x``, ``u = -k x``. With ``reference`` other than
  ``"none"`` it is the version **with a reference input** (beyond the notes):
  ``xm_dot = -a_m xm + a_m r``, ``u = -k x + l r``, ``kdot = gamma e x``,
  ``ldot = -gamma e r``.
* :func:`mrac_lyapunov` - ``V = e^2/2 + ktilde^2/(2 gamma) [+ ltilde^2/(2 gamma)]``
  in the states, and :func:`lyapunov_values` along a simulated trajectory.
* :func:`second_order_lyapunov_mrac` - the Lyapunov-designed law for the
  second-order plant of notes 3.3.1 (full state measured), the comparison for the
  MIT rule: ``theta_dot = -gamma [yd, y] b'P e``.

Examples
--------
>>> from nlctrl_helpers.core.simulation import simulate
>>> sys_ = first_order_mrac()
>>> sys_.state_names
('x', 'x_m', 'k')
>>> tr = simulate(sys_, [1.0, 0.5, 0.0], 20.0)
>>> tr.ok, bool(abs(tr["e"][-1]) < 1e-6)
(True, True)
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import (
    REFERENCE_KINDS,
    T,
    reference_signal,
    second_order_symbols,
)

__all__ = [
    "first_order_mrac",
    "first_order_parameters",
    "lyapunov_values",
    "mrac_lyapunov",
    "mrac_symbols",
    "model_matrix_lyapunov",
    "second_order_lyapunov_mrac",
]


def mrac_symbols() -> dict[str, sp.Symbol]:
    """Symbols of the first-order MRAC example, by name (all real).

    ``x, x_m, k, l`` (states), ``a, a_m, gamma`` (parameters), ``A, omega``
    (reference amplitude and frequency) and ``q`` (the dissipation integral).

    Examples
    --------
    >>> mrac_symbols()["a_m"]
    a_m
    """
    names = "x x_m k l a a_m gamma A omega q"
    return dict(zip(names.split(), sp.symbols(names, real=True), strict=True))


def first_order_parameters() -> list[Parameter]:
    """Parameters (with slider ranges) of :func:`first_order_mrac`.

    Examples
    --------
    >>> [p.name for p in first_order_parameters()]
    ['a', 'a_m', 'gamma', 'A', 'omega']
    """
    s = mrac_symbols()
    return [
        Parameter(s["a"], 1.0, -2.0, 4.0, 0.1, "unknown plant pole a"),
        Parameter(s["a_m"], 2.0, 0.2, 5.0, 0.1, "model pole is at -a_m"),
        Parameter(s["gamma"], 2.0, 0.05, 20.0, 0.05, "adaptation gain"),
        Parameter(s["A"], 1.0, 0.0, 3.0, 0.1, "reference amplitude"),
        Parameter(s["omega"], 1.0, 0.1, 5.0, 0.1, "reference frequency", "rad/s"),
    ]


def _plant_gain(b):
    """``(b, sign)`` for a plant gain ``b`` (None: the notes' ``b = 1``)."""
    if b is None:
        return sp.S.One, 1
    try:
        value = float(b)
    except (TypeError, ValueError):
        raise ValueError(f"b must be a finite nonzero number, got {b!r}") from None
    if not np.isfinite(value) or value == 0:
        raise ValueError(f"b must be a finite nonzero number (its sign must be known), got {b!r}")
    return sp.nsimplify(value), (1 if value > 0 else -1)


@cache
def first_order_mrac(
    reference: str = "none", track_dissipation: bool = False, b=None
) -> SymbolicSystem:
    """Build the first-order MRAC closed loop as a :class:`SymbolicSystem`.

    Parameters
    ----------
    reference : {"none", "step", "sine", "square"}
        ``"none"`` is the notes' example (states ``x, x_m, k``). Any other kind
        adds the reference input ``r(t)`` of :func:`~.adaptive_plant.reference_signal`
        with amplitude ``A`` and frequency ``omega`` and the feedforward gain ``l``
        (states ``x, x_m, k, l``); this version goes beyond the notes.
    track_dissipation : bool, optional
        Add a state ``q`` with ``qdot = a_m e^2``, so that ``V + q`` is constant
        along every solution (a numeric check of ``Vdot = -a_m e^2``).
    b : float, optional
        Plant input gain, ``xdot = a x + b u`` (beyond the notes, which have ``b = 1``):
        any nonzero value whose **sign** is known. Only ``sign(b)`` enters the law
        (``kdot = gamma sign(b) e x``, ``ldot = -gamma sign(b) e r``, Slotine & Li,
        Section 8.3); the ideal gains become ``(a + a_m) / b`` and ``a_m / b``.

    Returns
    -------
    SymbolicSystem
        Parameters ``a, a_m, gamma, A, omega``; outputs ``e = x - x_m``, ``u``,
        ``r``, ``ktilde = k - (a + a_m)`` and (with a reference) ``ltilde = l - a_m``.

    Examples
    --------
    >>> first_order_mrac("sine").state_names
    ('x', 'x_m', 'k', 'l')
    >>> first_order_mrac().rhs[2]
    gamma*x*(x - x_m)
    >>> first_order_mrac(b=-2.0).rhs[2]
    -gamma*x*(x - x_m)
    """
    if reference not in REFERENCE_KINDS:
        raise ValueError(f"reference must be one of {REFERENCE_KINDS}, got {reference!r}")
    s = mrac_symbols()
    x, xm, k, ell, a, am, g = (s[n] for n in ("x", "x_m", "k", "l", "a", "a_m", "gamma"))
    bb, sgn = _plant_gain(b)
    e = x - xm
    outputs = {"e": e, "ktilde": k - (a + am) / bb}
    if reference == "none":
        states = [x, xm, k]
        u = -k * x
        rhs = [a * x + bb * u, -am * xm, sgn * g * e * x]
        r = sp.S.Zero
    else:
        r = reference_signal(reference, s["A"], s["omega"])
        states = [x, xm, k, ell]
        u = -k * x + ell * r
        rhs = [a * x + bb * u, -am * xm + am * r, sgn * g * e * x, -sgn * g * e * r]
        outputs["ltilde"] = ell - am / bb
    outputs.update(u=u, r=r)
    if track_dissipation:
        states.append(s["q"])
        rhs.append(am * e**2)
    name = "MRAC (notes 3.2.4)" if reference == "none" else f"MRAC with {reference} reference"
    return SymbolicSystem(
        states,
        rhs,
        params=first_order_parameters(),
        time=T,
        outputs=outputs,
        name=name,
    )


def mrac_lyapunov(with_reference: bool = False, b=None) -> sp.Expr:
    """``V = e^2/2 + ktilde^2/(2 gamma)`` (``+ ltilde^2/(2 gamma)`` with a reference).

    Written in the states and parameters of :func:`first_order_mrac`:
    ``e = x - x_m``, ``ktilde = k - (a + a_m)``, ``ltilde = l - a_m``. With a plant gain
    ``b`` (as in :func:`first_order_mrac`), ``ktilde = k - (a + a_m)/b``,
    ``ltilde = l - a_m/b`` and the adaptation terms are weighted by ``|b|``.

    Examples
    --------
    >>> from nlctrl_helpers.core.lyapunov import lie_derivative
    >>> s = mrac_symbols()
    >>> vdot = lie_derivative(mrac_lyapunov(), first_order_mrac())
    >>> sp.simplify(vdot + s["a_m"] * (s["x"] - s["x_m"]) ** 2)
    0
    """
    s = mrac_symbols()
    bb, sgn = _plant_gain(b)
    e = s["x"] - s["x_m"]
    kt = s["k"] - (s["a"] + s["a_m"]) / bb
    V = e**2 / 2 + sgn * bb * kt**2 / (2 * s["gamma"])
    if with_reference:
        V += sgn * bb * (s["l"] - s["a_m"] / bb) ** 2 / (2 * s["gamma"])
    return V


def lyapunov_values(trajectory, params: dict | None = None) -> np.ndarray:
    """Evaluate :func:`mrac_lyapunov` along a trajectory of :func:`first_order_mrac`.

    Parameters
    ----------
    trajectory : Trajectory
        From ``simulate(first_order_mrac(...), ...)``.
    params : dict, optional
        The parameter values used in the simulation (defaults otherwise).

    Returns
    -------
    numpy.ndarray, shape (N,)
        ``V(t)`` (NaN where the trajectory is NaN).

    Examples
    --------
    >>> from nlctrl_helpers.core.simulation import simulate
    >>> tr = simulate(first_order_mrac(), [1.0, 0.0, 0.0], 5.0, {"gamma": 1.0})
    >>> V = lyapunov_values(tr, {"gamma": 1.0})
    >>> bool(np.all(np.diff(V) <= 1e-9)), round(float(V[0]), 6)  # V(0) = 1/2 + 3^2/2
    (True, 5.0)
    """
    names = trajectory.state_names
    with_reference = "l" in names
    system = first_order_mrac("step" if with_reference else "none")
    pvals = dict(zip((p.name for p in system.params), system.resolve_params(params), strict=True))
    s = mrac_symbols()
    states = [s[n] for n in ("x", "x_m", "k", "l") if n in names]
    fn = lambdify(
        [*states, s["a"], s["a_m"], s["gamma"]], mrac_lyapunov(with_reference), modules="numpy"
    )
    cols = [np.asarray(trajectory[str(v)], dtype=float) for v in states]
    values = fn(*cols, pvals["a"], pvals["a_m"], pvals["gamma"])
    return np.asarray(values, dtype=float) * np.ones_like(cols[0])


@cache
def model_matrix_lyapunov() -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """``(Am, b, P)`` of the second-order reference model, with ``Am'P + P Am = -I``.

    ``Am = [[0, 1], [-1, -2]]`` (state ``[y, yd]``), ``b = [0, 1]'``; ``P`` is
    the exact rational solution of the Lyapunov equation with ``Q = I``.

    Examples
    --------
    >>> Am, b, P = model_matrix_lyapunov()
    >>> P
    Matrix([
    [3/2, 1/2],
    [1/2, 1/2]])
    >>> Am.T * P + P * Am
    Matrix([
    [-1,  0],
    [ 0, -1]])
    """
    Am = sp.Matrix([[0, 1], [-1, -2]])
    b = sp.Matrix([0, 1])
    p1, p2, p3 = sp.symbols("p1 p2 p3")
    P = sp.Matrix([[p1, p2], [p2, p3]])
    (sol,) = sp.linsolve(list(Am.T * P + P * Am + sp.eye(2)), [p1, p2, p3])  # linear in P
    return Am, b, P.subs(dict(zip((p1, p2, p3), sol, strict=True)))


def second_order_lyapunov_mrac(reference: str = "sine") -> SymbolicSystem:
    """Lyapunov-designed adaptive law for the plant of notes 3.3.1 (full state measured).

    Plant ``ydd = -a1 yd - a2 y + u``, model ``ymdd = -2 ymd - ym + r``,
    ``u = theta1 yd + theta2 y + r``. With ``e = [y - ym, yd - ymd]`` the error
    obeys ``edot = Am e + b (theta1~ yd + theta2~ y)``; the law
    ``theta1_dot = -gamma yd b'P e``, ``theta2_dot = -gamma y b'P e`` makes
    ``V = e'Pe + (theta1~^2 + theta2~^2)/gamma`` satisfy ``Vdot = -e'e`` for
    every ``gamma > 0``. Here ``b'P e = (e + edot)/2``.

    Parameters
    ----------
    reference : {"step", "sine", "square"}
        Reference type (amplitude ``A``, frequency ``omega``).

    Returns
    -------
    SymbolicSystem
        States ``y, yd, ym, ymd, theta1, theta2``; parameters ``a1, a2, gamma,
        A, omega`` (those of :func:`.mit_rule.second_order_parameters`);
        outputs ``e``, ``u``, ``r``.

    Examples
    --------
    >>> sys_ = second_order_lyapunov_mrac()
    >>> sys_.state_names
    ('y', 'yd', 'ym', 'ymd', 'theta1', 'theta2')
    >>> sys_.rhs[4]
    -gamma*yd*(y/2 + yd/2 - ym/2 - ymd/2)
    """
    from nlctrl_helpers.course.nb03_adaptive.mit_rule import second_order_parameters

    if reference not in REFERENCE_KINDS or reference == "none":
        raise ValueError(f"reference must be one of {REFERENCE_KINDS[1:]}, got {reference!r}")
    s = second_order_symbols()
    y, yd, ym, ymd, a1, a2, th1, th2 = (
        s[n] for n in ("y", "yd", "ym", "ymd", "a1", "a2", "theta1", "theta2")
    )
    params = second_order_parameters()
    g, A, w = (p.symbol for p in params[2:5])
    r = reference_signal(reference, A, w)
    _, b, P = model_matrix_lyapunov()
    err = sp.Matrix([y - ym, yd - ymd])
    bPe = sp.expand((b.T * P * err)[0])
    u = th1 * yd + th2 * y + r
    rhs = [yd, -a1 * yd - a2 * y + u, ymd, -2 * ymd - ym + r, -g * yd * bPe, -g * y * bPe]
    return SymbolicSystem(
        [y, yd, ym, ymd, th1, th2],
        rhs,
        params=params,
        time=T,
        outputs={"e": y - ym, "u": u, "r": r},
        name=f"Lyapunov MRAC, {reference} reference",
    )
