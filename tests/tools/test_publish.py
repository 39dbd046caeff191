import pathlib
import re
import urllib.parse

import nbformat
import pytest

from nlctrl_helpers.tools.publish import (
    NOTES_ORDER,
    WIDGET_MIME,
    build_site,
    check_site,
    errata_markdown,
    launch_links,
    static_outputs,
    tag_for_book,
)

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_errata_page_is_up_to_date():
    text = (ROOT / "errata.md").read_text(encoding="utf-8")
    assert text == errata_markdown(), "run: python -m nlctrl_helpers errata > errata.md"


def test_readme_links_the_errata_page():
    assert "(errata.md)" in (ROOT / "README.md").read_text()


def test_notes_order_covers_every_course_notebook():
    stems = {p.stem for p in (ROOT / "notebooks").glob("*.ipynb")}
    assert stems <= {stem for stem, _ in NOTES_ORDER}


def test_static_outputs_keeps_the_picture_and_notes_picture_less_widgets():
    nb = nbformat.v4.new_notebook()
    with_png = nbformat.v4.new_output(
        "display_data",
        data={WIDGET_MIME: {"model_id": "x"}, "image/png": "AA==", "text/plain": "P"},
    )
    bare = nbformat.v4.new_output("display_data", data={WIDGET_MIME: {"model_id": "y"}})
    text = nbformat.v4.new_output("stream", name="stdout", text="hi")
    nb.cells.append(nbformat.v4.new_code_cell("p", outputs=[with_png, bare, text]))
    nb.metadata["widgets"] = {"state": {}}
    assert static_outputs(nb) == 2
    outs = nb.cells[0].outputs
    assert set(outs[0].data) == {"image/png"}
    assert "interactive panel" in outs[1].data["text/plain"]
    assert outs[2].text == "hi"
    assert "widgets" not in nb.metadata


def _write(folder, name, sources):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(f"# {name} title\n\nwith $\\dot x = -x^3$")] + [
        nbformat.v4.new_code_cell(s) for s in sources
    ]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, folder / f"{name}.ipynb")


@pytest.fixture(scope="module")
def tiny_site(tmp_path_factory):
    course = tmp_path_factory.mktemp("course")
    _write(course, "00_start_here", ["x = 1 + 1", "assert x == 2"])
    _write(course, "01_beyond_nominal_design", ["import sys; print('oops', file=sys.stderr)"])
    _write(course, "05_backstepping", ["raise RuntimeError('broken')"])
    before = {p.name: p.read_bytes() for p in course.iterdir()}
    out = course / "site"
    report = build_site(course, out, timeout=60)
    return course, out, report, before


def test_site_has_pages_in_notes_order_and_leaves_the_course_untouched(tiny_site):
    course, out, report, before = tiny_site
    assert {p.name for p in out.glob("*.html")} >= {
        "00_start_here.html",
        "01_beyond_nominal_design.html",
        "05_backstepping.html",
        "index.html",
        "errata.html",
        "search.html",
    }
    assert not (out / "06_wheeled_robot.html").exists()
    # the report lists the pages it built: the notebooks plus errata, beyond and api
    assert {p.name for p in report.pages} >= {"api.html", "beyond.html", "errata.html"}
    index = (out / "index.html").read_text()
    assert index.index('href="00_start_here.html"') < index.index('href="05_backstepping.html"')
    assert "00_start_here title" in index
    assert {p.name: p.read_bytes() for p in course.glob("*.ipynb")} == {
        k: v for k, v in before.items() if k.endswith(".ipynb")
    }


def test_check_site_reports_errors_and_stderr(tiny_site):
    course, out, _, _ = tiny_site
    problems = " | ".join(check_site(course, out).problems)
    assert "05_backstepping" in problems and "RuntimeError" in problems
    assert "01_beyond_nominal_design" in problems and "stderr" in problems
    assert "00_start_here" not in problems


