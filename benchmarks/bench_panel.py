"""Time a live panel update: simulate, draw (blit / full), PNG encode, end to end.

Run:  .venv/bin/python benchmarks/bench_panel.py [--repeat N]

The figure is the typical course panel: two axes (time response of a 2-state
system, and its phase plane), a simulation over 5 s, 501 output points. The "diff frame
PNG" rows time encoding the frame ipympl sends after a blit (matplotlib WebAgg's diff image
of the whole figure) at PIL's default zlib level, as WebAgg does, and at level 1, at device
ratios 1 and 2: what bounds the draw-and-send part. Only the kernel side is timed; the
browser's decoding and painting are not included.
Ends with one ``ok:``/``OVER:`` line (ipympl with the front end connected, target median
<= 25 ms); exits 1 when that row could not be measured (no ipympl), 2 when over target.
"""

from __future__ import annotations

import argparse
import io
import platform
import sys
import time

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from scipy.integrate import solve_ivp

from nlctrl_helpers.widgets._canvas import Blitter, png_bytes
from nlctrl_helpers.widgets.builder import panel_from
from nlctrl_helpers.widgets.panels import Panel
from nlctrl_helpers.widgets.plots import plot_time_response

TARGET_MS = 25.0
T = np.linspace(0.0, 5.0, 501)
X0 = [1.0, 0.0]
PARAMS = {"k": (1.0, 0.2, 4.0, 0.05), "d": (0.5, 0.1, 2.0, 0.05)}


def scipy_simulator():
    def simulate(k, d):
        sol = solve_ivp(
            lambda _, x: [x[1], -k * np.sin(x[0]) - d * x[1]],
            (0.0, 5.0), X0, t_eval=T, rtol=1e-6, atol=1e-9,
        )  # fmt: skip
        return sol.y

    return "scipy solve_ivp RK45 rtol=1e-6", simulate


def nlctrl_simulator():
    """The course's own simulate() on a symbolic pendulum, if that module is there."""
    try:
        import sympy as sp

        from nlctrl_helpers.core.simulation import simulate
        from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
    except ImportError:
        return None
    q, w = sp.symbols("q w")
    k = Parameter("k", 1.0, 0.2, 4.0)
    d = Parameter("d", 0.5, 0.1, 2.0)
    system = SymbolicSystem([q, w], [w, -k.symbol * sp.sin(q) - d.symbol * w], params=[k, d])

    def run(k, d):
        traj = simulate(system, X0, T, params={"k": k, "d": d})
        if traj.status != "ok":
            raise RuntimeError(traj.message)
        return traj.x

    return "nlctrl simulate() DOP853 rtol=1e-8", run


def stats(samples_s) -> tuple[float, float]:
    ms = 1e3 * np.asarray(samples_s)
    return float(np.median(ms)), float(np.percentile(ms, 90))


def timed(func, repeat) -> list[float]:
    out = []
    for i in range(repeat):
        start = time.perf_counter()
        func(i)
        out.append(time.perf_counter() - start)
    return out


def diff_frame(simulate, ratio: int) -> np.ndarray:
    """The RGBA diff image of one blitted update at device ratio ``ratio`` (WebAgg's rule)."""
    fig = Figure(figsize=(8, 3.5), dpi=100 * ratio)
    FigureCanvasAgg(fig)
    setup, update = setup_two_axes(simulate)
    artists = setup(fig)
    blitter = Blitter(fig, artists)
    blitter.full()
    before = np.asarray(fig.canvas.buffer_rgba()).copy()
    update(sweep(1), artists)
    blitter.blit()
    after = np.asarray(fig.canvas.buffer_rgba()).copy()
    old, new = before.view(np.uint32).squeeze(2), after.view(np.uint32).squeeze(2)
    return np.where(new != old, new, 0).view(np.uint8).reshape(after.shape)


def encode(rgba: np.ndarray, level: int | None) -> bytes:
    """PNG bytes of ``rgba``: PIL's default zlib level (``None``) or ``level``."""
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(rgba).save(
        out, format="png", **({} if level is None else {"compress_level": level})
    )
    return out.getvalue()


def setup_two_axes(simulate):
    draw, update = draw_two_axes(simulate)
    return (lambda fig: draw(*fig.subplots(1, 2))), update


def draw_two_axes(simulate):
    """The figure's artists on two given axes (for Panel via setup, or for panel_from)."""

    def draw(ax1, ax2):
        x = simulate(1.0, 0.5)
        _, _, lines = plot_time_response(ax1, T, x, ["angle", "rate"], ["rad", "rad/s"])
        (phase,) = ax2.plot(x[0], x[1])
        ax2.set_xlabel("angle [rad]")
        ax2.set_ylabel("rate [rad/s]")
        ax1.set_ylim(-3, 3)  # fixed limits: every update can be blitted
        ax2.set_xlim(-1.5, 1.5)
        ax2.set_ylim(-3, 3)
        return [*lines, phase]

    def update(values, artists):
        x = simulate(values["k"], values["d"])
        artists[0].set_ydata(x[0])
        artists[1].set_ydata(x[1])
        artists[2].set_data(x[0], x[1])

    return draw, update


def sweep(i):
    return {"k": 0.5 + 3.0 * ((i * 0.37) % 1.0), "d": 0.2 + 1.5 * ((i * 0.61) % 1.0)}


