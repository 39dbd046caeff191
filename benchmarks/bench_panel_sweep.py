"""Every panel of every notebook, every slider across its whole range: kernel-side update times.

Run:  .venv/bin/python benchmarks/bench_panel_sweep.py [--points N] [notebook ...]

Each course notebook is executed in a real kernel (``tests/notebooks/kernel.py``, Run All as
JupyterLab does). Then, in that kernel, every panel the notebook displays is driven: each
slider in turn goes through ``N`` positions evenly spread over its whole range (both extremes
included) while the other controls stay at their defaults, and each choice takes each of its
options once. Every update is timed end to end (``Panel.set``, or ``Panel.run`` for panels with
a Run button: simulate + draw + send), wall clock and process CPU.

ipympl canvases are set up as if the browser were connected (no PNG data URL per frame, as
after the front end's "initialized" message). The pass is then repeated at a device pixel
ratio of 2 (HiDPI: the browser asks for 4x the pixels), on the midpoints between the first
pass's positions so that caches of already computed runs do not hide the work.

Each row also gives where the time goes at device ratio 1: the medians of the panel's own
callback (``Panel.last_timing["update"]``: simulate, solve) and of drawing and sending the
frame (``"draw"``), and the share of updates that needed a full redraw (a rescale).

Targets: no update over 50 ms at any position (device ratio 1); the median of a 2-axes panel
<= 10 ms, and <= 15 ms at HiDPI x2. Prints one row per panel and ends with one ``ok:`` or
``OVER:`` line naming the worst figure; exits 1 when a notebook could not be run or a panel
not driven (an update that fails counts too), 2 when a target is missed.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import platform
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "notebooks"))
sys.path.insert(0, str(ROOT / "tests_browser"))

from _verdict import ratio_verdict  # noqa: E402 - benchmarks/ is on sys.path
from kernel import KernelNotebook  # noqa: E402
from labdriver import PANELS_IN_KERNEL  # noqa: E402

WORST_MS = 50.0
MEDIAN_2AXES_MS = 10.0
HIDPI_2AXES_MS = 15.0
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"

# Runs in the notebook's kernel: TOP (displayed widget ids with their cell), POINTS.
_SWEEP = (
    PANELS_IN_KERNEL
    + r"""
import json, math, re, time
import numpy as np

def title_of(p):
    for d in walk(p.widget):
        if isinstance(d, W.HTML) and d is not p.status_line and d.value:
            return re.sub(r"<[^>]+>", "", d.value).strip()[:48]
    return ""

def timed_update(p, **values):
    t0, c0 = time.perf_counter(), time.process_time()
    p.set(**values)
    if not p.live:
        p.run()
    lt = p.last_timing if p.ok else {}
    return (1e3 * (time.perf_counter() - t0), 1e3 * (time.process_time() - c0),
            1e3 * lt.get("update", float("nan")), 1e3 * lt.get("draw", float("nan")),
            bool(lt.get("full", False)))

def positions(c, n, mid):
    lo, hi, step = float(c.min), float(c.max), float(c.step)
    xs = np.linspace(lo, hi, n)
    if mid:
        xs = 0.5 * (xs[:-1] + xs[1:])
    return sorted({min(hi, lo + round((x - lo) / step) * step) for x in xs})

def sweep(p, mid):
    rows = []  # (control, value, wall ms, cpu ms, ok, status, callback ms, draw ms, full)
    for name, c in p.controls.items():
        if isinstance(c, W.FloatSlider):
            values = positions(c, POINTS, mid)
        elif isinstance(c, W.Checkbox):
            values = [not p._defaults[name]] if not mid else [p._defaults[name]]
        else:
            values = list(p._options[name])
        for v in values:
            wall, cpu, cb, drawn, full = timed_update(p, **{name: v})
            rows.append((name, v if not isinstance(v, float) else round(v, 6), wall, cpu,
                         bool(p.ok), p.status[:160], cb, drawn, full))
        p.reset()
    return rows

_result = []
seen = set()
for cell, mid_ in TOP:
    if mid_ not in shown:
        continue
    for d in walk(shown[mid_]):
        p = panels.get(d.model_id)
        if p is None or d.model_id in seen:
            continue
        seen.add(d.model_id)
        canvas = p.fig.canvas
        ipympl = hasattr(canvas, "syncing_data_url")
        if ipympl:
            canvas.syncing_data_url = False  # as once the browser view reports "initialized"
        entry = {"cell": cell, "title": title_of(p), "axes": len(p.fig.axes),
                 "backend": p.backend, "live": p.live, "dpr1": sweep(p, mid=False)}
        if ipympl:
            canvas.handle_event({"type": "set_device_pixel_ratio", "device_pixel_ratio": 2})
            entry["dpr2"] = sweep(p, mid=True)
            canvas.handle_event({"type": "set_device_pixel_ratio", "device_pixel_ratio": 1})
        _result.append(entry)
"""
)


def displayed_widgets(nb) -> list[tuple[int, str]]:
    """``(cell index, model id)`` of every widget view the notebook's outputs show, in order."""
    out = []
    for index, cell in enumerate(nb.cells):
        for o in cell.get("outputs", []):
            view = o.get("data", {}).get(WIDGET_VIEW)
            if view:
                out.append((index, view["model_id"]))
    return out


