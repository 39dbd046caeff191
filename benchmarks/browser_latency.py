"""Slider-to-repaint latency of each notebook's main panel, in headless Chromium.

Run: ``make browser-latency`` (or ``.venv/bin/python benchmarks/browser_latency.py``).
For every course notebook: open it in JupyterLab, Run All, then press the arrow keys
on the main panel's first slider ``REPEATS`` times, each time measuring in the page
the milliseconds from the keydown event to the first animation frame in which the
figure's pixels differ. Prints a table of median and max per notebook.
Target: median <= 120 ms.
"""

import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests_browser"))

from labdriver import ROOT, LabServer, NotebookPage, launch_browser  # noqa: E402

REPEATS = 15


def main(names=None):
    from playwright.sync_api import sync_playwright

    names = names or sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
    rows = []
    with LabServer() as lab, sync_playwright() as p:
        browser = launch_browser(p)
        for name in names:
            page = browser.new_context(viewport={"width": 1400, "height": 1000}).new_page()
            nb = NotebookPage(page, lab, name).open()
            state = nb.run_all()
            if state["errors"]:
                rows.append((name, None, None, "run-all failed"))
                nb.shutdown()
                continue
            panel = nb.panel(0)
            samples = []
            for i in range(REPEATS):
                key = "ArrowRight" if (i // 2) % 2 == 0 else "ArrowLeft"
                lat = nb.measure_latency(panel, key)
                if lat is not None:
                    samples.append(lat)
                time.sleep(0.15)
            nb.shutdown()
            page.context.close()
            if samples:
                rows.append((name, statistics.median(samples), max(samples), f"{len(samples)}"))
            else:
                rows.append((name, None, None, "no repaint seen"))
        browser.close()
    print(f"{'notebook':34s} {'median':>9s} {'max':>9s}  samples")
    for name, med, worst, note in rows:
        if med is None:
            print(f"{name:34s} {'-':>9s} {'-':>9s}  {note}")
        else:
            print(f"{name:34s} {med:7.0f}ms {worst:7.0f}ms  {note}")
    return rows


if __name__ == "__main__":
    main(sys.argv[1:] or None)
