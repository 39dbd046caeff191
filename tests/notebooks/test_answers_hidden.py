r"""No exercise's answer appears in a notebook before the cell that checks it.

For every course notebook: each exercise check cell (``nb.check_<name>(...)``, where
``check_<name>`` comes from the folder's ``exercises`` module) is found, the check's
expected answer is listed in the printed forms its checker accepts
(:func:`nlctrl_helpers.grading.checks.expected_forms`: ``str``/LaTeX of an expression,
a number to 2, 3 and 4 significant figures, a matrix, a reference function's ``return``
expression, the text of a correct option), and none of these forms may occur in the
Markdown, the code or (after Run All in a real kernel) the outputs of any cell above
that check cell (the outputs: see
:func:`no_answer_in_the_outputs_above_its_check`, which each notebook's module runs).

How forms are matched:

* numbers as whole number tokens, sign ignored (``0.73`` does not match ``10.735``);
  text without whitespace and without LaTeX's braces, ``\left``/``\right`` and spacing
  commands (``-k*x - x**3`` matches ``-k*x-x**3``, ``a_{2} - 1`` matches ``a_2 - 1``),
  case-blind;
* trivial forms are skipped, since they occur everywhere: single characters (digits,
  one-letter symbols) and the numbers 0, 1 and 2 in any spelling (``1.0``, ``-2``);
* the options of a choice question are not searched: they are the course's vocabulary
  (``exponentially stable`` is a definition used all through notebook 04), so finding one
  says nothing; a give-away there is a sentence tying the exercise's system to its answer,
  which a string search cannot tell apart (the notebook review has to catch those);
* in *outputs*, small whole numbers (below 100) are not searched: outputs print counts
  (iterations, steps, sizes) that vary with the BLAS kernel and the release, so a
  horizon of 11 would "appear" on one machine and not on another; they are still
  searched in the Markdown and the code;
* notebooks without a course folder (the toolkit notebook 08) have no exercise checks.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import re
import textwrap

import pytest
from kernel import ROOT

from nlctrl_helpers.grading.checks import AnswerCheck, expected_forms

NOTEBOOKS = sorted(
    p
    for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")
    if "from nlctrl_helpers.course import nb" in p.read_text(encoding="utf-8")
)
IMPORT = re.compile(r"from\s+nlctrl_helpers\.course\s+import\s+(nb\w+)\s+as\s+nb\b")
CHECK_CALL = re.compile(r"\bnb\.(check_\w+)\s*\(")
NUMBER = re.compile(r"-?\d+(\.\d+)?([eE][-+]?\d+)?")


# ------------------------------------------------------------------------- the exercises
def course_folder(nb):
    """The course folder the notebook imports as ``nb``."""
    for cell in nb.cells:
        match = IMPORT.search(cell.source) if cell.cell_type == "code" else None
        if match:
            return importlib.import_module(f"nlctrl_helpers.course.{match.group(1)}")
    raise AssertionError("the notebook imports no course folder as nb")


def exercise_names(folder) -> set[str]:
    """The ``check_*`` names the folder exports from its ``exercises`` module."""
    return {n for n in folder._EXPORTS.get(".exercises", []) if n.startswith("check_")}


def resolve_check(folder, name: str) -> AnswerCheck:
    """The :class:`AnswerCheck` behind ``folder.<name>``.

    Either the check itself (``check_x = make_*_check(...)``) or a wrapper function
    whose body calls a zero-argument builder's result, ``return _builder()(answer)``.
    """
    obj = getattr(folder, name)
    if isinstance(obj, AnswerCheck):
        return obj
    tree = ast.parse(textwrap.dedent(inspect.getsource(obj)))
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Call)
            and isinstance(node.func.func, ast.Name)
            and not node.func.args
            and not node.func.keywords
        ):
            made = obj.__globals__[node.func.func.id]()
            if isinstance(made, AnswerCheck):
                return made
    raise AssertionError(
        f"{name}: no AnswerCheck found; define it as `{name} = make_*_check(...)` or as a "
        "function `return _builder()(answer)`"
    )


def first_check_cells(nb, folder) -> dict[str, int]:
    """Exercise check name -> index of the first cell that calls it."""
    exercises = exercise_names(folder)
    first: dict[str, int] = {}
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            for name in CHECK_CALL.findall(cell.source):
                if name in exercises:
                    first.setdefault(name, index)
    return first


# ------------------------------------------------------------------------- the matching
def _is_number(form: str) -> bool:
    return NUMBER.fullmatch(form) is not None


def trivial(form: str) -> bool:
    """Single characters and the numbers 0, 1, 2 occur everywhere: not searched."""
    squeezed = "".join(form.split())
    if len(squeezed) <= 1:
        return True
    return _is_number(squeezed) and float(squeezed) in (0.0, 1.0, 2.0, -1.0, -2.0)


def _small_integer(form: str) -> bool:
    squeezed = "".join(form.split())
    return _is_number(squeezed) and float(squeezed).is_integer() and abs(float(squeezed)) < 100


LATEX_NOISE = re.compile(r"\\left|\\right|\\[,;!]|[{}\s]")


def _squeeze(text: str) -> str:
    """Drop whitespace and LaTeX's grouping and spacing: ``a_{2} - 1`` -> ``a_2-1``."""
    return LATEX_NOISE.sub("", text).casefold()


