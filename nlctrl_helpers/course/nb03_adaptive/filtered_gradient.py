"""Gradient and least-squares adaptation with filtered signals (notes 3.3.2).

Adding ``2 yd + y`` to both sides of the plant ``ydd = -a1 yd - a2 y + u`` and
dividing by the model polynomial ``(p + 1)^2`` (``p = d/dt``) gives a model that
is *linear in the ideal parameters* and uses only measured, filtered signals:

``y = theta1* yd_f + theta2* y_f + u_f`` (plus terms that decay like ``t e^{-t}``),
with ``yd_f = -p/(p+1)^2 y``, ``y_f = -1/(p+1)^2 y``, ``u_f = +1/(p+1)^2 u``.

(The notes print ``ydd`` on the left and a minus sign in ``u_f``: erratum
``3.3.2-filtered``.) With the prediction error
``eps = y - theta1 yd_f - theta2 y_f - u_f`` and ``J = eps^2/2``:

* gradient law (the notes'): ``theta_dot = gamma eps phi``, ``phi = [yd_f, y_f]``;
* least squares (beyond the notes): ``theta_dot = P phi eps``,
  ``P_dot = beta P - P phi phi' P`` (``P(0) = p0 I``), the continuous-time recursive
  least-squares estimator with forgetting rate ``beta >= 0``.

The controller is certainty equivalence: ``u = theta1 yd + theta2 y + r`` with
the current estimates.

Examples
--------
>>> sys_ = filtered_gradient_system("sine")
>>> sys_.state_names
('y', 'yd', 'ym', 'ymd', 'z', 'zd', 'w', 'wd', 'theta1', 'theta2')
>>> sys_.outputs["eps"]
theta1*zd + theta2*z - w + y
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import positive
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import (
    T,
    second_order_symbols,
)
from nlctrl_helpers.course.nb03_adaptive.mit_rule import adaptive_loop

__all__ = ["LAWS", "filtered_gradient_system", "initial_state", "filtered_parametrisation"]

#: Adaptation laws of :func:`filtered_gradient_system`.
LAWS = ("gradient", "least_squares")


def filtered_parametrisation() -> dict[str, sp.Expr]:
    """Return the filtered plant model in the Laplace domain (zero initial conditions).

    Returns
    -------
    dict
        ``"Y"``: the plant output ``U/(s^2 + a1 s + a2)``; ``"yd_f"``, ``"y_f"``,
        ``"u_f"``: the filtered signals; ``"model"``:
        ``theta1* yd_f + theta2* y_f + u_f``, equal to ``Y``. Symbols ``s``,
        ``U`` and ``a1, a2``.

    Examples
    --------
    >>> d = filtered_parametrisation()
    >>> sp.simplify(d["model"] - d["Y"])
    0
    """
    s, U = sp.symbols("s U")
    sym = second_order_symbols()
    a1, a2 = sym["a1"], sym["a2"]
    lam = (s + 1) ** 2
    Y = U / (s**2 + a1 * s + a2)
    yd_f, y_f, u_f = -s * Y / lam, -Y / lam, U / lam
    return {
        "Y": Y,
        "yd_f": yd_f,
        "y_f": y_f,
        "u_f": u_f,
        "model": (a1 - 2) * yd_f + (a2 - 1) * y_f + u_f,
    }


@cache
def filtered_gradient_system(reference: str = "sine", law: str = "gradient") -> SymbolicSystem:
    """Build the certainty-equivalence loop with filtered-signal adaptation (notes 3.3.2).

    Parameters
    ----------
    reference : {"step", "sine", "square"}
        Reference type (amplitude ``A``, frequency ``omega``).
    law : {"gradient", "least_squares"}
        ``"gradient"``: ``theta_dot = gamma eps phi`` (the notes' law, one gain
        ``gamma`` for both parameters); ``"least_squares"``:
        ``theta_dot = P phi eps``, ``P_dot = beta P - P phi phi' P``, three extra
        states ``P11, P12, P22`` whose initial value sets the gain (``gamma``
        unused) and an extra parameter ``beta`` (forgetting rate, default 0).

    Returns
    -------
    SymbolicSystem
        States ``y, yd, ym, ymd, z, zd, w, wd, theta1, theta2`` (``z = y/(p+1)^2``,
        so ``y_f = -z`` and ``yd_f = -zd``; ``w = u/(p+1)^2 = u_f``), then
        ``P11, P12, P22`` for least squares. Outputs ``e = y - ym``, ``eps``,
        ``u``, ``r``.

    Examples
    --------
    >>> filtered_gradient_system("step", "least_squares").n_states
    13
    """
    loop = adaptive_loop(reference)
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got {law!r}")
    y, yd, ym, ymd, th1, th2 = (loop[n] for n in ("y", "yd", "ym", "ymd", "theta1", "theta2"))
    g, r, u, params = loop["gamma"], loop["r"], loop["u"], loop["params"]
    z, zd, w, wd = sp.symbols("z zd w wd", real=True)
    phi = sp.Matrix([-zd, -z])  # [yd_f, y_f]
    eps = y - th1 * phi[0] - th2 * phi[1] - w
    states = [y, yd, ym, ymd, z, zd, w, wd, th1, th2]
    rhs = [*loop["rhs"], zd, -2 * zd - z + y, wd, -2 * wd - w + u]
    if law == "gradient":
        rhs += list(g * eps * phi)
    else:
        p11, p12, p22 = sp.symbols("P11 P12 P22", real=True)
        P = sp.Matrix([[p11, p12], [p12, p22]])
        rhs += list(P * phi * eps)
        beta = sp.Symbol("beta", real=True)
        params = [*params, Parameter(beta, 0.0, 0.0, 2.0, 0.05, "forgetting rate")]
        Pdot = beta * P - P * phi * phi.T * P
        states += [p11, p12, p22]
        rhs += [Pdot[0, 0], Pdot[0, 1], Pdot[1, 1]]
    return SymbolicSystem(
        states,
        rhs,
        params=params,
        time=T,
        outputs={"e": y - ym, "eps": eps, "u": u, "r": r},
        name=f"filtered {law.replace('_', ' ')}, {reference} reference",
    )


def initial_state(system: SymbolicSystem, theta0=(0.0, 0.0), p0: float = 10.0) -> np.ndarray:
    """Return the initial state of :func:`filtered_gradient_system`: plant at rest, ``P(0) = p0 I``.

    Parameters
    ----------
    system : SymbolicSystem
        A system from :func:`filtered_gradient_system`.
    theta0 : pair of float, optional
        Initial estimates ``(theta1, theta2)``.
    p0 : float, optional
        Initial covariance scale for least squares, > 0.

    Returns
    -------
    numpy.ndarray

    Examples
    --------
    >>> initial_state(filtered_gradient_system("sine", "least_squares"), p0=5.0)[-3:]
    array([5., 0., 5.])
    """
    p0 = positive(p0, "p0")
    x0 = np.zeros(system.n_states)
    names = system.state_names
    x0[names.index("theta1")], x0[names.index("theta2")] = theta0
    if "P11" in names:
        x0[names.index("P11")] = x0[names.index("P22")] = p0
    return x0
