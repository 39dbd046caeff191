"""How pytest runs the course notebooks: nbval, plus the course's rules (a pytest plugin).

``pytest --nbval-lax notebooks/05_backstepping.ipynb`` executes the notebook with nbval, one
test item per code cell, in one kernel, in order (Run All). The root ``conftest.py`` loads
this plugin, which adds what the course asks of a notebook run:

* **stderr fails a cell.** nbval fails a cell that raises; a cell that writes to stderr
  (a warning, a logged error) fails here too, with what it wrote.
* **The kernel questions follow the cells, in the same kernel.** A notebook
  ``notebooks/<stem>.ipynb`` with a module ``tests/notebooks/test_<stem>.py`` gets that module
  as a child of its collector, after its last cell: its tests take the fixture ``nbk``
  (a :class:`kernel.KernelSession` on nbval's kernel, after Run All) and ask or drive what
  the notebook built (``nbk.value("panel.values")``, ``nbk.run("panel.set(k1=0.5)")``),
  so no assert cell stands in front of the student and the notebook runs once. Those
  modules are collected only this way: ``pytest --nbval-lax notebooks/05_backstepping.ipynb``
  (or ``make test-notebook NB=05``) runs notebook 05 and then its tests.
* **Nothing on the page depends on the machine.** Right after the cells, one more item per
  notebook, ``nothing on the page depends on the machine``, fails when an output or the
  status line of an object the notebook built (a panel's) shows a duration, a CPU or load
  figure, an iteration or thread count (:data:`MACHINE`): a reader could not reproduce it,
  and a test reading it would pass or fail by chance.
* **One notebook, one worker.** Under pytest-xdist (``make test`` runs ``-n 2 --dist
  loadgroup``), every item of one notebook (its cells and its tests) is put in one xdist
  group, so they run in order on one worker; the notebooks go first, the longest first,
  and the unit tests fill the workers around them.
"""

from __future__ import annotations

import copy
import json
import pathlib
import re

import pytest
from kernel import KernelSession, problem
from nbval.plugin import IPyNbCell, IPyNbFile

#: What the machine decides, as it would show in an output or a status line: a duration in
#: ms/us/ns, wall-clock or CPU time, a load, a count of iterations, evaluations or threads.
MACHINE = re.compile(
    r"(?<![\w.])\d+(?:\.\d+)?\s*(?-i:ms|µs|us|ns)\b"
    r"|\b(?:wall[- ]?(?:clock|time)|cpu[- ]time|elapsed|load average)\b"
    r"|\b(?:took|takes) (?:about )?\d"
    r"|\b\d+\s+(?:iterations?|it|function evaluations|threads?)\b",
    re.IGNORECASE,
)

#: Kernel code: ``{name: text}`` of every object of the toolkit with a text ``status``, and
#: the HTML its status line shows in the page (a panel's ``status_line``), if it has one (an
#: object whose ``status`` raises is skipped: that is its own tests' business).
STATUSES = """
def _nlctrl_statuses():
    found = {}
    for name, value in list(globals().items()):
        if name.startswith("_") or not str(type(value).__module__).startswith("nlctrl_helpers"):
            continue
        texts = []
        for read in (lambda: value.status, lambda: value.status_line.value):
            try:
                text = read()  # the status, then what the page shows of it (HTML)
            except Exception:
                continue
            if isinstance(text, str):
                texts.append(text)
        if texts:
            found[name] = "\\n".join(texts)
    return found
"""


def questions_module(root: pathlib.Path, notebook: pathlib.Path) -> pathlib.Path | None:
    """``tests/notebooks/test_<stem>.py`` under ``root`` for notebook ``<stem>.ipynb``, if any."""
    path = root / "tests" / "notebooks" / f"test_{notebook.stem}.py"
    return path if path.is_file() else None


def is_questions_module(root: pathlib.Path, path: pathlib.Path) -> bool:
    """Whether ``path`` is the questions module of a notebook in ``root/notebooks/``."""
    return (
        path.parent == root / "tests" / "notebooks"
        and path.name.startswith("test_")
        and (root / "notebooks" / f"{path.stem.removeprefix('test_')}.ipynb").is_file()
    )


