"""Slider-to-repaint latency of every panel of every notebook, as a ratio to the round-trip floor.

Run: ``make browser-latency`` (or ``.venv/bin/python benchmarks/browser_latency.py [--repeats N]
[notebook ...]``). JupyterLab serves a temporary copy of the notebooks (``tests_browser/
labdriver.py``) to headless Chromium. At each device scale factor (1, then 2: a HiDPI
screen, 4x the pixels), first the *floor* is measured: a widget whose callback only changes a
label, the cheapest kernel round trip a panel can approach. Then each course notebook is
opened, Run All, and every panel on the page (found in the page, in document order) gets
``N`` arrow-key presses on its first slider that repaints (from an end of its range when a
step where it opens changes nothing visible; a panel with a Run button: a key, then the time
from the click on Run); each sample is the milliseconds from the keydown to the first
animation frame in which the figure's pixels differ.

Prints per panel median and 95th percentile, and each as a ratio to that scale factor's
floor median. Targets: median <= 1.3x floor, p95 <= 2x floor. Ends with one ``ok:``/``OVER:``
line naming the worst ratio. Exits 1 when anything could not be measured (a notebook's Run
All failed, a panel never repainted), 2 when a target is missed.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests_browser"))

from _verdict import ratio_verdict  # noqa: E402 - benchmarks/ is on sys.path
from labdriver import ROOT, LabServer, NotebookPage, chromium  # noqa: E402

MEDIAN_RATIO = 1.3
P95_RATIO = 2.0
FLOOR_NOTEBOOK = "zz_latency_floor.ipynb"
FLOOR_CODE = """import ipywidgets as W
slider = W.FloatSlider(value=1.0, min=0.0, max=2.0, step=0.1, description="a")
label = W.HTML("a = 1.0")
slider.observe(lambda change: setattr(label, "value", f"a = {change['new']:.1f}"), "value")
slider.add_class("nlctrl-slider")
label.add_class("nlctrl-figure")
box = W.VBox([slider, label])
box.add_class("nlctrl-panel")
box"""


def write_floor_notebook(folder: pathlib.Path) -> None:
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_code_cell(FLOOR_CODE))
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    nbformat.write(nb, folder / FLOOR_NOTEBOOK)


def p95(xs) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, round(0.95 * (len(xs) - 1)))]


def sample_panel(nb: NotebookPage, panel, repeats: int) -> list[float]:
    """``repeats`` latencies on the panel's first slider that repaints (empty: none did).

    A slider whose step changes nothing visible where it opens (notebook 05's actuator
    limit at 800 does not bind, so the figure is the same) is measured from an end of its
    range instead: ``Home``, then ``End`` moves the handle there (not timed) and the key
    presses start from that end.
    """
    n_sliders = panel.locator(".nlctrl-slider .noUi-handle").count()
    for index in range(n_sliders):
        for start in (None, "Home", "End"):
            if start is not None:
                nb.press_slider(panel, start, index)
                time.sleep(2.0)  # let that update (not timed) reach the page
            samples = slider_samples(nb, panel, index, repeats)
            if samples:
                return samples
    return []


def slider_samples(nb: NotebookPage, panel, index: int, repeats: int) -> list[float]:
    """``repeats`` latencies of slider ``index`` from where it is (empty: no repaint)."""
    samples, misses = [], 0
    for i in range(repeats):
        key = "ArrowRight" if (i // 2) % 2 == 0 else "ArrowLeft"
        lat = nb.measure_latency(panel, key, index, timeout=5.0)
        if lat is None:  # at the end of its range, or no visible change: other way once
            other = "ArrowLeft" if key == "ArrowRight" else "ArrowRight"
            lat = nb.measure_latency(panel, other, index, timeout=5.0)
        if lat is None:
            misses += 1
            if misses >= 2 and not samples:
                return []  # no repaint from here
            continue
        samples.append(lat)
        time.sleep(0.15)
    return samples


def measure_notebook(browser, lab, name: str, scale: int, repeats: int) -> tuple[list, list]:
    """Rows ``(label, samples)`` for every panel of ``name``, and problems."""
    context = browser.new_context(
        viewport={"width": 1400, "height": 1000}, device_scale_factor=scale
    )
    page = context.new_page()
    rows, problems = [], []
    try:
        nb = NotebookPage(page, lab, name).open()
        state = nb.run_all(timeout=240)
        if state["errors"]:
            problems.append(f"{name} x{scale}: Run All failed: {state['errors'][0][:200]}")
            return rows, problems
        n_panels = page.locator(".nlctrl-panel").count()
        if n_panels == 0:
            problems.append(f"{name} x{scale}: no panel found on the page")
        for i in range(n_panels):
            panel = nb.panel(i)
            samples = sample_panel(nb, panel, repeats)
            label = f"{name[:2]} panel {i}"
            if name == FLOOR_NOTEBOOK:
                label = "floor (label only)"
            if not samples:
                problems.append(f"{label} x{scale}: no repaint seen on any slider")
            rows.append((label, samples))
        nb.shutdown()
    except Exception as exc:  # noqa: BLE001 - reported; the exit status says so
        problems.append(f"{name} x{scale}: {type(exc).__name__}: {str(exc).splitlines()[0][:200]}")
    finally:
        context.close()
    return rows, problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", help="notebook names (default: all)")
    parser.add_argument("--repeats", type=int, default=15, help="samples per panel")
    parser.add_argument("--scales", default="1,2", help="device scale factors")
    parser.add_argument("--json", help="write every sample to this file")
    args = parser.parse_args(argv)
    names = sorted(p.name for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    if args.notebooks:
        names = [n for n in names if any(a in n for a in args.notebooks)]
    scales = [int(s) for s in args.scales.split(",")]
    problems, table, worst, missed = [], [], (0.0, "nothing measured"), 0
    print(f"browser latency: load average {os.getloadavg()[0]:.2f} at start, "
          f"{args.repeats} samples per panel")  # fmt: skip
    with LabServer() as lab, chromium() as browser:
        write_floor_notebook(lab.tmp / "notebooks")
        for scale in scales:
            rows, probs = measure_notebook(browser, lab, FLOOR_NOTEBOOK, scale, args.repeats)
            problems += probs
            floor = statistics.median(rows[0][1]) if rows and rows[0][1] else None
            if floor is None:
                problems.append(f"floor x{scale}: not measured; no ratio can be given")
            print(f"\ndevice scale factor {scale}: floor median "
                  + (f"{floor:.0f} ms" if floor else "-"))  # fmt: skip
            print(f"{'panel':28s} {'median':>8s} {'p95':>8s} {'med/floor':>10s} "
                  f"{'p95/floor':>10s}  n")  # fmt: skip
            for name in [None, *names]:
                if name is None:
                    nb_rows = rows  # the floor's own row first
                else:
                    nb_rows, probs = measure_notebook(browser, lab, name, scale, args.repeats)
                    problems += probs
                for label, samples in nb_rows:
                    if not samples:
                        print(f"{label:28s} {'-':>8s} {'-':>8s}  not measured")
                        continue
                    med, q95 = statistics.median(samples), p95(samples)
                    table.append({"scale": scale, "panel": label, "samples": samples})
                    if floor is None:
                        print(f"{label:28s} {med:6.0f}ms {q95:6.0f}ms")
                        continue
                    r_med, r_95 = med / floor, q95 / floor
                    print(f"{label:28s} {med:6.0f}ms {q95:6.0f}ms {r_med:9.2f}x {r_95:9.2f}x"
                          f"  {len(samples)}")  # fmt: skip
                    if label.startswith("floor"):
                        continue
                    for ratio, target, what in ((r_med, MEDIAN_RATIO, "median"),
                                                (r_95, P95_RATIO, "p95")):  # fmt: skip
                        missed += ratio > target
                        if ratio / target > worst[0]:
                            worst = (ratio / target, f"{label} x{scale} {what} {ratio:.2f}x "
                                     f"floor (target {target}x)")  # fmt: skip
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(table, indent=1))
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    return ratio_verdict(problems, worst, missed)


if __name__ == "__main__":
    sys.exit(main())
