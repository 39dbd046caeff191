"""Shared pieces of the adaptive-control examples (notes section 3).

* :func:`reference_signal` - the reference inputs ``r(t)`` of the examples, as
  sympy expressions of the time symbol :data:`T` (so they can sit in a
  :class:`~nlctrl_helpers.core.systems.SymbolicSystem` right-hand side).
* The second-order example of notes 3.3.1/3.3.2: plant
  ``ydd = -a1 yd - a2 y + u``, reference model ``ymdd = -2 ymd - ym + r``,
  controller ``u = theta1 yd + theta2 y + r`` and its ideal parameters
  (:func:`ideal_parameters`).

Examples
--------
>>> import sympy as sp
>>> reference_signal("sine", amplitude=2.0, omega=0.5)
2.0*sin(0.5*t)
>>> ideal_parameters(3, 5)
(1, 4)
"""

from __future__ import annotations

import sympy as sp

from nlctrl_helpers.core._validate import finite_scalar, positive

__all__ = [
    "REFERENCE_KINDS",
    "T",
    "closed_loop_coefficients",
    "ideal_parameters",
    "reference_signal",
    "second_order_symbols",
]

#: The time symbol of every adaptive-control system (the package's default ``t``).
T = sp.Symbol("t", real=True)

#: Reference types understood by :func:`reference_signal`.
REFERENCE_KINDS = ("none", "step", "sine", "square")


def reference_signal(kind: str, amplitude=1.0, omega=1.0, *, sharpness: float = 8.0):
    """Return the reference ``r(t)`` as a sympy expression of :data:`T`.

    Parameters
    ----------
    kind : {"none", "step", "sine", "square"}
        ``"none"``: ``r = 0`` (the notes' MRAC example); ``"step"``: ``r = A``
        for ``t >= 0``; ``"sine"``: ``r = A sin(omega t)``; ``"square"``: a
        smooth square wave ``A tanh(sharpness sin(omega t))`` (smooth, so the
        integrator needs no special care at the switches).
    amplitude : float or sympy.Symbol
        ``A`` (a number or a symbol, e.g. a panel parameter).
    omega : float or sympy.Symbol
        Angular frequency in rad/s (sine and square).
    sharpness : float, optional
        Steepness of the square wave's edges, > 0.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ValueError
        For an unknown ``kind`` or a non-positive ``sharpness``.

    Examples
    --------
    >>> reference_signal("step", amplitude=3)
    3
    >>> reference_signal("square", omega=2)
    1.0*tanh(8.0*sin(2*t))
    >>> reference_signal("ramp")
    Traceback (most recent call last):
    ...
    ValueError: kind must be one of ('none', 'step', 'sine', 'square'), got 'ramp'
    """
    if kind not in REFERENCE_KINDS:
        raise ValueError(f"kind must be one of {REFERENCE_KINDS}, got {kind!r}")
    sharpness = positive(sharpness, "sharpness")
    A, w = sp.sympify(amplitude), sp.sympify(omega)
    if kind == "none":
        return sp.S.Zero
    if kind == "step":
        return A
    if kind == "sine":
        return A * sp.sin(w * T)
    return A * sp.tanh(sp.Float(sharpness) * sp.sin(w * T))


def second_order_symbols() -> dict[str, sp.Symbol]:
    """Return the symbols of the second-order example, by name.

    The names are ``y, yd, ym, ymd, a1, a2, theta1, theta2, r`` (``yd`` is
    ``dy/dt``); all are real.

    Examples
    --------
    >>> sorted(second_order_symbols())[:4]
    ['a1', 'a2', 'r', 'theta1']
    """
    names = "y yd ym ymd a1 a2 theta1 theta2 r"
    return dict(zip(names.split(), sp.symbols(names, real=True), strict=True))


def closed_loop_coefficients(a1, a2, theta1, theta2) -> tuple:
    """Closed-loop damping and stiffness of ``ydd = -a1 yd - a2 y + theta1 yd + theta2 y + r``.

    The closed loop is ``ydd = -c1 yd - c0 y + r`` with ``c1 = a1 - theta1`` and
    ``c0 = a2 - theta2``; it matches the model ``ymdd = -2 ymd - ym + r`` when
    ``(c1, c0) = (2, 1)``.

    Examples
    --------
    >>> closed_loop_coefficients(1.0, 2.0, -1.0, 1.0)
    (2.0, 1.0)
    """
    return (a1 - theta1, a2 - theta2)


def ideal_parameters(a1, a2) -> tuple:
    """Return the perfect-knowledge controller parameters ``(theta1*, theta2*)``.

    Matching ``a1 - theta1 = 2`` and ``a2 - theta2 = 1`` gives
    ``theta1* = a1 - 2`` and ``theta2* = a2 - 1`` (the notes print
    ``theta2* = a1 - 1``: erratum ``3.3.1-theta2``).

    Parameters
    ----------
    a1, a2 : float or sympy expression
        Plant coefficients (finite when numbers).

    Returns
    -------
    tuple
        ``(a1 - 2, a2 - 1)``.

    Examples
    --------
    >>> ideal_parameters(1.0, 2.0)
    (-1.0, 1.0)
    """
    vals = []
    for value, name in ((a1, "a1"), (a2, "a2")):
        if isinstance(value, sp.Basic) and not value.is_number:
            vals.append(value)
        else:
            vals.append(finite_scalar(value, name) if not isinstance(value, int) else value)
    return (vals[0] - 2, vals[1] - 1)