def percentile(xs, q):
    import numpy as np

    return float(np.percentile(xs, q)) if xs else float("nan")


def sweep_notebook(path: pathlib.Path, points: int) -> list[dict]:
    nbk = KernelNotebook(path, timeout=600)
    try:
        nbk.start()
        top = displayed_widgets(nbk.nb)
        code = f"TOP = {top!r}\nPOINTS = {points}\n" + _SWEEP
        nbk.run(code)
        return nbk.value("_result")
    finally:
        nbk.stop()


def summarise(entry) -> dict:
    import numpy as np

    s = {}
    for key in ("dpr1", "dpr2"):
        rows = entry.get(key) or []
        wall = [r[2] for r in rows]
        s[key] = {
            "n": len(rows),
            "median": float(np.median(wall)) if wall else float("nan"),
            "p95": percentile(wall, 95),
            "worst": max(wall) if wall else float("nan"),
            "worst_at": max(rows, key=lambda r: r[2])[:2] if rows else None,
            "cpu_median": float(np.median([r[3] for r in rows])) if rows else float("nan"),
            # what the time goes to: the panel's callback (simulate, solve) vs draw + send,
            # and the share of updates that needed a full redraw (a rescale)
            "cb_median": float(np.nanmedian([r[6] for r in rows])) if rows else float("nan"),
            "draw_median": float(np.nanmedian([r[7] for r in rows])) if rows else float("nan"),
            "full_share": float(np.mean([r[8] for r in rows])) if rows else float("nan"),
            "failed": [(r[0], r[1], r[5]) for r in rows if not r[4]],
        }
    return s


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", help="notebook names (default: all)")
    parser.add_argument("--points", type=int, default=7, help="positions per slider (>= 2)")
    args = parser.parse_args(argv)
    if args.points < 2:
        parser.error("--points must be at least 2 (both extremes)")
    os.environ.setdefault("NLCTRL_PANEL_BACKEND", "ipympl")
    paths = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    if args.notebooks:
        # a name, a stem or a path: notebooks/00_start_here.ipynb, 00_start_here or 00
        wanted = [pathlib.Path(n).stem for n in args.notebooks]
        paths = [p for p in paths if any(n in p.stem for n in wanted)]
        if not paths:
            print(f"OVER: no notebook matches {args.notebooks}: nothing was measured")
            return 1
    problems, misses = [], []
    worst = (0.0, "")  # (ratio to its target, text)
    print(f"panel sweep: python {platform.python_version()}, {args.points} positions per slider, "
          f"load average {os.getloadavg()[0]:.2f} at start")  # fmt: skip
    head = (
        "  dpr1 med / p95 / worst ms   dpr2 med / p95 / worst ms  CPU med"
        "  callback/draw med  full  worst position"
    )
    print(f"\n{'notebook / panel':58s}{head}")
    for path in paths:
        start = time.perf_counter()
        try:
            entries = sweep_notebook(path, args.points)
        except Exception as exc:  # noqa: BLE001 - reported, and the exit status says so
            problems.append(f"{path.name}: could not run: {str(exc).splitlines()[0][:200]}")
            print(f"{path.name}: NOT MEASURED ({problems[-1]})")
            continue
        if not entries:
            print(f"{path.name}: no panels  ({time.perf_counter() - start:.0f} s)")
            continue
        for entry in entries:
            s = summarise(entry)
            label = f"{path.stem[:2]} cell {entry['cell']}: {entry['title']}"[:56]
            d1, d2 = s["dpr1"], s["dpr2"]
            cols = f"{d1['median']:8.1f} {d1['p95']:6.1f} {d1['worst']:7.1f}"
            cols += (
                f"     {d2['median']:8.1f} {d2['p95']:6.1f} {d2['worst']:7.1f}"
                if d2["n"]
                else f"     {'-':>8s} {'-':>6s} {'-':>7s}"
            )
            at = "{}={}".format(*d1["worst_at"]) if d1["worst_at"] else ""
            split = f"{d1['cb_median']:8.1f} /{d1['draw_median']:6.1f}"
            split += f" {100 * d1['full_share']:4.0f}%"
            print(f"{label:58s}{cols}  {d1['cpu_median']:7.1f}  {split}  {at}  "
                  f"[{entry['axes']} axes]")  # fmt: skip
            for name, value, status in d1["failed"] + d2["failed"]:
                problems.append(f"{label}: update failed at {name}={value}: {status}")
            checks = [(d1["worst"], WORST_MS, f"worst {d1['worst']:.0f} ms at {at}")]
            if entry["axes"] == 2:
                checks.append((d1["median"], MEDIAN_2AXES_MS, f"median {d1['median']:.1f} ms"))
                if d2["n"]:
                    checks.append(
                        (d2["median"], HIDPI_2AXES_MS, f"HiDPI median {d2['median']:.1f} ms")
                    )
            for value, target, text in checks:
                ratio = value / target
                if ratio > worst[0]:
                    worst = (ratio, f"{label}: {text} (target {target:.0f} ms)")
                if ratio > 1:
                    misses.append(f"{label}: {text} > {target:.0f} ms")
        print(f"  ({path.name}: {time.perf_counter() - start:.0f} s incl. Run All)")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return ratio_verdict(problems, worst, len(misses))


if __name__ == "__main__":
    sys.exit(main())
