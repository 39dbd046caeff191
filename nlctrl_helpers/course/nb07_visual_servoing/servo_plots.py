"""Figures of the visual-servoing notebook: camera path, features on the sphere, error norms.

Every function creates its artists once and returns them, so a live panel
(:mod:`.servo_panels`) can update them in place with :func:`update_servo_artists`.

Examples
--------
>>> from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
>>> from nlctrl_helpers.course.nb07_visual_servoing.servoing import simulate_servo, target_points
>>> P = target_points(4)
>>> run = simulate_servo(P, Pose.identity().moved([0.1, 0, -0.2], [0, 0, 0.3]), n_steps=20)
>>> fig, artists = plot_servo_run(run, P)
>>> sorted(artists)[:3]
['camera_end', 'camera_path', 'error']
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "light_log_axis",
    "draw_unit_sphere",
    "plot_servo_run",
    "update_servo_artists",
    "plot_error_norms",
    "sphere_paths",
]


_SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _power_of_ten_label(value, _pos=None) -> str:
    """``10⁻¹²`` in plain text (Unicode superscripts): no mathtext to parse and lay out."""
    if not value > 0:
        return ""
    exponent = int(round(np.log10(value)))
    return "10" + str(exponent).translate(_SUPERSCRIPTS)


def light_log_axis(ax, numticks: int = 7) -> None:
    """Give a log-scaled y axis few labelled ticks and no minor ticks (fast to redraw).

    The labels read ``10⁻¹²`` as with matplotlib's default, but are plain text with Unicode
    superscripts: mathtext labels cost more to draw than the rest of a small axes.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> ax.set_yscale("log"); light_log_axis(ax); ax.get_yscale()
    'log'
    >>> ax.yaxis.get_major_formatter()(1e-12)
    '10⁻¹²'
    """
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    ax.yaxis.set_major_locator(LogLocator(numticks=numticks))
    ax.yaxis.set_major_formatter(FuncFormatter(_power_of_ten_label))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.grid(True, which="major", alpha=0.3)


def draw_unit_sphere(ax, *, n: int = 13) -> None:
    """Draw a light wireframe of the unit sphere (optical axis = z) on a 3-D axes.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot(projection="3d")
    >>> draw_unit_sphere(ax); len(ax.lines) > 0
    True
    """
    t = np.linspace(0, 2 * np.pi, 73)
    for lat in np.linspace(0, np.pi, n)[1:-1]:
        ax.plot(
            np.sin(lat) * np.cos(t),
            np.sin(lat) * np.sin(t),
            np.full_like(t, np.cos(lat)),
            color="0.85",
            lw=0.5,
        )
    for lon in np.linspace(0, np.pi, n // 2 + 1)[:-1]:
        ax.plot(np.cos(lon) * np.sin(t), np.sin(lon) * np.sin(t), np.cos(t), color="0.85", lw=0.5)
    ax.plot([0, 0], [0, 0], [-1.2, 1.2], color="0.5", lw=0.8, ls="--")  # optical axis: poles
    ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(-1, 1), xlabel="x", ylabel="y", zlabel="z")
    ax.set_box_aspect((1, 1, 1))


def sphere_paths(s) -> np.ndarray:
    """Return the unit vectors of feature trajectories: ``(2N, K)`` -> ``(N, 3, K)``.

    Examples
    --------
    >>> sphere_paths(np.array([[np.pi / 2], [0.0]])).ravel().round(12).tolist()
    [1.0, 0.0, 0.0]
    """
    s = np.asarray(s, dtype=float)
    if s.ndim != 2 or s.shape[0] % 2:
        raise ValueError(f"s must have shape (2N, K), got {s.shape}")
    th, ph = s[0::2], s[1::2]
    return np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], axis=1)


def plot_servo_run(run, points_world, *, fig=None, time_axis: bool = False, max_points: int = 12):
    """Three panels: camera path in 3-D, features on the unit sphere, error norm per step.

    Parameters
    ----------
    run : nlctrl_helpers.course.nb07_visual_servoing.servoing.ServoRun
        The run to draw.
    points_world : array_like, shape (3, N)
        The target points.
    fig : matplotlib.figure.Figure, optional
        Figure to draw in (a new one by default).
    time_axis : bool, optional
        Error norm against time ``k dT`` in s instead of the step ``k``.
    max_points : int, optional
        Number of feature lines created (a panel may later show up to this many points).

    Returns
    -------
    fig : matplotlib.figure.Figure
    artists : dict
        ``camera_path``, ``camera_end``, ``targets``, ``features`` (list of lines),
        ``feature_start``, ``feature_star``, ``error``, ``increase`` (steps where V grew).

    Examples
    --------
    >>> from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
    >>> from nlctrl_helpers.course.nb07_visual_servoing.servoing import (
    ...     simulate_servo,
    ...     target_points,
    ... )
    >>> P = target_points(3)
    >>> fig, a = plot_servo_run(simulate_servo(P, Pose.identity(), n_steps=3), P)
    >>> len(a["features"])
    12
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 3.8), layout="constrained") if fig is None else fig
    ax_path = fig.add_subplot(1, 3, 1, projection="3d")
    ax_sph = fig.add_subplot(1, 3, 2, projection="3d")
    ax_err = fig.add_subplot(1, 3, 3)
    P = np.asarray(points_world, dtype=float)
    ax_path.plot(P[0], P[1], P[2], "k*", ms=8, label="target points")
    ax_path.plot([0], [0], [0], "gs", ms=6, label="reference pose")
    (path,) = ax_path.plot([], [], [], "C0.-", ms=3, lw=1, label="camera centre")
    (end,) = ax_path.plot([], [], [], "C3o", ms=6, label="last pose")
    ax_path.set(
        xlim=(-1, 1),
        ylim=(-1, 1),
        zlim=(-1.5, 1.2),
        xlabel="x [m]",
        ylabel="y [m]",
        zlabel="z [m]",
        title="camera path (world frame)",
    )
    ax_path.legend(loc="upper left", fontsize=7)
    draw_unit_sphere(ax_sph)
    features = [
        ax_sph.plot([], [], [], "-", color=f"C{i % 10}", lw=1.2)[0] for i in range(max_points)
    ]
    (start,) = ax_sph.plot([], [], [], "o", color="C0", ms=4, label="start")
    (star,) = ax_sph.plot([], [], [], "gx", ms=7, mew=2, label="reference s*")
    ax_sph.set_title("features on the unit sphere (camera frame)")
    ax_sph.legend(loc="upper left", fontsize=7)
    (err,) = ax_err.semilogy([], [], "C0.-", ms=3, label="|e_k| (true features)")
    (inc,) = ax_err.semilogy([], [], "rv", ms=6, label="V increased at this step")
    ax_err.set(
        xlabel="time k dT [s]" if time_axis else "step k",
        ylabel="|e_k| [rad]",
        title="feature error norm",
    )
    ax_err.set_ylim(1e-12, 20)
    light_log_axis(ax_err)
    ax_err.legend(loc="lower left", fontsize=7)  # failing runs stay high, good ones fall late
    artists = {
        "camera_path": path,
        "camera_end": end,
        "features": features,
        "feature_start": start,
        "feature_star": star,
        "error": err,
        "increase": inc,
        "targets": ax_path.lines[0],
    }
    update_servo_artists(artists, run, time_axis=time_axis)
    ax_err.relim()
    ax_err.autoscale_view(scaley=False)
    return fig, artists


