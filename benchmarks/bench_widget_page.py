"""Slider-to-repaint latency in the page of ipympl against data-only widget libraries (issue 29).

Install the candidates into a scratch place (they are not course dependencies), then run::

    make venv
    apt-get install -y chromium            # Debian's; Playwright's own browser is not used
    .venv/bin/pip install --target /tmp/wl --no-deps bqplot plotly anywidget bqplot-gl \\
        bqscales traittypes narwhals psygnal pandas
    .venv/bin/python benchmarks/bench_widget_page.py [--libs /tmp/wl] [--repeats 30]

(``--no-deps`` with the listed dependencies that the venv lacks: a plain ``--target``
install also puts its own ipywidgets, numpy, IPython ... in ``/tmp/wl``, which would shadow
the venv's.) The script puts ``--libs`` on ``PYTHONPATH`` (server and kernel) and its
``share/jupyter`` on ``JUPYTER_PATH`` so that JupyterLab finds the prebuilt extensions.

One run: a temporary notebook per view kind (``_widget_views.py``: time response, phase
plane, region image, many-trajectory portrait, camera view), each holding the label-only
floor of ``browser_latency.py`` and the view built once per library: ipympl (the course's
``Panel``), bqplot (SVG), bqplot-gl (WebGL marks), plotly ``FigureWidget`` (SVG
``Scatter``) and plotly-gl (``Scattergl``). Every library draws the same precomputed
frames; a slider step only indexes them. In each notebook, at device scale factor 1 then
2, the key presses are interleaved: press ``i`` goes to every panel in turn (starting at a
different panel each round), so load hits all alike. A sample is ``labdriver``'s
keydown-to-first-changed-frame latency, with a fingerprint that sees every kind of figure:
2-D canvas pixels, WebGL canvas pixels (the page is told to preserve WebGL drawing buffers
so that they can be read back) and SVG markup, each hashed in full. Once per panel and
scale the script checks the detector: a screenshot before and after one step must differ,
and the fingerprint must change exactly once after the key (the first changed frame is
the final one).

Prints a table (library x view x scale: median, p95, ratio to the floor of the same notebook
and scale, rendered yes/no), the kernel time per update per library, and ends with one
line ``ok:`` (the best library meets median <= 1.3x and p95 <= 2x floor in every view at
both scales) or ``OVER:``, naming it. Exits 1 when something could not be measured (a
notebook failed, a panel did not render or never repainted), 2 when no library meets
the targets. ``--screens DIR`` keeps the screenshots (``DIR/<view>_<lib>_x<scale>.png``).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import pathlib
import statistics
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests_browser"))

import _widget_views as V  # noqa: E402 - benchmarks/ is on sys.path
import browser_latency as BL  # noqa: E402
import labdriver  # noqa: E402
from labdriver import CHROMIUM, CHROMIUM_ARGS, KernelProbe, LabServer, NotebookPage  # noqa: E402

LIBS = ("floor", *V.LIBRARIES)

# Record each canvas's context kind, and keep WebGL drawing buffers so that their pixels can
# be read back in a later frame (without it a WebGL canvas reads back blank).
INIT_SCRIPT = """(() => {
  const orig = HTMLCanvasElement.prototype.getContext;
  HTMLCanvasElement.prototype.getContext = function (kind, attrs) {
    if (/webgl/.test(kind)) attrs = Object.assign({}, attrs || {}, {preserveDrawingBuffer: true});
    const ctx = orig.call(this, kind, attrs);
    if (ctx && !this.__nlctrlCtx) this.__nlctrlCtx = kind;
    return ctx;
  };
})();"""

# what the figure shows, hashed in full: 2-D and WebGL canvas pixels, SVG markup, image
# sources; a figure with none of these is its text (the floor's label)
FINGERPRINT_ANY = """(el) => {
  let h = 0, n = 0;
  const mix = (v) => { h = (Math.imul(h, 31) + v) | 0; };
  const pixels = (data) => { const a = new Int32Array(data.buffer);
                             for (let i = 0; i < a.length; i++) mix(a[i]); };
  for (const c of el.querySelectorAll('canvas')) {
    const kind = c.__nlctrlCtx;
    if (!kind || !c.width || !c.height) continue;
    n++;
    if (kind === '2d') {
      pixels(c.getContext('2d').getImageData(0, 0, c.width, c.height).data);
    } else {
      const s = window.__nlctrlScratch || (window.__nlctrlScratch =
        document.createElement('canvas'));
      s.width = c.width; s.height = c.height;
      const ctx = s.getContext('2d', {willReadFrequently: true});
      ctx.clearRect(0, 0, s.width, s.height);
      ctx.drawImage(c, 0, 0);
      pixels(ctx.getImageData(0, 0, s.width, s.height).data);
    }
  }
  for (const s of el.querySelectorAll('svg')) {
    const t = s.outerHTML; n++;
    for (let i = 0; i < t.length; i++) mix(t.charCodeAt(i));
  }
  for (const img of el.querySelectorAll('img')) {
    const t = img.src; n++;
    for (let i = 0; i < t.length; i++) mix(t.charCodeAt(i));
  }
  return n ? 'p' + n + ':' + h : 't' + el.innerText;
}"""

# labdriver measures with its own fingerprint (2-D canvas, else <img>, else text); the same
# arm-and-watch code is used here with the fingerprint above put in its place
labdriver._JS_ARM = labdriver._JS_ARM.replace(labdriver._JS_FINGERPRINT, FINGERPRINT_ANY)
labdriver._JS_FINGERPRINT = FINGERPRINT_ANY

# the detector's check: every distinct fingerprint in the frames after a key press
_JS_WATCH = """(el) => {
  const fp = __FP__;
  window.__nlctrlSeq = [fp(el)];
  const t0 = performance.now();
  const loop = () => { const f = fp(el), seq = window.__nlctrlSeq;
    if (f !== seq[seq.length - 1]) seq.push(f);
    if (performance.now() - t0 < 2500) requestAnimationFrame(loop); };
  requestAnimationFrame(loop);
}""".replace("__FP__", FINGERPRINT_ANY)

_JS_RENDER_INFO = """(el) => ({
  canvases: [...el.querySelectorAll('canvas')].map(c => c.__nlctrlCtx || 'none'),
  svgs: el.querySelectorAll('svg').length,
  paths: el.querySelectorAll('path').length,
  errors: el.innerText.includes('Error') ? el.innerText.slice(0, 200) : '',
})"""


def notebook_for(view: str, data_path: pathlib.Path, folder: pathlib.Path) -> str:
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_code_cell(
        f"import sys\nsys.path.insert(0, {str(HERE)!r})\nimport _widget_views as V\n"
        f"DATA = {str(data_path)!r}"))  # fmt: skip
    nb.cells.append(nbformat.v4.new_code_cell(BL.FLOOR_CODE + '\nbox.add_class("wl-floor")\nbox'))
    for lib in V.LIBRARIES:
        nb.cells.append(nbformat.v4.new_code_cell(f"V.build({lib!r}, {view!r}, DATA)"))
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    name = f"wl_{view}.ipynb"
    nbformat.write(nb, folder / name)
    return name


def png_array(png: bytes) -> np.ndarray:
    import matplotlib.image as mpimg

    return (mpimg.imread(io.BytesIO(png), format="png")[..., :3] * 255).astype(np.int16)


def ink(img: np.ndarray) -> float:
    """Fraction of pixels that are not the figure's background (its most common colour)."""
    flat = img.reshape(-1, 3)
    values, counts = np.unique(flat, axis=0, return_counts=True)
    bg = values[counts.argmax()]
    return float((np.abs(flat - bg).max(axis=1) > 40).mean())