def occurs(form: str, text: str) -> bool:
    """Whether ``form`` occurs in ``text`` (see the module docstring)."""
    if _is_number(form):
        magnitude = re.escape(form.lstrip("-"))
        return re.search(rf"(?<![\w.]){magnitude}(?![\w]|\.\d)", text) is not None
    return _squeeze(form) in _squeeze(text)


def lists_every_option(check: AnswerCheck, text: str) -> bool:
    options = getattr(check._judge, "options", None)
    return bool(options) and all(_squeeze(o) in _squeeze(text) for o in options)


def give_aways(nb, folder, outputs=None) -> list[str]:
    """Every (exercise, form, cell) where an answer shows before its check cell.

    ``outputs(index)`` gives a cell's output text (None: look at sources only).
    """
    found = []
    for name, check_index in sorted(first_check_cells(nb, folder).items()):
        check = resolve_check(folder, name)
        if getattr(check._judge, "options", None):
            continue  # a choice question: its options are vocabulary (module docstring)
        forms = [f for f in expected_forms(check) if not trivial(f)]
        for index in range(check_index):
            cell = nb.cells[index]
            texts = {f"{cell.cell_type} of": cell.source}
            if outputs is not None and cell.cell_type == "code":
                texts = {"output of": outputs(index)}
            for where, text in texts.items():
                if lists_every_option(check, text):
                    continue
                for form in forms:
                    if where == "output of" and _small_integer(form):
                        continue  # counts in outputs vary by machine (module docstring)
                    if occurs(form, text):
                        found.append(
                            f"{name} (cell {check_index}): {form!r} in the {where} cell {index}"
                        )
    return found


# ------------------------------------------------------------------------- the tests
@pytest.fixture(scope="module", params=NOTEBOOKS, ids=lambda p: p.stem)
def notebook(request):
    import nbformat

    nb = nbformat.read(request.param, as_version=4)
    return request.param, nb, course_folder(nb)


def test_matching_rules_find_what_they_should():
    assert occurs("0.73", "the gain is 0.73.") and occurs("0.73", "$k = -0.73$")
    assert not occurs("0.73", "10.735") and not occurs("0.73", "0.731")
    assert occurs("-k*x - x**3", "phi = -k * x -x**3") and occurs("Stable", "it is stable")
    assert occurs(r"a_{2} - 1", r"$\theta_2^* = a_2 - 1$")
    assert occurs(r"\left(1 - \gamma\right)^{2}", r"$V_{k+1} = (1-\gamma)^2 V_k$")
    assert trivial("1.0") and trivial("-2") and trivial("x") and trivial("7")
    assert not trivial("12") and not trivial("0.5") and not trivial("x1")
    assert _small_integer("11") and _small_integer("-7.0") and not _small_integer("0.5")
    assert not _small_integer("120")


def test_every_exercise_check_is_found_and_has_forms(notebook):
    path, nb, folder = notebook
    first = first_check_cells(nb, folder)
    assert first, f"{path.name}: no exercise check cell found"
    for name in first:
        assert expected_forms(resolve_check(folder, name)), f"{name}: no expected forms"


def test_no_answer_in_the_markdown_or_code_above_its_check(notebook):
    path, nb, folder = notebook
    found = give_aways(nb, folder)
    assert not found, f"{path.name}:\n" + "\n".join(found)


def no_answer_in_the_outputs_above_its_check(nbk):
    """The test each notebook's module imports as ``test_no_answer_in_the_outputs_...``.

    It reads the outputs of the Run All that nbval did (``nbk.nb``), in the notebook's own
    kernel session, so the notebook is not run a second time for it.
    """
    folder = course_folder(nbk.nb)
    found = give_aways(nbk.nb, folder, outputs=nbk.outputs_text)
    assert not found, f"{nbk.name}:\n" + "\n".join(found)


def test_every_notebook_module_searches_its_outputs(notebook):
    """Each notebook's questions module runs the outputs check (it needs that kernel)."""
    path, _, _ = notebook
    module = ROOT / "tests" / "notebooks" / f"test_{path.stem}.py"
    assert module.is_file(), f"{path.name} has no questions module {module.name}"
    assert (
        "test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check"
        in module.read_text(encoding="utf-8")
    ), f"{module.name} does not run no_answer_in_the_outputs_above_its_check"
