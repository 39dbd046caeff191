"""What a student sees in a real kernel: figures after a panel, a cell run too early.

Each test writes a small notebook, runs it with :class:`kernel.KernelNotebook` (Run All
in a real kernel, as JupyterLab does) and looks at the outputs the front end receives.
"""

import re
import subprocess
import sys

import nbformat
import pytest
from kernel import ROOT, KernelNotebook

from nlctrl_helpers.widgets.cell_order import run_first_note
from nlctrl_helpers.widgets.panels import RERUN_NOTE

WIDGET = "application/vnd.jupyter.widget-view+json"


def _run(tmp_path, cells, files=None):
    """Run ``cells`` (sources; a ``(source, "raises")`` pair may raise) as a notebook."""
    for name, text in (files or {}).items():
        (tmp_path / name).write_text(text)
    nb = nbformat.v4.new_notebook()
    for cell in cells:
        source, raises = (cell, False) if isinstance(cell, str) else (cell[0], True)
        new = nbformat.v4.new_code_cell(source)
        if raises:
            new.metadata["tags"] = ["raises-exception"]
        nb.cells.append(new)
    path = tmp_path / "student.ipynb"
    nbformat.write(nb, path)
    nbk = KernelNotebook(path, timeout=120)
    try:
        nbk.start()
    except BaseException:
        nbk.stop()
        raise
    return nbk


PANEL = (
    "panel = Panel({'a': (1.0, 0.0, 2.0, 0.5)},\n"
    "              lambda fig: fig.add_subplot().plot([0, 1], [0, 1])[0],\n"
    "              lambda v, line: line.set_ydata([0, v['a']]), backend='ipympl')\n"
    "panel"
)
PYPLOT_FIGURE = "fig, ax = plt.subplots()\nax.plot([0, 1], [1, 0])\nplt.show()"


def test_pyplot_figures_stay_static_images_after_an_ipympl_panel(tmp_path):
    pytest.importorskip("ipympl")
    nbk = _run(
        tmp_path,
        [
            "%matplotlib inline\nimport matplotlib.pyplot as plt\n"
            "from nlctrl_helpers.widgets.panels import Panel",
            PANEL,
            PYPLOT_FIGURE,
            PYPLOT_FIGURE,
        ],
    )
    try:
        panel_outs = nbk.nb.cells[1].outputs
        assert any(WIDGET in o.get("data", {}) for o in panel_outs), "the panel has its canvas"
        for index in (2, 3):
            (out,) = nbk.nb.cells[index].outputs  # one figure, nothing else
            assert out["output_type"] == "display_data"
            assert "image/png" in out["data"] and WIDGET not in out["data"], index
        backend = nbk.value("plt.get_backend()")  # "inline" (matplotlib >= 3.9) or its module
        assert backend in ("inline", "module://matplotlib_inline.backend_inline"), backend
        # the panel's canvas still is ipympl's widget
        assert nbk.value("type(panel.fig.canvas).__module__") == "ipympl.backend_nbagg"
    finally:
        nbk.stop()


def test_panel_display_text_says_to_run_the_cell(tmp_path):
    """A reopened notebook has no widget model; the text form says what to do."""
    nbk = _run(
        tmp_path,
        ["from nlctrl_helpers.widgets.panels import Panel", PANEL.replace("ipympl", "image")],
    )
    try:
        (out,) = nbk.nb.cells[1].outputs
        text = out["data"]["text/plain"]
        assert text.startswith("<Panel a=1 (image, status: ok)>")
        assert text.splitlines()[-1] == RERUN_NOTE == "(run the cell to show the live panel)"
        assert WIDGET in out["data"] and "image/png" in out["data"]
        assert nbk.value("repr(panel)") == "<Panel a=1 (image, status: ok)>"  # repr unchanged
    finally:
        nbk.stop()


def _error(nbk, index):
    (out,) = (o for o in nbk.nb.cells[index].outputs if o["output_type"] == "error")
    return out["ename"], out["evalue"]


def test_cell_run_before_its_set_up_says_run_the_cells_above(tmp_path):
    nbk = _run(
        tmp_path,
        [
            "from nlctrl_helpers.course import nb05_backstepping as nb",
            ("print(x0)", "raises"),
            ("def f():\n    return eta0 + 1\n\nf()", "raises"),
            ("import libmod\nlibmod.broken()", "raises"),  # a library's own NameError
            ("1 / 0", "raises"),
            ("nb.check_virtual_control(undefined_answer)", "raises"),
            "x0 = 1.5\nprint(x0)",  # the kernel goes on as usual
        ],
        files={"libmod.py": "def broken():\n    return missing_in_library\n"},
    )
    try:
        assert _error(nbk, 1) == ("NameError", f"name 'x0' is not defined. {run_first_note('x0')}")
        assert _error(nbk, 2)[1].endswith(run_first_note("eta0"))
        assert _error(nbk, 3) == ("NameError", "name 'missing_in_library' is not defined")
        assert _error(nbk, 4) == ("ZeroDivisionError", "division by zero")
        assert _error(nbk, 5)[1].endswith(run_first_note("undefined_answer"))
        assert "Run > Run All Cells" in run_first_note("x0")
        (out,) = nbk.nb.cells[6].outputs
        assert out["text"] == "1.5\n"
        # the traceback still names the error and points at the cell's line
        (err,) = (o for o in nbk.nb.cells[1].outputs if o["output_type"] == "error")
        plain = [re.sub(r"\x1b\[[0-9;]*m", "", line) for line in err["traceback"]]
        assert any("print(x0)" in line for line in plain)  # (colours split tokens on 8.x)
    finally:
        nbk.stop()


def test_guard_does_nothing_in_plain_python():
    code = (
        "import sys\n"
        "import nlctrl_helpers.course.nb05_backstepping\n"
        "from nlctrl_helpers.widgets.cell_order import install_cell_order_guard\n"
        "print(install_cell_order_guard(), 'IPython' in sys.modules)\n"
        "x0\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert proc.stdout == "False False\n"
    assert proc.stderr.rstrip().endswith("NameError: name 'x0' is not defined")
