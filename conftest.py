"""pytest's set-up for the whole repository: the course's nbval plugin.

``tests/notebooks/nbval_course.py`` says what it adds to ``pytest --nbval-lax``: a cell that
writes to stderr fails, a notebook's test module runs after its cells in the same kernel,
and every item of one notebook runs on one xdist worker.
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "tests" / "notebooks"))

pytest_plugins = ["nbval_course"]