class CourseNotebook(IPyNbFile):
    """nbval's notebook collector, with the notebook's questions module after its cells."""

    def collect(self):
        yield from super().collect()
        # before the questions, which drive the panels: this reads the page Run All left
        yield PageCheck.from_parent(self, name="nothing on the page depends on the machine")
        module = questions_module(self.config.rootpath, self.path)
        if module is not None:
            yield pytest.Module.from_parent(self, path=module)

    def after_run_all(self) -> KernelSession:
        """The kernel as Run All left it, with the notebook and the outputs nbval received.

        Fails (every test of the module then errors, naming the cell) when a cell raised
        or wrote to stderr, or did not run in this session (``-k`` picked some tests only).
        """
        if not hasattr(self, "_after"):
            self._after = self._make_session()
        if isinstance(self._after, str):
            pytest.fail(self._after, pytrace=False)
        return self._after

    def _make_session(self) -> KernelSession | str:
        name = self.path.name
        cells = [i for i in self.session.items if isinstance(i, IPyNbCell) and i.parent is self]
        ran = copy.deepcopy(self.nb)
        for item in cells:
            if item.test_outputs is None:
                return (
                    f"{name}: cell {item.cell_num} did not run in this session, so there is no "
                    f"state after Run All to ask; run the whole notebook: pytest --nbval-lax "
                    f"{self.path.relative_to(self.config.rootpath)}"
                )
            index = next(i for i, c in enumerate(self.nb.cells) if c is item.cell)
            ran.cells[index].outputs = copy.deepcopy(item.test_outputs)
            wrong = problem(item.test_outputs, may_raise=item.options["check_exception"])
            if wrong:
                return f"{name} cell {item.cell_num} {wrong}"
        if self.kernel is None or not self.kernel.is_alive():
            return f"{name}: the kernel is not running after its last cell"
        return KernelSession(self.kernel.kc, ran, name=name)


class PageCheck(pytest.Item):
    """After Run All: no output, no status line shows what the machine decides (:data:`MACHINE`)."""

    def runtest(self):
        session = self.parent.after_run_all()
        found = []
        for index, cell in enumerate(session.nb.cells):
            if cell.cell_type == "code":
                text = session.outputs_text(index)
                found += [
                    f"the output of cell {index}: {m.group()!r}" for m in MACHINE.finditer(text)
                ]
        session.run(STATUSES)
        try:
            statuses = session.value("_nlctrl_statuses()")
        finally:
            session.run("del _nlctrl_statuses")
        for name, status in statuses.items():
            if MACHINE.search(status):
                found.append(f"the status of {name}: {status!r}")
        if found:
            raise AssertionError(
                f"{session.name} shows what the machine decides (timings belong in benchmarks/):\n"
                + "\n".join(found)
            )

    def repr_failure(self, excinfo):
        return (
            str(excinfo.value)
            if excinfo.errisinstance(AssertionError)
            else super().repr_failure(excinfo)
        )

    def reportinfo(self):
        return self.path, None, f"{self.path.name}::{self.name}"


@pytest.hookimpl(wrapper=True)
def pytest_collect_file(file_path, parent):
    """nbval's collector becomes a :class:`CourseNotebook`; questions modules stay out."""
    collected = yield
    config = parent.config
    if is_questions_module(config.rootpath, file_path):
        named = {
            (config.invocation_params.dir / arg.split("::")[0]).resolve()
            for arg in config.invocation_params.args
            if not arg.startswith("-")
        }
        if file_path.resolve() in named:
            notebook = f"notebooks/{file_path.stem.removeprefix('test_')}.ipynb"
            raise pytest.UsageError(
                f"{file_path.name} asks the kernel of {notebook} after its last cell; run the "
                f"notebook and then it: pytest --nbval-lax {notebook}"
            )
        return []  # collected as a child of its notebook (module docstring)
    return [
        CourseNotebook.from_parent(parent, path=file_path) if type(c) is IPyNbFile else c
        for c in collected or []
    ]


@pytest.fixture(scope="module")
def nbk(request) -> KernelSession:
    """The kernel of the notebook this module's tests are about, after Run All (see above)."""
    notebook = request.node.getparent(CourseNotebook)
    if notebook is None:
        raise pytest.UsageError(
            f"{request.node.nodeid}: nbk is the kernel of a notebook run by nbval; run the "
            "notebook: pytest --nbval-lax notebooks/<name>.ipynb"
        )
    return notebook.after_run_all()


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    """A cell that wrote to stderr fails, as one that raised does."""
    result = yield
    if isinstance(item, IPyNbCell):
        for out in item.test_outputs or []:
            if out["output_type"] == "stream" and out.get("name") == "stderr":
                item.raise_cell_error("Cell wrote to stderr", "\n" + out["text"][:4000])
    return result


def _notebook_weight(root: pathlib.Path, path: pathlib.Path) -> int:
    """How much a notebook's run costs, roughly: its code and its questions, in characters."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    code = sum(len("".join(c["source"])) for c in nb["cells"] if c["cell_type"] == "code")
    module = questions_module(root, path)
    return code + (len(module.read_text(encoding="utf-8")) if module else 0)


def pytest_configure(config):
    # the plugin marks notebooks' items whether or not xdist runs (-p no:xdist)
    config.addinivalue_line("markers", "xdist_group(name): run on one xdist worker, in order")


def pytest_collection_modifyitems(config, items):
    """One xdist group per notebook; notebooks first, heaviest first (module docstring)."""
    weight: dict[pathlib.Path, int] = {}
    for item in items:
        notebook = item.getparent(IPyNbFile)
        if notebook is not None:
            if notebook.path not in weight:
                weight[notebook.path] = _notebook_weight(config.rootpath, notebook.path)
            item.add_marker(pytest.mark.xdist_group(notebook.path.stem))

    def order(item):
        notebook = item.getparent(IPyNbFile)
        return (0, -weight[notebook.path]) if notebook is not None else (1, 0)

    items.sort(key=order)  # stable: cells keep their order, unit tests theirs
