"""Pictures of the wheeled robot: paths with heading arrows, polar coordinates, an animation.

* :func:`draw_path` / :class:`PathArtists` - one path with arrows showing the
  heading, spaced evenly along the path; ``update`` moves them in place (for panels).
* :func:`plot_paths` - many paths to the goal on one axes.
* :func:`draw_goal` - the goal pose (origin, heading along ``+x``).
* :func:`plot_coordinates` - ``z1, z2, z3`` against time.
* :func:`robot_animation` - the robot driving to the goal, as HTML/JavaScript
  (``FuncAnimation.to_jshtml``) that plays in JupyterLab and in an HTML export.

Figures are created with :class:`matplotlib.figure.Figure` (never pyplot), so
none piles up in a notebook.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0, 1, 50)
>>> pose = np.vstack([1 - t, 0 * t, 0 * t])
>>> fig, ax, paths = plot_paths([pose])
>>> len(paths), paths[0].arrows.N
(1, 8)
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from matplotlib.quiver import Quiver

from nlctrl_helpers.core._validate import finite_array, positive

__all__ = [
    "PathArtists",
    "arrow_points",
    "draw_goal",
    "draw_path",
    "plot_coordinates",
    "plot_paths",
    "robot_animation",
    "robot_outline",
]

_COORD_LABELS = (r"$z_1$ distance [m]", r"$z_2$ position angle [rad]", r"$z_3$ [rad]")


def _pose_array(pose, name="pose") -> np.ndarray:
    p = np.asarray(pose, dtype=float)
    if p.ndim != 2 or p.shape[0] != 3:
        raise ValueError(f"{name} must have shape (3, N) (x, y, theta along a path), got {p.shape}")
    keep = np.all(np.isfinite(p), axis=0)
    if not keep.any():
        raise ValueError(f"{name} has no finite point")
    return p[:, keep]


def arrow_points(pose, n_arrows: int = 8) -> np.ndarray:
    """Pick ``n_arrows`` poses evenly spaced in arc length along a path.

    Time-spaced arrows would bunch up near the goal, where the robot slows
    down. A path of zero length gives ``n_arrows`` copies of its start.

    Parameters
    ----------
    pose : array_like, shape (3, N)
        Poses along the path (non-finite columns are dropped).
    n_arrows : int, optional
        Number of arrows, >= 1; the first is at the start.

    Returns
    -------
    numpy.ndarray, shape (3, n_arrows)

    Examples
    --------
    >>> s = np.linspace(0, 1, 11)
    >>> arrow_points(np.vstack([s**2, 0 * s, 0 * s]), 3)[0].round(3).tolist()
    [0.0, 0.333, 0.667]
    """
    if not (isinstance(n_arrows, int | np.integer) and n_arrows >= 1):
        raise ValueError(f"n_arrows must be an integer >= 1, got {n_arrows!r}")
    p = _pose_array(pose)
    seg = np.hypot(np.diff(p[0]), np.diff(p[1]))
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(p[:, :1], n_arrows, axis=1)
    targets = np.arange(n_arrows) * s[-1] / n_arrows
    idx = np.clip(np.searchsorted(s, targets, side="right") - 1, 0, p.shape[1] - 2)
    w = np.where(seg[idx] > 0, (targets - s[idx]) / np.where(seg[idx] > 0, seg[idx], 1.0), 0.0)
    return p[:, idx] + w * (p[:, idx + 1] - p[:, idx])


@dataclass
class PathArtists:
    """Artists of one drawn path; :meth:`update` changes them in place.

    Attributes
    ----------
    line : matplotlib.lines.Line2D
        The path.
    arrows : matplotlib.quiver.Quiver
        Heading arrows (their number is fixed).
    start : matplotlib.lines.Line2D
        Marker at the start position.
    arrow_length : float
        Length of the arrows in data units [m].

    Examples
    --------
    >>> fig = Figure(); ax = fig.add_subplot()
    >>> art = draw_path(ax, np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]))
    >>> art.update(np.array([[2.0, 1.0], [1.0, 1.0], [0.0, 0.0]]))
    >>> [float(v) for v in art.start.get_xdata()]
    [2.0]
    """

    line: Line2D
    arrows: Quiver
    start: Line2D
    arrow_length: float

    def update(self, pose) -> None:
        """Show a new path (same number of arrows)."""
        p = _pose_array(pose)
        self.line.set_data(p[0], p[1])
        self.start.set_data([p[0, 0]], [p[1, 0]])
        a = arrow_points(p, self.arrows.N)
        self.arrows.set_offsets(a[:2].T)
        self.arrows.set_UVC(self.arrow_length * np.cos(a[2]), self.arrow_length * np.sin(a[2]))

    def artists(self) -> list:
        """Return the artists (what a panel's ``setup`` returns)."""
        return [self.line, self.arrows, self.start]


def draw_path(
    ax: Axes,
    pose,
    *,
    n_arrows: int = 8,
    arrow_length: float = 0.25,
    color: str = "tab:blue",
    label: str | None = None,
) -> PathArtists:
    """Draw one path with heading arrows on ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    pose : array_like, shape (3, N)
        Poses ``(x, y, theta)`` along the path.
    n_arrows : int, optional
        Number of heading arrows (evenly spaced along the path).
    arrow_length : float, optional
        Arrow length [m], > 0.
    color : str, optional
        Colour of line and arrows.
    label : str, optional
        Legend label.

    Returns
    -------
    PathArtists

    Examples
    --------
    >>> fig = Figure(); ax = fig.add_subplot()
    >>> draw_path(ax, np.zeros((3, 2)), n_arrows=3).arrows.N
    3
    """
    if not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes, got {type(ax).__name__}")
    arrow_length = positive(arrow_length, "arrow_length")
    p = _pose_array(pose)
    (line,) = ax.plot(p[0], p[1], color=color, lw=1.5, label=label)
    (start,) = ax.plot([p[0, 0]], [p[1, 0]], "o", color=color, ms=5)
    a = arrow_points(p, n_arrows)
    arrows = ax.quiver(
        a[0],
        a[1],
        arrow_length * np.cos(a[2]),
        arrow_length * np.sin(a[2]),
        color=color,
        angles="xy",
        scale_units="xy",
        scale=1.0,
        width=0.006,
    )
    return PathArtists(line, arrows, start, arrow_length)


def draw_goal(ax: Axes, size: float = 0.3) -> list:
    """Mark the goal pose: the origin, heading along ``+x``.

    Examples
    --------
    >>> fig = Figure(); ax = fig.add_subplot()
    >>> len(draw_goal(ax))
    2
    """
    size = positive(size, "size")
    (mark,) = ax.plot([0.0], [0.0], marker="*", color="black", ms=12, ls="none", label="goal")
    arrow = ax.annotate(
        "", xy=(size, 0.0), xytext=(0.0, 0.0), arrowprops={"arrowstyle": "->", "lw": 1.5}
    )
    return [mark, arrow]


def _plane_axes(ax: Axes, title: str = "") -> None:
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=title)
    ax.grid(True, alpha=0.3)


