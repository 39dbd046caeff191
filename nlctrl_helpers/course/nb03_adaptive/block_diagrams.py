"""Block diagrams of adaptive control (the figures 1-6 that notes section 3 cites but lacks).

Drawn with matplotlib patches and arrows on a :class:`~matplotlib.figure.Figure`
(no pyplot). A :class:`Diagram` places labelled boxes and summing junctions on a
grid and connects them with arrows along horizontal/vertical segments;
:func:`figure` draws one of the six named diagrams.

Examples
--------
>>> d = figure("mrac")
>>> sorted(d.blocks)[:3]
['adapt', 'controller', 'error']
>>> d.fig.axes[0].get_title()
'6. Model reference adaptive control (MRAC)'
"""

from __future__ import annotations

from dataclasses import dataclass, field

from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch

__all__ = ["FIGURES", "Block", "Diagram", "figure"]


@dataclass
class Block:
    """A box (or a summing junction) of a diagram, centred at ``(x, y)``.

    Examples
    --------
    >>> Block("plant", 2.0, 1.0).left
    (1.4, 1.0)
    """

    text: str
    x: float
    y: float
    width: float = 1.2
    height: float = 0.6
    junction: bool = False

    @property
    def left(self):
        """Middle of the left edge."""
        return (round(self.x - self.width / 2, 9), self.y)

    @property
    def right(self):
        """Middle of the right edge."""
        return (round(self.x + self.width / 2, 9), self.y)

    @property
    def top(self):
        """Middle of the top edge."""
        return (self.x, round(self.y + self.height / 2, 9))

    @property
    def bottom(self):
        """Middle of the bottom edge."""
        return (self.x, round(self.y - self.height / 2, 9))

    def bbox(self):
        """``(x0, y0, x1, y1)`` of the block."""
        return (
            self.x - self.width / 2,
            self.y - self.height / 2,
            self.x + self.width / 2,
            self.y + self.height / 2,
        )


