"""Every course and solutions notebook runs top to bottom: no error, no warning.

A notebook with its own module here (``test_<stem>.py``, which runs it once in a shared
kernel and then asks that kernel questions) is run there instead, not twice.
"""

import pathlib

import pytest
from kernel import ROOT, KernelNotebook

HERE = pathlib.Path(__file__).parent
OWN_MODULE = {p.stem.removeprefix("test_") for p in HERE.glob("test_[0-9]*.py")}
NOTEBOOKS = sorted(
    str(p.relative_to(ROOT))
    for p in (ROOT / "notebooks").rglob("*.ipynb")
    if ".ipynb_checkpoints" not in p.parts and p.stem not in OWN_MODULE
)


@pytest.mark.parametrize("relpath", NOTEBOOKS)
def test_runs_without_errors_or_warnings(relpath):
    nbk = KernelNotebook(ROOT / relpath)
    try:
        nbk.start()
    finally:
        nbk.stop()
