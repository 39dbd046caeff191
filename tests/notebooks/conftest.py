"""One kernel per notebook test module, shared by its tests (see kernel.py).

A module ``tests/notebooks/test_<stem>.py`` (``test_05_backstepping.py``) runs notebook
``<stem>`` once: ``nbk = notebook_fixture("notebooks/05_backstepping.ipynb")`` at module
level, then every test takes ``nbk`` and asks the kernel (``nbk.value(...)``,
``nbk.run(...)``). Run All errors and warnings fail the fixture, so every test of the
module fails with the cell named. ``test_run_all.py`` skips notebooks that have a module.

Every test about one notebook (its module, and ``test_answers_hidden.py``'s tests of it)
is put in one xdist group (``make notebooks`` and ``make test`` run ``--dist loadgroup``),
so they run in one worker, which executes the notebook once (:func:`kernel.after_run_all`).
Only those are grouped: the tests of ``test_run_all.py`` (a solutions notebook each) and
``test_student_view.py`` (a small notebook each), and the unit tests when ``make test``
runs them in the same session, go to whichever worker is free.
"""

import pathlib
import sys

import pytest

sys.path.insert(0, __import__("os").path.dirname(__file__))

from kernel import ROOT, KernelNotebook  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent


def _group(item) -> str | None:
    """The notebook an item of this folder is about (its stem), else None (no group)."""
    if item.path.parent != HERE:
        return None  # a unit test, when one session runs the whole suite
    module = item.path.stem
    if module.startswith("test_") and module[5:7].isdigit():
        return module[5:]
    path = getattr(getattr(item, "callspec", None), "params", {}).get("notebook")
    if module == "test_answers_hidden" and path is not None:
        return pathlib.Path(path).stem
    return None


def pytest_collection_modifyitems(items):
    for item in items:
        group = _group(item)
        if group is not None:
            item.add_marker(pytest.mark.xdist_group(group))


def notebook_fixture(relpath: str):
    """A module-scoped fixture that runs ``relpath`` (from the repository root) once."""

    @pytest.fixture(scope="module")
    def _nbk():
        nbk = KernelNotebook(ROOT / relpath).start()
        try:
            yield nbk
        finally:
            nbk.stop()

    return _nbk


def prompt(nbk, panel: str) -> str:
    """The "Try this" text that panel ``panel`` (a kernel variable) shows."""
    return nbk.value(
        f"next(w.value for w in {panel}.widget.children if 'nlctrl-prompt' in w._dom_classes)"
    )


def assert_answers_not_before(nbk, before: dict) -> None:
    """Fail if a form of an answer appears in a cell above its check (``before``: call -> forms)."""
    order = [c.source for c in nbk.nb.cells]
    for check, forms in before.items():
        at = next(i for i, src in enumerate(order) if check in src)
        earlier = "\n".join(order[:at])
        for form in forms:
            assert form not in earlier, (check, form)
