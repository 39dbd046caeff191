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
  return 'none';
}"""

# measure one slider-to-repaint latency: arm a frame loop, then the caller presses a key
_JS_ARM = """(el) => {
  const fp = __FINGERPRINT__;
  const start = fp(el);
  window.__nlctrl_lat = {t0: null, t1: null};
  const handle = el.closest('.nlctrl-panel').querySelector('.nlctrl-slider .noUi-handle');
  handle.addEventListener('keydown', () => { window.__nlctrl_lat.t0 = performance.now(); },
                          {once: true, capture: true});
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

    def measure_latency(self, panel, key: str) -> float | None:
        """Milliseconds from a key press on the first slider to the figure repainting."""
        self.figure(panel).evaluate(_JS_ARM)
        self.press_slider(panel, key)
        deadline = time.time() + 10
        while time.time() < deadline:
            lat = self.page.evaluate("() => window.__nlctrl_lat")
            if lat["t1"] is not None and lat["t0"] is not None:
                return lat["t1"] - lat["t0"]
            time.sleep(0.02)
        return None
