"""One-call phase portrait of a planar system: :func:`phase_portrait`.

It finds and classifies the equilibria in the box
(:func:`nlctrl_helpers.core.analysis.equilibria` and
:func:`~nlctrl_helpers.core.analysis.classify`), draws the vector field or streamlines,
the stable and unstable manifolds of every saddle, nullclines on request, trajectories
from a seed set (the box's edges, an interior grid and small rings around the
non-saddle equilibria; escaping runs marked), and optional Lyapunov level sets and a
region-of-attraction estimate (:func:`nlctrl_helpers.core.lyapunov.decrease_region_estimate`).
The drawing itself is :func:`nlctrl_helpers.widgets.plots.plot_phase_portrait`.

Examples
--------
>>> import sympy as sp
>>> x1, x2 = sp.symbols("x1 x2")
>>> res = phase_portrait(([x2, -sp.sin(x1) - 0.5 * x2], [x1, x2]), [(-4, 4), (-3, 3)])
>>> [c.type for c in res.classifications]
['saddle', 'stable focus', 'saddle']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core._validate import finite_scalar
from nlctrl_helpers.core.analysis import (
    Classification,
    Equilibria,
    box_bounds,
    classify,
    equilibria,
)
from nlctrl_helpers.core.lyapunov import numeric_setup
from nlctrl_helpers.core.simulation import simulate_batch
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.widgets.plots import PhasePortrait, plot_phase_portrait

__all__ = ["PortraitResult", "phase_portrait"]

SEPARATRIX_COLOR = "tab:purple"
NULLCLINE_COLORS = ("tab:orange", "tab:cyan")
ESTIMATE_COLOR = "k"
_SHORT = {
    "stable node": "stable node",
    "unstable node": "unstable node",
    "stable focus": "stable focus",
    "unstable focus": "unstable focus",
    "saddle": "saddle",
    "centre or inconclusive": "centre?",
    "non-hyperbolic": "non-hyperbolic",
}


@dataclass
class PortraitResult:
    """What :func:`phase_portrait` drew and computed.

    Attributes
    ----------
    fig, ax : matplotlib Figure and Axes
    portrait : PhasePortrait
        Artists of the field, trajectories, level sets (from ``plot_phase_portrait``).
    equilibria : Equilibria
        The equilibria in the box.
    classifications : list of Classification
        One per equilibrium, in the same order.
    separatrices : list of matplotlib.lines.Line2D
        Stable (dashed) and unstable (solid) manifolds of the saddles.
    nullclines : list
        Contour sets of ``f1 = 0`` and ``f2 = 0`` (empty unless asked for).
    trajectories : Trajectory
        The simulated runs from the seed set (``x`` of shape (2, m, N), ``escaped``).
    estimate_line : matplotlib.lines.Line2D or None
        Boundary of the region-of-attraction estimate, when one was given.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> res = phase_portrait(([y, -x - y], [x, y]), 2, trajectories=False)
    >>> len(res.equilibria), res.trajectories is None
    (1, True)
    """

    fig: object
    ax: object
    portrait: PhasePortrait
    equilibria: Equilibria
    classifications: list[Classification]
    separatrices: list = field(default_factory=list)
    nullclines: list = field(default_factory=list)
    trajectories: object = None
    estimate_line: object = None


def _default_seeds(low, high, eqs: Equilibria, classes, n_edge: int) -> np.ndarray:
    span = high - low
    t = (np.arange(n_edge) + 0.5) / n_edge
    edges = [
        np.vstack([low[0] + span[0] * t, np.full(n_edge, low[1])]),
        np.vstack([low[0] + span[0] * t, np.full(n_edge, high[1])]),
        np.vstack([np.full(n_edge, low[0]), low[1] + span[1] * t]),
        np.vstack([np.full(n_edge, high[0]), low[1] + span[1] * t]),
    ]
    g = (np.arange(3) + 0.5) / 3
    G1, G2 = np.meshgrid(low[0] + span[0] * g, low[1] + span[1] * g)
    chunks = [*edges, np.vstack([G1.ravel(), G2.ravel()])]
    ring = np.array([[np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 4, endpoint=False)])
    for p, c in zip(eqs, classes, strict=True):
        if c.type != "saddle":
            radius = 0.06 * span
            chunks.append(p[:, None] + (ring * radius).T)
    return np.hstack(chunks)


def _streamlines(ax, field_fn, low, high, n_seed: int):
    """Draw direction-field streamlines (one LineCollection and arrows); return the collection.

    Seeds on an ``n_seed x n_seed`` grid; each line follows the normalised field forwards
    and backwards with fixed Heun steps, all lines at once with numpy, and stops at the
    box's edge or where the field vanishes. Much faster than ``matplotlib.streamplot``
    (a Python loop per line), and deterministic.
    """
    from matplotlib.collections import LineCollection

    span = high - low
    g = (np.arange(n_seed) + 0.5) / n_seed
    G1, G2 = np.meshgrid(low[0] + span[0] * g, low[1] + span[1] * g)
    seeds = np.vstack([G1.ravel(), G2.ravel()])
    n_steps = 16
    h = 0.9 / n_seed / n_steps  # in box units: each half-line about 0.9 cell long

    def direction(X):
        F = field_fn(X) / span[:, None]  # box units
        norm = np.hypot(F[0], F[1])
        with np.errstate(all="ignore"):
            D = np.where(norm > 1e-12, F / norm, np.nan)
        return D * span[:, None]

    halves = []
    for sgn in (1.0, -1.0):
        X = seeds.copy()
        path = [X]
        for _ in range(n_steps):
            with np.errstate(all="ignore"):
                k1 = direction(X)
                k2 = direction(X + sgn * h * k1)
                X = X + sgn * h * 0.5 * (k1 + k2)
            out = np.any((X < low[:, None]) | (X > high[:, None]), axis=0)
            X = np.where(out, np.nan, X)
            path.append(X)
        halves.append(np.array(path))  # (steps + 1, 2, m)
    full = np.concatenate([halves[1][::-1], halves[0][1:]], axis=0)  # (2 steps + 1, 2, m)
    segs = np.transpose(full, (2, 0, 1))  # (m, N, 2)
    lc = LineCollection(list(segs), colors="0.7", linewidths=0.8, zorder=0.5)
    ax.add_collection(lc)
    with np.errstate(all="ignore"):
        D = direction(seeds) / span[:, None]
    ax.quiver(
        seeds[0], seeds[1], D[0] * span[0], D[1] * span[1], angles="xy", pivot="mid",
        color="0.6", scale=2.2 * n_seed, width=0.0025, headwidth=5, headlength=5, zorder=0.6,
    )  # fmt: skip
    return lc


def _manifolds(system, reverse, eqs, classes, span, t_final, escape):
    """Return ``[(x (2, N), stable?)]``: branches of the saddles' manifolds."""
    starts, which = [], []
    for p, c in zip(eqs, classes, strict=True):
        if c.type != "saddle":
            continue
        w, vecs = np.linalg.eig(c.A)
        for lam, v in zip(w.real, vecs.real.T, strict=True):
            v = v / np.linalg.norm(v / span)
            for sgn in (1.0, -1.0):
                starts.append(p + sgn * 1e-3 * v)
                which.append(lam < 0)
    if not starts:
        return []
    X0 = np.array(starts).T
    which = np.array(which)
    out = []
    for stable, sysm in ((True, reverse), (False, system)):
        idx = np.flatnonzero(which == stable)
        if idx.size:
            tr = simulate_batch(
                sysm, X0[:, idx], t_final, method="DP45", n_points=600, escape_norm=escape
            )
            out.extend((tr.x[:, j, :], stable) for j in range(idx.size))
    return out