@dataclass
class Diagram:
    """A block diagram under construction.

    Parameters
    ----------
    title : str
        Axes title.
    size : tuple of float
        Figure size in inches.
    xlim, ylim : tuple of float
        Drawing area in diagram units.

    Attributes
    ----------
    fig : matplotlib.figure.Figure
    ax : matplotlib.axes.Axes
    blocks : dict of str to Block
    arrows : list of tuple
        ``(points, label)`` of every connection.

    Examples
    --------
    >>> d = Diagram("loop")
    >>> _ = d.block("c", "controller", 1, 1); _ = d.block("p", "plant", 3, 1)
    >>> _ = d.connect([d.blocks["c"].right, d.blocks["p"].left], "u")
    >>> len(d.arrows), d.overlaps()
    (1, [])
    """

    title: str
    size: tuple = (7.0, 3.2)
    xlim: tuple = (0.0, 10.0)
    ylim: tuple = (0.0, 4.5)
    blocks: dict = field(default_factory=dict)
    arrows: list = field(default_factory=list)

    def __post_init__(self):
        self.fig = Figure(figsize=self.size, layout="constrained")
        self.ax = self.fig.add_subplot()
        self.ax.set_xlim(*self.xlim)
        self.ax.set_ylim(*self.ylim)
        self.ax.set_aspect("equal")
        self.ax.axis("off")
        self.ax.set_title(self.title)

    def block(self, key, text, x, y, width=1.6, height=0.7, *, color="#e8f0fe", junction=False):
        """Add a labelled box (or a summing junction with ``junction=True``).

        Examples
        --------
        >>> Diagram("t").block("s", "", 1, 1, junction=True).width
        0.3
        """
        if key in self.blocks:
            raise ValueError(f"block key {key!r} is used twice")
        if junction:
            b = Block(text, x, y, 0.3, 0.3, True)
            self.ax.add_patch(Circle((x, y), 0.15, fc="white", ec="black", lw=1.2))
            if text:
                self.ax.text(x + 0.12, y + 0.12, text, fontsize=8, ha="left", va="bottom")
        else:
            b = Block(text, x, y, width, height)
            self.ax.add_patch(
                FancyBboxPatch(
                    (x - width / 2, y - height / 2),
                    width,
                    height,
                    boxstyle="round,pad=0.02",
                    fc=color,
                    ec="black",
                    lw=1.2,
                )
            )
            self.ax.text(x, y, text, ha="center", va="center", fontsize=8.5, wrap=True)
        self.blocks[key] = b
        return b

    def connect(self, points, label="", *, label_at=0, dashed=False, through=False):
        """Draw an arrow along the polyline ``points`` (last segment gets the head).

        ``label`` is written next to segment ``label_at``. ``through=True`` draws
        a diagonal "adjusts" arrow across a block (the adaptation symbol).

        Examples
        --------
        >>> d = Diagram("t")
        >>> d.connect([(0, 0), (1, 0), (1, 1)], "y")
        [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
        """
        pts = [tuple(map(float, p)) for p in points]
        if len(pts) < 2:
            raise ValueError("points must hold at least two points")
        style = "--" if dashed else "-"
        color = "#b3261e" if (dashed or through) else "black"
        for a, b in zip(pts[:-2], pts[1:-1], strict=True):
            self.ax.plot([a[0], b[0]], [a[1], b[1]], style, color=color, lw=1.2)
        self.ax.add_patch(
            FancyArrowPatch(
                pts[-2],
                pts[-1],
                arrowstyle="-|>",
                mutation_scale=12,
                color=color,
                lw=1.2,
                linestyle=style,
                shrinkA=0,
                shrinkB=0,
            )
        )
        if label:
            (x0, y0), (x1, y1) = pts[label_at], pts[label_at + 1]
            horizontal = abs(y1 - y0) < abs(x1 - x0)
            xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
            offset = (0, 0.14) if horizontal else (0.12, 0)
            self.ax.text(
                xm + offset[0],
                ym + offset[1],
                label,
                fontsize=8,
                ha="center" if horizontal else "left",
                va="bottom" if horizontal else "center",
                color=color,
            )
        self.arrows.append((pts, label))
        return pts

    def adjusts(self, key, source):
        """Draw the adaptation symbol: a diagonal arrow through block ``key``, fed from ``source``.

        A red line runs from ``source`` (e.g. the adaptation block's edge) to the
        tip of the diagonal arrow.

        Examples
        --------
        >>> d = Diagram("t"); _ = d.block("c", "controller", 3, 2)
        >>> d.adjusts("c", (3, 3.5))
        [(3.0, 3.5), (4.0, 3.5), (4.0, 2.55)]
        """
        b = self.blocks[key]
        x0, y0, x1, y1 = b.bbox()
        tip = (x1 + 0.2, y1 + 0.2)
        self.ax.add_patch(
            FancyArrowPatch(
                (x0 - 0.2, y0 - 0.2), tip, arrowstyle="-|>", mutation_scale=12,
                color="#b3261e", lw=1.4, shrinkA=0, shrinkB=0,
            )
        )  # fmt: skip
        pts = [tuple(map(float, source)), (round(tip[0], 9), float(source[1])), tip]
        xs, ys = zip(*pts, strict=True)
        self.ax.plot(xs, ys, "-", color="#b3261e", lw=1.2)
        self.arrows.append((pts, "adjusts"))
        return [(round(x, 9), round(y, 9)) for x, y in pts]

    def overlaps(self):
        """Pairs of blocks whose boxes overlap (a layout check).

        Examples
        --------
        >>> d = Diagram("t"); _ = d.block("a", "", 1, 1); _ = d.block("b", "", 1.5, 1)
        >>> d.overlaps()
        [('a', 'b')]
        """
        keys = list(self.blocks)
        bad = []
        for i, k1 in enumerate(keys):
            a = self.blocks[k1].bbox()
            for k2 in keys[i + 1 :]:
                b = self.blocks[k2].bbox()
                if a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]:
                    bad.append((k1, k2))
        return bad


def _feedback_loop(d: Diagram, y0: float = 1.0, *, with_sum: bool = True):
    """Draw reference -> (sum) -> controller -> plant -> y, with the feedback path."""
    s = d.block("sum", "", 1.6, y0, junction=True) if with_sum else None
    c = d.block("controller", "controller\n(parameters $\\theta$)", 4.0, y0, 2.0)
    p = d.block("plant", "plant", 7.0, y0)
    d.connect([(0.3, y0), s.left if s else c.left], "r")
    if s:
        d.connect([s.right, c.left])
    d.connect([c.right, p.left], "u")
    d.connect([p.right, (9.6, y0)], "y")
    if s:
        d.connect([(8.6, y0), (8.6, y0 - 0.75), (s.x, y0 - 0.75), s.bottom], "", label_at=1)
        d.ax.text(s.x - 0.32, y0 - 0.35, "$-$", fontsize=10)
    return c, p


def _fig_design() -> Diagram:
    d = Diagram("1. Principle of (non-adaptive) control design")
    perf = d.block("performance", "desired\nperformance", 1.6, 3.6, 2.0)
    model = d.block("model", "plant model", 4.6, 3.6, 2.0)
    design = d.block("design", "controller\ndesign", 7.6, 3.6, 2.0)
    c, _ = _feedback_loop(d)
    d.connect([perf.right, model.left])
    d.connect([model.right, design.left])
    d.connect([design.bottom, (design.x, 2.3), (c.x, 2.3), c.top], "parameters, set offline")
    return d


def _fig_adaptive() -> Diagram:
    d = Diagram("2. An adaptive control system")
    adapt = d.block("adapt", "adaptation scheme", 6.6, 3.4, 3.0, color="#fdecea")
    c, p = _feedback_loop(d)
    d.connect([(5.7, c.y), (5.7, adapt.bottom[1])], "u")
    d.connect([(8.6, p.y), (8.6, 3.4), adapt.right], "y", label_at=1)
    d.adjusts("controller", (5.2, adapt.bottom[1]))
    return d


