"""The course's nbval plugin, end to end: a small course run as ``make test`` runs the real one.

One pytest run (a subprocess) over a tree laid out like the repository: ``notebooks/`` with two
small notebooks, ``tests/notebooks/`` with the plugin's files and two questions modules. It
shows that:

* a cell that raises fails, and so does one that writes to stderr (nbval alone passes it);
* a questions module runs after its notebook's cells, in the same kernel (it reads what the
  cells built, in order) and is not collected a second time on its own;
* when a cell fails, the questions of that notebook error, naming the cell;
* the page check fails a notebook whose output shows a timing, and passes one that shows none.

That every item of one notebook runs on one xdist worker is shown by ``make test`` itself:
with the cells scattered over two workers, each worker would start a kernel of its own and
the cells after the first would fail on names their kernel never saw.
"""

import pathlib
import re
import shutil
import subprocess
import sys

import nbformat

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PAGE_CHECK = "nothing on the page depends on the machine"


def _notebook(path: pathlib.Path, *sources: str) -> None:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    nb.cells = [nbformat.v4.new_markdown_cell("# a course notebook")]
    nb.cells += [nbformat.v4.new_code_cell(s) for s in sources]
    nbformat.write(nb, path)


GOOD_QUESTIONS = """
def test_reads_what_the_cells_built(nbk):
    assert nbk.value("x") == 42
    assert nbk.value("seen") == [0, 1, 2]  # the cells ran in order, in this kernel


def test_drives_the_kernel_and_sees_the_outputs(nbk):
    nbk.run("x += 1")
    assert nbk.value("x") == 43
    assert "hello" in nbk.outputs_text(2)
"""

BROKEN_QUESTIONS = """
def test_never_gets_a_kernel(nbk):
    raise AssertionError("unreachable: the fixture fails first")
"""

#: ``notebooks/good.ipynb::Cell 0 PASSED`` in verbose output (a cell is named by nbval's
#: location, ``notebooks/good::ipynb::Cell 0``)
RESULT = re.compile(r"^((?:notebooks|tests)/\S+?::.*?) (PASSED|FAILED|ERROR)\b", re.M)


def test_plugin_runs_cells_then_questions_and_checks_the_page(tmp_path):
    (tmp_path / "pyproject.toml").write_text("[tool.pytest.ini_options]\n")
    shutil.copy(ROOT / "conftest.py", tmp_path / "conftest.py")
    tests = tmp_path / "tests" / "notebooks"
    tests.mkdir(parents=True)
    for name in ("kernel.py", "nbval_course.py"):
        shutil.copy(HERE / name, tests / name)
    (tests / "test_good.py").write_text(GOOD_QUESTIONS)
    (tests / "test_broken.py").write_text(BROKEN_QUESTIONS)
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    _notebook(
        notebooks / "good.ipynb",
        "seen = [0]",
        "seen.append(1)\nprint('hello')",
        "seen.append(2)\nx = 42",
    )
    _notebook(
        notebooks / "broken.ipynb",
        "y = 1",
        "1 / 0",
        "import sys\nprint('careful', file=sys.stderr)",
    )
    _notebook(
        notebooks / "timed.ipynb",
        "print('solved in 3.2 ms')",
        # a toolkit object (a panel, say) whose status line shows a timing
        "class Probe:\n    status = 'stabilised; median solve 1.1 ms per step'\n\n\n"
        "Probe.__module__ = 'nlctrl_helpers.demo'\nprobe = Probe()",
        # a panel-like object whose status is clean but whose status line adds a timing
        "class Line:\n    value = '<span>ok</span> <span>64 ms</span>'\n\n\n"
        "class Shown:\n    status = 'ok'\n    status_line = Line()\n\n\n"
        "Shown.__module__ = 'nlctrl_helpers.demo'\nshown = Shown()",
    )
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-p", "no:xdist", "-v"]
        + ["--nbval-lax", "--nbval-current-env", "tests", "notebooks"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    out = proc.stdout + proc.stderr
    ran = {
        nodeid.replace("::ipynb::", ".ipynb::"): outcome
        for nodeid, outcome in RESULT.findall(proc.stdout)
    }
    assert ran == {
        "notebooks/broken.ipynb::Cell 0": "PASSED",
        "notebooks/broken.ipynb::Cell 1": "FAILED",  # raised
        "notebooks/broken.ipynb::Cell 2": "FAILED",  # wrote to stderr
        f"notebooks/broken.ipynb::{PAGE_CHECK}": "FAILED",  # no state after Run All to read
        "tests/notebooks/test_broken.py::test_never_gets_a_kernel": "ERROR",
        "notebooks/good.ipynb::Cell 0": "PASSED",
        "notebooks/good.ipynb::Cell 1": "PASSED",
        "notebooks/good.ipynb::Cell 2": "PASSED",
        f"notebooks/good.ipynb::{PAGE_CHECK}": "PASSED",
        "tests/notebooks/test_good.py::test_reads_what_the_cells_built": "PASSED",
        "tests/notebooks/test_good.py::test_drives_the_kernel_and_sees_the_outputs": "PASSED",
        "notebooks/timed.ipynb::Cell 0": "PASSED",
        "notebooks/timed.ipynb::Cell 1": "PASSED",
        "notebooks/timed.ipynb::Cell 2": "PASSED",
        f"notebooks/timed.ipynb::{PAGE_CHECK}": "FAILED",
    }, out
    assert "the output of cell 1: '3.2 ms'" in out and "the status of probe: 'stabilised;" in out
    assert "the status of shown: 'ok\\n<span>ok</span> <span>64 ms</span>'" in out
    assert "Cell wrote to stderr" in out and "careful" in out
    assert "broken.ipynb cell 1 raised:" in out and "ZeroDivisionError" in out
    assert proc.returncode == 1, out
