"""The views of ``bench_widget_page.py``: one deterministic data set, one builder per library.

The benchmark's driver calls :func:`write_data` once; every kernel then loads the same
``.npz`` and :func:`build` makes a panel (a slider and a figure) for one library and one
view kind. A slider step only indexes the precomputed frames (``k`` in 0..K-1), so the
kernel's work per update is the library's own: set the arrays and send them. The time each
update takes in the kernel is appended to ``COST[library]`` (ms), read afterwards through
the kernel probe.

Libraries: ``ipympl`` (the course's ``nlctrl_helpers.widgets.panels.Panel``), ``bqplot``
(SVG marks), ``bqplot-gl`` (bqplot's figure with bqplot-gl's ``LinesGL``/``ScatterGL``;
it has no image mark, so the image view uses bqplot's ``HeatMap``), ``plotly``
(``FigureWidget`` with ``Scatter``), ``plotly-gl`` (``Scattergl``; plotly has no WebGL
heatmap, so the image view uses ``Heatmap``).
"""

from __future__ import annotations

import time

import numpy as np

K = 21  # slider positions
START = 10
VIEWS = ("time", "phase", "image", "portrait", "camera")
LIBRARIES = ("ipympl", "bqplot", "bqplot-gl", "plotly", "plotly-gl")
WIDTH, HEIGHT = 700, 320  # CSS px of every figure
LABELS = {  # axis labels: Unicode in the time view, LaTeX in the phase view
    "time": ("t [s]", "θ [rad]"),
    "phase": ("$x_1$", r"$\dot V$"),
    "image": ("x₁", "x₂"),
    "portrait": ("x₁", "x₂"),
    "camera": ("u [px]", "v [px]"),
}
LEGEND = ("θ [rad]", "ω [rad/s]", "u")
COST: dict[str, list[float]] = {}
_DATA: dict = {}


def make_data() -> dict[str, np.ndarray]:
    """Every frame of every view, computed once (no randomness)."""
    p = np.linspace(0.5, 1.5, K)
    t = np.linspace(0.0, 10.0, 500)
    z = 0.15 * p[:, None]
    w = 1.0 + 0.5 * p[:, None]
    x = np.exp(-z * w * t) * np.cos(w * t)
    v = -np.exp(-z * w * t) * np.sin(w * t)
    u = -0.5 * x - 0.2 * v
    time_frames = np.stack([x, v, u], axis=1)  # K, 3, 500
    s = np.linspace(0.0, 2 * np.pi, 200)
    c = 0.5 + p  # level V = x^2 + x y + y^2 = c
    r = np.sqrt(c[:, None] / (1.0 + np.cos(s) * np.sin(s)))
    level = np.stack([r * np.cos(s), r * np.sin(s)], axis=1)  # K, 2, 200
    tt = np.linspace(0.0, 15.0, 400)
    traj = np.stack(
        [
            2.0 * np.exp(-0.1 * p[:, None] * tt) * np.cos(tt),
            -2.0 * np.exp(-0.1 * p[:, None] * tt) * np.sin(tt),
        ],
        axis=1,
    )  # K, 2, 400
    g = np.linspace(-2.0, 2.0, 200)
    gx, gy = np.meshgrid(g, g)
    image = np.sign(
        gy * (gx**2 - p[:, None, None]) + 0.5 * np.sin(3 * gx) - 0.3 * p[:, None, None] * gy**3
    ).astype(np.float32)  # K, 200, 200
    a = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    ts = np.linspace(0.0, 6.0, 200)
    decay = np.exp(-0.2 * p[:, None, None] * ts)  # K, 1, 200
    ang = a[None, :, None] + ts[None, None, :] * (0.5 + 0.5 * p[:, None, None])
    portrait = np.stack([2 * decay * np.cos(ang), 2 * decay * np.sin(ang)], axis=2)
    # K, 40, 2, 200; camera: 8 corners of a cube seen by a pinhole camera that orbits
    cube = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    hist = np.arange(30)
    ang = (p[:, None] * 1.2 - 0.02 * hist[None, ::-1])[:, :, None, None]  # K, 30, 1, 1
    cx = cube[None, None, :, 0] * np.cos(ang[..., 0]) - cube[None, None, :, 2] * np.sin(ang[..., 0])
    cz = cube[None, None, :, 0] * np.sin(ang[..., 0]) + cube[None, None, :, 2] * np.cos(ang[..., 0])
    depth = cz + 5.0
    uv = np.stack([400 * cx / depth + 320, 400 * cube[None, None, :, 1] / depth + 240], axis=-1)
    trails = np.transpose(uv, (0, 2, 3, 1))  # K, 8, 2, 30
    return {
        "t": t,
        "time": time_frames,
        "level": level,
        "traj": traj,
        "grid": g,
        "image": image,
        "portrait": portrait,
        "points": trails[..., -1],  # K, 8, 2
        "trails": trails,
    }


