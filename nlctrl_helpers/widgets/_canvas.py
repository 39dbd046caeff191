"""Fast in-place redraw of a figure inside a widget: blitting and two displays.

A full Agg redraw of a two-axes figure costs tens of milliseconds, mostly for
tick labels. The changing artists are therefore marked *animated*: a full draw
renders only the static parts, whose pixels are cached (``copy_from_bbox``) in
a ``draw_event`` handler; an update then restores that background and draws
just the changed artists (``draw_artist``), well under a millisecond.

When the data leave the axis limits the panel rescales and redraws everything. The
constrained layout engine then costs about as much again as the draw itself, although
new limits change only the tick labels. :class:`KeptLayout` therefore runs the layout
engine at the first draw and keeps its result: a later full draw runs it again only
when an axis' tick labels would reach beyond the room the layout made for them (or
leave much of it empty), or when a title or axis label changed.

The result reaches the browser through one of two displays:

``IpymplDisplay``
    ipympl's :class:`~ipympl.backend_nbagg.Canvas` widget for a standalone
    figure (no pyplot, so nothing piles up in pyplot's figure list).
    ``canvas.blit()`` makes the canvas send a *diff* frame (only the changed
    pixels, a small PNG) once the front end is connected; a full draw sends a
    frame by itself. Only public API of ipympl and matplotlib's WebAgg
    protocol is used (``manager.resize``, ``manager.handle_json``,
    ``canvas.on_msg``), so a new ipympl release cannot break a private hook.
``ImageDisplay``
    An :class:`ipywidgets.Image` whose PNG bytes are replaced; works wherever
    ipywidgets render (Colab, static export) but sends the whole image.
"""

from __future__ import annotations

import asyncio
import importlib.util
import io
import os
import sys
import warnings

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.layout_engine import ConstrainedLayoutEngine, TightLayoutEngine

from nlctrl_helpers.core._validate import finite_scalar

BACKENDS = ("auto", "ipympl", "image")
BACKEND_ENV = "NLCTRL_PANEL_BACKEND"

#: CSS class of a panel's figure widget (ipympl canvas or image)
FIGURE_CLASS = "nlctrl-figure"

# A figure has a fixed size in pixels (inches x dpi), but the notebook's width depends on
# the screen, the zoom and the side bars: at 150 % zoom with the file browser open a
# notebook's outputs are about 510 px wide. So a panel's figure is shown at most as wide
# as its output area, scaled down with its aspect ratio kept (never up). ipympl draws its
# canvas at the device's pixel ratio, so a scaled-down figure stays sharp. The selectors
# are the class names of ipympl's front end (jupyter-matplotlib-*); were they renamed, the
# figure would only stop shrinking (the browser test's layout check reports that).
# Limitation: ipympl maps mouse positions in CSS pixels, so while a figure is shown
# scaled down its toolbar's zoom rectangle lands off by that scale.
_FIT_CSS = f"""
.{FIGURE_CLASS}, .{FIGURE_CLASS} .jupyter-matplotlib-figure,
.{FIGURE_CLASS} .jupyter-matplotlib-canvas-container {{ max-width: 100%; min-width: 0; }}
.{FIGURE_CLASS} .jupyter-matplotlib-canvas-div {{
  max-width: 100%; height: auto !important; }}
.{FIGURE_CLASS} .jupyter-matplotlib-canvas-div canvas:first-child {{
  position: relative !important; }}
.{FIGURE_CLASS} canvas, img.{FIGURE_CLASS} {{ max-width: 100%; height: auto !important; }}
"""


def fit_to_width_style():
    """Return a hidden widget whose style sheet shows panel figures at most page-wide.

    Part of every panel (the browser applies a ``<style>`` wherever it is in the page;
    the widget itself takes no space).

    Examples
    --------
    >>> w = fit_to_width_style()
    >>> w.layout.display, "max-width: 100%" in w.value
    ('none', True)
    """
    import ipywidgets as widgets

    return widgets.HTML(f"<style>{_FIT_CSS}</style>", layout=widgets.Layout(display="none"))


