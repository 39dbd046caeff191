"""The errata of the course notes: one table, each row proved by a unit test.

This module is the shared engine; the rows live with the notebook that shows them,
in ``nlctrl_helpers/course/nbNN_<topic>/errata.py``, each defining ``ERRATA``: a list
of :class:`Erratum`. Every row names the test that proves its correction
(``tests/course/test_nbNN_errata.py::test_erratum_<slug>``); a meta-test checks that
each such test exists.

Notebooks show a row with :func:`show_erratum`; a lecturer prints the whole list
with :func:`errata_table` (Markdown) or reads the rendered errata page.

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

import importlib
import importlib.util
import pkgutil
from dataclasses import dataclass
from functools import cache

__all__ = ["Erratum", "all_errata", "get", "for_section", "show_erratum", "errata_table"]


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
    kind : str
        ``"typo"``, ``"sign"``, ``"index"``, ``"claim"`` (stronger than the
        proof) or ``"derivation"``.
    notebook : str
        Notebook that shows the Erratum box.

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
    kind: str
    notebook: str

    @property
    def slug(self) -> str:
        """Identifier usable in a test-function name (``test_erratum_<slug>``)."""
        return "e" + "".join(c if c.isalnum() else "_" for c in self.id).lower()

    @property
    def test_name(self) -> str:
        """Name of the unit test that proves the correction."""
        return f"test_erratum_{self.slug}"

    def to_markdown(self) -> str:
        """Render the row as a Markdown block (used by the Erratum box).

        Examples
        --------
        >>> "**Correct:**" in get("4.4-lyap-eq").to_markdown()
        True
        """
        return (
            f"**Erratum (notes {self.section}, {self.location})**\n\n"
            f"**The notes write:** {self.notes_say}\n\n"
            f"**Correct:** {self.correction}\n\n"
            f"**Why:** {self.why}\n\n"
            f"*Checked by the unit test `{self.test_name}` and an assert cell below.*"
        )

    def _repr_markdown_(self) -> str:
        return self.to_markdown()

    def _repr_html_(self) -> str:
        import html

        body = html.escape(self.to_markdown()).replace("\n\n", "<br><br>")
        return (
            '<div class="nlctrl-erratum" style="border-left:6px solid #d9822b;'
            'background:#fff6ec;padding:0.6em 1em;margin:0.5em 0">'
            f"{body}</div>"
        )


_KINDS = ("typo", "sign", "index", "claim", "derivation")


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


def show_erratum(erratum_id: str):
    """Display the Erratum box for one row in a notebook (returns the row).

    Examples
    --------
    >>> show_erratum("4.6.1-nu").id  # doctest: +ELLIPSIS
    <IPython.core.display.Markdown object>
    '4.6.1-nu'
    """
    from IPython.display import Markdown, display

    row = get(erratum_id)
    display(Markdown("> " + row.to_markdown().replace("\n", "\n> ")))
    return row


def errata_table(rows=None) -> str:
    """Return the errata as one Markdown table (for printing or the errata page).

    Examples
    --------
    >>> errata_table().splitlines()[0]
    '| id | notes section | where | the notes write | correct | why | checked by |'
    """
    rows = all_errata() if rows is None else rows

    def cell(text: str) -> str:
        return text.replace("|", "\\|").replace("\n", " ")

    lines = [
        "| id | notes section | where | the notes write | correct | why | checked by |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.id} | {r.section} | {cell(r.location)} | {cell(r.notes_say)} | "
            f"{cell(r.correction)} | {cell(r.why)} | `{r.test_name}` |"
        )
    return "\n".join(lines)
