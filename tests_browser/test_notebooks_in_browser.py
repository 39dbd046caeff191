"""Every course notebook in a real JupyterLab: the smoke test CI runs (make test-browser).

The student's view, checked strictly (page = kernel = defaults, layout at three screens,
a scripted walkthrough), is in test_student_view.py (make test-student-view).

Run All without errors, then the main panel
responds to the keyboard and to a drag, and really repaints.
"""

import pathlib

import pytest
from labdriver import ROOT, NotebookPage


@pytest.fixture()
def page(browser):
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    pg = context.new_page()
    yield pg
    context.close()


NOTEBOOKS = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_runs_and_its_panel_repaints(lab, page, screenshots, name):
    nb = NotebookPage(page, lab, name).open()
    try:
        _run_and_move_the_panel(nb, page, screenshots, name)
    finally:
        nb.shutdown()


def _run_and_move_the_panel(nb, page, screenshots, name):
    state = nb.run_all()
    stem = pathlib.Path(name).stem
    page.screenshot(path=str(screenshots / f"{stem}.png"), full_page=False)
    assert not state["errors"], state["errors"]
    assert state["pending"] == 0 and state["status"] == "idle", state

    panel = nb.panel(0)
    assert "update failed" not in nb.status_text(panel)
    before = nb.fingerprint(panel)
    assert before != "none", "the panel shows no canvas or image"

    nb.press_slider(panel, "ArrowRight")
    nb.press_slider(panel, "ArrowRight")
    assert nb.wait_for_change(panel, before), "the plot did not change after a key press"
    after_keys = nb.fingerprint(panel)

    nb.drag_slider(panel, dx=60)
    assert nb.wait_for_change(panel, after_keys), "the plot did not change after a drag"
    panel.screenshot(path=str(screenshots / f"{stem}-panel.png"))
    # the repainted figure still has its axes and labels, not only the changed lines
    assert nb.ink_fraction(panel) > 0.005, "the figure lost its background after redraws"
    status = nb.status_text(panel)
    assert "update failed" not in status and "Traceback" not in status, status