def ipympl_available() -> bool:
    """Whether ipympl can be used (installed, and not in Colab, which lacks its front end).

    Examples
    --------
    >>> isinstance(ipympl_available(), bool)
    True
    """
    if "google.colab" in sys.modules:
        return False
    return importlib.util.find_spec("ipympl") is not None


def resolve_backend(backend: str) -> str:
    """Turn ``"auto"`` into ``"ipympl"`` or ``"image"``; check the name.

    ``"auto"`` follows the environment variable ``NLCTRL_PANEL_BACKEND``
    (``ipympl`` or ``image``) when it is set, e.g. on a JupyterHub whose front
    end lacks ipympl's extension although the kernel can import it.

    Examples
    --------
    >>> resolve_backend("image")
    'image'
    """
    if backend not in BACKENDS:
        raise ValueError(
            f"backend must be one of {', '.join(map(repr, BACKENDS))}, got {backend!r}"
        )
    if backend == "auto":
        forced = os.environ.get(BACKEND_ENV, "").strip().lower()
        if forced:
            if forced not in BACKENDS[1:]:
                raise ValueError(
                    f"{BACKEND_ENV} must be 'ipympl' or 'image' (or unset), got {forced!r}"
                )
            return resolve_backend(forced)
        return "ipympl" if ipympl_available() else "image"
    if backend == "ipympl" and importlib.util.find_spec("ipympl") is None:
        raise ValueError("backend='ipympl' needs the ipympl package; use 'image' or 'auto'")
    return backend


def load_ipympl():
    """Import ipympl's notebook backend module without letting it take over pyplot.

    ``import ipympl`` calls ``matplotlib.use("module://ipympl.backend_nbagg")``
    whenever matplotlib is already imported, which switches *pyplot* to ipympl: after
    the first panel, every ordinary ``plt.show()`` figure of the notebook would become
    an interactive canvas with a "Figure N" caption. A panel only needs ipympl's
    ``Canvas`` class for its own figure, so the pyplot backend in use before the import
    (``inline`` in a notebook) is put back with the public :func:`matplotlib.use`.

    Examples
    --------
    >>> import matplotlib
    >>> before = matplotlib.get_backend()
    >>> load_ipympl().__name__, matplotlib.get_backend() == before
    ('ipympl.backend_nbagg', True)
    """
    if "ipympl.backend_nbagg" not in sys.modules:
        import matplotlib

        before = matplotlib.get_backend()
        importlib.import_module("ipympl.backend_nbagg")
        if matplotlib.get_backend() != before:
            matplotlib.use(before)
    return sys.modules["ipympl.backend_nbagg"]


def png_bytes(canvas, compress_level: int = 1) -> bytes:
    r"""Encode the canvas's current pixels as PNG, without redrawing.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> canvas = FigureCanvasAgg(Figure(figsize=(1, 1))); canvas.draw()
    >>> png_bytes(canvas)[:4]
    b'\x89PNG'
    """
    return _encode_png(np.asarray(canvas.get_renderer().buffer_rgba()), compress_level)


def _encode_png(rgba: np.ndarray, compress_level: int = 1) -> bytes:
    from PIL import Image

    with io.BytesIO() as out:
        Image.fromarray(rgba).save(out, format="png", compress_level=compress_level)
        return out.getvalue()


def _texts(ax) -> tuple:
    """Return what besides the tick labels a layout makes room for, as strings."""
    legend = ax.get_legend()
    entries = tuple(t.get_text() for t in legend.get_texts()) if legend is not None else ()
    titles = tuple(ax.get_title(loc) for loc in ("left", "center", "right"))
    return (*titles, ax.get_xlabel(), ax.get_ylabel(), entries)