def phase_portrait(
    system,
    box,
    *,
    params: Mapping | None = None,
    ax=None,
    field: str = "stream",
    density: int = 25,
    trajectories: bool = True,
    seeds=None,
    t_final: float = 12.0,
    separatrices: bool = True,
    nullclines: bool = False,
    V=None,
    levels=None,
    estimate=None,
    labels: Sequence[str] | None = None,
    legend: bool = True,
    solve_timeout: float = 1.0,
    figsize=(5.5, 4.8),
) -> PortraitResult:
    """Draw the phase portrait of a planar system in one call.

    Parameters
    ----------
    system : SymbolicSystem or (f, states) pair
        A continuous-time system with two states (inputs are held at 0).
    box : float, mapping or sequence of two pairs
        The plotted box: a half-width, ``{state: (low, high)}`` or
        ``[(x1_low, x1_high), (x2_low, x2_high)]``.
    params : mapping, optional
        Parameter values by name (a system's defaults fill the rest).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.
    field : {"stream", "quiver"}, optional
        Streamlines (short lines of the direction field through a grid, with arrows) or
        normalised arrows.
    density : int, optional
        Grid points per axis of the arrows (streamlines: half as many seeds).
    trajectories : bool, optional
        Simulate and draw trajectories from the seed set.
    seeds : array_like, shape (2, m), optional
        Initial states instead of the default set (the box's edges, a 3 x 3 interior
        grid and rings around the non-saddle equilibria).
    t_final : float, optional
        Horizon of the trajectories and of the manifolds.
    separatrices : bool, optional
        Draw the stable (dashed, integrated backwards) and unstable (solid) manifolds
        of every saddle.
    nullclines : bool, optional
        Draw ``f1 = 0`` and ``f2 = 0``.
    V : sympy expression, optional
        A Lyapunov function of the two states; its level sets are drawn.
    levels : int or array_like, optional
        Levels of ``V``.
    estimate : RegionEstimate, optional
        A region-of-attraction estimate (from ``decrease_region_estimate``); its
        boundary is drawn.
    labels : sequence of str, optional
        Axis labels (default the state names).
    legend : bool, optional
        Draw a legend.
    solve_timeout : float, optional
        Time limit of ``sympy.solve`` in the equilibrium search (Newton from a grid
        runs in any case).
    figsize : tuple of float, optional
        Size of a new figure.

    Returns
    -------
    PortraitResult
        Figure, axes, artists, the equilibria and their classification, trajectories.

    Raises
    ------
    ValueError
        For a system without exactly two states, a bad box, or an unknown ``field``.

    Examples
    --------
    Van der Pol's oscillator (Khalil, Example 2.6 with ``eps = 1``): an unstable focus
    at the origin inside a stable limit cycle.

    >>> import sympy as sp
    >>> x1, x2 = sp.symbols("x1 x2")
    >>> vdp = ([x2, -x1 + (1 - x1**2) * x2], [x1, x2])
    >>> res = phase_portrait(vdp, 3, nullclines=True)
    >>> res.classifications[0].type, len(res.nullclines)
    ('unstable focus', 2)
    """
    f, states, kind, _ = numeric_setup(system, params, None, 0.0)
    if kind != "continuous" or len(states) != 2:
        raise ValueError(
            f"phase_portrait needs a continuous-time system with 2 states, got {kind} time "
            f"with {len(states)}"
        )
    if field not in ("stream", "quiver"):
        raise ValueError(f"field must be 'stream' or 'quiver', got {field!r}")
    t_final = finite_scalar(t_final, "t_final", low=0.0, low_open=True)
    low, high, _ = box_bounds(box, states)
    span = high - low
    sysm = SymbolicSystem(list(states), list(f))
    reverse = SymbolicSystem(list(states), [-e for e in f])
    eqs = equilibria(
        (f, list(states)), [(low[0], high[0]), (low[1], high[1])], timeout=solve_timeout
    )
    classes = [classify((f, list(states)), p) for p in eqs]
    rhs = lambdify(list(states), list(f), modules="numpy")

    def field_fn(X):
        return np.array([np.broadcast_to(np.asarray(v, float), X[0].shape) for v in rhs(*X)])

    escape = 50.0 * float(np.max(np.maximum(np.abs(low), np.abs(high))))
    tr = None
    if trajectories:
        X0 = (
            _default_seeds(low, high, eqs, classes, 4)
            if seeds is None
            else np.asarray(seeds, dtype=float)
        )
        tr = simulate_batch(sysm, X0, t_final, method="DP45", n_points=400, escape_norm=escape)
    Vfn = None
    if V is not None:
        Vfn = lambdify(list(states), sp.sympify(V), modules="numpy")
    pp = plot_phase_portrait(
        field_fn,
        (low[0], high[0]),
        (low[1], high[1]),
        trajectories=None if tr is None else tr.x,
        V=None if Vfn is None else (lambda a, b: np.broadcast_to(Vfn(a, b), a.shape)),
        levels=levels,
        escaped=None if tr is None else tr.escaped,
        ax=ax,
        kind="quiver",
        density=density if field == "quiver" else 3,
        labels=tuple(labels) if labels else tuple(map(str, states)),
        equilibria=eqs.points if len(eqs) else None,
        legend=False,
        figsize=figsize,
    )
    fig, ax = pp.fig, pp.ax
    if field == "stream":
        pp.field.remove()
        pp.field = _streamlines(ax, field_fn, low, high, max(6, density // 2))
    handles = list(pp.legend.legend_handles) if pp.legend is not None else []
    for p, c in zip(eqs, classes, strict=True):
        ax.annotate(
            _SHORT.get(c.type, c.type),
            p,
            textcoords="offset points",
            xytext=(5, 5),
            fontsize="x-small",
        )
    sep_lines = []
    if separatrices:
        for x, stable in _manifolds(sysm, reverse, eqs, classes, span, t_final, escape):
            (line,) = ax.plot(
                x[0], x[1], color=SEPARATRIX_COLOR, linewidth=1.8, linestyle="--" if stable else "-"
            )
            sep_lines.append(line)
    null_sets = []
    if nullclines:
        g1, g2 = np.meshgrid(np.linspace(low[0], high[0], 201), np.linspace(low[1], high[1], 201))
        F = field_fn(np.array([g1, g2]))
        for comp, color in zip(F, NULLCLINE_COLORS, strict=True):
            null_sets.append(ax.contour(g1, g2, comp, levels=[0.0], colors=color, linewidths=1.2))
    est_line = None
    if estimate is not None:
        b = estimate.boundary()
        (est_line,) = ax.plot(b[0], b[1], color=ESTIMATE_COLOR, linewidth=2.0)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    if legend:
        from matplotlib.lines import Line2D

        if tr is not None:
            handles.append(Line2D([], [], color="tab:blue", label="trajectory"))
            if np.any(tr.escaped):
                handles.append(Line2D([], [], color="tab:red", marker="x", ls="", label="escaped"))
        if Vfn is not None:
            handles.append(Line2D([], [], color="tab:green", label="V level sets"))
        if len(eqs):
            handles.append(Line2D([], [], marker="o", mfc="w", mec="k", ls="", label="equilibrium"))
        if sep_lines:
            handles.append(Line2D([], [], color=SEPARATRIX_COLOR, label="unstable manifold"))
            handles.append(Line2D([], [], color=SEPARATRIX_COLOR, ls="--", label="stable manifold"))
        for name, color, _ in zip(states, NULLCLINE_COLORS, null_sets, strict=False):
            handles.append(Line2D([], [], color=color, label=f"{name}' = 0"))
        if est_line is not None:
            handles.append(Line2D([], [], color=ESTIMATE_COLOR, lw=2, label="region estimate"))
        ax.legend(handles=handles, loc="upper right", fontsize="x-small")
    return PortraitResult(fig, ax, pp, eqs, classes, sep_lines, null_sets, tr, est_line)