def update_servo_artists(artists: dict, run, *, time_axis: bool = False) -> None:
    """Put the data of ``run`` into the artists made by :func:`plot_servo_run`.

    Examples
    --------
    >>> from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
    >>> from nlctrl_helpers.course.nb07_visual_servoing.servoing import (
    ...     simulate_servo,
    ...     target_points,
    ... )
    >>> P = target_points(3)
    >>> fig, a = plot_servo_run(simulate_servo(P, Pose.identity(), n_steps=3), P)
    >>> update_servo_artists(a, simulate_servo(P, Pose.identity(), n_steps=5))
    >>> len(a["error"].get_xdata())
    6
    """
    c = run.c
    artists["camera_path"].set_data_3d(c[0], c[1], c[2])
    last = run.last
    artists["camera_end"].set_data_3d(
        c[0, last : last + 1], c[1, last : last + 1], c[2, last : last + 1]
    )
    paths = sphere_paths(run.s)
    for i, line in enumerate(artists["features"]):
        if i < paths.shape[0]:
            line.set_data_3d(paths[i, 0], paths[i, 1], paths[i, 2])
        else:
            line.set_data_3d([], [], [])
    first = paths[:, :, 0]
    artists["feature_start"].set_data_3d(first[:, 0], first[:, 1], first[:, 2])
    s_star = run.s[:, last] - run.e[:, last]
    star = sphere_paths(s_star[:, None])[:, :, 0]
    artists["feature_star"].set_data_3d(star[:, 0], star[:, 1], star[:, 2])
    x = run.t if time_axis else np.arange(run.t.size, dtype=float)
    norm = np.maximum(run.error_norm, 1e-16)
    artists["error"].set_data(x, norm)
    grew = np.flatnonzero(run.dV > 1e-12)
    artists["increase"].set_data(x[grew + 1], norm[grew + 1])


def plot_error_norms(ax, runs, labels, *, time_axis: bool = False):
    """Error norms of several runs on one log axis; an escaped run ends with an ``x``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    runs : sequence of ServoRun
    labels : sequence of str
    time_axis : bool, optional
        Plot against ``k dT`` instead of ``k``.

    Returns
    -------
    list of matplotlib.lines.Line2D
        One line per run.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
    >>> from nlctrl_helpers.course.nb07_visual_servoing.servoing import (
    ...     simulate_servo,
    ...     target_points,
    ... )
    >>> run = simulate_servo(target_points(4), Pose.identity().moved([0, 0, -0.1], [0, 0, 0]),
    ...                      n_steps=10)
    >>> lines = plot_error_norms(Figure().add_subplot(), [run], ["gamma 0.5"])
    >>> lines[0].get_label()
    'gamma 0.5'
    """
    if len(runs) != len(labels):
        raise ValueError(
            f"runs and labels must have the same length, got {len(runs)} and {len(labels)}"
        )
    lines = []
    for i, (run, label) in enumerate(zip(runs, labels, strict=True)):
        x = run.t if time_axis else np.arange(run.t.size, dtype=float)
        norm = np.maximum(run.error_norm, 1e-16)
        (line,) = ax.semilogy(x, norm, ".-", ms=3, color=f"C{i}", label=label)
        if not run.ok:
            ax.semilogy(x[run.last], norm[run.last], "x", color=f"C{i}", ms=10, mew=2)
        lines.append(line)
    ax.set(xlabel="time k dT [s]" if time_axis else "step k", ylabel="|e_k| [rad]")
    light_log_axis(ax)
    # beside the axes: converging runs cross every height, escaping ones end with a mark
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return lines