def tick_label_problems(fig: Figure) -> list[str]:
    """List the drawn tick labels that are clipped by the figure's edge or lie over another axes.

    What a layout must prevent; used to check :class:`KeptLayout`. Call after a draw.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure(figsize=(2, 2), layout="constrained"); canvas = FigureCanvasAgg(fig)
    >>> ax = fig.add_subplot(); _ = ax.set_ylim(0, 1000); canvas.draw()
    >>> tick_label_problems(fig)
    []
    >>> ax.set_position([0.05, 0.1, 0.9, 0.85]); fig.set_layout_engine("none"); canvas.draw()
    >>> any("clipped at" in problem for problem in tick_label_problems(fig))
    True
    """
    renderer = fig.canvas.get_renderer()
    problems = []
    for i, ax in enumerate(fig.axes):
        others = [o.get_window_extent(renderer) for o in fig.axes if o is not ax]
        drawn = []
        for axis, coordinate in ((ax.xaxis, 0), (ax.yaxis, 1)):
            low, high = sorted(axis.get_view_interval())
            drawn += [
                label
                for label in axis.get_ticklabels()
                if low <= label.get_position()[coordinate] <= high
                and label.get_visible()
                and label.get_text()
            ]
        for label in drawn:
            box = label.get_window_extent(renderer)
            inside = 0 <= box.x0 <= box.x1 <= fig.bbox.x1 and 0 <= box.y0 <= box.y1 <= fig.bbox.y1
            if not inside:
                where = [round(float(v)) for v in box.extents]
                problems.append(f"axes {i}: {label.get_text()!r} clipped at {where}")
            if any(box.overlaps(o) for o in others):
                problems.append(f"axes {i}: {label.get_text()!r} over another axes")
    return problems


#: points between a grown axis and the figure's edge / another axes' labels, at least
EDGE_GAP, NEIGHBOUR_GAP = 1.0, 2.0


def _overlap(a, b) -> bool:
    return bool(a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3])


