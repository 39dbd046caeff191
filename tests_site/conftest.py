"""Fixtures of the book's browser test: the built site served on loopback, Chromium, screenshots."""

import functools
import http.server
import json
import pathlib
import sys
import threading

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests_browser"))

from labdriver import chromium, free_port  # noqa: E402

SITE = ROOT / "build" / "html"
SHOTS = ROOT / "build" / "browser" / "site"


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="session")
def site():
    if not (SITE / "index.html").exists():
        pytest.fail("build/html/index.html is missing: run `make html` first (make test-site does)")
    port = free_port()
    handler = functools.partial(_Quiet, directory=str(SITE))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.shutdown()
        server.server_close()


@pytest.fixture(scope="session")
def build_report():
    return json.loads((SITE / "build-report.json").read_text())


@pytest.fixture(scope="session")
def browser():
    with chromium() as b:
        yield b


@pytest.fixture()
def page(browser):
    """A page that may reach only the loopback server: any other request is refused and recorded."""
    context = browser.new_context(viewport={"width": 1366, "height": 768})
    outside = []

    def route(r):
        if r.request.url.startswith(("http://127.0.0.1", "data:", "blob:")):
            r.continue_()
        else:
            outside.append(r.request.url)
            r.abort()

    context.route("**/*", route)
    pg = context.new_page()
    pg.outside_requests = outside
    yield pg
    context.close()


@pytest.fixture(scope="session")
def shots():
    SHOTS.mkdir(parents=True, exist_ok=True)
    return SHOTS
