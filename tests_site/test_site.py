"""The book as a reader sees it, in headless Chromium with no network but loopback.

Every page loads without reaching outside, its maths is typeset (no raw ``$...$`` or
``\\(`` left), its images load, its internal links resolve, the search finds
"backstepping", and every notebook page carries launch links built as environment.md
documents them. Screenshots go to ``build/browser/site/``.
"""

import re
import urllib.parse

import pytest

from conftest import SITE
from nlctrl_helpers.tools.publish import NOTES_ORDER, launch_links

PAGES = [f"{stem}.html" for stem, _ in NOTES_ORDER]
PAGES += ["index.html", "errata.html", "beyond.html", "api.html"]
RAW_MATH = re.compile(r"\$[^$\s][^$\n]*\$|\\\(|\\\[|\\begin\{")


def _canonical(url):
    """A URL with its query decoded and sorted (``%3A//`` and ``%3A%2F%2F`` are the same)."""
    parts = urllib.parse.urlsplit(url)
    return (
        parts.scheme,
        parts.netloc,
        parts.path,
        tuple(sorted(urllib.parse.parse_qsl(parts.query))),
    )


def _open(page, url):
    response = page.goto(url, wait_until="load")
    assert response is not None and response.ok, f"{url}: {response and response.status}"
    page.wait_for_function(
        "() => !window.MathJax || (MathJax.startup && MathJax.startup.promise)", timeout=30_000
    )
    page.evaluate("() => window.MathJax ? MathJax.startup.promise : null")
    return response


@pytest.mark.parametrize("name", PAGES)
def test_page_loads_offline_with_maths_and_images(site, page, shots, name):
    _open(page, f"{site}/{name}")
    assert not page.outside_requests, f"{name} tried to reach: {page.outside_requests[:5]}"
    text = page.evaluate(
        """() => {
        const clone = document.querySelector('main') || document.body;
        return Array.from(clone.querySelectorAll('*'))
          .filter(e => !e.closest('mjx-container, pre, code, .highlight, script, style'))
          .map(e => Array.from(e.childNodes).filter(n => n.nodeType === 3)
                    .map(n => n.textContent).join(''))
          .join('\\n');
        }"""
    )
    raw = RAW_MATH.findall(text)
    assert not raw, f"{name}: maths left untypeset: {raw[:5]}"
    if name.startswith(("0", "errata")) and name != "00_start_here.html":
        assert page.locator("mjx-container").count() > 0, f"{name}: no typeset maths at all"
    broken = page.evaluate(
        "() => Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
        ".map(i => i.src)"
    )
    assert not broken, f"{name}: images that did not load: {broken[:5]}"
    page.screenshot(path=str(shots / name.replace(".html", ".png")))


@pytest.mark.parametrize("name", PAGES)
def test_internal_links_resolve(site, page, name):
    _open(page, f"{site}/{name}")
    hrefs = page.evaluate("() => Array.from(document.querySelectorAll('a[href]')).map(a => a.href)")
    internal = sorted({h.split("#")[0] for h in hrefs if h.startswith(site)})
    assert len(internal) >= 3, f"{name}: hardly any navigation links: {internal}"
    for url in internal:
        path = urllib.parse.urlparse(url).path.lstrip("/") or "index.html"
        target = SITE / urllib.parse.unquote(path)
        if target.is_dir():
            target = target / "index.html"
        assert target.exists(), f"{name} links to a missing page: {url}"
    anchors = [h for h in hrefs if h.startswith(site + "/" + name + "#")]
    for href in anchors[:50]:
        frag = urllib.parse.unquote(href.split("#", 1)[1])
        if frag:
            assert page.locator(f"[id='{frag}']").count() == 1, f"{name}: no anchor #{frag}"


def test_navigation_is_in_the_notes_order(site, page):
    _open(page, f"{site}/index.html")
    nav = page.evaluate(
        "() => Array.from(document.querySelectorAll('nav.bd-links a.reference.internal'))"
        ".map(a => a.getAttribute('href'))"
    )
    stems = [h.split(".html")[0] for h in nav if h.endswith(".html")]
    expected = [stem for stem, _ in NOTES_ORDER]
    assert [s for s in stems if s in expected] == expected, stems


def test_search_finds_backstepping(site, page, shots):
    _open(page, f"{site}/search.html?q=backstepping")
    page.wait_for_selector("#search-results li", timeout=30_000)
    results = page.evaluate(
        "() => Array.from(document.querySelectorAll('#search-results li a'))"
        ".map(a => a.getAttribute('href'))"
    )
    assert any(r.startswith("05_backstepping.html") for r in results), results
    page.screenshot(path=str(shots / "search-backstepping.png"))
    assert not page.outside_requests, page.outside_requests[:5]


@pytest.mark.parametrize("stem", [stem for stem, _ in NOTES_ORDER])
def test_launch_links_point_at_the_notebook(site, page, build_report, stem):
    cfg = build_report["launch"]
    expected = launch_links(
        f"notebooks/{stem}.ipynb",
        repo_url=cfg["repo_url"],
        branch=cfg["branch"],
        hub_url=cfg["hub_url"],
    )
    _open(page, f"{site}/{stem}.html")
    hrefs = {
        _canonical(h) for h in page.evaluate("() => Array.from(document.links).map(a => a.href)")
    }
    for kind, url in expected.items():
        assert _canonical(url) in hrefs, f"{stem}: no {kind} launch link {url}"
    assert ("jupyterhub" in expected) == bool(cfg["hub_url"])


def test_panels_are_pictures_with_a_note(site, page):
    _open(page, f"{site}/05_backstepping.html")
    assert page.locator("img").count() >= 3
    assert "initial state" in page.inner_text("main")
    # set-up and check cells are collapsed: their sources are inside closed <details>
    assert page.locator("details.hide-input, details.above-input").count() >= 1
