"""The course's nbval plugin, end to end: a small course run as ``make test`` runs the real one.

One pytest run (a subprocess, two xdist workers) over a tree laid out like the repository:
``notebooks/`` with three small notebooks, ``tests/notebooks/`` with the plugin's files and
two questions modules. What it shows:

* a cell that writes to stderr fails (nbval alone passes it), and so does one that raises;
* a questions module runs after its notebook's cells, in the same kernel (it reads a variable
  a cell set), and is not collected a second time on its own;
* every item of one notebook runs on one worker, in order (with cells scattered over two
  workers, the questions would not find the kernel's variables);
* when a cell fails, the questions of that notebook error, naming the cell.
"""

import pathlib
import re
import shutil
import subprocess
import sys

import nbformat

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def _notebook(path: pathlib.Path, *sources: str) -> None:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.cells = [nbformat.v4.new_markdown_cell("# a course notebook")]
    nb.cells += [nbformat.v4.new_code_cell(s) for s in sources]
    nbformat.write(nb, path)


GOOD_QUESTIONS = """
def test_reads_what_the_cells_built(nbk):
    assert nbk.value("x") == 42
    assert nbk.value("sorted(seen)") == [0, 1, 2]  # the cells ran in order, in this kernel


def test_drives_the_kernel_and_sees_the_outputs(nbk):
    nbk.run("x += 1")
    assert nbk.value("x") == 43
    assert "hello" in nbk.outputs_text(2)
"""

BROKEN_QUESTIONS = """
def test_never_gets_a_kernel(nbk):
    raise AssertionError("unreachable: the fixture fails first")
"""


def test_plugin_runs_cells_then_questions_on_one_worker(tmp_path):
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
    _notebook(notebooks / "broken.ipynb", "y = 1", "1 / 0", "y = 2")
    _notebook(notebooks / "warns.ipynb", "import sys\nprint('careful', file=sys.stderr)", "z = 3")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-p",
            "no:cacheprovider",
            "-v",
            "-n",
            "2",
            "--dist",
            "loadgroup",
            "--nbval-lax",
            "--nbval-current-env",
            "tests",
            "notebooks",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    out = proc.stdout + proc.stderr
    # (verbose lines name a cell by nbval's location, "notebooks/good::ipynb::Cell 0")
    ran = {
        nodeid.replace("::ipynb::", ".ipynb::"): (worker, outcome)
        for worker, outcome, nodeid in RESULT.findall(proc.stdout)
    }
    assert {nodeid: outcome for nodeid, (_, outcome) in ran.items()} == {
        "notebooks/broken.ipynb::Cell 0": "PASSED",
        "notebooks/broken.ipynb::Cell 1": "FAILED",  # raised
        "notebooks/broken.ipynb::Cell 2": "PASSED",
        "notebooks/good.ipynb::Cell 0": "PASSED",
        "notebooks/good.ipynb::Cell 1": "PASSED",
        "notebooks/good.ipynb::Cell 2": "PASSED",
        "notebooks/warns.ipynb::Cell 0": "FAILED",  # wrote to stderr
        "notebooks/warns.ipynb::Cell 1": "PASSED",
        "tests/notebooks/test_good.py::test_reads_what_the_cells_built": "PASSED",
        "tests/notebooks/test_good.py::test_drives_the_kernel_and_sees_the_outputs": "PASSED",
        "tests/notebooks/test_broken.py::test_never_gets_a_kernel": "ERROR",
    }, out
    for stem in ("good", "broken", "warns"):
        workers = {
            w
            for nodeid, (w, _) in ran.items()
            if f"/{stem}." in nodeid or f"test_{stem}.py" in nodeid
        }
        assert len(workers) == 1, (stem, workers)
    assert "Cell wrote to stderr" in out and "careful" in out
    assert "broken.ipynb cell 1 raised:" in out and "ZeroDivisionError" in out
    assert proc.returncode == 1, out


#: ``[gw0] PASSED notebooks/good.ipynb::Cell 0`` in pytest-xdist's verbose output
RESULT = re.compile(r"^\[(gw\d+)\] \[\s*\d+%\] (PASSED|FAILED|ERROR) (\S+(?: \d+)?)\s*$", re.M)
