"""One builder for the course panels: axes from a description, artists, update, Panel.

Every course panel factory does the same five things: make the figure's axes, label and
limit them, create the artists that change, define an ``update`` that computes and sets
their data (and returns the status text), and wrap all of it in a
:class:`~nlctrl_helpers.widgets.panels.Panel`. :func:`panel_from` does the generic parts
(the subplots, ``ax.set(...)``, grid, legend and the ``Panel``); a factory only says what
is particular to it: its sliders, ``draw`` (the artists) and ``update``.
:func:`lines` makes the common dict of lines keyed by their labels.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0, 2, 200)
>>> panel = panel_from(
...     {"w": (1.0, 0.1, 10.0, 0.1)},
...     lambda ax: lines(ax, ["sin"], t),
...     lambda v, art: art["sin"].set_ydata(np.sin(v["w"] * t)),
...     axes=[{"xlabel": "t [s]", "ylim": (-1.1, 1.1), "legend": True}],
...     backend="image",
... )
>>> panel.set(w=3.0); panel.ok, sorted(panel.artists)
(True, ['sin'])
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from nlctrl_helpers.widgets.panels import Panel
from nlctrl_helpers.widgets.plots import LEGEND_OUTSIDE, legend_outside

__all__ = ["lines", "panel_from"]

#: ``"legend": True`` in an axes description means ``ax.legend(**LEGEND)``
LEGEND = {"fontsize": "small"}
#: ``"grid": True`` in an axes description means ``ax.grid(True, **GRID)``
GRID = {"alpha": 0.3}


def lines(ax, labels, x=(), **plot_kw) -> dict:
    """Plot one line per label on ``ax``, zeros over ``x`` for now; return them by label.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to plot.
    labels : sequence of str
        One line per label (its legend entry and its key).
    x : array_like, optional
        Abscissae of the placeholder data (zeros); empty lines by default.
    **plot_kw
        Passed to ``ax.plot`` (same for every line).

    Returns
    -------
    dict
        Label -> :class:`~matplotlib.lines.Line2D`, in the order of ``labels``.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> art = lines(Figure().add_subplot(), ["x", "y"], [0.0, 1.0], lw=2)
    >>> list(art), art["y"].get_ydata().tolist(), art["x"].get_linewidth()
    (['x', 'y'], [0.0, 0.0], 2.0)
    """
    x = np.asarray(x, dtype=float)
    return {lab: ax.plot(x, np.zeros_like(x), label=lab, **plot_kw)[0] for lab in labels}


def _decorate(ax, description: Mapping, index: int) -> Callable[[], None]:
    """``ax.set(...)`` now; return what must wait for the artists (grid, legend)."""
    if not isinstance(description, Mapping):
        raise ValueError(
            f"axes[{index}] must be a dict of Axes.set properties (plus 'grid', 'legend'), "
            f"got {description!r}"
        )
    props = dict(description)
    grid, legend = props.pop("grid", None), props.pop("legend", None)
    if isinstance(legend, str) and legend not in LEGEND_OUTSIDE:
        raise ValueError(
            f"axes[{index}]['legend'] must be True, a dict of ax.legend keywords, or one of "
            f"{', '.join(map(repr, LEGEND_OUTSIDE))} (outside the axes); got {legend!r}"
        )
    if props:
        ax.set(**props)

    def finish():
        if grid:
            ax.grid(True, **(GRID if grid is True else dict(grid)))
        if isinstance(legend, str):
            legend_outside(ax, legend)
        elif legend:
            ax.legend(**(LEGEND if legend is True else {**LEGEND, **legend}))

    return finish


def panel_from(
    params,
    draw: Callable[..., object],
    update: Callable[..., object],
    *,
    axes: Sequence[Mapping] | None = ({},),
    subplots: Mapping | None = None,
    **panel_kwargs,
) -> Panel:
    """Build a :class:`~nlctrl_helpers.widgets.panels.Panel` from sliders, artists, update.

    The panel's ``setup(fig)`` makes ``fig.subplots(...)``, applies each axes
    description, calls ``draw`` and then adds the grids and legends; ``update`` and
    everything else go to ``Panel`` unchanged.

    Parameters
    ----------
    params : dict or list
        The sliders, as for ``Panel``.
    draw : callable
        ``draw(ax1, ax2, ...) -> artists``: create the artists that ``update`` changes
        (and any static extras) on the axes made from ``axes``, in their order. With
        ``axes=None`` it is called as ``draw(fig)`` and makes its own axes.
    update : callable
        ``update(values, artists) -> status``, as for ``Panel``.
    axes : sequence of dict or None, optional
        One description per subplot, row by row: properties for ``ax.set(...)``
        (applied before ``draw``), plus ``"grid"`` (``True``: ``ax.grid(True, alpha=0.3)``,
        or a dict of ``ax.grid`` keywords) and ``"legend"`` (``True``:
        ``ax.legend(fontsize="small")``, a dict of ``ax.legend`` keywords, small
        font by default, or ``"right"`` / ``"above"``: outside the axes, off the data
        whatever the sliders do, see :func:`~nlctrl_helpers.widgets.plots.legend_outside`),
        all applied after ``draw``. Default: one plain axes.
    subplots : dict, optional
        Keywords of ``fig.subplots`` (``nrows``, ``sharex``, ``width_ratios``,
        ``gridspec_kw``, ...); by default one row holding all ``axes``.
    **panel_kwargs
        Passed to ``Panel``: ``choices``, ``title``, ``prompt``, ``backend``, ``figsize``,
        ``layout``, ``dpi``, ``live``, ...

    Returns
    -------
    Panel
        Its ``artists`` are what ``draw`` returned.

    Examples
    --------
    Two axes side by side, the left with a grid and a legend:

    >>> import numpy as np
    >>> t = np.linspace(0, 1, 50)
    >>> def draw(ax_y, ax_phase):
    ...     art = lines(ax_y, ["y"], t)
    ...     art["phase"] = ax_phase.plot([], [])[0]
    ...     return art
    >>> def update(v, art):
    ...     y = np.exp(-v["a"] * t)
    ...     art["y"].set_ydata(y)
    ...     art["phase"].set_data(y, -v["a"] * y)
    ...     return f"y(1) = {y[-1]:.3f}"
    >>> panel = panel_from({"a": (1.0, 0.0, 5.0, 0.1)}, draw, update,
    ...                    axes=[{"xlabel": "t [s]", "grid": True, "legend": True},
    ...                          {"xlabel": "y", "ylabel": "ydot"}], backend="image")
    >>> panel.set(a=2.0); panel.status, [ax.get_xlabel() for ax in panel.fig.axes]
    ('y(1) = 0.135', ['t [s]', 'y'])
    """
    if not callable(draw):
        raise ValueError(f"draw must be callable, draw(ax, ...) -> artists; got {draw!r}")
    descriptions = None if axes is None else list(axes)
    if descriptions is not None and not descriptions:
        raise ValueError("axes must describe at least one subplot (or be None: draw(fig))")
    grid = dict(subplots or {})
    if descriptions is None and grid:
        raise ValueError("subplots needs axes: with axes=None, draw(fig) makes the axes")

    def setup(fig):
        if descriptions is None:
            return draw(fig)
        kw = dict(grid)
        nrows = kw.pop("nrows", 1)
        ncols = kw.pop("ncols", max(1, len(descriptions) // nrows))
        made = fig.subplots(nrows, ncols, squeeze=False, **kw).ravel().tolist()
        if len(made) != len(descriptions):
            raise ValueError(
                f"axes describes {len(descriptions)} subplots but subplots makes "
                f"{nrows} x {ncols} = {len(made)}"
            )
        pairs = enumerate(zip(made, descriptions, strict=True))
        finish = [_decorate(ax, d, i) for i, (ax, d) in pairs]
        artists = draw(*made)
        for step in finish:
            step()
        return artists

    return Panel(params, setup, update, **panel_kwargs)