class KeptLayout:
    """Run a figure's layout engine once and keep its result while the labels fit.

    The first full draw runs the engine (constrained or tight); its result, the axes'
    positions, is then kept (the figure's engine is set to ``"none"``), together with
    the room each axes got (its tight bounding box as the layout engine measures it,
    in figure coordinates). Before a later full draw, :meth:`prepare` measures the x
    and y axis (tick labels, axis labels, offset text) of the axes whose limits
    changed. The engine runs again for that draw when they reach beyond that room into
    space that is not free (within ``EDGE_GAP`` points of the figure's edge, where they
    would be clipped, or within ``NEIGHBOUR_GAP`` points of another axes' room or
    labels), when they leave more than ``slack`` points of a side they had filled
    empty, when a title, axis label or legend entry changed, or when the figure was
    resized (or has figure-level texts or legends, which are not measured). So no tick
    label is ever clipped or drawn over a neighbour that the layout engine would have
    moved away.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure; a figure without a constrained or tight layout engine is left alone.
    slack : float, optional
        Points of room an axis may leave empty before the layout is recomputed.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure(layout="constrained"); canvas = FigureCanvasAgg(fig)
    >>> ax = fig.add_subplot(); _ = ax.plot([0, 1], [0, 1])
    >>> kept = KeptLayout(fig); canvas.draw(); kept.layouts
    1
    >>> _ = ax.set_ylim(0, 1.5); kept.prepare(), kept.layouts  # the labels fit: no layout
    (False, 1)
    >>> canvas.draw(); _ = ax.set_ylim(0, 2e6); kept.prepare()  # wider labels: layout again
    True
    """

    def __init__(self, fig: Figure, slack: float = 12.0):
        self.fig = fig
        self.slack = finite_scalar(slack, "slack", low=0.0)
        engine = fig.get_layout_engine()
        managed = isinstance(engine, ConstrainedLayoutEngine | TightLayoutEngine)
        self.engine = engine if managed else None
        self.layouts = 0  #: draws that ran the layout engine
        self.checks = 0  #: x or y axes measured
        self._room = None  # the state the last layout made room for
        self._seen = {}  # axes -> limits at the last prepare()
        self._measured = {}  # x or y axis -> ((limits, position), extent)
        self._now = {}  # axes -> the extent of its x and y axis as last drawn
        self._cids = []
        if managed:
            canvas = fig.canvas
            self._cids = [
                canvas.mpl_connect("draw_event", self._on_draw),
                canvas.mpl_connect("resize_event", self._on_resize),
            ]

    def _on_draw(self, event) -> None:
        canvas = self.fig.canvas
        if event.canvas is canvas and not canvas.is_saving():
            self._drawn()

    def _on_resize(self, event) -> None:
        # e.g. the figure resized in the browser (ipympl), which then draws by itself:
        # that draw must lay the figure out again for its new size
        if self._room is not None and self._room["size"] != self._size():
            self.fig.set_layout_engine(self.engine)

    def disconnect(self) -> None:
        """Stop listening to draws and resizes."""
        for cid in self._cids:
            self.fig.canvas.mpl_disconnect(cid)

    def _limits(self, ax):
        zlim = getattr(ax, "get_zlim", None)  # a 3D axes
        return (*ax.get_xlim(), *ax.get_ylim(), *(zlim() if zlim is not None else ()))

    def _fraction(self, box):
        return None if box is None else box.transformed(self.fig.transFigure.inverted()).extents

    def _axis_extent(self, axis, renderer):
        # measured again only when its limits or its axes' position changed
        key = (tuple(axis.get_view_interval()), tuple(axis.axes.get_position().bounds))
        cached = self._measured.get(axis)
        if cached is None or cached[0] != key:
            self.checks += 1
            box = axis.get_tightbbox(renderer, for_layout_only=True)
            cached = self._measured[axis] = (key, self._fraction(box))
        return cached[1]

    def _axes_extent(self, ax, renderer):
        # the union of what the x and y axis draw (tick labels, axis label, offset text)
        ax.apply_aspect()  # as the draw will (an equal-aspect axes moves with its limits)
        boxes = [self._axis_extent(axis, renderer) for axis in (ax.xaxis, ax.yaxis)]
        boxes = [b for b in boxes if b is not None]
        if not boxes:
            return None
        return np.concatenate([np.min(boxes, axis=0)[:2], np.max(boxes, axis=0)[2:]])

    def _room_box(self, ax, extent, renderer):
        # ax.get_tightbbox(renderer, for_layout_only=True), the layout engine's measure, from
        # the x and y axis extents already measured (half the cost): the axes itself and
        # the artists not clipped to it (legends, texts); with a title, measured in full
        if extent is None or any(ax.get_title(loc) for loc in ("left", "center", "right")):
            return self._fraction(ax.get_tightbbox(renderer, for_layout_only=True))
        parts = [extent, self._fraction(ax.get_window_extent(renderer))]
        for artist in ax.get_default_bbox_extra_artists():
            box = artist.get_tightbbox(renderer)
            if box is not None and (box.width != 0 or box.height != 0):
                parts.append(self._fraction(box))
        return np.concatenate([np.min(parts, axis=0)[:2], np.max(parts, axis=0)[2:]])

    def _size(self):
        return tuple(self.fig.get_size_inches())

    def _fits(self, ax, extents) -> bool:
        room, new = self._room["axes"][ax], extents[ax]
        if new is None or room["axes"] is None:
            return new is None and room["axes"] is None
        width, height = self.fig.bbox.size
        pt = self.fig.dpi / 72.0  # pixels per point
        # pixels by which an extent reaches out on each side (left, bottom, right, top)
        outward = np.array([-width, -height, width, height])
        beyond = (new - room["box"]) * outward > 0.5
        if np.any(beyond):
            # outside its own room: fine only in free space, clear of the figure's edge
            # and of every other axes' room and labels (never clipped, never over them)
            edge_gap = np.array([0.0, 0.0, 1.0, 1.0]) - new
            if np.any(beyond & (edge_gap * outward < EDGE_GAP * pt)):
                return False
            grown = new + np.array([-1, -1, 1, 1]) * NEIGHBOUR_GAP * pt / np.abs(outward)
            for other, other_room in self._room["axes"].items():
                # the other's room, and its labels now (which may have grown out of it)
                now = extents.get(other, self._now.get(other))
                boxes = [] if other is ax else [other_room["box"], now]
                for box in boxes:
                    if box is not None and _overlap(grown, box):
                        return False
        # a side the axis labels defined at the layout, now far inside: wasted room
        defined = np.abs((room["axes"] - room["box"]) * outward) <= 1.0
        freed = (room["axes"] - new) * outward
        return not np.any(defined & (freed > self.slack * pt))

    def prepare(self) -> bool:
        """Before a full draw: choose whether it runs the layout engine; return that.

        Examples
        --------
        >>> from matplotlib.figure import Figure
        >>> KeptLayout(Figure(layout=None)).prepare()
        False
        """
        if self.engine is None:
            return False
        relayout = self._room is None or self._room["size"] != self._size()
        relayout = relayout or bool(self.fig.texts or self.fig.legends)  # not measured
        if not relayout:  # a title, axis label or legend entry changed, or a new axes
            rooms = self._room["axes"]
            relayout = any(
                ax not in rooms or rooms[ax]["box"] is None or rooms[ax]["texts"] != _texts(ax)
                for ax in self.fig.axes
            )
        if not relayout:
            renderer = self.fig.canvas.get_renderer()
            changed = [ax for ax in self.fig.axes if self._seen.get(ax) != self._limits(ax)]
            # measured here: x and y axes of plain (rectilinear) axes; a 3D or polar one
            # that changed is laid out again
            relayout = any(ax.name != "rectilinear" for ax in changed)
        if not relayout:
            # measure all first: two of them may grow towards each other
            extents = {ax: self._axes_extent(ax, renderer) for ax in changed}
            relayout = not all(self._fits(ax, extents) for ax in changed)
            if not relayout:
                self._seen.update((ax, self._limits(ax)) for ax in changed)
                self._now.update(extents)
        self.fig.set_layout_engine(self.engine if relayout else "none")
        return relayout

    def _drawn(self) -> None:
        # after a draw: if it ran the layout engine, record the room it made
        if self.fig.get_layout_engine() is not self.engine:
            return
        self.layouts += 1
        renderer = self.fig.canvas.get_renderer()
        axes = {}
        for ax in self.fig.axes:
            extent = self._axes_extent(ax, renderer)
            axes[ax] = {"texts": _texts(ax), "box": self._room_box(ax, extent, renderer)}
            axes[ax]["axes"] = extent
        self._room = {"size": self._size(), "axes": axes}
        self._seen = {ax: self._limits(ax) for ax in self.fig.axes}
        self._now = {ax: room["axes"] for ax, room in axes.items()}
        self.fig.set_layout_engine("none")  # keep these positions