def main(repeat: int) -> int:
    sims = [s for s in (nlctrl_simulator(), scipy_simulator()) if s is not None]
    rows = []

    for name, sim in sims:
        rows.append(
            (f"simulate: {name}", *stats(timed(lambda i, sim=sim: sim(**sweep(i)), repeat)))
        )
    sim_name, sim = sims[0]

    # raw drawing on an Agg figure (what every backend does in the kernel)
    for layout in ("constrained", None):
        fig = Figure(figsize=(8, 3.5), dpi=100, layout=layout)
        FigureCanvasAgg(fig)
        setup, update = setup_two_axes(sim)
        artists = setup(fig)
        blitter = Blitter(fig, artists)
        blitter.full()
        if layout is None:
            full = timed(lambda i, b=blitter: b.full(), 10)
            rows.append(("draw (full), no layout engine", *stats(full)))
            continue

        def relayout(i, fig=fig, engine=blitter.layout.engine):
            fig.set_layout_engine(engine)  # what every full draw did before KeptLayout
            fig.canvas.draw()

        rows.append(("draw (full), constrained layout run again", *stats(timed(relayout, 10))))
        rows.append(("draw (full), constrained layout kept (labels fit)",
                     *stats(timed(lambda i, b=blitter: b.full(), 10))))  # fmt: skip
    rows.append(("draw (blit): restore + 3 lines", *stats(timed(lambda i: blitter.blit(), repeat))))
    rows.append(("image-fallback encode (PNG, level 1)",
                 *stats(timed(lambda i: png_bytes(fig.canvas), repeat))))  # fmt: skip

    # the frame ipympl sends after a blit: matplotlib WebAgg's diff image (changed pixels,
    # the rest 0) of the whole figure, PNG-encoded by PIL at its default zlib level; the
    # same at level 1 (which matplotlib offers no setting for) shows what that costs
    for ratio in (1, 2):
        frame = diff_frame(sim, ratio)
        px = f"{frame.shape[1]}x{frame.shape[0]} px"
        for level in (None, 1):
            word = "PIL default level (as WebAgg)" if level is None else "zlib level 1"
            samples = timed(lambda i, f=frame, v=level: encode(f, v), repeat)
            rows.append((f"diff frame PNG, {px}, {word}", *stats(samples)))

    # end to end through the Panel (update callback + draw + sending the frame)
    panels = [("image", {}), ("image", {"builder": True})]
    try:
        import ipympl  # noqa: F401

        panels += [
            ("ipympl", {"connected": False}),
            ("ipympl", {"connected": True}),
            ("ipympl", {"connected": True, "hidpi": True}),
        ]
    except ImportError:
        pass
    e2e = []
    for backend, opts in panels:
        if opts.get("builder"):
            draw, update = draw_two_axes(sim)
            panel = panel_from(PARAMS, draw, update, axes=[{}, {}], backend=backend)
            label = f"{backend}, built with panel_from"
        else:
            setup, update = setup_two_axes(sim)
            panel = Panel(PARAMS, setup, update, backend=backend)
            label = backend
        if backend == "ipympl":
            # Until the browser view reports "initialized", ipympl also re-encodes a
            # full PNG per frame for embedding; afterwards it sends only diff frames.
            panel.fig.canvas.syncing_data_url = not opts["connected"]
            label += ", front end connected" if opts["connected"] else ", no front end yet"
            if opts.get("hidpi"):
                # a HiDPI screen makes the browser ask for twice the pixels per axis
                panel.fig.canvas._handle_set_device_pixel_ratio(2)
                panel.fig.canvas.draw()
                label += ", HiDPI x2"
        totals, updates, draws, cpu = [], [], [], []
        for i in range(repeat):
            start, start_cpu = time.perf_counter(), time.process_time()
            panel.set(**sweep(i))
            totals.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
            updates.append(panel.last_timing["update"])
            draws.append(panel.last_timing["draw"])
            assert panel.ok, panel.status
        assert panel.full_draws <= 2, "fixed limits: only the first draws are full"
        e2e.append((label, stats(updates), stats(draws), stats(totals), stats(cpu)))
        panel.close()

    print(f"nlctrl panel benchmark  (python {platform.python_version()}, "
          f"matplotlib {matplotlib.__version__}, {repeat} repeats, 800x350 px figure)")  # fmt: skip
    print(f"\n{'step':58s} {'median ms':>10s} {'p90 ms':>8s}")
    for name, med, p90 in rows:
        print(f"{name:58s} {med:10.2f} {p90:8.2f}")
    print(f"\nPanel.set() end to end, simulate = {sim_name}")
    heads = ("update cb", "draw+send", "total", "total CPU")
    print(f"{'backend':36s}" + "".join(f" {h:>14s}" for h in heads))
    print(f"{'':36s}" + f" {'(median/p90)':>14s}" * len(heads))
    for label, *cols in e2e:
        cells = "".join(f" {f'{m:6.1f}/{p:5.1f}':>14s}" for m, p in cols)
        ok = "ok" if cols[2][0] <= TARGET_MS else "OVER"
        print(f"{label:36s}{cells}  {ok}")
    print(f"\ntarget: total median <= {TARGET_MS:.0f} ms per update (wall clock); 'total CPU' is")
    print("the process CPU time, less distorted when other jobs share the machine")
    target = [cols for label, *cols in e2e if label == "ipympl, front end connected"]
    if not target:
        print("OVER: the target row (ipympl, front end connected) was not measured: no ipympl")
        return 1
    med = target[0][2][0]
    verdict = "ok" if med <= TARGET_MS else "OVER"
    print(f"{verdict}: ipympl connected, total median {med:.1f} ms, target {TARGET_MS:.0f} ms")
    return 0 if verdict == "ok" else 2


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=60, help="samples per measurement")
    sys.exit(main(parser.parse_args().repeat))