def check_panel(nb, panel, lib, shot_path) -> dict:
    """Did it render, and does the first changed frame show the new data? (one step)"""
    fig = nb.figure(panel)
    panel.scroll_into_view_if_needed()
    time.sleep(0.3)
    before = fig.screenshot()
    fig.evaluate(_JS_WATCH)
    nb.press_slider(panel, "ArrowRight")
    time.sleep(2.7)
    after = fig.screenshot()
    changes = len(nb.page.evaluate("() => window.__nlctrlSeq")) - 1
    nb.press_slider(panel, "ArrowLeft")  # back where it was
    time.sleep(1.0)
    a, b = png_array(before), png_array(after)
    diff = float((np.abs(a - b).max(axis=2) > 40).mean()) if a.shape == b.shape else 1.0
    if shot_path is not None:
        shot_path.write_bytes(after)
    info = fig.evaluate(_JS_RENDER_INFO)
    kind = nb.fingerprint(panel)[0]
    rendered = lib == "floor" or (ink(a) > 0.003 and diff > 0 and kind == "p")
    return {"rendered": rendered, "ink": ink(a), "diff": diff, "changes": changes,
            "kind": kind, **info}  # fmt: skip


def sample_round(nb, panel, key: str) -> float | None:
    panel.scroll_into_view_if_needed()
    time.sleep(0.1)
    lat = nb.measure_latency(panel, key, 0, timeout=5.0)
    if lat is None:  # no visible change that way (an end of the range): the other way
        other = "ArrowLeft" if key == "ArrowRight" else "ArrowRight"
        lat = nb.measure_latency(panel, other, 0, timeout=5.0)
    return lat


