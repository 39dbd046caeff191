"""The package layout's import rules, read from every file's imports with ``ast``.

- ``core`` imports only ``core`` (and never ipywidgets, ipympl or IPython, not even
  inside a function);
- ``widgets`` and ``grading`` never import ``course`` (or ``tools``);
- no course folder imports another course folder;
- a notebook imports only its own course folder, ``core``, ``widgets``, ``grading`` and
  the top-level ``nlctrl_helpers``;
- each course folder is imported by its own notebooks (course + solutions) and by
  tests, benchmarks and browser tests only, and its notebooks do import it.

String constants that are a module path (``"nlctrl_helpers.core.lyapunov"``, as in a
course folder's lazy ``_EXPORTS``) count as imports.
"""

import ast
import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = "nlctrl_helpers"
JUPYTER = ("ipywidgets", "ipympl", "IPython")
ROLES = ("core", "widgets", "grading", "course", "tools")
MODULE_PATH = re.compile(r"^nlctrl_helpers(\.\w+)+$")
NOTEBOOK_COURSE = re.compile(r"^(\d\d)_")


def _module_name(root, path):
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(source, module=None, is_package=False):
    """Every absolute module named by an import (or a module-path string) in ``source``."""
    tree = ast.parse(source)
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = module.split(".") if is_package else module.split(".")[:-1]
                parts = parts[: len(parts) - (node.level - 1)]
                base = ".".join(parts + ([node.module] if node.module else []))
            found.add(base)
            found |= {f"{base}.{alias.name}" for alias in node.names if alias.name != "*"}
        elif (
            isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and id(node) not in docstrings
            and MODULE_PATH.match(node.value)
        ):
            found.add(node.value)
    return found


def _notebook_source(path):
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
    code = ["".join(c["source"]) for c in cells if c["cell_type"] == "code"]
    # IPython magics and shell lines are not Python: blank them out
    return "\n".join(
        "" if line.lstrip().startswith(("%", "!")) else line
        for cell in code
        for line in cell.splitlines()
    )


def _role(name):
    """``("core", None)``, ``("course", "nb05_backstepping")``, ... or None for other modules."""
    parts = name.split(".")
    if parts[0] != PKG or len(parts) < 2 or parts[1] not in ROLES:
        return None
    if parts[1] == "course":
        return ("course", parts[2] if len(parts) > 2 else None)
    return (parts[1], None)


def _course_of_notebook(path, courses):
    match = NOTEBOOK_COURSE.match(path.name)
    return next((c for c in courses if match and c.startswith(f"nb{match.group(1)}_")), None)


def _private_reaches(path, root, name, mine):
    """``from nlctrl_helpers.<other folder>.m import _private``: shared code must be public."""
    problems = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.ImportFrom) or not (node.module or "").startswith(PKG + "."):
            continue
        folder_mine = name.rsplit(".", 1)[0] if mine else name
        folder_theirs = node.module.rsplit(".", 1)[0]
        for alias in node.names:
            private = alias.name.startswith("_") and not alias.name.startswith("__")
            if private and folder_theirs != folder_mine:
                problems.append(
                    f"{path.relative_to(root)} imports the private {alias.name} from "
                    f"{node.module}: make it a package-public name"
                )
    return problems


def layout_violations(root):
    """Return a list of rule violations for the repository (or synthetic tree) at ``root``."""
    root = pathlib.Path(root)
    pkg = root / PKG
    courses = sorted(p.name for p in (pkg / "course").iterdir() if (p / "__init__.py").exists())
    problems = []
    importers = {c: set() for c in courses}

    for path in sorted(pkg.rglob("*.py")):
        name = _module_name(root, path)
        mine = _role(name)
        for target in _imports(path.read_text(encoding="utf-8"), name, path.name == "__init__.py"):
            theirs = _role(target)
            where = f"{path.relative_to(root)} imports {target}"
            if mine and mine[0] == "core":
                if target.split(".")[0] in JUPYTER:
                    problems.append(f"{where}: core must not use Jupyter")
                elif target.startswith(PKG + ".") and (theirs is None or theirs[0] != "core"):
                    problems.append(f"{where}: core imports only core")
            if (
                mine
                and mine[0] in ("widgets", "grading")
                and theirs
                and theirs[0]
                in (
                    "course",
                    "tools",
                )
            ):
                problems.append(f"{where}: {mine[0]} must not import {theirs[0]}")
            if theirs and theirs[0] == "course" and theirs[1]:
                if mine != theirs:
                    if mine and mine[0] == "course":
                        problems.append(f"{where}: a course folder imports another course folder")
                    else:
                        problems.append(f"{where}: only its notebooks and tests import a course")

        problems += _private_reaches(path, root, name, mine)

    others = [root / d for d in ("tests", "benchmarks", "tests_browser")]
    for path in sorted(p for d in others if d.exists() for p in d.rglob("*.py")):
        for target in _imports(path.read_text(encoding="utf-8")):
            theirs = _role(target)
            if theirs and theirs[0] == "course" and theirs[1]:
                importers[theirs[1]].add("tests")

    notebooks = sorted(
        p for p in (root / "notebooks").rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts
    )
    for path in notebooks:
        own = _course_of_notebook(path, courses)
        for target in _imports(_notebook_source(path)):
            if not (target == PKG or target.startswith(PKG + ".")):
                continue
            theirs = _role(target)
            where = f"{path.relative_to(root)} imports {target}"
            if target == PKG or (theirs and theirs[0] in ("core", "widgets", "grading")):
                continue
            if theirs == ("course", None) and own:
                continue  # `from nlctrl_helpers.course import nbNN_... as nb`
            if theirs and theirs[0] == "course" and theirs[1] == own:
                importers[own].add(path.name)
                continue
            problems.append(
                f"{where}: a notebook imports its own course folder, core, widgets, grading"
            )
        if own and not any(
            (_role(t) or (None, None))[1] == own for t in _imports(_notebook_source(path))
        ):
            problems.append(f"{path.relative_to(root)} does not import its course folder {own}")
    for course in courses:
        if not importers[course] - {"tests"}:
            problems.append(f"course folder {course} is imported by no notebook")
    return problems


