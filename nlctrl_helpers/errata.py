"""The errata of the course notes, and where the notebooks go beyond them.

This module is the shared engine; the rows live with the notebook that shows them,
in ``nlctrl_helpers/course/nbNN_<topic>/errata.py``, each defining ``ERRATA``: a list
of :class:`Erratum`. A row is of one of two kinds:

* ``kind="erratum"``: the notes are *wrong* (a false equation, sign, index, or a
  claim their argument does not give). Its test
  (``tests/course/test_nbNN_errata.py::test_erratum_<slug>``) states the printed claim and
  the corrected one as two callables and shows the printed one false and the
  corrected one true on a concrete case; a meta-test swaps them for every row.
* ``kind="beyond"``: the notes are right but stop short (e.g. stability is
  proved; convergence needs LaSalle). Its test (``test_beyond_<slug>``) checks
  that the notes' statement holds and proves the further result.

Every row carries a one-line ``verdict``: why it is of its kind.

Notebooks show a row with :func:`show_erratum` (an "Erratum" or a "Beyond the
notes" box); a lecturer prints the lists with :func:`errata_table` (Markdown) or
reads the rendered errata page.

Examples
--------
>>> from nlctrl_helpers import errata
>>> row = errata.get("4.6.1-nu")
>>> row.section
'4.6.1'
>>> len(errata.all_errata()) >= 10
True
"""

from __future__ import annotations

import html
import importlib
import importlib.util
import pkgutil
from dataclasses import dataclass
from functools import cache

__all__ = [
    "Erratum",
    "all_errata",
    "errata",
    "get",
    "for_section",
    "show_erratum",
    "errata_table",
]


@dataclass(frozen=True)
class Erratum:
    """One mistake in the course notes and its verified correction.

    Parameters
    ----------
    id : str
        Stable identifier, ``"<section>-<short name>"`` (e.g. ``"4.6.1-nu"``).
    section : str
        Notes section (e.g. ``"4.6.1"``).
    location : str
        Where in the section (equation number, theorem, sentence).
    notes_say : str
        What the notes write (Markdown with LaTeX).
    correction : str
        The corrected statement (Markdown with LaTeX).
    why : str
        One or two sentences of reasoning.
    category : str
        ``"typo"``, ``"sign"``, ``"index"``, ``"claim"`` (stronger than the
        proof) or ``"derivation"`` for an erratum; ``"further"`` (a stronger or
        more precise result than the notes state) for a beyond row.
    notebook : str
        Notebook that shows the box.
    kind : str
        ``"erratum"`` (the notes are wrong) or ``"beyond"`` (the notes are right
        and the row goes further).
    verdict : str
        One line: why the row is of its kind.

    Examples
    --------
    >>> Erratum("9.9-x", "9.9", "eq. (1)", "$a=b$", "$a=-b$", "sign flip", "sign", "nb").slug
    'e9_9_x'
    """

    id: str
    section: str
    location: str
    notes_say: str
    correction: str
    why: str
    category: str
    notebook: str
    kind: str = "erratum"
    verdict: str = ""

    @property
    def slug(self) -> str:
        """Identifier usable in a test-function name (``test_erratum_<slug>``)."""
        return "e" + "".join(c if c.isalnum() else "_" for c in self.id).lower()

    @property
    def is_erratum(self) -> bool:
        """True for a real error of the notes, False for a "Beyond the notes" row."""
        return self.kind == "erratum"

    @property
    def title(self) -> str:
        """Box title: ``"Erratum"`` or ``"Beyond the notes"``."""
        return "Erratum" if self.is_erratum else "Beyond the notes"

    @property
    def test_name(self) -> str:
        """Name of the unit test that checks the row."""
        prefix = "test_erratum_" if self.is_erratum else "test_beyond_"
        return prefix + self.slug

    @property
    def test_id(self) -> str:
        """Pytest node id of the test that checks the row (for lecturers).

        Examples
        --------
        >>> get("4.6.1-nu").test_id
        'tests/course/test_nb05_errata.py::test_erratum_e4_6_1_nu'
        """
        return f"tests/course/test_nb{self.notebook[:2]}_errata.py::{self.test_name}"

    @property
    def _labels(self) -> tuple[str, str, str]:
        if self.is_erratum:
            return ("What the notes say", "The correction", "Why")
        return ("What the notes show (right)", "Going further", "Why it matters")

    def to_markdown(self) -> str:
        """Render the row as a callout: Markdown (with LaTeX) inside a styled ``<div>``.

        The ``<div>`` lines are separated from the Markdown by blank lines, so both
        JupyterLab and the book (MyST) render the bold labels and the ``$...$`` maths
        inside the box. An erratum has an orange left border, a "Beyond the notes" row a
        blue one; a small muted last line names the test that checks the row.

        Examples
        --------
        >>> md = get("4.4-lyap-eq").to_markdown()
        >>> "**Erratum (notes 4.4)**" in md and "**The correction:**" in md
        True
        >>> "**Beyond the notes (notes 4.6.3)**" in get("4.6.3-claim").to_markdown()
        True
        """
        css, border, background = _BOX_STYLE[self.kind]
        say, correct, why = self._labels
        return (
            f'<div class="nlctrl-callout {css}" style="border-left:6px solid {border};'
            f"background:{background};color:#1f2328;padding:0.3em 1em;margin:0.6em 0;"
            'border-radius:3px">\n\n'
            f"**{self.title} (notes {self.section})** &middot; {self.location}\n\n"
            f"**{say}:** {self.notes_say}\n\n"
            f"**{correct}:** {self.correction}\n\n"
            f"**{why}:** {self.why}\n\n"
            f'<p class="nlctrl-lecturer-note" style="font-size:0.8em;color:#57606a;'
            f"margin:0.4em 0 0.2em\">lecturer's note: checked by "
            f"<code>{html.escape(self.test_id)}</code></p>\n\n"
            "</div>"
        )

    def to_text(self) -> str:
        """Render the row as plain text (terminals, ``text/plain``).

        Examples
        --------
        >>> get("4.6.1-nu").to_text().splitlines()[0]
        'Erratum (notes 4.6.1, control law (4.33))'
        """
        say, correct, why = self._labels
        return (
            f"{self.title} (notes {self.section}, {self.location})\n"
            f"{say}: {self.notes_say}\n{correct}: {self.correction}\n{why}: {self.why}"
        )

    def __str__(self) -> str:
        return self.to_text()

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict:
        return {"text/markdown": self.to_markdown(), "text/plain": self.to_text()}


