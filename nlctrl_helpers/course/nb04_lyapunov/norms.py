"""Vector p-norms and the balls ``B_r`` they define (notes 4.2.2).

* :func:`p_norm` - ``||x||_p`` for ``p`` in ``[1, inf]``, column-wise for a batch.
* :func:`unit_ball_boundary` - the boundary of the 2-D ball ``{x : ||x||_p <= r}``, for plots.
* :func:`in_ball` - which points lie in ``B_r``.
* :func:`equivalence_constants` - ``c1, c2`` with ``c1 ||x||_q <= ||x||_p <= c2 ||x||_q`` in
  ``R^n``: all p-norms are equivalent, so a ball in one norm sits between two balls of
  another and the stability definitions do not depend on the norm chosen.

For ``p = inf`` the sum formula of the notes has no meaning; ``||x||_inf = max_i |x_i|``
is its limit as ``p -> inf`` (see erratum ``4.2.2-pnorm-inf``).

Examples
--------
>>> import numpy as np
>>> x = np.array([3.0, -4.0])
>>> [float(p_norm(x, p)) for p in (1, 2, np.inf)]
[7.0, 5.0, 4.0]
"""

from __future__ import annotations

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive

__all__ = ["p_norm", "unit_ball_boundary", "in_ball", "equivalence_constants"]


def _p(p) -> float:
    if isinstance(p, str) and p.strip().lower() in ("inf", "infinity", "oo"):
        return np.inf
    try:
        value = float(p)
    except (TypeError, ValueError):
        raise ValueError(f"p must be a number in [1, inf], got {p!r}") from None
    if np.isnan(value) or value < 1:
        raise ValueError(f"p must be in [1, inf], got {p!r}")
    return value


def p_norm(x, p=2):
    """Return ``||x||_p``; for a batch ``x`` of shape ``(n, m)``, one norm per column.

    Parameters
    ----------
    x : array_like, shape (n,) or (n, m)
        A vector, or one vector per column (the package's state convention).
    p : float or "inf", optional
        The norm index, in ``[1, inf]``. ``p = inf`` gives ``max_i |x_i|``.

    Returns
    -------
    float or numpy.ndarray
        The norm (shape ``(m,)`` for a batch).

    Raises
    ------
    ValueError
        For ``p < 1`` (not a norm: the triangle inequality fails) or a non-finite ``x``.

    Examples
    --------
    >>> float(p_norm([1.0, 1.0], 1)), float(p_norm([1.0, 1.0], "inf"))
    (2.0, 1.0)
    >>> p_norm([[3.0, 0.0], [4.0, 2.0]], 2)
    array([5., 2.])
    """
    pv = _p(p)
    arr = finite_array(x, "x", ndim=(1, 2))
    return np.linalg.norm(arr, ord=pv, axis=0)


def unit_ball_boundary(p=2, n_points: int = 400, radius: float = 1.0) -> np.ndarray:
    """Return points on the boundary of the 2-D ball ``{x : ||x||_p <= radius}``.

    Each direction ``(cos theta, sin theta)`` is scaled to p-norm ``radius``,
    so the curve is closed (first point repeated at the end) and exact.

    Parameters
    ----------
    p : float or "inf", optional
        Norm index in ``[1, inf]``.
    n_points : int, optional
        Number of directions, at least 8.
    radius : float, optional
        Ball radius ``r > 0``.

    Returns
    -------
    numpy.ndarray, shape (2, n_points + 1)
        The boundary curve.

    Examples
    --------
    >>> b = unit_ball_boundary(1, n_points=8)
    >>> np.allclose(np.abs(b).sum(axis=0), 1.0), b.shape
    (True, (2, 9))
    """
    pv = _p(p)
    if int(n_points) != n_points or n_points < 8:
        raise ValueError(f"n_points must be an integer >= 8, got {n_points!r}")
    r = positive(radius, "radius")
    theta = np.linspace(0.0, 2 * np.pi, int(n_points) + 1)
    d = np.vstack([np.cos(theta), np.sin(theta)])
    return r * d / np.linalg.norm(d, ord=pv, axis=0)


def in_ball(x, radius: float = 1.0, p=2):
    """Return whether ``x`` (or each column of ``x``) lies in ``B_r = {||x||_p <= r}``.

    Parameters
    ----------
    x : array_like, shape (n,) or (n, m)
        Point(s).
    radius : float, optional
        Ball radius ``r > 0``.
    p : float or "inf", optional
        Norm index in ``[1, inf]``.

    Returns
    -------
    bool or numpy.ndarray of bool

    Examples
    --------
    >>> in_ball([[0.6, 0.9], [0.6, 0.0]], 1.0, p=1).tolist()
    [False, True]
    """
    r = positive(radius, "radius")
    return p_norm(x, p) <= r


def equivalence_constants(p, q, n: int) -> tuple[float, float]:
    """Return the best ``c1, c2`` with ``c1 ||x||_q <= ||x||_p <= c2 ||x||_q`` on ``R^n``.

    For ``p <= q``: ``c1 = 1`` and ``c2 = n**(1/p - 1/q)``; for ``p > q`` the
    roles swap (``c1 = n**(1/p - 1/q)``, ``c2 = 1``). Both bounds are attained
    (by a unit vector and by the all-ones vector).

    Parameters
    ----------
    p, q : float or "inf"
        Norm indices in ``[1, inf]``.
    n : int
        Dimension, at least 1.

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> c1, c2 = equivalence_constants(1, "inf", 2)   # ||x||_inf <= ||x||_1 <= 2 ||x||_inf
    >>> c1, c2
    (1.0, 2.0)
    """
    pv, qv = _p(p), _p(q)
    n = finite_scalar(n, "n", low=1)
    if int(n) != n:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    exponent = (0.0 if np.isinf(pv) else 1 / pv) - (0.0 if np.isinf(qv) else 1 / qv)
    factor = float(n**exponent)
    return (1.0, factor) if pv <= qv else (factor, 1.0)
