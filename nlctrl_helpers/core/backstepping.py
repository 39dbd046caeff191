"""Recursive backstepping for strict-feedback systems, with the designer's own first step.

:func:`design_strict_feedback` handles
``x_i' = f_i(x_1..x_i) + g_i(x_1..x_i) x_{i+1}`` (``i < n``) and
``x_n' = f_n(x) + g_n(x) u`` with nonvanishing gains ``g_i`` (Khalil, Section 14.3). The
first virtual control ``phi(x_1)`` may be the designer's (for example one that keeps a
helpful ``-x1**3`` instead of cancelling it); it is checked to make
``V1dot = x1 (f_1 + g_1 phi)`` negative definite. The later steps are the standard
recursion with ``z_1 = x_1``, ``z_i = x_i - alpha_{i-1}``, ``V = sum z_i**2 / 2`` and

``alpha_i = (-f_i + d alpha_{i-1}/dt - g_{i-1} z_{i-1} - k_i z_i) / g_i``,

so that ``Vdot = V1dot - sum_{i >= 2} k_i z_i**2``. The course's two-state designer
(notebook 05) uses ``phi = -f - k1 x1``; this one is for exercises beyond the notes.

Examples
--------
>>> import sympy as sp
>>> x1, x2, u = sp.symbols("x1 x2 u")
>>> d = design_strict_feedback([x1**2 - x1**3, 0], [1, 1], [x1, x2], u,
...                            phi=-x1**2 - x1, gains=[1, 1])
>>> sp.Poly(d.law, x1, x2).total_degree()
4
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from nlctrl_helpers.core.lyapunov import check_definite
from nlctrl_helpers.core.symbolic import check_identity

__all__ = ["StrictFeedbackDesign", "design_strict_feedback"]


@dataclass(frozen=True)
class StrictFeedbackDesign:
    """Outcome of :func:`design_strict_feedback`.

    Attributes
    ----------
    states : tuple of sympy.Symbol
    u : sympy.Symbol
    alphas : tuple
        Virtual controls ``alpha_1 = phi, ..., alpha_{n-1}`` as functions of the states.
    z : tuple
        Error coordinates ``z_1 = x_1, z_i = x_i - alpha_{i-1}``.
    law : sympy expression
        The control ``u(x)``.
    V : sympy expression
        ``sum z_i**2 / 2`` in the original states.
    V1dot : sympy expression
        ``x1 (f_1 + g_1 phi)``.
    Vdot : sympy expression
        ``Vdot`` along the closed loop (not simplified).
    Vdot_expected : sympy expression
        ``V1dot - sum_{i >= 2} k_i z_i**2``.
    Vdot_check : IdentityCheck
        ``Vdot == Vdot_expected`` (time-bounded symbolic check, else sampled).
    V1dot_check : DefinitenessCheck
        The check that ``V1dot`` is negative definite.
    closed_loop : list
        The closed-loop right-hand side.

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2, u = sp.symbols("x1 x2 u")
    >>> d = design_strict_feedback([0, 0], [1, 1], [x1, x2], u, gains=[1, 1])
    >>> sp.expand(d.law)
    -2*x1 - 2*x2
    """

    states: tuple
    u: object
    alphas: tuple
    z: tuple
    law: object
    V: object
    V1dot: object
    Vdot: object
    Vdot_expected: object
    Vdot_check: object
    V1dot_check: object
    closed_loop: list


def design_strict_feedback(
    f: Sequence,
    g: Sequence,
    states: Sequence,
    u,
    *,
    phi=None,
    gains: Sequence = None,
    region=2.0,
    timeout: float = 5.0,
) -> StrictFeedbackDesign:
    """Backstepping control law for a strict-feedback system.

    Parameters
    ----------
    f, g : sequences of sympy expressions, length n
        ``x_i' = f_i + g_i x_{i+1}`` (``x_{n+1} = u``); ``f_i`` and ``g_i`` may depend on
        ``x_1..x_i`` only, and ``g_i`` must not vanish.
    states : sequence of sympy.Symbol, length n >= 2
    u : sympy.Symbol
        The input.
    phi : sympy expression, optional
        The designer's first virtual control ``phi(x_1)``; default
        ``(-f_1 - k_1 x_1) / g_1``.
    gains : sequence of positive numbers or symbols, optional
        ``k_1..k_n`` (``k_1`` is unused when ``phi`` is given); default all 1.
    region : float or mapping, optional
        Where ``V1dot`` is checked to be negative definite (as in ``check_definite``).
    timeout : float, optional
        Time limit of the symbolic check ``Vdot == V1dot - sum k_i z_i**2``.

    Returns
    -------
    StrictFeedbackDesign

    Raises
    ------
    ValueError
        If the lengths differ, ``f_i``/``g_i`` depend on later states or ``u``, ``phi``
        depends on more than ``x_1``, a gain is not positive, or ``phi`` does not make
        ``V1dot`` negative definite (with the counterexample).

    Examples
    --------
    Khalil (3rd ed.), Example 14.8: ``x1' = x1**2 - x1**3 + x2``, ``x2' = u``, with
    ``phi = -x1**2 - x1`` (keeping ``-x1**3``), gives ``V1dot = -x1**2 - x1**4``.

    >>> import sympy as sp
    >>> x1, x2, u = sp.symbols("x1 x2 u")
    >>> d = design_strict_feedback([x1**2 - x1**3, 0], [1, 1], [x1, x2], u, phi=-x1**2 - x1)
    >>> sp.expand(d.V1dot)
    -x1**4 - x1**2
    >>> design_strict_feedback([x1**2, 0], [1, 1], [x1, x2], u, phi=-x1**2 + x1)
    Traceback (most recent call last):
    ...
    ValueError: phi does not make V1dot = x1 (f1 + g1 phi) negative definite: ...
    """
    states = tuple(states)
    n = len(states)
    if n < 2 or not all(isinstance(s, sp.Symbol) for s in states):
        raise ValueError(f"states must be at least two sympy Symbols, got {states!r}")
    f = [sp.sympify(e) for e in f]
    g = [sp.sympify(e) for e in g]
    if len(f) != n or len(g) != n:
        raise ValueError(f"f and g must have one entry per state ({n}), got {len(f)} and {len(g)}")
    if not isinstance(u, sp.Symbol):
        raise ValueError(f"u must be a sympy Symbol, got {u!r}")
    for i in range(n):
        later = set(states[i + 1 :]) | {u}
        for name, e in (("f", f[i]), ("g", g[i])):
            bad = sorted(map(str, e.free_symbols & later))
            if bad:
                raise ValueError(
                    f"{name}[{i}] may depend on {states[: i + 1]} only (strict feedback), "
                    f"uses {bad}"
                )
        if g[i] == 0:
            raise ValueError(f"g[{i}] must not vanish")
    gains = [sp.S.One] * n if gains is None else [sp.sympify(k) for k in gains]
    if len(gains) != n:
        raise ValueError(f"gains must have {n} entries, got {len(gains)}")
    for i, k in enumerate(gains):
        if k.is_positive is not True:
            raise ValueError(f"gains[{i}] must be positive, got {k}")
    x1 = states[0]
    if phi is None:
        phi = (-f[0] - gains[0] * x1) / g[0]
    else:
        phi = sp.sympify(phi)
        bad = sorted(map(str, phi.free_symbols & (set(states[1:]) | {u})))
        if bad:
            raise ValueError(f"phi must be a function of {x1} (and parameters), uses {bad}")
    V1dot = sp.expand(x1 * (f[0] + g[0] * phi))
    check = check_definite(V1dot, [x1], "negative", region=region)
    if not check.holds:
        raise ValueError(
            f"phi does not make V1dot = x1 (f1 + g1 phi) negative definite: {check.message}"
        )
    xdot = [f[i] + g[i] * (states[i + 1] if i + 1 < n else u) for i in range(n)]
    alphas = [phi]
    z = [x1, states[1] - phi]
    for i in range(1, n):
        prev = alphas[-1]
        dprev = sum((sp.diff(prev, states[j]) * xdot[j] for j in range(i)), sp.S.Zero)
        alpha = (-f[i] + dprev - g[i - 1] * z[i - 1] - gains[i] * z[i]) / g[i]
        alphas.append(alpha)
        if i + 1 < n:
            z.append(states[i + 1] - alpha)
    law = alphas.pop()
    closed = [e.xreplace({u: law}) for e in xdot]
    V = sum((zi**2 for zi in z), sp.S.Zero) / 2
    Vdot = sum((sp.diff(V, s) * e for s, e in zip(states, closed, strict=True)), sp.S.Zero)
    expected = V1dot - sum((gains[i] * z[i] ** 2 for i in range(1, n)), sp.S.Zero)
    identity = check_identity(Vdot, expected, timeout=timeout)
    if not identity.holds:  # pragma: no cover - the recursion guarantees it
        raise RuntimeError(f"internal error: Vdot is not V1dot - sum k_i z_i^2: {identity}")
    return StrictFeedbackDesign(
        states, u, tuple(alphas), tuple(z), law, V, V1dot, Vdot, expected, identity, check, closed
    )
