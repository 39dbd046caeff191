"""Drive the course notebooks in a real JupyterLab in headless Chromium.

Used by the browser tests (``make test-browser``) and by
``benchmarks/browser_latency.py``. A :class:`LabServer` serves a temporary copy of
``notebooks/`` (autosave cannot touch the repository) on 127.0.0.1 with a random
token and a free port, and stops the server and its kernels when done, also on
failure. :class:`NotebookPage` opens a notebook, runs all cells, waits for the
kernel, reads errors from the notebook model (not the DOM, which JupyterLab
renders lazily), and moves the sliders of a panel.
"""

from __future__ import annotations

import contextlib
import json
import os
import pathlib
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

ROOT = pathlib.Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("NLCTRL_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
]

# JupyterLab settings for a quiet, fully rendered notebook: no news pop-up, and
# every cell in the DOM (windowing off) so panels can be found and screenshotted.
LAB_SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {
        "fetchNews": "false",
        "checkForUpdates": False,
    },
}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LabServer:
    """A JupyterLab server on a temporary copy of the notebooks (context manager)."""

    def __init__(self, notebooks=ROOT / "notebooks", startup_timeout: float = 60.0):
        self.source = pathlib.Path(notebooks)
        self.startup_timeout = startup_timeout
        self.token = secrets.token_hex(16)
        self.port = free_port()
        self.tmp = None
        self.proc = None

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def url(self, notebook: str) -> str:
        # a fresh, empty workspace per notebook: nothing restored from earlier pages
        workspace = "nb-" + "".join(c if c.isalnum() else "-" for c in notebook)
        return f"{self.base}/lab/workspaces/{workspace}/tree/{notebook}?reset&token={self.token}"

    def __enter__(self):
        self.tmp = pathlib.Path(tempfile.mkdtemp(prefix="nlctrl-lab-"))
        root = self.tmp / "notebooks"
        shutil.copytree(self.source, root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
        settings = self.tmp / "settings"
        for rel, value in LAB_SETTINGS.items():
            path = settings / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(value))
        env = dict(os.environ)
        env["JUPYTER_CONFIG_DIR"] = str(self.tmp / "config")
        env["JUPYTER_RUNTIME_DIR"] = str(self.tmp / "runtime")
        env["NLCTRL_PANEL_BACKEND"] = env.get("NLCTRL_PANEL_BACKEND", "ipympl")
        cmd = [
            sys.executable,
            "-m",
            "jupyterlab",
            "--no-browser",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.port={self.port}",
            "--ServerApp.port_retries=0",
            f"--IdentityProvider.token={self.token}",
            f"--ServerApp.root_dir={root}",
            f"--LabApp.user_settings_dir={settings}",
            f"--LabApp.workspaces_dir={self.tmp / 'workspaces'}",
            "--LabApp.expose_app_in_browser=True",
            "--LabApp.news_url=None",
        ]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            cmd.append("--allow-root")  # CI and containers run as root
        self.log = open(self.tmp / "server.log", "w")  # noqa: SIM115 - closed in __exit__
        self.proc = subprocess.Popen(
            cmd, stdout=self.log, stderr=subprocess.STDOUT, env=env, start_new_session=True
        )
        deadline = time.time() + self.startup_timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                log = (self.tmp / "server.log").read_text()[-2000:]
                self.__exit__(None, None, None)
                raise RuntimeError(f"JupyterLab exited:\n{log}")
            try:
                with urllib.request.urlopen(
                    f"{self.base}/api/status?token={self.token}", timeout=2
                ) as resp:
                    if resp.status == 200:
                        return self
            except OSError:
                time.sleep(0.3)
        self.__exit__(None, None, None)
        raise RuntimeError("JupyterLab did not start in time")

    def __exit__(self, *exc):
        if self.proc is not None and self.proc.poll() is None:
            try:  # the whole process group: the server and every kernel it started
                os.killpg(self.proc.pid, signal.SIGTERM)
                self.proc.wait(timeout=15)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        if getattr(self, "log", None):
            self.log.close()
        if self.tmp is not None and not os.environ.get("NLCTRL_KEEP_LAB"):
            shutil.rmtree(self.tmp, ignore_errors=True)
        return False


def launch_browser(playwright):
    return playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)


