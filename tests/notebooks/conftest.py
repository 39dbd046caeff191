"""One kernel per notebook test module, shared by its tests (see kernel.py).

A module ``tests/notebooks/test_<stem>.py`` (``test_05_backstepping.py``) runs notebook
``<stem>`` once: ``nbk = notebook_fixture("notebooks/05_backstepping.ipynb")`` at module
level, then every test takes ``nbk`` and asks the kernel (``nbk.value(...)``,
``nbk.run(...)``). Run All errors and warnings fail the fixture, so every test of the
module fails with the cell named. ``test_run_all.py`` skips notebooks that have a module.
"""

import sys

import pytest

sys.path.insert(0, __import__("os").path.dirname(__file__))

from kernel import ROOT, KernelNotebook  # noqa: E402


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