class Blitter:
    """Redraw ``artists`` of ``fig`` over a cached background.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Figure whose canvas is Agg based (Agg, WebAgg, ipympl).
    artists : list of Artist
        The artists that change; they are set animated.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure(); _ = FigureCanvasAgg(fig)
    >>> (line,) = fig.add_subplot().plot([0, 1], [0, 1])
    >>> b = Blitter(fig, [line]); b.full(); line.set_ydata([1, 0]); b.blit()
    >>> b.full_draws, b.blits
    (1, 1)
    """

    def __init__(self, fig: Figure, artists):
        self.fig = fig
        self.artists = list(artists)
        for artist in self.artists:
            artist.set_animated(True)
        self._background = None
        self._background_size = None
        self.full_draws = 0
        self.blits = 0
        self.layout = KeptLayout(fig)
        self._cid = fig.canvas.mpl_connect("draw_event", self._on_draw)

    def _on_draw(self, event) -> None:
        canvas = self.fig.canvas
        if (event is not None and event.canvas is not canvas) or canvas.is_saving():
            return  # a savefig() must not become the cached background
        self._background = canvas.copy_from_bbox(self.fig.bbox)
        self._background_size = self._size()
        self._draw_artists()

    def _size(self):
        return tuple(self.fig.bbox.size) + (self.fig.dpi,)

    def _draw_artists(self) -> None:
        for artist in self.artists:
            self.fig.draw_artist(artist)

    def full(self) -> None:
        """Redraw everything (new background), e.g. after axis limits changed.

        The layout engine runs only when the labels no longer fit (see :class:`KeptLayout`).
        """
        self.full_draws += 1
        self.layout.prepare()
        self.fig.canvas.draw()

    def blit(self) -> None:
        """Restore the background and draw the changed artists over it."""
        if self._background is None or self._background_size != self._size():
            self.full()  # nothing cached yet, or the canvas was resized / its dpi changed
            return
        self.blits += 1
        self.fig.canvas.restore_region(self._background)
        self._draw_artists()

    def disconnect(self) -> None:
        """Stop listening to draws."""
        self.fig.canvas.mpl_disconnect(self._cid)
        self.layout.disconnect()


