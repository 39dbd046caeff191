"""Every notebook is committed clean: no outputs, python3 kernel, portable paths."""

import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").rglob("*.ipynb"))
NOTEBOOKS = [p for p in NOTEBOOKS if ".ipynb_checkpoints" not in p.parts]
IDS = [str(p.relative_to(ROOT)) for p in NOTEBOOKS]
ABSOLUTE_PATH = re.compile(r"(?<![\w.])(/home/|/Users/|/work/|/tmp/|/root/|[A-Za-z]:\\\\)")


def load(path):
    return json.loads(path.read_text(encoding="utf-8"))


def test_there_are_notebooks():
    assert any(p.name == "00_start_here.ipynb" for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_kernelspec_is_python3(path):
    assert load(path)["metadata"].get("kernelspec", {}).get("name") == "python3"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_no_outputs_or_execution_counts(path):
    for i, cell in enumerate(load(path)["cells"]):
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [], f"cell {i} has stored outputs"
            assert cell.get("execution_count") is None, f"cell {i} has an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_no_widget_state_or_stray_metadata(path):
    nb = load(path)
    assert "widgets" not in nb["metadata"]
    for i, cell in enumerate(nb["cells"]):
        meta = cell.get("metadata", {})
        assert "widgets" not in meta and "execution" not in meta, f"cell {i} metadata: {meta}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_no_absolute_paths(path):
    for i, cell in enumerate(load(path)["cells"]):
        src = "".join(cell["source"])
        assert not ABSOLUTE_PATH.search(src), f"cell {i} has an absolute path"


COURSE = [p for p in NOTEBOOKS if p.parent.name == "notebooks"]
NOTES_SECTION = re.compile(r"[Nn]otes?,? (section|sections|§)")


@pytest.mark.parametrize("path", COURSE, ids=[p.name for p in COURSE])
def test_course_notebook_opens_with_a_title_and_names_its_notes_section(path):
    cells = load(path)["cells"]
    first = "".join(cells[0]["source"])
    assert cells[0]["cell_type"] == "markdown" and first.startswith("# ")
    if path.name != "00_start_here.ipynb":
        assert NOTES_SECTION.search(first), "the first cell must name the notes section"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_no_cell_relies_on_a_trailing_semicolon(path):
    """nbval runs cells without history, where IPython's ``;`` does not silence the value.

    A cell ending in ``ax.legend();`` shows no ``Legend`` repr in JupyterLab but shows one
    under nbval, so the tests would not see what a student sees. End such a cell with
    ``plt.show()`` (or with a call that returns None, as ``show_erratum``).
    """
    for i, cell in enumerate(load(path)["cells"]):
        source = "".join(cell["source"]).rstrip()
        if cell["cell_type"] == "code" and source.endswith(";"):
            pytest.fail(f"cell {i} ends with ';': {source.splitlines()[-1]}")


#: prose about the machine a notebook ran on, which no reader can check
MACHINE_PROSE = re.compile(
    r"development machine|on some CPUs|on this machine|finishes in (?:a few|\d+) seconds"
    r"|\((?:it takes |about )?(?:a few|ten|\d+) seconds\)|\btook about\b"
    r"|\d+(?:\.\d+)? ?ms per (?:solve|step|update)",
    re.IGNORECASE,
)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_no_prose_about_the_machine(path):
    """Timings and machine talk belong in benchmarks/ (its README), not in the course."""
    for i, cell in enumerate(load(path)["cells"]):
        found = MACHINE_PROSE.search("".join(cell["source"]))
        assert found is None, f"cell {i}: {found.group()!r}"


def test_machine_prose_pattern_finds_what_it_should():
    for text in (
        "On the (busy) 2-core development machine",
        "converges on some CPUs and stops on others",
        "*Run All* (about ten seconds)",
        "took about 85 ms per solve",
        "median solve 1.1 ms per step",
    ):
        assert MACHINE_PROSE.search(text), text
    for text in ("After how many seconds does xi reach 10?", "the 50 ms sampling period"):
        assert not MACHINE_PROSE.search(text), text
