"""Snapshot, restore and sanity-check the data of matplotlib artists.

A live panel lets a callback change artists in place; if the callback fails
half-way (or produces inf), the panel restores the snapshot so the last good
plot stays on screen.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import Collection, LineCollection, PolyCollection
from matplotlib.figure import Figure, SubFigure
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle
from matplotlib.quiver import Quiver
from matplotlib.text import Text


def flatten_artists(obj) -> list[Artist]:
    """Collect the artists in ``obj`` (artist, list, tuple, dict or dataclass).

    Axes and figures are skipped: they are containers, not updatable artists.
    An object with a ``dynamic_artists`` attribute (e.g. a
    :class:`~nlctrl_helpers.widgets.plots.PhasePortrait`) contributes only those.

    Examples
    --------
    >>> from matplotlib.lines import Line2D
    >>> a, b = Line2D([], []), Line2D([], [])
    >>> flatten_artists({"x": a, "rest": [b, None]}) == [a, b]
    True
    """
    found: list[Artist] = []
    _collect(obj, found, set())
    return found


def _collect(obj, found, seen) -> None:
    if obj is None or id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, Axes | Figure | SubFigure):
        return
    if hasattr(obj, "dynamic_artists"):  # e.g. PhasePortrait: only what changes
        _collect(list(obj.dynamic_artists), found, seen)
    elif isinstance(obj, Artist):
        found.append(obj)
    elif isinstance(obj, dict):
        for value in obj.values():
            _collect(value, found, seen)
    elif isinstance(obj, list | tuple | set):
        for value in obj:
            _collect(value, found, seen)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            _collect(getattr(obj, f.name), found, seen)


def _copy(value):
    return np.ma.copy(value) if np.ma.isMaskedArray(value) else np.array(value, copy=True)


def _state(artist):
    if isinstance(artist, Line2D):
        x, y = artist.get_data(orig=True)
        return _copy(x), _copy(y)
    if isinstance(artist, Text):
        return artist.get_text(), artist.get_position()
    if isinstance(artist, AxesImage):
        return _copy(artist.get_array())
    if isinstance(artist, Quiver):
        mask = artist.Umask
        return np.ma.array(artist.U, mask=mask, copy=True), np.ma.array(
            artist.V, mask=mask, copy=True
        )
    if isinstance(artist, LineCollection):
        return [_copy(s) for s in artist.get_segments()]
    if isinstance(artist, PolyCollection):
        return [_copy(p.vertices) for p in artist.get_paths()]
    if isinstance(artist, Collection):
        return _copy(artist.get_offsets())
    if isinstance(artist, Rectangle):
        return artist.get_bbox().bounds
    if isinstance(artist, Polygon):
        return _copy(artist.get_xy())
    return None


def _set_state(artist, state) -> None:
    if state is None:
        return
    if isinstance(artist, Line2D):
        artist.set_data(*state)
    elif isinstance(artist, Text):
        artist.set_text(state[0])
        artist.set_position(state[1])
    elif isinstance(artist, AxesImage):
        artist.set_data(state)
    elif isinstance(artist, Quiver):
        artist.set_UVC(*state)
    elif isinstance(artist, LineCollection):
        artist.set_segments(state)
    elif isinstance(artist, PolyCollection):
        artist.set_verts(state)
    elif isinstance(artist, Collection):
        artist.set_offsets(state)
    elif isinstance(artist, Rectangle):
        artist.set_bounds(*state)
    elif isinstance(artist, Polygon):
        artist.set_xy(state)


def snapshot(artists) -> list:
    """Record the data (and visibility) of ``artists`` for :func:`restore`.

    Line2D, Text, AxesImage, Quiver, Line/Poly/Path collections, Rectangle and
    Polygon keep their data; other artists keep only their visibility.

    Examples
    --------
    >>> from matplotlib.lines import Line2D
    >>> line = Line2D([0, 1], [0, 1])
    >>> snap = snapshot([line]); line.set_data([5], [5]); restore(snap)
    >>> line.get_xdata().tolist()
    [0, 1]
    """
    return [(a, a.get_visible(), _state(a)) for a in artists]


def restore(snap) -> None:
    """Put back the data recorded by :func:`snapshot`.

    Examples
    --------
    >>> restore([])
    """
    for artist, visible, state in snap:
        _set_state(artist, state)
        artist.set_visible(visible)


def _float(values):
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        return None


def data_problem(artists) -> str | None:
    """Describe the first artist holding infinite or no finite data, else ``None``.

    NaN gaps in a line are fine (matplotlib leaves a gap); an infinite value, or
    a non-empty line without a single finite point, is reported.

    Examples
    --------
    >>> from matplotlib.lines import Line2D
    >>> data_problem([Line2D([0, 1], [0, float("inf")], label="x1")])
    "line 'x1' has infinite values"
    """
    for artist in artists:
        label = artist.get_label()
        name = f"'{label}'" if label and not label.startswith("_") else f"#{artists.index(artist)}"
        if isinstance(artist, Line2D):
            x, y = (_float(v) for v in artist.get_data())
            if x is None or y is None or x.size == 0:
                continue
            if np.isinf(x).any() or np.isinf(y).any():
                return f"line {name} has infinite values"
            if x.shape == y.shape and not np.any(np.isfinite(x) & np.isfinite(y)):
                return f"line {name} has no finite point (all NaN)"
        elif isinstance(artist, AxesImage | Collection):
            arr = _float(
                artist.get_array() if isinstance(artist, AxesImage) else artist.get_offsets()
            )
            if arr is not None and np.isinf(arr).any():
                return f"{type(artist).__name__} {name} has infinite values"
    return None