def write_data(path) -> None:
    np.savez(path, **make_data())


def _data(path=None) -> dict:
    if not _DATA:
        with np.load(path) as f:
            _DATA.update({k: f[k] for k in f.files})
    return _DATA


def _nan_join(lines: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Many lines (n, 2, m) as one x/y pair with NaN gaps (one trace, plotly's idiom)."""
    n = lines.shape[0]
    pad = np.full((n, 2, 1), np.nan)
    joined = np.concatenate([lines, pad], axis=2)
    return joined[:, 0].ravel(), joined[:, 1].ravel()


def _limits(view: str):
    return {
        "time": ((0, 10), (-1.2, 1.2)),
        "phase": ((-2.6, 2.6), (-2.6, 2.6)),
        "image": ((-2, 2), (-2, 2)),
        "portrait": ((-2.2, 2.2), (-2.2, 2.2)),
        "camera": ((150, 490), (120, 360)),
    }[view]


def _wrap(lib: str, view: str, figure, update):
    """Slider + figure in the classes labdriver looks for; the update timed into COST."""
    import ipywidgets as W

    slider = W.FloatSlider(value=START, min=0, max=K - 1, step=1, description="k")
    slider.add_class("nlctrl-slider")
    box = W.Box([figure])
    box.add_class("nlctrl-figure")
    cost = COST.setdefault(lib, [])

    def on_change(change):
        t0 = time.perf_counter()
        update(int(round(change["new"])))
        cost.append((time.perf_counter() - t0) * 1e3)

    slider.observe(on_change, "value")
    panel = W.VBox([W.HTML(f"<b>{lib}</b> ({view})"), slider, box])
    panel.add_class("nlctrl-panel")
    panel.add_class(f"wl-{lib}")
    return panel


# ipympl: the course's Panel ---------------------------------------------------------------
def _ipympl(view: str, d: dict):
    from matplotlib.collections import LineCollection

    from nlctrl_helpers.widgets.panels import Panel

    (xlim, ylim), (xl, yl) = _limits(view), LABELS[view]
    holder = {}
    cost = COST.setdefault("ipympl", [])

    def setup(fig):
        ax = fig.add_subplot()
        ax.set(xlim=xlim, ylim=ylim, xlabel=xl, ylabel=yl)
        if view == "time":
            lines = [ax.plot(d["t"], d["time"][START, i], label=LEGEND[i])[0] for i in range(3)]
            ax.legend(loc="upper right")
            return lines
        if view == "phase":
            ax.set_aspect("equal")
            (lv,) = ax.plot(*d["level"][START], label="V = c")
            (tr,) = ax.plot(*d["traj"][START], label="trajectory")
            return [lv, tr]
        if view == "image":
            g = d["grid"]
            im = ax.imshow(d["image"][START], extent=(g[0], g[-1], g[0], g[-1]), origin="lower",
                           cmap="RdBu", vmin=-1, vmax=1, interpolation="nearest")  # fmt: skip
            return im
        if view == "portrait":
            lc = LineCollection(np.transpose(d["portrait"][START], (0, 2, 1)), linewidths=0.8)
            ax.add_collection(lc)
            return lc
        trails = LineCollection(np.transpose(d["trails"][START], (0, 2, 1)), linewidths=1)
        ax.add_collection(trails)
        (pts,) = ax.plot(*d["points"][START].T, "o")
        return [trails, pts]

    def update(values, artists):
        panel = holder.get("panel")
        if panel is not None and panel.last_timing:  # the previous update's update + draw
            cost.append(1e3 * (panel.last_timing["update"] + panel.last_timing["draw"]))
        k = int(round(values["k"]))
        if view == "time":
            for i, line in enumerate(artists):
                line.set_ydata(d["time"][k, i])
        elif view == "phase":
            artists[0].set_data(*d["level"][k])
            artists[1].set_data(*d["traj"][k])
        elif view == "image":
            artists.set_data(d["image"][k])
        elif view == "portrait":
            artists.set_segments(np.transpose(d["portrait"][k], (0, 2, 1)))
        else:
            artists[0].set_segments(np.transpose(d["trails"][k], (0, 2, 1)))
            artists[1].set_data(*d["points"][k].T)

    panel = Panel({"k": (float(START), 0.0, float(K - 1), 1.0)}, setup, update,
                  backend="ipympl", figsize=(WIDTH / 100, HEIGHT / 100), dpi=100)  # fmt: skip
    holder["panel"] = panel
    panel.widget.add_class("wl-ipympl")
    return panel.widget


# bqplot and bqplot-gl ---------------------------------------------------------------------
def _bqplot(view: str, d: dict, gl: bool):
    """bqplot's idiom for many lines is one ``Lines`` with 2-D ``x``/``y``; bqplot-gl's
    ``LinesGL`` draws nothing for 2-D data (its geometry gets NaN positions, seen in the
    page), so there each line is its own ``LinesGL`` mark."""
    import bqplot as bq
    import ipywidgets as W

    if gl:
        from bqplot_gl import LinesGL as Lines
        from bqplot_gl import ScatterGL as Scatter
    else:
        Lines, Scatter = bq.Lines, bq.Scatter
    (xlim, ylim), (xl, yl) = _limits(view), LABELS[view]
    sx = bq.LinearScale(min=xlim[0], max=xlim[1])
    sy = bq.LinearScale(min=ylim[0], max=ylim[1])
    sc = {"x": sx, "y": sy}
    axes = [bq.Axis(scale=sx, label=xl), bq.Axis(scale=sy, orientation="vertical", label=yl)]
    extra = {}
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c"]

    def multi(x, y, color=None, labels=None, **kw):
        """Lines for rows of ``y`` (``x`` 1-D shared, or 2-D like ``y``)."""
        if not gl:
            kw.update(colors=[color] if color else colors)
            if labels:
                kw.update(labels=list(labels), display_legend=True)
            return [Lines(x=x, y=y, scales=sc, **kw)]
        marks = []
        for i in range(y.shape[0]):
            each = dict(kw, colors=[color or colors[i % 3]])
            if labels:
                each.update(labels=[labels[i]], display_legend=True)
            marks.append(Lines(x=x if x.ndim == 1 else x[i], y=y[i], scales=sc, **each))
        return marks

    def set_multi(marks, x, y):
        if not gl:
            with marks[0].hold_sync():
                if x is not None:
                    marks[0].x = x
                marks[0].y = y
            return
        for i, m in enumerate(marks):
            with m.hold_sync():
                if x is not None:
                    m.x = x[i]
                m.y = y[i]

    if view == "time":
        marks = multi(d["t"], d["time"][START], labels=LEGEND)
        extra["legend_location"] = "top-right"

        def update(k):
            set_multi(marks, None, d["time"][k])
    elif view == "phase":
        marks = [Lines(x=d["level"][START, 0], y=d["level"][START, 1], scales=sc),
                 Lines(x=d["traj"][START, 0], y=d["traj"][START, 1], scales=sc,
                       colors=["#ff7f0e"])]  # fmt: skip
        extra.update(min_aspect_ratio=1.0, max_aspect_ratio=1.0)

        def update(k):
            with marks[0].hold_sync(), marks[1].hold_sync():
                marks[0].x, marks[0].y = d["level"][k]
                marks[1].x, marks[1].y = d["traj"][k]
    elif view == "image":
        cs = bq.ColorScale(scheme="RdBu", min=-1, max=1)
        marks = [bq.HeatMap(x=d["grid"], y=d["grid"], color=d["image"][START],
                            scales={"x": sx, "y": sy, "color": cs})]  # fmt: skip

        def update(k):
            marks[0].color = d["image"][k]
    elif view == "portrait":
        f = d["portrait"]
        marks = multi(f[START, :, 0], f[START, :, 1], color="#1f77b4", stroke_width=1)

        def update(k):
            set_multi(marks, f[k, :, 0], f[k, :, 1])
    else:
        f = d["trails"]
        trails = multi(f[START, :, 0], f[START, :, 1], color="#1f77b4")
        pts = Scatter(x=d["points"][START, :, 0], y=d["points"][START, :, 1], scales=sc,
                      colors=["#ff7f0e"])  # fmt: skip
        marks = [*trails, pts]

        def update(k):
            set_multi(trails, f[k, :, 0], f[k, :, 1])
            with pts.hold_sync():
                pts.x, pts.y = d["points"][k, :, 0], d["points"][k, :, 1]

    fig = bq.Figure(marks=marks, axes=axes, animation_duration=0,
                    fig_margin={"top": 10, "bottom": 40, "left": 60, "right": 10},
                    layout=W.Layout(width=f"{WIDTH}px", height=f"{HEIGHT}px"),
                    **extra)  # fmt: skip
    return _wrap("bqplot-gl" if gl else "bqplot", view, fig, update)


# plotly and plotly-gl ---------------------------------------------------------------------
def _plotly(view: str, d: dict, gl: bool):
    import plotly.graph_objects as go

    Sc = go.Scattergl if gl else go.Scatter
    (xlim, ylim), (xl, yl) = _limits(view), LABELS[view]
    layout = dict(width=WIDTH, height=HEIGHT, margin=dict(l=60, r=10, t=10, b=40),
                  xaxis=dict(range=list(xlim), title=dict(text=xl)),
                  yaxis=dict(range=list(ylim), title=dict(text=yl)),
                  showlegend=view == "time")  # fmt: skip
    if view == "time":
        traces = [Sc(x=d["t"], y=d["time"][START, i], mode="lines", name=LEGEND[i])
                  for i in range(3)]  # fmt: skip

        def update(k):
            with fig.batch_update():
                for i in range(3):
                    fig.data[i].y = d["time"][k, i]
    elif view == "phase":
        layout["yaxis"].update(scaleanchor="x", scaleratio=1)
        traces = [Sc(x=d["level"][START, 0], y=d["level"][START, 1], mode="lines"),
                  Sc(x=d["traj"][START, 0], y=d["traj"][START, 1], mode="lines")]  # fmt: skip

        def update(k):
            with fig.batch_update():
                fig.data[0].x, fig.data[0].y = d["level"][k]
                fig.data[1].x, fig.data[1].y = d["traj"][k]
    elif view == "image":
        traces = [go.Heatmap(x=d["grid"], y=d["grid"], z=d["image"][START], colorscale="RdBu",
                             zmin=-1, zmax=1, showscale=False)]  # fmt: skip

        def update(k):
            fig.data[0].z = d["image"][k]
    elif view == "portrait":
        px, py = _nan_join(d["portrait"][START])
        traces = [Sc(x=px, y=py, mode="lines", line=dict(width=1))]

        def update(k):
            with fig.batch_update():
                fig.data[0].x, fig.data[0].y = _nan_join(d["portrait"][k])
    else:
        px, py = _nan_join(d["trails"][START])
        traces = [Sc(x=px, y=py, mode="lines"),
                  Sc(x=d["points"][START, :, 0], y=d["points"][START, :, 1],
                     mode="markers")]  # fmt: skip

        def update(k):
            with fig.batch_update():
                fig.data[0].x, fig.data[0].y = _nan_join(d["trails"][k])
                fig.data[1].x, fig.data[1].y = d["points"][k, :, 0], d["points"][k, :, 1]

    fig = go.FigureWidget(data=traces, layout=layout)
    return _wrap("plotly-gl" if gl else "plotly", view, fig, update)


def build(lib: str, view: str, data_path):
    """The panel of ``lib`` for ``view``, on the data in ``data_path``."""
    d = _data(data_path)
    if lib == "ipympl":
        return _ipympl(view, d)
    if lib.startswith("bqplot"):
        return _bqplot(view, d, gl=lib.endswith("-gl"))
    return _plotly(view, d, gl=lib.endswith("-gl"))