def plot_paths(
    poses: Sequence,
    ax: Axes | None = None,
    *,
    n_arrows: int = 8,
    arrow_length: float | None = None,
    labels: Sequence[str] | None = None,
    title: str = "paths to the goal",
    figsize=(6.0, 5.0),
):
    """Plot many paths to the goal with heading arrows.

    Parameters
    ----------
    poses : sequence of array_like, each shape (3, N)
        One path per entry (a ``(3, m, N)`` batch array also works).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure otherwise.
    n_arrows : int, optional
        Arrows per path.
    arrow_length : float, optional
        Arrow length [m]; by default 6% of the largest start distance.
    labels : sequence of str, optional
        Legend labels, one per path.
    title : str, optional
        Axes title.
    figsize : tuple, optional
        Size of a new figure.

    Returns
    -------
    fig, ax, list of PathArtists

    Examples
    --------
    >>> fig, ax, paths = plot_paths(np.zeros((3, 2, 5)))
    >>> len(paths), ax.get_xlabel()
    (2, 'x [m]')
    """
    if isinstance(poses, np.ndarray) and poses.ndim == 3:
        poses = [poses[:, j, :] for j in range(poses.shape[1])]
    poses = [_pose_array(p, f"poses[{i}]") for i, p in enumerate(poses)]
    if not poses:
        raise ValueError("poses must contain at least one path")
    if labels is not None and len(labels) != len(poses):
        raise ValueError(f"labels must have one entry per path ({len(poses)}), got {len(labels)}")
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        ax = fig.add_subplot()
    elif not isinstance(ax, Axes):
        raise ValueError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
    else:
        fig = ax.figure
    if arrow_length is None:
        reach = max(float(np.hypot(p[0], p[1]).max()) for p in poses)
        arrow_length = 0.06 * reach if reach > 0 else 0.1
    colors = [f"C{i % 10}" for i in range(len(poses))]
    paths = [
        draw_path(
            ax,
            p,
            n_arrows=n_arrows,
            arrow_length=arrow_length,
            color=c,
            label=None if labels is None else labels[i],
        )
        for i, (p, c) in enumerate(zip(poses, colors, strict=True))
    ]
    draw_goal(ax, size=2 * arrow_length)
    _plane_axes(ax, title)
    if labels is not None:
        ax.legend(loc="best", fontsize="small")
    return fig, ax, paths