def measure_view(browser, lab, name, view, scale, repeats, screens) -> tuple[dict, list]:
    context = browser.new_context(
        viewport={"width": 1400, "height": 1000}, device_scale_factor=scale
    )
    context.add_init_script(INIT_SCRIPT)
    page = context.new_page()
    out, problems = {}, []
    try:
        nb = NotebookPage(page, lab, name).open()
        state = nb.run_all(timeout=300)
        if state["errors"]:
            return {}, [f"{view} x{scale}: Run All failed: {state['errors'][0][:300]}"]
        time.sleep(3.0)  # let every view draw itself once
        panels = {lib: page.locator(f".nlctrl-panel.wl-{lib}").first for lib in LIBS}
        for lib, panel in panels.items():
            shot = screens / f"{view}_{lib}_x{scale}.png" if screens else None
            out[lib] = {"check": check_panel(nb, panel, lib, shot), "samples": []}
        for i in range(repeats):
            key = "ArrowRight" if (i // 2) % 2 == 0 else "ArrowLeft"
            order = LIBS[i % len(LIBS):] + LIBS[:i % len(LIBS)]  # fmt: skip
            for lib in order:
                lat = sample_round(nb, panels[lib], key)
                if lat is not None:
                    out[lib]["samples"].append(lat)
                time.sleep(0.15)
        probe = KernelProbe(lab, name)
        try:
            cost = probe.value("import _widget_views as V\n_result = V.COST")
        finally:
            probe.close()
        for lib, c in cost.items():
            out[lib]["kernel_ms"] = c
        nb.shutdown()
    except Exception as exc:  # noqa: BLE001 - reported; the exit status says so
        problems.append(f"{view} x{scale}: {type(exc).__name__}: {str(exc).splitlines()[0][:300]}")
    finally:
        context.close()
    return out, problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--libs", default="/tmp/wl", help="where the candidates are installed")
    parser.add_argument("--repeats", type=int, default=30, help="key presses per panel")
    parser.add_argument("--scales", default="1,2", help="device scale factors")
    parser.add_argument("--views", default=",".join(V.VIEWS), help="view kinds")
    parser.add_argument("--screens", help="keep the screenshots in this folder")
    parser.add_argument("--json", help="write every sample to this file")
    parser.add_argument("--extra-arg", action="append", default=[],
                        help="extra Chromium flag (e.g. --enable-unsafe-swiftshader)")  # fmt: skip
    args = parser.parse_args(argv)
    libs = pathlib.Path(args.libs).resolve()
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(libs), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    os.environ["JUPYTER_PATH"] = str(libs / "share" / "jupyter")
    os.environ["NLCTRL_PANEL_BACKEND"] = "ipympl"
    scales = [int(s) for s in args.scales.split(",")]
    views = args.views.split(",")
    screens = pathlib.Path(args.screens) if args.screens else None
    if screens:
        screens.mkdir(parents=True, exist_ok=True)
    print(f"widget libraries in the page: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}, load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} at start, {args.repeats} presses "
          f"per panel, Chromium flags {' '.join(CHROMIUM_ARGS + args.extra_arg)}")  # fmt: skip
    results, problems = {}, []
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="nlctrl-wl-") as tmp:
        folder = pathlib.Path(tmp) / "nb"
        folder.mkdir()
        data = pathlib.Path(tmp) / "views.npz"
        V.write_data(data)
        names = {view: notebook_for(view, data, folder) for view in views}
        with LabServer(notebooks=folder) as lab, sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, headless=True,
                                        args=CHROMIUM_ARGS + args.extra_arg)  # fmt: skip
            try:
                for scale in scales:
                    for view in views:
                        t0 = time.time()
                        out, probs = measure_view(browser, lab, names[view], view, scale,
                                                  args.repeats, screens)  # fmt: skip
                        problems += probs
                        results[(view, scale)] = out
                        print(f"  {view} x{scale}: {time.time() - t0:.0f} s, load "
                              f"{os.getloadavg()[0]:.2f}", flush=True)  # fmt: skip
            finally:
                browser.close()
    return report(results, problems, views, scales, args)