# kind -> (CSS class, left-border colour, background); text #1f2328 on these is WCAG AAA
_BOX_STYLE = {
    "erratum": ("nlctrl-erratum", "#c15c00", "#fff4e5"),
    "beyond": ("nlctrl-beyond", "#1f5fbf", "#eaf2fd"),
}


_KINDS = ("erratum", "beyond")
_CATEGORIES = {"erratum": ("typo", "sign", "index", "claim", "derivation"), "beyond": ("further",)}


@cache
def all_errata() -> tuple[Erratum, ...]:
    """Return every erratum, ordered by notes section.

    Examples
    --------
    >>> sections = [e.section for e in all_errata()]
    >>> sections == sorted(sections, key=lambda s: [int(p) for p in s.split(".")])
    True
    """
    import nlctrl_helpers.course as course

    rows: list[Erratum] = []
    # Discovered, not listed: each course folder with an ``errata`` module contributes.
    for info in pkgutil.iter_modules(course.__path__):
        if info.ispkg and importlib.util.find_spec(f"{course.__name__}.{info.name}.errata"):
            module = importlib.import_module(f"{course.__name__}.{info.name}.errata")
            rows.extend(module.ERRATA)
    ids = [r.id for r in rows]
    dup = {i for i in ids if ids.count(i) > 1}
    if dup:
        raise RuntimeError(f"duplicate erratum ids: {sorted(dup)}")
    for r in rows:
        if r.kind not in _KINDS:
            raise RuntimeError(f"erratum {r.id}: kind must be one of {_KINDS}, got {r.kind!r}")
        if r.category not in _CATEGORIES[r.kind]:
            raise RuntimeError(
                f"erratum {r.id}: category of a {r.kind} row must be one of "
                f"{_CATEGORIES[r.kind]}, got {r.category!r}"
            )
        if not r.verdict.strip():
            raise RuntimeError(f"erratum {r.id}: the verdict (one-line reason) is empty")
    return tuple(sorted(rows, key=lambda r: ([int(p) for p in r.section.split(".")], r.id)))


def get(erratum_id: str) -> Erratum:
    """Return the erratum with this id.

    Examples
    --------
    >>> get("3.3.1-theta2").section
    '3.3.1'
    """
    for row in all_errata():
        if row.id == erratum_id:
            return row
    known = ", ".join(r.id for r in all_errata())
    raise ValueError(f"unknown erratum id {erratum_id!r}; known ids: {known}")


def for_section(prefix: str) -> list[Erratum]:
    """Return the errata of a section and its subsections (``"4.6"`` gives 4.6.x).

    Examples
    --------
    >>> all(e.section.startswith("4.6") for e in for_section("4.6"))
    True
    """
    return [r for r in all_errata() if r.section == prefix or r.section.startswith(prefix + ".")]


def show_erratum(erratum_id: str) -> None:
    """Display the box of one row in a notebook: "Erratum" or "Beyond the notes".

    It returns nothing, so a cell that ends with it shows the box once, with or without a
    trailing ``;`` (which a kernel run without history, as nbval's, does not honour); the
    row itself is :func:`get`'s.

    Examples
    --------
    >>> show_erratum("4.6.1-nu")  # outside a notebook: the text form
    Erratum (notes 4.6.1, control law (4.33))
    What the notes say: ...
    """
    from IPython.display import display

    display(get(erratum_id))


def errata(kind: str = "erratum") -> list[Erratum]:
    """Return the rows of one kind: ``"erratum"`` (real errors) or ``"beyond"``.

    Examples
    --------
    >>> all(r.is_erratum for r in errata("erratum"))
    True
    >>> any(r.is_erratum for r in errata("beyond"))
    False
    """
    if kind not in _KINDS:
        raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")
    return [r for r in all_errata() if r.kind == kind]


def errata_table(rows=None, kind: str = "erratum") -> str:
    """Return one kind of row as a Markdown table (for printing or the errata page).

    ``rows`` defaults to every row of ``kind``; rows of the other kind are left out,
    so errata and "beyond the notes" rows never share a table.

    Examples
    --------
    >>> errata_table().splitlines()[0]
    '| id | notes section | where | the notes write | correct | why | verdict | checked by |'
    >>> errata_table(kind="beyond").splitlines()[0].split(" | ")[3:5]
    ['the notes show (right)', 'going further']
    """
    rows = errata(kind) if rows is None else [r for r in rows if r.kind == kind]

    def cell(text: str) -> str:
        return text.replace("|", "\\|").replace("\n", " ")

    head = (
        "the notes write | correct"
        if kind == "erratum"
        else "the notes show (right) | going further"
    )
    lines = [
        f"| id | notes section | where | {head} | why | verdict | checked by |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.id} | {r.section} | {cell(r.location)} | {cell(r.notes_say)} | "
            f"{cell(r.correction)} | {cell(r.why)} | {cell(r.verdict)} | `{r.test_name}` |"
        )
    return "\n".join(lines)