def test_check_site_notices_a_missing_page(tiny_site):
    course, out, _, _ = tiny_site
    _write(course, "06_wheeled_robot", ["pass"])
    try:
        assert "missing page: 06_wheeled_robot.html" in check_site(course, out).problems
    finally:
        (course / "06_wheeled_robot.ipynb").unlink()


def test_book_is_offline_and_collapses_the_checks(tiny_site):
    _, out, _, _ = tiny_site
    page = (out / "00_start_here.html").read_text()
    assert (out / "_static" / "mathjax" / "tex-chtml.js").exists()
    assert "_static/mathjax/tex-chtml.js" in page
    assert not re.search(r'src="https?://', page), "a page loads a script from the network"
    assert "hide-input" in page or "above-input" in page  # the first (set-up) cell, collapsed
    assert "hide-cell" in page or "tag_hide-cell" in page  # the assert cell, collapsed


def test_tag_for_book_collapses_setup_and_assert_only_cells():
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("# t"),
        nbformat.v4.new_code_cell("import numpy as np"),
        nbformat.v4.new_code_cell("x = 2\nassert x == 2"),  # computes: stays open
        nbformat.v4.new_code_cell("assert np.isclose(\n    x, 2\n)  # the check"),
    ]
    assert tag_for_book(nb) == {"hide-input": 1, "hide-cell": 1}
    assert [c.metadata.get("tags") for c in nb.cells[1:]] == [["hide-input"], None, ["hide-cell"]]
    assert tag_for_book(nb) == {"hide-input": 0, "hide-cell": 0}  # idempotent


def test_static_outputs_adds_the_live_note_after_a_picture():
    nb = nbformat.v4.new_notebook()
    out = nbformat.v4.new_output("display_data", data={WIDGET_MIME: {}, "image/png": "AA=="})
    nb.cells.append(nbformat.v4.new_code_cell("panel", outputs=[out]))
    static_outputs(nb, live_note=True)
    assert [o.data.get("text/markdown", "")[:4] for o in nb.cells[0].outputs] == ["", "*The"]


def test_launch_links_follow_the_documented_patterns():
    links = launch_links(
        "notebooks/06_wheeled_robot.ipynb",
        repo_url="https://github.com/uni/nlctrl",
        branch="s2",
        hub_url="https://hub.uni.edu/",
    )
    assert links["binder"] == (
        "https://mybinder.org/v2/gh/uni/nlctrl/s2?urlpath=lab/tree/notebooks/06_wheeled_robot.ipynb"
    )
    assert links["colab"] == (
        "https://colab.research.google.com/github/uni/nlctrl/blob/s2/notebooks/06_wheeled_robot.ipynb"
    )
    hub = urllib.parse.urlparse(links["jupyterhub"])
    assert (hub.scheme, hub.netloc) == ("https", "hub.uni.edu")
    assert hub.path == "/hub/user-redirect/git-pull"
    assert urllib.parse.parse_qs(hub.query) == {
        "repo": ["https://github.com/uni/nlctrl"],
        "urlpath": ["lab/tree/nlctrl/notebooks/06_wheeled_robot.ipynb"],
        "branch": ["s2"],
    }
    env_md = (ROOT / "environment.md").read_text()
    assert "/hub/user-redirect/git-pull?repo=" in env_md and "/v2/gh/" in env_md
    assert "jupyterhub" not in launch_links("notebooks/a.ipynb", repo_url="https://github.com/u/r")
    with pytest.raises(ValueError, match="repo_url must look like https://github.com"):
        launch_links("notebooks/a.ipynb", repo_url="git@github.com:u/r.git")
    with pytest.raises(ValueError, match="notebook must be a relative path"):
        launch_links("/abs/a.ipynb", repo_url="https://github.com/u/r")


def test_readme_images_exist():
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", (ROOT / "README.md").read_text())
    assert "docs/screenshots/book.png" in images and "docs/screenshots/panel.png" in images
    for path in images:
        assert (ROOT / path).is_file(), path