@contextlib.contextmanager
def chromium():
    """The system's headless Chromium under Playwright, closed on exit (one per test session)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = launch_browser(p)
        try:
            yield b
        finally:
            b.close()


# JavaScript run in the page ------------------------------------------------------------
_JS_FIND = """(path) => {
  const app = window.jupyterapp;
  if (!app || !app.shell) return null;
  for (const w of app.shell.widgets('main')) {
    if (w.context && w.context.path === path) return w;
  }
  return null;
}"""

_JS_READY = """(path) => {
  const w = (__FIND__)(path);
  return !!(w && w.sessionContext && w.sessionContext.session &&
            w.sessionContext.session.kernel && w.content && w.content.widgets.length);
}""".replace("__FIND__", _JS_FIND)

_JS_IDLE = """(path) => {
  const w = (__FIND__)(path);
  return !!(w && w.sessionContext.session.kernel.status === 'idle');
}""".replace("__FIND__", _JS_FIND)

_JS_RUN_ALL = """async (path) => {
  const app = window.jupyterapp;
  const w = (__FIND__)(path);
  app.shell.activateById(w.id);
  await app.commands.execute('notebook:run-all-cells');
}""".replace("__FIND__", _JS_FIND)

_JS_SHUTDOWN = """async (path) => {
  const w = (__FIND__)(path);
  if (w && w.sessionContext) await w.sessionContext.shutdown();
}""".replace("__FIND__", _JS_FIND)

_JS_STATE = """(path) => {
  const w = (__FIND__)(path);
  const kernel = w.sessionContext.session && w.sessionContext.session.kernel;
  const cells = w.content.widgets;
  let pending = 0, errors = [];
  cells.forEach((cell, i) => {
    const m = cell.model;
    if (m.type !== 'code') return;
    if (m.executionCount === null || cell.promptNode && cell.promptNode.textContent.includes('*'))
      pending += 1;
    const outs = m.outputs.toJSON();
    for (const o of outs) {
      if (o.output_type === 'error') errors.push(`cell ${i}: ${o.ename}: ${o.evalue}`);
      if (o.output_type === 'stream' && o.name === 'stderr')
        errors.push(`cell ${i} stderr: ${String(o.text).slice(0, 300)}`);
    }
  });
  return {status: kernel ? kernel.status : 'none', pending, errors, n: cells.length};
}""".replace("__FIND__", _JS_FIND)

# a cheap fingerprint of what the figure shows: canvas pixels, or the image source
_JS_FINGERPRINT = """(el) => {
  const canvas = el.querySelector('canvas');
  if (canvas && canvas.width > 0) {
    const ctx = canvas.getContext('2d');
    const d = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
    let h = 0;
    for (let i = 0; i < d.length; i += 61) h = (h * 31 + d[i]) | 0;
    return 'c' + h;
  }
  const img = el.querySelector('img');
  if (img) { const s = img.src; let h = 0;
    for (let i = 0; i < s.length; i += 7) h = (h * 31 + s.charCodeAt(i)) | 0; return 'i' + h; }
  return 't' + el.innerText;  // no figure: the text shown (the latency floor's label)
}"""

# measure one input-to-repaint latency: arm a frame loop, then the caller presses a key on
# a slider (or clicks the panel's Run button); t0 is that keydown (or pointerdown)
_JS_ARM = """(el) => {
  const fp = __FINGERPRINT__;
  const start = fp(el);
  window.__nlctrl_lat = {t0: null, t1: null};
  const mark = () => { if (window.__nlctrl_lat.t0 === null)
                         window.__nlctrl_lat.t0 = performance.now(); };
  const panel = el.closest('.nlctrl-panel');
  panel.addEventListener('keydown', mark, {once: true, capture: true});
  panel.addEventListener('pointerdown', mark, {once: true, capture: true});
  const loop = () => {
    if (window.__nlctrl_lat.t0 !== null && fp(el) !== start) {
      window.__nlctrl_lat.t1 = performance.now(); return; }
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  return start;
}""".replace("__FINGERPRINT__", _JS_FINGERPRINT)


class NotebookPage:
    """One notebook open in JupyterLab."""

    def __init__(self, page, server: LabServer, notebook: str):
        self.page = page
        self.server = server
        self.notebook = notebook

    def open(self, timeout: float = 90.0):
        self.page.goto(self.server.url(self.notebook), wait_until="domcontentloaded")
        self.page.wait_for_function(
            _JS_READY, arg=self.notebook, timeout=timeout * 1000, polling=250
        )
        # the kernel must be idle before "run all" so the first cell is not dropped
        self.page.wait_for_function(
            _JS_IDLE, arg=self.notebook, timeout=timeout * 1000, polling=250
        )
        return self

    def shutdown(self) -> None:
        """Shut the notebook's kernel down (keeps later notebooks fast)."""
        try:
            self.page.evaluate(_JS_SHUTDOWN, self.notebook)
        except Exception:  # noqa: BLE001 - best effort; the server stops all kernels at the end
            pass

    def run_all(self, timeout: float = 120.0) -> dict:
        self.page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        deadline = time.time() + timeout
        state = {}
        time.sleep(0.5)
        while time.time() < deadline:
            state = self.page.evaluate(_JS_STATE, self.notebook)
            if state["errors"]:
                return state
            if state["pending"] == 0 and state["status"] == "idle":
                # idle twice, 0.5 s apart: panel updates scheduled by the last cells are done
                time.sleep(0.5)
                again = self.page.evaluate(_JS_STATE, self.notebook)
                if again["errors"] or (again["pending"] == 0 and again["status"] == "idle"):
                    return again
            time.sleep(0.25)
        state["errors"] = state.get("errors", []) + [f"not finished after {timeout:.0f} s"]
        return state

    def panel(self, index: int = 0):
        panel = self.page.locator(".nlctrl-panel").nth(index)
        panel.wait_for(state="visible", timeout=30_000)
        panel.scroll_into_view_if_needed()
        return panel

    def figure(self, panel):
        return panel.locator(".nlctrl-figure").first

    def fingerprint(self, panel) -> str:
        return self.figure(panel).evaluate(_JS_FINGERPRINT)

    def ink_fraction(self, panel) -> float:
        """Fraction of dark pixels in the figure as shown: axes, ticks and labels give
        about 1 %; a figure that lost its background (lines only) far less."""
        import io

        import matplotlib.image as mpimg

        png = self.figure(panel).screenshot()
        img = mpimg.imread(io.BytesIO(png), format="png")
        return float((img[..., :3].mean(axis=2) < 0.35).mean())

    def status_text(self, panel) -> str:
        return panel.locator(".nlctrl-status").first.inner_text()

    def wait_for_change(self, panel, before: str, timeout: float = 10.0) -> bool:
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.fingerprint(panel) != before:
                return True
            time.sleep(0.05)
        return False

    def slider_handle(self, panel, index: int = 0):
        return panel.locator(".nlctrl-slider .noUi-handle").nth(index)

    def press_slider(self, panel, key: str = "ArrowRight", index: int = 0) -> None:
        handle = self.slider_handle(panel, index)
        handle.focus()
        handle.press(key)

    def drag_slider(self, panel, dx: float = 40.0, index: int = 0) -> None:
        handle = self.slider_handle(panel, index)
        box = handle.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        self.page.mouse.move(x, y)
        self.page.mouse.down()
        self.page.mouse.move(x + dx / 2, y, steps=4)
        self.page.mouse.move(x + dx, y, steps=4)
        self.page.mouse.up()

    def measure_latency(
        self, panel, key: str, index: int = 0, timeout: float = 10.0
    ) -> float | None:
        """Milliseconds from a key press on slider ``index`` to the figure repainting.

        A panel with a Run button (``live=False``) computes on Run only: the key moves the
        slider first, then the time runs from the click on Run. None: nothing repainted
        within ``timeout`` seconds.
        """
        run = panel.locator(".nlctrl-run")
        if run.count():
            self.press_slider(panel, key, index)
            time.sleep(0.2)
            self.figure(panel).evaluate(_JS_ARM)
            run.first.click()
        else:
            self.figure(panel).evaluate(_JS_ARM)
            self.press_slider(panel, key, index)
        deadline = time.time() + timeout
        while time.time() < deadline:
            lat = self.page.evaluate("() => window.__nlctrl_lat")
            if lat["t1"] is not None and lat["t0"] is not None:
                return lat["t1"] - lat["t0"]
            time.sleep(0.02)
        return None

    # what a student sees ---------------------------------------------------------------

    def cells(self) -> list[dict]:
        return self.page.evaluate(_JS_OUTPUTS, self.notebook)

    def output_text(self) -> list[dict]:
        return self.page.evaluate(_JS_OUTPUT_TEXT)

    def page_panels(self) -> list[dict]:
        return self.page.evaluate(_JS_PAGE_PANELS)

    def layout_problems(self) -> list[str]:
        return self.page.evaluate(_JS_LAYOUT)

    def panel_heights(self) -> list[int]:
        return self.page.evaluate(_JS_PANEL_HEIGHTS)

    def cell_element(self, index: int):
        return self.page.locator(".jp-Notebook .jp-Cell").nth(index)

    def run_cell(self, index: int, timeout: float = 60.0) -> dict:
        """Run one cell through the notebook UI; wait until it finished."""
        before = self.page.evaluate(_JS_CELL, [self.notebook, index])["count"]
        self.page.evaluate(_JS_RUN_CELL, [self.notebook, index])
        return self.wait_for_cell(index, before, timeout)

    def wait_for_cell(self, index: int, before, timeout: float = 60.0) -> dict:
        deadline = time.time() + timeout
        while time.time() < deadline:
            state = self.page.evaluate(_JS_CELL, [self.notebook, index])
            if state["count"] not in (None, before) and not state["running"]:
                if state["status"] == "idle":
                    return state
            time.sleep(0.2)
        raise AssertionError(f"cell {index} did not finish within {timeout:.0f} s")

    def type_into_cell(self, index: int, text: str) -> None:
        """Replace a cell's code the way a student does: click, select all, paste."""
        editor = self.cell_element(index).locator(".cm-content").first
        editor.click()
        self.page.keyboard.press("Control+a")
        self.page.keyboard.insert_text(text)

    def run_typed_cell(self, index: int, timeout: float = 60.0) -> dict:
        """Shift+Enter in the cell being edited; wait until it finished."""
        before = self.page.evaluate(_JS_CELL, [self.notebook, index])["count"]
        self.page.keyboard.press("Shift+Enter")
        return self.wait_for_cell(index, before, timeout)

    def feedback(self, index: int):
        return self.cell_element(index).evaluate(_JS_FEEDBACK)


# The kernel side -------------------------------------------------------------------------
class KernelProbe:
    """Ask a notebook's live kernel questions, outside the notebook.

    Connects a :class:`jupyter_client.BlockingKernelClient` to the kernel the server
    started for ``notebook`` (found through ``/api/sessions``, connection file in the
    server's runtime dir). Code runs with ``silent=True`` in a fresh namespace, so
    nothing appears in the notebook, the execution count does not move and the
    student's variables are untouched.
    """

    def __init__(self, server: LabServer, notebook: str, timeout: float = 30.0):
        from jupyter_client import BlockingKernelClient

        with urllib.request.urlopen(
            f"{server.base}/api/sessions?token={server.token}", timeout=10
        ) as resp:
            sessions = json.load(resp)
        ids = [s["kernel"]["id"] for s in sessions if s.get("path") == notebook]
        if len(ids) != 1:
            raise RuntimeError(f"expected one kernel session for {notebook}, got {sessions!r}")
        connection = server.tmp / "runtime" / f"kernel-{ids[0]}.json"
        self.client = BlockingKernelClient(connection_file=str(connection))
        self.client.load_connection_file()
        self.client.start_channels()
        self.client.wait_for_ready(timeout=timeout)
        self.timeout = timeout

    def value(self, code: str):
        """Run ``code`` (which must set ``_result`` to something JSON-able); return it."""
        import ast

        expr = f"(lambda ns: exec({code!r}, ns) or __import__('json').dumps(ns['_result']))({{}})"
        msg_id = self.client.execute(
            "", silent=True, store_history=False, user_expressions={"r": expr}
        )
        deadline = time.time() + self.timeout
        while time.time() < deadline:
            reply = self.client.get_shell_msg(timeout=max(0.1, deadline - time.time()))
            if reply["parent_header"].get("msg_id") == msg_id:
                break
        else:
            raise RuntimeError("the kernel did not answer in time")
        out = reply["content"]["user_expressions"]["r"]
        if out.get("status") != "ok":
            raise RuntimeError(f"kernel probe failed: {out.get('ename')}: {out.get('evalue')}")
        return json.loads(ast.literal_eval(out["data"]["text/plain"]))

    def close(self) -> None:
        self.client.stop_channels()


# Kernel code: the open panels (``panels``, by widget model id) and the widgets with a
# front end (``shown``); the browser probe and benchmarks/bench_panel_sweep.py both start so.
PANELS_IN_KERNEL = """
import gc
import ipywidgets as W
from nlctrl_helpers.widgets.panels import Panel

def walk(w):
    yield w
    for c in getattr(w, "children", ()) or ():
        yield from walk(c)

objs = gc.get_objects()
panels = {p.widget.model_id: p for p in objs if isinstance(p, Panel) and not p.closed}
shown = {w.model_id: w for w in objs
         if isinstance(w, W.Widget) and getattr(w, "comm", None) is not None}
"""

# what every displayed panel holds, in the order the notebook shows them
_PANELS_PROBE = (
    PANELS_IN_KERNEL
    + """
import math

def plain(v):
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    return v if isinstance(v, (bool, int, float, str, type(None))) else repr(v)

_result = []
for mid in TOP:
    if mid not in shown:
        continue
    for d in walk(shown[mid]):
        p = panels.get(d.model_id)
        if p is None:
            continue
        defaults = p._defaults  # the Parameter defaults the panel was made with
        sliders, choices = [], []
        for name, c in p.controls.items():
            if isinstance(c, W.FloatSlider):
                sliders.append({"name": name, "value": plain(p.values[name]),
                                "widget": plain(float(c.value)), "default": plain(defaults[name]),
                                "format": c.readout_format, "step": c.step})
            else:
                choices.append({"name": name, "value": plain(p.values[name]),
                                "default": plain(defaults[name])})
        _result.append({"model_id": d.model_id, "top": mid, "sliders": sliders,
                        "choices": choices, "status": p.status, "ok": p.ok})
"""
)


def kernel_panels(probe: KernelProbe, top_model_ids) -> list[dict]:
    """Every panel inside the displayed widgets ``top_model_ids``, in that order."""
    return probe.value(f"TOP = {list(top_model_ids)!r}\n" + _PANELS_PROBE)


# What the page shows ---------------------------------------------------------------------
# per code cell: its index, the widget views it shows, its outputs as the model has them
_JS_OUTPUTS = """(path) => {
  const w = (__FIND__)(path);
  const cells = [];
  w.content.widgets.forEach((cell, i) => {
    if (cell.model.type !== 'code') return;
    const outs = cell.model.outputs.toJSON();
    const views = [];
    for (const o of outs) {
      const v = o.data && o.data['application/vnd.jupyter.widget-view+json'];
      if (v) views.push(v.model_id);
    }
    cells.push({index: i, source: cell.model.sharedModel.getSource(),
                count: cell.model.executionCount, views, outputs: outs});
  });
  return cells;
}""".replace("__FIND__", _JS_FIND)

# the text the page shows in every output, and widget errors rendered in place of a widget
_JS_OUTPUT_TEXT = """() => [...document.querySelectorAll('.jp-Cell')].map((cell, i) => ({
  index: i,
  text: [...cell.querySelectorAll('.jp-OutputArea-output')].map(o => o.innerText).join('\\n'),
}))"""

# every panel in document order: its sliders as the page shows them
_JS_PAGE_PANELS = """() => [...document.querySelectorAll('.nlctrl-panel')].map(p => ({
  status: (p.querySelector('.nlctrl-status') || {}).innerText || '',
  sliders: [...p.querySelectorAll('.nlctrl-slider')].map(s => {
    const label = s.querySelector('.widget-label');
    const readout = s.querySelector('.widget-readout');
    const handle = s.querySelector('.noUi-handle');
    return {label: label ? label.innerText.trim() : '',
            readout: readout ? (readout.value !== undefined && readout.value !== ''
                                ? readout.value : readout.innerText).trim() : '',
            aria: handle ? handle.getAttribute('aria-valuenow') : null};
  }),
}))"""

# layout problems a student would see; one line each
_JS_LAYOUT = """() => {
  const MIN_GAP = 16;  // px at least between two sliders side by side
  const problems = [];
  const visible = (el) => el.offsetParent !== null && el.clientWidth > 0;
  const nb = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden) .jp-Notebook');
  const nbRect = nb.getBoundingClientRect();
  const cellOf = (el) => {
    const c = el.closest('.jp-Cell');
    return c ? [...c.parentNode.children].indexOf(c) : -1;
  };
  const figures = '.jp-OutputArea-output img, .jp-OutputArea-output canvas';
  for (const fig of document.querySelectorAll(figures)) {
    if (!visible(fig) && !(fig.width > 0)) continue;
    const r = fig.getBoundingClientRect();
    if (r.width < 2) continue;
    if (r.width > nbRect.width + 1 || r.left < nbRect.left - 1 || r.right > nbRect.right + 1)
      problems.push(`cell ${cellOf(fig)}: ${fig.tagName.toLowerCase()} ${Math.round(r.width)} px ` +
                    `wide reaches x=${Math.round(r.right)}, the notebook shows up to ` +
                    `x=${Math.round(nbRect.right)}`);
  }
  for (const label of document.querySelectorAll('.jp-OutputArea-output .widget-label')) {
    if (!visible(label)) continue;
    if (label.scrollWidth > label.clientWidth + 1)
      problems.push(`cell ${cellOf(label)}: label "${label.innerText}" clipped ` +
                    `(${label.scrollWidth} px of text in ${label.clientWidth} px)`);
  }
  // visible extent of an element's text: its text box, cut to the element's own box
  // when the element hides what overflows it
  const textRect = (el) => {
    const range = document.createRange();
    range.selectNodeContents(el);
    const t = range.getBoundingClientRect();
    const b = getComputedStyle(el).overflowX === 'visible' ? t : el.getBoundingClientRect();
    const left = Math.max(t.left, b.left), right = Math.min(t.right, b.right);
    const top = Math.max(t.top, b.top), bottom = Math.min(t.bottom, b.bottom);
    return right > left && bottom > top ? {left, right, top, bottom} : null;
  };
  const overlap = (a, b) => a && b && Math.min(a.right, b.right) - Math.max(a.left, b.left) > 1 &&
                            Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > 1;
  document.querySelectorAll('.nlctrl-panel').forEach((panel, pi) => {
    const rows = [];
    for (const s of panel.querySelectorAll('.nlctrl-slider')) {
      const label = s.querySelector('.widget-label');
      const track = s.querySelector('.slider-container') || s.querySelector('.slider');
      const readout = s.querySelector('.widget-readout');
      const box = s.parentElement.classList.contains('widget-hbox') ? s.parentElement : null;
      const note = box ? box.querySelector('.widget-html-content') : null;
      const name = label ? label.innerText.trim() : '?';
      const items = [[`label "${name}"`, label && textRect(label)],
                     [`slider ${name}`, track && track.getBoundingClientRect()],
                     [`readout of ${name}`, readout && readout.getBoundingClientRect()],
                     [`note "${note ? note.innerText.trim() : ''}"`, note && textRect(note)]];
      if (overlap(items[0][1], items[1][1]))
        problems.push(`panel ${pi}: label "${name}" runs into its own slider`);
      rows.push(items);
    }
    const extent = (items) => {
      const rs = items.map(([, r]) => r).filter(Boolean);
      return {left: Math.min(...rs.map(r => r.left)), right: Math.max(...rs.map(r => r.right)),
              top: Math.min(...rs.map(r => r.top)), bottom: Math.max(...rs.map(r => r.bottom))};
    };
    for (let i = 0; i < rows.length; i++)
      for (let j = i + 1; j < rows.length; j++) {
        for (const [na, ra] of rows[i])
          for (const [nb2, rb] of rows[j])
            if (overlap(ra, rb)) problems.push(`panel ${pi}: ${na} runs into ${nb2}`);
        // side by side on one line: a clear gap, so each description stays with its slider
        const a = extent(rows[i]), b = extent(rows[j]);
        const sameLine = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > 1;
        const gap = b.left - a.right;
        if (sameLine && gap >= -1 && gap < MIN_GAP) {
          const last = rows[i].filter(([, r]) => r).pop()[0];
          problems.push(`panel ${pi}: ${last} is only ${Math.round(gap)} px before ` +
                        `${rows[j][0][0]} (reads as one)`);
        }
      }
  });
  return problems;
}"""

_JS_PANEL_HEIGHTS = """() => [...document.querySelectorAll('.nlctrl-panel')].map(
  p => Math.round(p.getBoundingClientRect().height))"""

_JS_RUN_CELL = """async ([path, index]) => {
  const app = window.jupyterapp;
  const w = (__FIND__)(path);
  w.content.activeCellIndex = index;
  await app.commands.execute('notebook:run-cell');
}""".replace("__FIND__", _JS_FIND)

_JS_CELL = """([path, index]) => {
  const w = (__FIND__)(path);
  const cell = w.content.widgets[index];
  const running = !!(cell.promptNode && cell.promptNode.textContent.includes('*'));
  return {count: cell.model.executionCount, running, outputs: cell.model.outputs.toJSON(),
          status: w.sessionContext.session.kernel.status};
}""".replace("__FIND__", _JS_FIND)

# the feedback box of a check as the student sees it: its words and its colour
_JS_FEEDBACK = """(cellEl) => {
  const box = cellEl.querySelector('.jp-OutputArea-output [role=status]');
  if (!box) return null;
  return {text: box.innerText, border: getComputedStyle(box).borderLeftColor};
}"""