def _fig_configuration() -> Diagram:
    d = Diagram("3. Two levels: conventional loop and adaptation loop", size=(7.0, 3.8))
    d.ylim = (0.0, 5.2)
    d.ax.set_ylim(*d.ylim)
    want = d.block("want", "desired\nperformance", 1.4, 4.5, 1.9)
    meas = d.block("measure", "performance\nmeasurement", 8.2, 4.5, 2.2)
    comp = d.block("compare", "comparison /\ndecision", 4.6, 4.5, 2.0)
    mech = d.block("adapt", "adaptation\nmechanism", 4.6, 2.8, 2.0, color="#fdecea")
    c, p = _feedback_loop(d)
    d.connect([want.right, comp.left])
    d.connect([meas.left, comp.right])
    d.connect([comp.bottom, mech.top])
    d.connect([(8.6, p.y), (8.6, meas.bottom[1])], "u, y")
    d.adjusts("controller", (5.2, mech.bottom[1]))
    d.ax.text(0.2, 0.05, "level 1: feedback loop", fontsize=8, color="#555")
    d.ax.text(0.2, 2.9, "level 2: adaptation loop", fontsize=8, color="#b3261e")
    return d


def _fig_scheduling() -> Diagram:
    d = Diagram("4. Open-loop adaptation: gain scheduling")
    env = d.block("environment", "operating condition\n(speed, altitude, density)", 8.0, 3.6, 3.2)
    table = d.block("schedule", "gain schedule\n$\\theta_i$ per condition", 4.0, 3.6, 2.6)
    c, p = _feedback_loop(d)
    d.connect([env.left, table.right], "measured")
    d.adjusts("controller", (5.2, table.bottom[1]))
    d.connect([p.top, (p.x, 2.6), (env.x, 2.6), env.bottom], "", dashed=True)
    d.ax.text(p.x + 0.1, 2.2, "no feedback from\nperformance", fontsize=7.5, color="#b3261e")
    return d


def _fig_indirect() -> Diagram:
    d = Diagram("5. Indirect adaptive control")
    est = d.block("estimator", "plant estimation\n(identification)", 7.7, 3.6, 2.4, color="#fdecea")
    des = d.block("design", "controller design\nfrom the estimate", 4.2, 3.6, 2.6)
    c, p = _feedback_loop(d)
    d.connect([(5.7, c.y), (5.7, 2.4), (7.0, 2.4), (7.0, est.bottom[1])], "u")
    d.connect([(8.6, p.y), (8.6, est.y), est.right], "y")
    d.connect([est.left, des.right], "$\\hat a$")
    d.adjusts("controller", (5.2, des.bottom[1]))
    return d


def _fig_mrac() -> Diagram:
    d = Diagram("6. Model reference adaptive control (MRAC)")
    model = d.block("model", "reference model", 4.0, 3.7, 2.2)
    err = d.block("error", "", 8.6, 3.7, junction=True)
    mech = d.block("adapt", "adaptation\nmechanism", 6.4, 2.55, 1.9, color="#fdecea")
    c, p = _feedback_loop(d)
    d.connect([(0.9, c.y), (0.9, model.y), model.left], "r", label_at=1)
    d.connect([model.right, err.left], "$y_m$")
    d.ax.text(err.x - 0.45, err.y - 0.35, "$-$", fontsize=10)
    d.connect([(8.6, p.y), err.bottom], "y")
    d.connect(
        [err.top, (8.6, 4.3), (9.6, 4.3), (9.6, 2.55), mech.right], "$e = y - y_m$", label_at=1
    )
    d.adjusts("controller", (mech.left[0], mech.y))
    return d


#: The six diagrams, by name (in the notes' order).
FIGURES = {
    "design": _fig_design,
    "adaptive": _fig_adaptive,
    "configuration": _fig_configuration,
    "scheduling": _fig_scheduling,
    "indirect": _fig_indirect,
    "mrac": _fig_mrac,
}


def figure(name: str) -> Diagram:
    """Draw one of the diagrams of notes section 3 (its figures 1-6).

    Parameters
    ----------
    name : {"design", "adaptive", "configuration", "scheduling", "indirect", "mrac"}
        Figures 1 to 6 of the notes, in order.

    Returns
    -------
    Diagram
        ``.fig`` is the matplotlib figure.

    Examples
    --------
    >>> figure("design").overlaps()
    []
    >>> figure("figure 7")
    Traceback (most recent call last):
    ...
    ValueError: name must be one of design, adaptive, configuration, scheduling, indirect, mrac; got 'figure 7'
    """  # noqa: E501
    if name not in FIGURES:
        raise ValueError(f"name must be one of {', '.join(FIGURES)}; got {name!r}")
    return FIGURES[name]()
