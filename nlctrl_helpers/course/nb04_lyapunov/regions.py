"""Basins of attraction, limit cycles and level sets of 2-D systems (notes 4.4.1).

* :func:`basin_grid` - simulate a grid of initial states with
  :func:`~nlctrl_helpers.core.simulation.simulate_batch` and sort them into
  converged, escaped and undecided: the *true* basin, as far as a finite
  simulation can tell.
* :func:`limit_cycle` - one period of an attracting periodic orbit (e.g. the
  Van der Pol cycle, which bounds the basin of the reversed system).
* :func:`inside_curve`, :func:`polygon_area` - point-in-curve and area of a closed curve.
* :func:`level_set_lines` - level sets ``V = c`` of any ``V(x1, x2)`` as one
  NaN-separated line, so a panel can redraw them in place with ``set_data``.

Examples
--------
>>> import numpy as np
>>> square = np.array([[0.0, 1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0, 0.0]])
>>> polygon_area(square), inside_curve(square, [[0.5, 2.0], [0.5, 0.5]]).tolist()
(1.0, [True, False])
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive
from nlctrl_helpers.core.live import live_simulate
from nlctrl_helpers.core.simulation import Trajectory, simulate, simulate_batch
from nlctrl_helpers.core.systems import SymbolicSystem

__all__ = [
    "BasinEstimate",
    "basin_grid",
    "limit_cycle",
    "inside_curve",
    "polygon_area",
    "level_set_lines",
]


@dataclass(frozen=True)
class BasinEstimate:
    """Outcome of :func:`basin_grid`.

    Attributes
    ----------
    X0 : numpy.ndarray, shape (2, m)
        The initial states (grid points, row by row).
    shape : tuple of int
        Grid shape ``(n_y, n_x)``, to reshape the masks for ``imshow``.
    converged : numpy.ndarray of bool, shape (m,)
        Final state within ``converge_tol`` of the origin.
    escaped : numpy.ndarray of bool, shape (m,)
        Passed ``escape_norm``.
    undecided : numpy.ndarray of bool, shape (m,)
        Neither (near the basin boundary, or slow); a longer run decides them.
    trajectory : Trajectory
        The batch simulation.

    Examples
    --------
    >>> from nlctrl_helpers.course.nb04_lyapunov.stability_examples import reversed_van_der_pol
    >>> b = basin_grid(reversed_van_der_pol(), (-3, 3), (-3, 3), n=5)
    >>> bool(b.converged.reshape(b.shape)[2, 2]), bool(b.escaped.reshape(b.shape)[0, 0])
    (True, True)
    """

    X0: np.ndarray
    shape: tuple
    converged: np.ndarray
    escaped: np.ndarray
    undecided: np.ndarray
    trajectory: Trajectory


def basin_grid(
    system: SymbolicSystem,
    xlim,
    ylim,
    n: int = 41,
    params: Mapping | None = None,
    *,
    t_final: float = 12.0,
    escape_norm: float = 10.0,
    converge_tol: float = 0.05,
) -> BasinEstimate:
    """Simulate an ``n x n`` grid of initial states and classify each run.

    The batch uses RK45 at ``rtol=1e-3`` (picture accuracy: the class of a
    run, not its digits, is wanted); runs that blow up are frozen at
    ``escape_norm``.

    Parameters
    ----------
    system : SymbolicSystem
        A 2-state continuous-time system with an equilibrium at the origin.
    xlim, ylim : tuple of float
        Grid ranges.
    n : int, optional
        Grid points per axis, in [3, 201].
    params : mapping, optional
        Parameter values.
    t_final : float, optional
        Simulated time.
    escape_norm : float, optional
        Norm beyond which a run counts as escaped.
    converge_tol : float, optional
        Final norm below which a run counts as converged.

    Returns
    -------
    BasinEstimate

    Examples
    --------
    >>> from nlctrl_helpers.course.nb04_lyapunov.stability_examples import reversed_van_der_pol
    >>> b = basin_grid(reversed_van_der_pol(), (-3, 3), (-3, 3), n=11)
    >>> int(b.converged.sum() + b.escaped.sum() + b.undecided.sum())
    121
    """
    n = int(finite_scalar(n, "n", low=3, high=201))
    x_lo, x_hi = finite_array(xlim, "xlim", shape=(2,))
    y_lo, y_hi = finite_array(ylim, "ylim", shape=(2,))
    if not (x_lo < x_hi and y_lo < y_hi):
        raise ValueError(f"xlim and ylim must be increasing pairs, got {xlim}, {ylim}")
    t_final = positive(t_final, "t_final")
    escape_norm = positive(escape_norm, "escape_norm")
    converge_tol = positive(converge_tol, "converge_tol")
    gx, gy = np.meshgrid(np.linspace(x_lo, x_hi, n), np.linspace(y_lo, y_hi, n))
    X0 = np.vstack([gx.ravel(), gy.ravel()])
    tr = simulate_batch(
        system,
        X0,
        t_final,
        params,
        method="RK45",
        rtol=1e-3,
        atol=1e-6,
        escape_norm=escape_norm,
        n_points=40,
    )
    escaped = np.asarray(tr.escaped, dtype=bool)
    final = np.linalg.norm(tr.x[:, :, -1], axis=0)
    converged = ~escaped & (final <= converge_tol)
    undecided = ~escaped & ~converged
    return BasinEstimate(X0, (n, n), converged, escaped, undecided, tr)


def limit_cycle(
    system: SymbolicSystem,
    x0,
    params: Mapping | None = None,
    *,
    t_settle: float = 30.0,
    t_window: float = 30.0,
    n_points: int = 6001,
    fast: bool = False,
) -> np.ndarray:
    """Return one period of the attracting periodic orbit reached from ``x0``.

    The system is simulated for ``t_settle + t_window``; in the window the
    last two upward crossings of ``x2 = 0`` bound one period.

    Parameters
    ----------
    system : SymbolicSystem
        A 2-state system with an attracting periodic orbit around the origin.
    x0 : array_like, shape (2,)
        Start in the orbit's basin.
    params : mapping, optional
        Parameter values.
    t_settle, t_window : float, optional
        Settling time, and the window searched for a period.
    n_points : int, optional
        Output samples of the simulation.
    fast : bool, optional
        Integrate with :func:`~nlctrl_helpers.core.live.live_simulate` (LSODA stepped in
        Fortran, checked for accuracy the same way; faster for live panels) instead of
        ``simulate``.

    Returns
    -------
    numpy.ndarray, shape (2, N)
        The closed curve (first and last points nearly equal).

    Raises
    ------
    RuntimeError
        If the run did not end ``"ok"`` or no full period was found.

    Examples
    --------
    >>> from nlctrl_helpers.course.nb04_lyapunov.stability_examples import van_der_pol
    >>> cyc = limit_cycle(van_der_pol(), [2.0, 0.0])
    >>> round(float(cyc[0].max()), 2)   # the Van der Pol cycle reaches x1 ~ 2.01 for mu = 1
    2.01
    """
    t_settle = positive(t_settle, "t_settle")
    t_window = positive(t_window, "t_window")
    if fast:
        tr = live_simulate(system, x0, t_settle + t_window, params, n_points=n_points,
                           rtol=1e-8, atol=1e-10)  # fmt: skip
    else:
        tr = simulate(system, x0, t_settle + t_window, params, n_points=n_points)
    if not tr.ok:
        raise RuntimeError(f"limit_cycle: simulation ended with {tr.status}: {tr.message}")
    x = tr.x[:, tr.t >= t_settle]
    s = np.sign(x[1])
    up = np.where((s[:-1] < 0) & (s[1:] >= 0))[0]
    if up.size < 2:
        raise RuntimeError("limit_cycle: no full period found; increase t_window")
    return x[:, up[-2] : up[-1] + 2]


def inside_curve(curve, X) -> np.ndarray:
    """Return which columns of ``X`` lie inside the closed curve ``curve``.

    Parameters
    ----------
    curve : array_like, shape (2, N)
        A simple closed curve.
    X : array_like, shape (2, m)
        Points.

    Returns
    -------
    numpy.ndarray of bool, shape (m,)

    Examples
    --------
    >>> from nlctrl_helpers.course.nb04_lyapunov.norms import unit_ball_boundary
    >>> inside_curve(unit_ball_boundary(2), [[0.0, 0.9], [0.0, 0.9]]).tolist()
    [True, False]
    """
    from matplotlib.path import Path

    curve = finite_array(curve, "curve", shape=(2, None))
    X = finite_array(X, "X", shape=(2, None))
    return Path(curve.T).contains_points(X.T)


def polygon_area(curve) -> float:
    """Return the area enclosed by a closed curve (shoelace formula).

    Examples
    --------
    >>> from nlctrl_helpers.course.nb04_lyapunov.norms import unit_ball_boundary
    >>> round(polygon_area(unit_ball_boundary(2, n_points=2000)), 4)
    3.1416
    """
    c = finite_array(curve, "curve", shape=(2, None))
    x, y = c
    return float(abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2)


def level_set_lines(V: Callable, xlim, ylim, levels, n_grid: int = 151) -> np.ndarray:
    """Return the level sets ``V = c`` for all ``c`` in ``levels`` as one NaN-separated line.

    Parameters
    ----------
    V : callable
        ``V(X1, X2)`` on mesh grids (vectorised).
    xlim, ylim : tuple of float
        Plotted ranges.
    levels : sequence of float
        Levels ``c``.
    n_grid : int, optional
        Grid points per axis, in [10, 1000].

    Returns
    -------
    numpy.ndarray, shape (2, N)
        Segments separated by NaN columns (``line.set_data(*lines)``).

    Examples
    --------
    >>> lines = level_set_lines(lambda a, b: a**2 + b**2, (-2, 2), (-2, 2), [1.0])
    >>> r = np.hypot(*lines[:, ~np.isnan(lines[0])])
    >>> bool(np.allclose(r, 1.0, atol=1e-3))
    True
    """
    import contourpy

    n_grid = int(finite_scalar(n_grid, "n_grid", low=10, high=1000))
    x_lo, x_hi = finite_array(xlim, "xlim", shape=(2,))
    y_lo, y_hi = finite_array(ylim, "ylim", shape=(2,))
    g1, g2 = np.meshgrid(np.linspace(x_lo, x_hi, n_grid), np.linspace(y_lo, y_hi, n_grid))
    with np.errstate(all="ignore"):
        z = np.asarray(V(g1, g2), dtype=float) * np.ones_like(g1)
    gen = contourpy.contour_generator(g1, g2, np.where(np.isfinite(z), z, np.nan))
    pieces = []
    for c in np.atleast_1d(np.asarray(levels, dtype=float)):
        for seg in gen.lines(float(c)):
            pieces.append(seg.T)
            pieces.append(np.full((2, 1), np.nan))
    if not pieces:
        return np.full((2, 1), np.nan)
    return np.hstack(pieces)
