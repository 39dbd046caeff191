"""Kernel-side cost of one panel update: today's ipympl canvas against data-only widgets.

Run:  .venv/bin/python benchmarks/bench_widget_libraries.py [--repeat N]

Issue 16 asked whether a maintained widget library built for data-only updates would beat
the ipympl canvas. Each row redraws the same thing, two traces of 501 points on two axes
(the typical course panel, as in ``bench_panel.py``), and times what the kernel does per
update until the message leaves (ipywidgets' comm is a no-op here, so serialising the state
or frame is included, the network and the browser's painting are not):

- ``ipympl``: the course's Panel draw path with the ipympl canvas, front end "connected"
  (blit the changed artists, encode the diff PNG, send it);
- ``bqplot``: two ``bqplot.Lines`` whose ``y`` arrays are replaced (binary buffers);
- ``anywidget``: a minimal canvas widget with the two arrays as ``Bytes`` traits (the
  JavaScript side would draw them; it is not needed to time the kernel).

bqplot and anywidget are not dependencies of the course: install them into a scratch
place to run the comparison (``pip install --target /tmp/bq bqplot anywidget`` and
``PYTHONPATH=/tmp/bq``); the script says which it could not import and exits non-zero.
The last line is ``ok:`` when the ipympl row, which the course uses, meets the 25 ms target.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

T = np.linspace(0.0, 5.0, 501)
TARGET_MS = 25.0


def traces(i: int):
    k = 1.0 + 0.02 * (i % 50)
    return np.exp(-0.3 * T) * np.cos(k * T), -np.exp(-0.3 * T) * np.sin(k * T)


def timed(update, repeat: int) -> list[float]:
    update(0)
    out = []
    for i in range(1, repeat + 1):
        start = time.perf_counter()
        update(i)
        out.append((time.perf_counter() - start) * 1e3)
    return out


def ipympl_update():
    from nlctrl_helpers.widgets.panels import Panel

    def setup(fig):
        ax1, ax2 = fig.subplots(1, 2)
        (l1,) = ax1.plot(T, traces(0)[0])
        (l2,) = ax2.plot(T, traces(0)[1])
        for ax in (ax1, ax2):
            ax.set(ylim=(-1.1, 1.1), xlim=(0, 5))
        return {"l1": l1, "l2": l2}

    def update(values, artists):
        a, b = traces(int(values["i"]))
        artists["l1"].set_ydata(a)
        artists["l2"].set_ydata(b)
        return "ok"

    panel = Panel({"i": (0, 0, 1000, 1)}, setup, update, backend="ipympl")
    panel.fig.canvas.syncing_data_url = False  # the front end is connected
    return lambda i: panel.set(i=i)


def _serialise(widget, keys):
    """What ``send_state`` does before the comm: state to JSON-able form, arrays to buffers.

    (Without a kernel ipywidgets' dummy comm skips this, so it is done explicitly.)
    """
    from ipywidgets.widgets.widget import _remove_buffers

    return _remove_buffers(widget.get_state(keys))


def bqplot_update():
    import bqplot as bq

    lines = []
    for _ in range(2):
        x, y = bq.LinearScale(), bq.LinearScale(min=-1.1, max=1.1)
        lines.append(bq.Lines(x=T, y=traces(0)[0], scales={"x": x, "y": y}))
        bq.Figure(
            marks=[lines[-1]], axes=[bq.Axis(scale=x), bq.Axis(scale=y, orientation="vertical")]
        )

    def update(i):
        a, b = traces(i)
        with lines[0].hold_sync(), lines[1].hold_sync():
            lines[0].y = a
            lines[1].y = b

    return update


def anywidget_update():
    import anywidget
    import traitlets

    class TwoTraces(anywidget.AnyWidget):
        _esm = "export default { render({ model, el }) {} }"
        a = traitlets.Bytes().tag(sync=True)
        b = traitlets.Bytes().tag(sync=True)

    widget = TwoTraces()

    def update(i):
        a, b = traces(i)
        widget.a = a.astype(np.float32).tobytes()
        widget.b = b.astype(np.float32).tobytes()
        _serialise(widget, ["a", "b"])

    return update


def main(repeat: int) -> int:
    rows, missing = [], []
    for name, make in (("ipympl", ipympl_update), ("bqplot", bqplot_update),
                       ("anywidget", anywidget_update)):  # fmt: skip
        try:
            update = make()
        except ImportError as exc:
            missing.append(f"{name} ({exc.name})")
            continue
        samples = timed(update, repeat)
        rows.append((name, statistics.median(samples), np.percentile(samples, 90)))
    print(f"kernel-side update, two traces of {T.size} points, {repeat} repeats")
    print(f"{'widget':12s} {'median ms':>10s} {'p90 ms':>8s}")
    for name, med, p90 in rows:
        print(f"{name:12s} {med:10.2f} {p90:8.2f}")
    if missing:
        print("could not measure: " + ", ".join(missing))
    ipympl = [r for r in rows if r[0] == "ipympl"]
    if missing or not ipympl:
        print(f"OVER: not measured: {', '.join(missing) or 'ipympl'}")
        return 1
    med = ipympl[0][1]
    verdict = "ok" if med <= TARGET_MS else "OVER"
    print(f"{verdict}: ipympl (the course's canvas) {med:.1f} ms median against {TARGET_MS:.0f} ms")
    return 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=100, help="samples per row")
    sys.exit(main(parser.parse_args().repeat))