def plot_coordinates(ax: Axes, t, z, *, title: str = "polar coordinates") -> list:
    """Plot ``z1, z2, z3`` against time on ``ax``; returns the three lines.

    Examples
    --------
    >>> fig = Figure(); ax = fig.add_subplot()
    >>> lines = plot_coordinates(ax, [0.0, 1.0], np.ones((3, 2)))
    >>> [line.get_label()[:5] for line in lines]
    ['$z_1$', '$z_2$', '$z_3$']
    """
    t = finite_array(t, "t", ndim=1)
    z = np.asarray(z, dtype=float)
    if z.shape != (3, t.size):
        raise ValueError(f"z must have shape (3, {t.size}), got {z.shape}")
    lines = [ax.plot(t, z[i], label=_COORD_LABELS[i])[0] for i in range(3)]
    ax.axhline(0.0, color="gray", lw=0.8)
    ax.set(xlabel="time t [s]", ylabel="coordinate", title=title)
    ax.legend(loc="upper right", fontsize="small")
    ax.grid(True, alpha=0.3)
    return lines


def robot_outline(pose, size: float = 0.2) -> np.ndarray:
    """Corners of a robot-shaped pentagon (pointed at the front) at a pose.

    Examples
    --------
    >>> robot_outline([0.0, 0.0, 0.0], 1.0)[0].tolist()  # the nose
    [1.0, 0.0]
    """
    x, y, th = finite_array(pose, "pose", shape=(3,))
    size = positive(size, "size")
    body = size * np.array([[1.0, 0.0], [0.3, 0.6], [-0.7, 0.6], [-0.7, -0.6], [0.3, -0.6]])
    c, s = np.cos(th), np.sin(th)
    return body @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def robot_animation(
    t,
    pose,
    *,
    n_frames: int = 30,
    size: float | None = None,
    figsize=None,
    dpi: float = 72,
    interval: float = 100,
):
    """Animate the robot along a path, as HTML that plays without a kernel.

    The frames are evenly spaced in time (the robot visibly slows down near
    the goal). The result is ``IPython.display.HTML`` built with
    ``FuncAnimation.to_jshtml()``: a JavaScript player that works in
    JupyterLab and in static HTML exports. Keep ``n_frames`` small: every
    frame is a PNG.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times [s].
    pose : array_like, shape (3, N)
        Poses at those times.
    n_frames : int, optional
        Number of frames, 2..200.
    size : float, optional
        Robot size [m]; by default 8% of the start distance.
    figsize : tuple, optional
        Figure size in inches; by default 4.5 wide, as high as the path needs.
    dpi : float, optional
        Resolution.
    interval : float, optional
        Milliseconds between frames.

    Returns
    -------
    IPython.display.HTML

    Examples
    --------
    >>> t = np.linspace(0, 2, 20)
    >>> html = robot_animation(t, np.vstack([np.exp(-t), 0 * t, 0 * t]), n_frames=3)
    >>> "<script" in html.data
    True
    """
    from IPython.display import HTML
    from matplotlib import animation

    t = finite_array(t, "t", ndim=1)
    p = np.asarray(pose, dtype=float)
    if p.shape != (3, t.size) or not np.all(np.isfinite(p)):
        raise ValueError(f"pose must be a finite array of shape (3, {t.size}), got {p.shape}")
    if not (isinstance(n_frames, int | np.integer) and 2 <= n_frames <= 200):
        raise ValueError(f"n_frames must be an integer in [2, 200], got {n_frames!r}")
    reach = float(np.hypot(p[0], p[1]).max())
    size = positive(size, "size") if size is not None else max(0.08 * reach, 1e-3)
    times = np.linspace(t[0], t[-1], n_frames)
    frames = np.vstack([np.interp(times, t, p[i]) for i in range(3)])

    # The static picture (axes, ticks, labels, the whole path, the goal) is drawn once and
    # pasted into every frame as a pixel image: rendering tick labels anew for each frame
    # would cost most of the time.
    pad = 2 * size
    xlim = (min(p[0].min(), 0) - pad, max(p[0].max(), 0) + pad)
    ylim = (min(p[1].min(), 0) - pad, max(p[1].max(), 0) + pad)
    if figsize is None:  # fit the figure to the path's aspect ratio
        ratio = (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
        figsize = (4.5, float(np.clip(3.6 * ratio + 1.0, 2.2, 5.5)))
    fig_static = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    ax_s = fig_static.add_subplot()
    ax_s.plot(p[0], p[1], color="tab:blue", lw=1, alpha=0.5)
    draw_goal(ax_s, size=1.5 * size)
    ax_s.set_xlim(*xlim)
    ax_s.set_ylim(*ylim)
    ax_s.set_aspect("equal", adjustable="box")
    ax_s.set(xlabel="x [m]", ylabel="y [m]", title="robot driving to the goal")
    ax_s.grid(True, alpha=0.3)
    canvas = FigureCanvasAgg(fig_static)
    canvas.draw()
    background = np.asarray(canvas.buffer_rgba()).copy()

    fig = Figure(figsize=figsize, dpi=dpi)
    fig.figimage(background, origin="upper", zorder=-1)
    ax = fig.add_axes(ax_s.get_position())
    ax.patch.set_alpha(0.0)
    ax.set(xlim=ax_s.get_xlim(), ylim=ax_s.get_ylim())
    ax.set_axis_off()
    (trail,) = ax.plot([], [], color="tab:blue", lw=2)
    body = Polygon(robot_outline(frames[:, 0], size), closed=True, fc="tab:orange", ec="k")
    ax.add_patch(body)
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes, va="top")

    def draw(i):
        body.set_xy(robot_outline(frames[:, i], size))
        keep = t <= times[i]
        trail.set_data(p[0, keep], p[1, keep])
        label.set_text(f"t = {times[i]:.1f} s")
        return [body, trail, label]

    anim = animation.FuncAnimation(fig, draw, frames=n_frames, interval=interval, blit=False)
    return HTML(offline_player(anim.to_jshtml(default_mode="once")))


