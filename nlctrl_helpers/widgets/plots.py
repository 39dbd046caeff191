"""Static plots of simulations: time responses and phase portraits.

Every function draws on a :class:`matplotlib.figure.Figure` it creates itself
(never through ``pyplot``, so no figure piles up in a notebook) or on axes passed
in, and returns the artists, so that a caller (e.g. a :class:`~nlctrl_helpers.widgets.panels.Panel`)
can update them in place with ``line.set_data(...)`` instead of drawing anew.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0, 5, 101)
>>> fig, ax, lines = plot_time_response(None, t, np.vstack([np.cos(t), -np.sin(t)]),
...                                     labels=["angle", "rate"], units=["rad", "rad/s"])
>>> [line.get_label() for line in lines]
['angle [rad]', 'rate [rad/s]']
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from nlctrl_helpers.core._validate import finite_array, finite_scalar

__all__ = [
    "LEGEND_OUTSIDE",
    "PhasePortrait",
    "autoscale_if_needed",
    "legend_outside",
    "plot_phase_portrait",
    "plot_time_response",
    "update_line",
]

ESCAPED_COLOR = "tab:red"
TRAJECTORY_COLOR = "tab:blue"
LEVEL_SET_COLOR = "tab:green"


def _with_unit(label: str, unit: str | None) -> str:
    return f"{label} [{unit}]" if unit else label


#: where :func:`legend_outside` puts a legend: beside the axes (top aligned) or above them
LEGEND_OUTSIDE = {
    "right": {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0},
    "above": {"loc": "lower center", "bbox_to_anchor": (0.5, 1.01), "borderaxespad": 0.0},
}


def legend_outside(ax: Axes, side: str = "right", **legend_kw):
    """Draw ``ax``'s legend outside the axes, where no data can be under it.

    A legend inside the axes covers data somewhere, and in a panel the data move with
    the sliders while the legend (part of the cached background) stays put. Outside,
    a ``"constrained"`` layout makes room for it. ``"above"`` puts all entries in one
    row unless ``ncols`` is given (it would collide with a title: use ``"right"`` then).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes whose labelled artists get the legend.
    side : {"right", "above"}, optional
        Where the legend goes.
    **legend_kw
        Passed to :meth:`~matplotlib.axes.Axes.legend` (small font by default).

    Returns
    -------
    matplotlib.legend.Legend

    Examples
    --------
    >>> fig = Figure(layout="constrained"); ax = fig.add_subplot()
    >>> _ = ax.plot([0, 1], label="x"); _ = ax.plot([1, 0], label="y")
    >>> leg = legend_outside(ax, "above"); fig.draw_without_rendering()
    >>> [t.get_text() for t in leg.get_texts()]
    ['x', 'y']
    >>> bool(leg.get_window_extent().y0 >= ax.get_window_extent().y1)  # above the axes
    True
    >>> legend_outside(ax, "below")
    Traceback (most recent call last):
    ...
    ValueError: side must be one of 'right', 'above', got 'below'
    """
    if side not in LEGEND_OUTSIDE:
        raise ValueError(
            f"side must be one of {', '.join(map(repr, LEGEND_OUTSIDE))}, got {side!r}"
        )
    kw = {"fontsize": "small", **LEGEND_OUTSIDE[side], **legend_kw}
    if side == "above" and "ncols" not in kw and "ncol" not in kw:
        handles = kw.get("handles") or ax.get_legend_handles_labels()[0]
        kw["ncols"] = max(1, len(handles))
    return ax.legend(**kw)


def _new_axes(ax: Axes | None, figsize) -> tuple[Figure, Axes]:
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        return fig, fig.add_subplot()
    if not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
    return ax.figure, ax


def plot_time_response(
    ax: Axes | None,
    t,
    x,
    labels: Sequence[str] | None = None,
    units: str | Sequence[str] | None = None,
    *,
    time_unit: str = "s",
    title: str | None = None,
    legend: bool | None = None,
    figsize=(6.0, 3.0),
    **line_kwargs,
) -> tuple[Figure, Axes, list[Line2D]]:
    """Plot states (or inputs) over time, one labelled line per row of ``x``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or None
        Axes to draw on; ``None`` creates a new :class:`~matplotlib.figure.Figure`.
    t : array_like, shape (N,)
        Time points (finite).
    x : array_like, shape (n, N) or (N,)
        Values, states x times as in ``Trajectory.x``. NaN leaves a gap (e.g.
        after a trajectory escaped).
    labels : sequence of str, optional
        One name per row; default ``x1 ... xn``.
    units : str or sequence of str, optional
        Unit of all rows (one string) or of each row.
    time_unit : str, optional
        Unit of ``t`` for the horizontal axis label.
    title : str, optional
        Axes title.
    legend : bool, optional
        Draw a legend; default when there is more than one line.
    figsize : tuple of float, optional
        Size of a newly created figure in inches.
    **line_kwargs
        Passed to :meth:`~matplotlib.axes.Axes.plot` for every line.

    Returns
    -------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes
    lines : list of matplotlib.lines.Line2D
        One line per row of ``x``, for updating with ``line.set_data``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 11)
    >>> fig, ax, (line,) = plot_time_response(None, t, t**2, labels=["x"], units="m")
    >>> ax.get_ylabel(), ax.get_xlabel()
    ('x [m]', 't [s]')
    """
    t = finite_array(t, "t", ndim=1)
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[np.newaxis, :]
    if x.ndim != 2 or x.shape[1] != t.size:
        raise ValueError(
            f"x must have shape (n, {t.size}) (states x times, matching t), got {x.shape}"
        )
    n = x.shape[0]
    labels = [f"x{i + 1}" for i in range(n)] if labels is None else list(labels)
    if len(labels) != n:
        raise ValueError(f"labels must have {n} entries (one per row of x), got {len(labels)}")
    if units is None or isinstance(units, str):
        units = [units] * n
    units = list(units)
    if len(units) != n:
        raise ValueError(f"units must be one string or {n} strings, got {len(units)}")

    fig, ax = _new_axes(ax, figsize)
    lines = [
        ax.plot(t, row, label=_with_unit(lab, unit), **line_kwargs)[0]
        for row, lab, unit in zip(x, labels, units, strict=True)
    ]
    if not _inner_of_shared_column(ax):
        ax.set_xlabel(_with_unit("t", time_unit))
    if n == 1:
        ax.set_ylabel(_with_unit(labels[0], units[0]))
    elif len(set(units)) == 1:
        ax.set_ylabel(_with_unit("states", units[0]))
    else:
        ax.set_ylabel("states")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    if legend if legend is not None else n > 1:
        ax.legend(loc="best", fontsize="small")
    return fig, ax, lines


def _inner_of_shared_column(ax: Axes) -> bool:
    """Return whether ``ax`` shares its x axis with the subplot below it (``sharex=True``).

    Then only the bottom one is labelled, as only its tick labels are shown.
    """
    spec = ax.get_subplotspec()
    siblings = ax.get_shared_x_axes().get_siblings(ax)
    return spec is not None and len(siblings) > 1 and not spec.is_last_row()


def update_line(line: Line2D, x, y=None) -> Line2D:
    """Set a line's data in place (``y`` alone keeps the x data).

    Parameters
    ----------
    line : matplotlib.lines.Line2D
        The line to update.
    x : array_like
        New x data, or the new y data when ``y`` is omitted.
    y : array_like, optional
        New y data; must have the length of ``x``.

    Returns
    -------
    matplotlib.lines.Line2D
        The same line.

    Examples
    --------
    >>> import numpy as np
    >>> fig, ax, (line,) = plot_time_response(None, np.arange(3.0), np.zeros(3))
    >>> update_line(line, [1.0, 2.0, 3.0]).get_ydata().tolist()
    [1.0, 2.0, 3.0]
    """
    if y is None:
        x, y = line.get_xdata(), x
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(
            f"x and y must be 1-D arrays of equal length, got shapes {x.shape} and {y.shape}"
        )
    line.set_data(x, y)
    return line


def _finite_bounds(artists, axis: int):
    lo, hi = np.inf, -np.inf
    for artist in artists:
        if not isinstance(artist, Line2D) or not artist.get_visible():
            continue
        data = np.asarray(artist.get_data()[axis], dtype=float)
        data = data[np.isfinite(data)]
        if data.size:
            lo, hi = min(lo, data.min()), max(hi, data.max())
    return (lo, hi) if lo <= hi else None


def autoscale_if_needed(
    ax: Axes, artists=None, *, shrink: float = 0.25, headroom: float = 0.0
) -> bool:
    """Rescale ``ax`` only if the data left its limits or fill much less of them.

    Rescaling forces a full redraw, which costs far more than redrawing a few
    lines, so a live plot keeps its limits while the data stay inside them. An
    axis whose autoscaling is off (e.g. after ``ax.set_ylim``) is never changed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to check.
    artists : iterable of Artist, optional
        Lines whose data must be visible (default: all lines of ``ax``).
    shrink : float, optional
        Rescale too when the data span less than this fraction of the view, in (0, 1).
    headroom : float, optional
        When the data left the limits, the new limits reach this fraction of the new
        span further on each side where they left (in the axis' own scale, so a log
        axis stays positive), in [0, 1). A response that keeps growing while a slider
        moves on then stays inside for the next steps instead of forcing a full redraw
        at every step. 0: fit the data (with matplotlib's margins).

    Returns
    -------
    bool
        Whether the limits changed (the caller must then redraw fully).

    Examples
    --------
    >>> import numpy as np
    >>> fig, ax, (line,) = plot_time_response(None, np.arange(3.0), np.zeros(3))
    >>> _ = update_line(line, [0.0, 50.0, 100.0])
    >>> autoscale_if_needed(ax), bool(ax.get_ylim()[1] >= 100)
    (True, True)
    >>> autoscale_if_needed(ax)
    False

    With headroom, a response that grows on by a little more stays inside:

    >>> _ = update_line(line, [0.0, 50.0, 200.0])
    >>> autoscale_if_needed(ax, headroom=0.25), bool(ax.get_ylim()[1] > 250)
    (True, True)
    >>> _ = update_line(line, [0.0, 50.0, 240.0]); autoscale_if_needed(ax, headroom=0.25)
    False
    """
    shrink = finite_scalar(shrink, "shrink", low=0.0, high=1.0, low_open=True, high_open=True)
    headroom = finite_scalar(headroom, "headroom", low=0.0, high=1.0, high_open=True)
    artists = list(ax.lines) if artists is None else [a for a in artists if a.axes is ax]
    checks = (
        (0, ax.get_autoscalex_on(), ax.get_xlim()),
        (1, ax.get_autoscaley_on(), ax.get_ylim()),
    )
    wanted = False
    state = {}  # axis -> (below, above, small, old limits): why it would rescale
    for axis, auto, (v0, v1) in checks:
        bounds = _finite_bounds(artists, axis)
        if not auto or bounds is None:
            continue
        vlo, vhi = min(v0, v1), max(v0, v1)
        span = vhi - vlo
        tol = 1e-9 * max(span, 1e-300)
        below, above = bounds[0] < vlo - tol, bounds[1] > vhi + tol
        small = (bounds[1] - bounds[0]) < shrink * span
        state[axis] = (below, above, small, (v0, v1))
        wanted = wanted or below or above or small
    if not wanted:
        return False
    before = (ax.get_xlim(), ax.get_ylim())
    ax.relim(visible_only=True)
    ax.autoscale_view()
    if headroom > 0:
        for axis, (below, above, small, old) in state.items():
            _with_headroom(ax, axis, below, above, small, old, headroom)
    after = (ax.get_xlim(), ax.get_ylim())
    return not np.allclose(before, after, rtol=1e-9, atol=0.0)


def _with_headroom(ax: Axes, axis: int, below, above, small, old, headroom: float) -> None:
    # after autoscale_view fitted x (0) or y (1) to the data: a side the data left gets
    # headroom x the fitted span beyond it; a side they did not leave keeps its old limit
    # (unless the data fill too little of the view: then the fit stays), so the view only
    # grows until it is far too big. In the axis' scale (log: by a factor); autoscaling
    # stays on.
    which = ax.xaxis if axis == 0 else ax.yaxis
    get, set_ = (ax.get_xlim, ax.set_xlim) if axis == 0 else (ax.get_ylim, ax.set_ylim)
    if small and not (below or above):
        return
    scale = which.get_transform()
    f0, f1 = scale.transform(get())
    o0, o1 = scale.transform(old)
    flip = f0 > f1  # an inverted axis
    (lo, hi), (old_lo, old_hi) = sorted((f0, f1)), sorted((o0, o1))
    grow = headroom * (hi - lo)
    lo = lo - grow if below else (lo if small else old_lo)
    hi = hi + grow if above else (hi if small else old_hi)
    n0, n1 = scale.inverted().transform([hi, lo] if flip else [lo, hi])
    if np.isfinite(n0) and np.isfinite(n1) and n0 != n1:
        set_(n0, n1, auto=True)


@dataclass
class PhasePortrait:
    """Artists of a phase portrait, returned by :func:`plot_phase_portrait`.

    Attributes
    ----------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes
    field : matplotlib.quiver.Quiver or matplotlib.streamplot.StreamplotSet
        The vector field.
    trajectories : list of matplotlib.lines.Line2D
        One line per trajectory (escaped ones drawn in red).
    starts : matplotlib.lines.Line2D or None
        Markers at the initial points.
    escaped_marker : matplotlib.lines.Line2D or None
        Crosses at the last finite point of every escaped trajectory.
    contours : matplotlib.contour.QuadContourSet or None
        Lyapunov level sets.
    legend : matplotlib.legend.Legend or None

    Examples
    --------
    >>> import numpy as np
    >>> pp = plot_phase_portrait(lambda X: -X, (-1, 1), (-1, 1),
    ...                          trajectories=[np.array([[1.0, 0.5], [1.0, 0.5]])])
    >>> len(pp.trajectories), len(pp.dynamic_artists)
    (1, 3)
    """

    fig: Figure
    ax: Axes
    field: object
    trajectories: list[Line2D] = field(default_factory=list)
    starts: Line2D | None = None
    escaped_marker: Line2D | None = None
    contours: object | None = None
    legend: object | None = None

    @property
    def dynamic_artists(self) -> list:
        """The artists :meth:`set_trajectories` changes (for a live panel to redraw)."""
        extra = [a for a in (self.starts, self.escaped_marker) if a is not None]
        return [*self.trajectories, *extra]

    def set_trajectories(self, trajectories, escaped=None) -> None:
        """Replace the trajectory data in place (at most as many as were plotted).

        Parameters
        ----------
        trajectories : array_like or list of array_like
            As for :func:`plot_phase_portrait`.
        escaped : array_like of bool, optional
            As for :func:`plot_phase_portrait`.

        Examples
        --------
        >>> import numpy as np
        >>> pp = plot_phase_portrait(lambda X: -X, (-1, 1), (-1, 1),
        ...                          trajectories=[np.ones((2, 2))])
        >>> pp.set_trajectories([np.array([[0.5, np.nan], [0.5, np.nan]])])
        >>> pp.escaped_marker.get_xdata().tolist()
        [0.5]
        """
        trajs = _as_trajectories(trajectories)
        if len(trajs) > len(self.trajectories):
            raise ValueError(
                f"trajectories: this portrait was created with {len(self.trajectories)} "
                f"trajectories, got {len(trajs)}; plot a new portrait for more"
            )
        escaped = _escaped_flags(trajs, escaped)
        for i, line in enumerate(self.trajectories):
            if i < len(trajs):
                line.set_data(trajs[i][0], trajs[i][1])
                line.set_color(ESCAPED_COLOR if escaped[i] else TRAJECTORY_COLOR)
            else:
                line.set_data(np.empty(0), np.empty(0))
        if self.starts is not None:
            first = np.array([tr[:, 0] for tr in trajs]).reshape(-1, 2).T
            self.starts.set_data(first[0], first[1])
        if self.escaped_marker is not None:
            ends = _escape_points(trajs, escaped)
            self.escaped_marker.set_data(ends[0], ends[1])


def _as_trajectories(trajectories) -> list[np.ndarray]:
    if isinstance(trajectories, np.ndarray) or not isinstance(trajectories, list | tuple):
        arr = np.asarray(trajectories, dtype=float)
        if arr.ndim == 2:
            arr = arr[:, np.newaxis, :]
        if arr.ndim != 3 or arr.shape[0] != 2:
            raise ValueError(
                "trajectories must have shape (2, m, N) or be a list of (2, N) arrays, "
                f"got shape {arr.shape}"
            )
        return [arr[:, i, :] for i in range(arr.shape[1])]
    out = []
    for i, tr in enumerate(trajectories):
        arr = np.asarray(tr, dtype=float)
        if arr.ndim != 2 or arr.shape[0] != 2 or arr.shape[1] < 1:
            raise ValueError(f"trajectories[{i}] must have shape (2, N), got {arr.shape}")
        out.append(arr)
    return out


def _escaped_flags(trajs, escaped) -> np.ndarray:
    if escaped is None:
        return np.array([not np.all(np.isfinite(tr[:, -1])) for tr in trajs], dtype=bool)
    flags = np.asarray(escaped, dtype=bool).reshape(-1)
    if flags.size != len(trajs):
        raise ValueError(
            f"escaped must have one entry per trajectory ({len(trajs)}), got {flags.size}"
        )
    return flags


def _escape_points(trajs, escaped) -> np.ndarray:
    points = []
    for tr, esc in zip(trajs, escaped, strict=True):
        finite = np.flatnonzero(np.all(np.isfinite(tr), axis=0))
        if esc and finite.size:
            points.append(tr[:, finite[-1]])
    return np.array(points).reshape(-1, 2).T


def _field_on_grid(f, xlim, ylim, density):
    x1 = np.linspace(xlim[0], xlim[1], density)
    x2 = np.linspace(ylim[0], ylim[1], density)
    X1, X2 = np.meshgrid(x1, x2)
    X = np.vstack([X1.ravel(), X2.ravel()])
    F = np.asarray(f(X), dtype=float)
    if F.shape != X.shape:
        raise ValueError(
            "f must be vectorised: f(X) with X of shape (2, m) must return shape (2, m); "
            f"got {F.shape} for X of shape {X.shape}"
        )
    U = np.ma.masked_invalid(F[0].reshape(X1.shape))
    V = np.ma.masked_invalid(F[1].reshape(X1.shape))
    return x1, x2, X1, X2, U, V


def _limits(value, name):
    lim = finite_array(value, name, shape=(2,))
    if not lim[0] < lim[1]:
        raise ValueError(f"{name} must be (low, high) with low < high, got {tuple(lim)}")
    return lim


def plot_phase_portrait(
    f: Callable[[np.ndarray], np.ndarray],
    xlim,
    ylim,
    trajectories=None,
    V: Callable | None = None,
    levels=None,
    escaped=None,
    *,
    ax: Axes | None = None,
    kind: str = "quiver",
    density: int = 21,
    labels: Sequence[str] = ("x1", "x2"),
    units: Sequence[str | None] = (None, None),
    equilibria=None,
    legend: bool = True,
    figsize=(5.0, 4.5),
) -> PhasePortrait:
    """Draw the vector field of a 2-D system with trajectories and level sets.

    Parameters
    ----------
    f : callable
        Vectorised right-hand side: ``f(X)`` with ``X`` of shape (2, m) returns
        the derivatives, shape (2, m).
    xlim, ylim : tuple of float
        Plotted ranges ``(low, high)`` of the two states.
    trajectories : array_like or list of array_like, optional
        Shape (2, m, N) (as ``simulate_batch(...).x``), a list of (2, N) arrays,
        or one (2, N) array. NaN gaps are allowed.
    V : callable, optional
        Lyapunov function ``V(X1, X2)`` on mesh grids; its level sets are drawn.
    levels : int or array_like, optional
        Contour levels of ``V`` (matplotlib chooses by default).
    escaped : array_like of bool, optional
        Which trajectories escaped (as ``simulate_batch(...).escaped``); by
        default those whose last point is not finite.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; default a new figure.
    kind : {"quiver", "stream"}, optional
        Arrows (normalised to show direction) or stream lines.
    density : int, optional
        Grid points per axis for the field, in [3, 200].
    labels, units : sequence of str, optional
        Names and units of the two states, for the axis labels.
    equilibria : array_like, shape (2, k), optional
        Equilibrium points to mark.
    legend : bool, optional
        Draw a legend (trajectories, escaped, level sets, equilibria).
    figsize : tuple of float, optional
        Size of a newly created figure in inches.

    Returns
    -------
    PhasePortrait
        The figure, axes and artists.

    Examples
    --------
    >>> import numpy as np
    >>> f = lambda X: np.vstack([X[1], -X[0] - X[1]])
    >>> pp = plot_phase_portrait(f, (-2, 2), (-2, 2), V=lambda a, b: a**2 + b**2,
    ...                          levels=[0.5, 1, 2])
    >>> [float(v) for v in pp.ax.get_xlim()], len(pp.contours.levels)
    ([-2.0, 2.0], 3)
    """
    xlim, ylim = _limits(xlim, "xlim"), _limits(ylim, "ylim")
    if kind not in ("quiver", "stream"):
        raise ValueError(f"kind must be 'quiver' or 'stream', got {kind!r}")
    density = int(finite_scalar(density, "density", low=3, high=200))
    fig, ax = _new_axes(ax, figsize)

    x1, x2, X1, X2, U, Vf = _field_on_grid(f, xlim, ylim, density)
    if kind == "quiver":
        speed = np.ma.hypot(U, Vf)
        speed = np.ma.masked_where(speed == 0, speed)
        vector_field = ax.quiver(
            X1, X2, U / speed, Vf / speed, angles="xy", pivot="mid", color="0.6",
            scale=1.3 * density, width=0.003,
        )  # fmt: skip
    else:
        vector_field = ax.streamplot(
            x1, x2, U, Vf, density=1.2, color="0.65", linewidth=0.8, arrowsize=0.8
        )
    handles = []

    contours = None
    if V is not None:
        g1, g2 = np.meshgrid(np.linspace(*xlim, 151), np.linspace(*ylim, 151))
        values = np.asarray(V(g1, g2), dtype=float)
        if values.shape != g1.shape:
            raise ValueError(
                f"V(X1, X2) must return an array of the grid's shape {g1.shape}, got {values.shape}"
            )
        contours = ax.contour(g1, g2, values, levels=levels, colors=LEVEL_SET_COLOR,
                              linewidths=1.0)  # fmt: skip
        handles.append(Line2D([], [], color=LEVEL_SET_COLOR, label="V level sets"))

    lines, starts, marker = [], None, None
    if trajectories is not None:
        trajs = _as_trajectories(trajectories)
        flags = _escaped_flags(trajs, escaped)
        for tr, esc in zip(trajs, flags, strict=True):
            color = ESCAPED_COLOR if esc else TRAJECTORY_COLOR
            lines.append(ax.plot(tr[0], tr[1], color=color, linewidth=1.3)[0])
        first = np.array([tr[:, 0] for tr in trajs]).reshape(-1, 2).T
        (starts,) = ax.plot(first[0], first[1], "o", color="k", markersize=3.5, label="start")
        ends = _escape_points(trajs, flags)
        (marker,) = ax.plot(ends[0], ends[1], "x", color=ESCAPED_COLOR, markersize=9,
                            markeredgewidth=2.2, label="escaped (diverged)")  # fmt: skip
        handles[:0] = [
            Line2D([], [], color=TRAJECTORY_COLOR, label="trajectory"),
            starts,
            marker,
        ]
    if equilibria is not None:
        eq = finite_array(equilibria, "equilibria", ndim=(1, 2)).reshape(2, -1)
        (eq_line,) = ax.plot(eq[0], eq[1], "o", markerfacecolor="w", markeredgecolor="k",
                             markersize=7, label="equilibrium")  # fmt: skip
        handles.append(eq_line)

    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel(_with_unit(labels[0], units[0]))
    ax.set_ylabel(_with_unit(labels[1], units[1]))
    leg = ax.legend(handles=handles, loc="upper right", fontsize="small") if (
        legend and handles
    ) else None  # fmt: skip
    return PhasePortrait(fig, ax, vector_field, lines, starts, marker, contours, leg)
