import pathlib

import nbformat
import pytest

from nlctrl_helpers.tools.publish import (
    NOTES_ORDER,
    WIDGET_MIME,
    build_site,
    check_site,
    errata_markdown,
    static_outputs,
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
    nb.cells = [nbformat.v4.new_markdown_cell(f"# {name} title")] + [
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
    assert {p.name for p in out.glob("*.html")} == {
        "00_start_here.html",
        "01_beyond_nominal_design.html",
        "05_backstepping.html",
        "index.html",
        "errata.html",
    }
    index = (out / "index.html").read_text()
    assert index.index("00_start_here.html") < index.index("05_backstepping.html")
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