def test_the_repository_follows_the_layout_rules():
    problems = layout_violations(ROOT)
    assert not problems, "\n".join(problems)


def _write(root, rel, text):
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


def _notebook(*sources):
    cells = [{"cell_type": "code", "source": s, "metadata": {}, "outputs": []} for s in sources]
    return json.dumps({"cells": cells, "metadata": {}, "nbformat": 4, "nbformat_minor": 5})


@pytest.fixture
def tree(tmp_path):
    """A tiny repository that follows every rule."""
    for rel in ("core/__init__.py", "widgets/__init__.py", "grading/__init__.py"):
        _write(tmp_path / PKG, rel, "")
    _write(tmp_path / PKG, "__init__.py", "")
    _write(tmp_path / PKG, "core/sim.py", "import numpy\n")
    _write(tmp_path / PKG, "widgets/panel.py", "from nlctrl_helpers.core import sim\n")
    _write(tmp_path / PKG, "course/__init__.py", "")
    for nb in ("nb01_one", "nb02_two"):
        _write(tmp_path / PKG, f"course/{nb}/__init__.py", "from . import model\n")
        _write(tmp_path / PKG, f"course/{nb}/model.py", "from ...core.sim import numpy\n")
    _write(
        tmp_path,
        "notebooks/01_one.ipynb",
        _notebook("%matplotlib inline\nfrom nlctrl_helpers.course import nb01_one as nb"),
    )
    _write(
        tmp_path,
        "notebooks/02_two.ipynb",
        _notebook("from nlctrl_helpers.course.nb02_two import model"),
    )
    _write(tmp_path, "tests/test_model.py", "from nlctrl_helpers.course.nb01_one import model\n")
    return tmp_path


def test_a_tree_that_follows_the_rules_passes(tree):
    assert layout_violations(tree) == []


@pytest.mark.parametrize(
    ("rel", "text", "message"),
    [
        (f"{PKG}/core/bad.py", "def f():\n    import ipywidgets\n", "core must not use Jupyter"),
        (f"{PKG}/core/bad.py", "from ..widgets import panel\n", "core imports only core"),
        (
            f"{PKG}/core/bad.py",
            'MOD = "nlctrl_helpers.course.nb01_one.model"\n',
            "core imports only core",
        ),
        (
            f"{PKG}/widgets/bad.py",
            "from nlctrl_helpers.course.nb01_one import model\n",
            "widgets must not import course",
        ),
        (
            f"{PKG}/grading/bad.py",
            "import nlctrl_helpers.course.nb02_two\n",
            "grading must not import course",
        ),
        (
            f"{PKG}/course/nb02_two/bad.py",
            "from ..nb01_one import model\n",
            "imports another course folder",
        ),
        (
            "notebooks/02_two.ipynb",
            _notebook("from nlctrl_helpers.course.nb01_one import model"),
            "a notebook imports its own",
        ),
        (
            f"{PKG}/widgets/bad.py",
            "from nlctrl_helpers.core.systems import _secret\n",
            "imports the private _secret",
        ),
        (
            "notebooks/01_one.ipynb",
            _notebook("import numpy"),
            "does not import its course folder nb01_one",
        ),
    ],
)
def test_each_rule_can_fail(tree, rel, text, message):
    _write(tree, rel, text)
    problems = layout_violations(tree)
    assert any(message in p for p in problems), problems