#: matplotlib's player takes its button icons from a CDN (Font Awesome); these glyphs
#: need no network, so the player works offline in JupyterLab and in the book
_OFFLINE_ICONS = (
    "<style>.anim-buttons .fa{font-style:normal;font-family:sans-serif}"
    ".fa-minus:before{content:'\\2212'}.fa-plus:before{content:'+'}"
    ".fa-fast-backward:before{content:'\\23EE'}.fa-fast-forward:before{content:'\\23ED'}"
    ".fa-step-backward:before{content:'\\23F4\\23F4'}.fa-step-forward:before{content:'\\23F5\\23F5'}"
    ".fa-play:before{content:'\\25B6'}.fa-pause:before{content:'\\23F8'}"
    ".fa-flip-horizontal{display:inline-block;transform:scaleX(-1)}</style>"
)


def offline_player(html: str) -> str:
    """Swap the CDN stylesheet of matplotlib's JavaScript animation player for local glyphs.

    Examples
    --------
    >>> page = '<link rel="stylesheet" href="https://cdn.x/font-awesome.min.css"><i class="fa">'
    >>> out = offline_player(page)
    >>> "https://" in out, out.startswith("<style>")
    (False, True)
    """
    return re.sub(r"<link[^>]*font-awesome[^>]*>", lambda _m: _OFFLINE_ICONS, html)