class ImageDisplay:
    r"""Show a figure as an :class:`ipywidgets.Image` whose PNG is replaced.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> d = ImageDisplay(Figure(figsize=(2, 1))); d.fig.canvas.draw(); d.present(full=True)
    >>> bytes(d.widget.value[:4]), d.frames
    (b'\x89PNG', 1)
    """

    name = "image"

    def __init__(self, fig: Figure):
        import ipywidgets as widgets

        self.fig = fig
        FigureCanvasAgg(fig)
        width = int(round(fig.get_figwidth() * fig.dpi))
        self.widget = widgets.Image(format="png", layout=widgets.Layout(width=f"{width}px"))
        self.frames = 0

    def present(self, full: bool) -> None:
        """Send the current pixels (after a blit or a full draw)."""
        self.widget.value = png_bytes(self.fig.canvas)
        self.frames += 1

    def close(self) -> None:
        """Close the widget."""
        self.widget.close()


class IpymplDisplay:
    """Show a figure in ipympl's canvas widget, sending diff frames on blit.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> d = IpymplDisplay(Figure(figsize=(2, 1)))
    >>> d.widget is d.fig.canvas
    True
    """

    name = "ipympl"
    _count = 0

    #: front-end messages after which the view sizes its canvas and repaints
    REPAINT_AFTER = ("initialized", "refresh", "resize")
    #: seconds after such a message at which a full frame is requested again
    REPAINT_DELAYS = (0.3, 1.0)

    def __init__(self, fig: Figure):
        nbagg = load_ipympl()

        self.fig = fig
        canvas = nbagg.Canvas(fig)
        IpymplDisplay._count += 1
        # A manager is needed for frames to be sent; it is not registered with pyplot.
        # ipympl's Toolbar (created by the manager) trips a traitlets deprecation
        # warning about its own multiple inheritance; it is harmless.
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "Passing unrecognized arguments", DeprecationWarning)
            self.manager = nbagg.FigureManager(canvas, -IpymplDisplay._count)
        canvas.header_visible = False
        canvas.footer_visible = False
        canvas.toolbar_position = "right"
        # The browser view takes its size from the canvas's "resize" event, which ipympl
        # sends from Canvas._repr_mimebundle_; that never runs for a canvas inside a box,
        # so send it here (without it the browser shows a 0 x 0 canvas).
        self.manager.resize(*fig.bbox.size)
        canvas.on_msg(self._on_front_end_message)
        self.widget = canvas
        self.frames = 0
        self.repaints = 0

    def _on_front_end_message(self, _widget, content, _buffers) -> None:
        # The browser view sizes its canvas asynchronously after these messages and then
        # repaints from the last frame it received, which may be a diff (changed pixels
        # only): a figure without axes. Ask for a full frame now and again shortly after,
        # so the view always ends on one.
        if not isinstance(content, dict) or content.get("type") not in self.REPAINT_AFTER:
            return
        self.request_full_frame()
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            return
        for delay in self.REPAINT_DELAYS:
            loop.call_later(delay, self.request_full_frame)

    def request_full_frame(self) -> None:
        """Make the next frame a full one, as the browser's own "refresh" message does.

        matplotlib's WebAgg protocol: ``refresh`` marks the next frame full and asks the
        front end for a draw; its reply draws and sends that full frame.
        """
        if self.widget.comm is None:  # closed: nothing to repaint
            return
        self.repaints += 1
        self.manager.handle_json({"type": "refresh"})

    def present(self, full: bool) -> None:
        """Send a frame; a full draw already sent one by itself."""
        if not full:
            self.widget.blit(self.fig.bbox)
        self.frames += 1

    def close(self) -> None:
        """Close the canvas and toolbar widgets."""
        toolbar = getattr(self.manager, "toolbar", None)
        if toolbar is not None:
            toolbar.close()
        self.widget.close()


def make_display(fig: Figure, backend: str):
    """Create the display for a resolved backend name.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> make_display(Figure(), "image").name
    'image'
    """
    return IpymplDisplay(fig) if resolve_backend(backend) == "ipympl" else ImageDisplay(fig)