def report(results, problems, views, scales, args) -> int:
    print(f"\n{'library':10s} {'view':9s} {'x':>2s} {'median':>7s} {'p95':>7s} {'med/fl':>7s} "
          f"{'p95/fl':>7s} {'n':>3s}  rendered  detector check")  # fmt: skip
    worst = {lib: (0.0, "") for lib in V.LIBRARIES}
    table = []
    for scale in scales:
        for view in views:
            out = results.get((view, scale), {})
            floor = out.get("floor", {}).get("samples") or []
            fl = statistics.median(floor) if floor else None
            if fl is None:
                problems.append(f"floor {view} x{scale}: not measured")
            for lib in LIBS:
                r = out.get(lib)
                if r is None:
                    print(f"{lib:10s} {view:9s} {scale:2d}  not measured")
                    if lib != "floor":
                        worst[lib] = (float("inf"), f"{view} x{scale} not measured")
                    continue
                s, c = r["samples"], r["check"]
                check = (f"ink {c['ink']:.3f}, step changes {c['diff']:.4f} of px, "
                         f"fp changes {c['changes']}, {c['kind']} {c['canvases']}")  # fmt: skip
                if lib != "floor" and not c["rendered"]:
                    problems.append(f"{lib} {view} x{scale}: did not render ({check})")
                if len(s) < args.repeats // 2:
                    problems.append(f"{lib} {view} x{scale}: only {len(s)} samples")
                if not s:
                    print(f"{lib:10s} {view:9s} {scale:2d}  no samples  {check}")
                    worst[lib] = (float("inf"), f"{view} x{scale} not measured")
                    continue
                med, q = statistics.median(s), BL.p95(s)
                rm, rq = (med / fl, q / fl) if fl else (float("nan"), float("nan"))
                table.append({"lib": lib, "view": view, "scale": scale, "samples": s,
                              "check": c, "kernel_ms": r.get("kernel_ms")})  # fmt: skip
                print(f"{lib:10s} {view:9s} {scale:2d} {med:6.0f}ms {q:6.0f}ms {rm:6.2f}x "
                      f"{rq:6.2f}x {len(s):3d}  {'yes' if c['rendered'] else 'NO ':8s}  "
                      f"{check}")  # fmt: skip
                if lib != "floor" and fl:
                    score = max(rm / BL.MEDIAN_RATIO, rq / BL.P95_RATIO)
                    if score > worst[lib][0]:
                        worst[lib] = (score, f"{view} x{scale}: median {rm:.2f}x, p95 {rq:.2f}x")
    print("\nkernel time per update (ms, median / p95 over every view and scale):")
    for lib in V.LIBRARIES:
        ks = [k for row in table if row["lib"] == lib for k in (row["kernel_ms"] or [])]
        if ks:
            print(f"  {lib:10s} {statistics.median(ks):6.2f} / {BL.p95(ks):6.2f}  (n={len(ks)})")
        else:
            print(f"  {lib:10s} not measured")
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(table, indent=1, default=str))
    best = min(V.LIBRARIES, key=lambda lib: worst[lib][0])
    for f in problems:
        print("NOT MEASURED:", f)
    ranking = ", ".join(f"{lib} {worst[lib][0]:.2f}" for lib in sorted(worst, key=lambda x:
                        worst[x][0]))  # fmt: skip
    if problems:
        print(f"OVER: {len(problems)} not measured ({problems[0]}); best measured {best} "
              f"(worst {worst[best][1]}); worst ratio / target: {ranking}")  # fmt: skip
        return 1
    if worst[best][0] > 1.0:
        print(f"OVER: no library meets the targets; best {best}, worst {worst[best][1]} = "
              f"{worst[best][0]:.2f}x target; worst ratio / target: {ranking}")  # fmt: skip
        return 2
    print(f"ok: {best} meets median <= {BL.MEDIAN_RATIO}x and p95 <= {BL.P95_RATIO}x floor in "
          f"every view at scales {args.scales}; closest {worst[best][1]}; {ranking}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
