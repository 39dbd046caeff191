"""The errata table itself: well-formed, two kinds of row, every row checked by a named test."""

import ast
import pathlib

import pytest

from nlctrl_helpers import errata

TESTS = pathlib.Path(__file__).parent
ROOT = TESTS.parent


def _test_function_names():
    """Top-level test functions of the errata test files (``test_erratum_*``, ``test_beyond_*``)."""
    names = set()
    for path in TESTS.glob("course/test_nb*_errata.py"):
        tree = ast.parse(path.read_text())
        names |= {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    return names


def test_every_erratum_has_a_proof_test():
    names = _test_function_names()
    missing = [e.id for e in errata.all_errata() if e.test_name not in names]
    assert not missing, f"errata without a proof test: {missing}"


def test_no_orphan_proof_tests():
    slugs = {e.test_name for e in errata.all_errata()}
    orphans = sorted(
        n
        for n in _test_function_names()
        if n.startswith(("test_erratum_", "test_beyond_")) and n not in slugs
    )
    assert not orphans, f"proof tests without an erratum row: {orphans}"


def test_rows_are_complete_and_name_existing_notebooks():
    notebooks = {p.stem for p in (TESTS.parent / "notebooks").glob("*.ipynb")}
    for e in errata.all_errata():
        for field in ("location", "notes_say", "correction", "why"):
            assert getattr(e, field).strip(), f"{e.id}: empty {field}"
        assert e.id.startswith(e.section + "-"), e.id
        assert e.notebook in notebooks, f"{e.id}: no notebook {e.notebook}"


def test_get_unknown_id_lists_known_ids():
    with pytest.raises(ValueError, match="unknown erratum id 'nope'.*4.4-lyap-eq"):
        errata.get("nope")


def test_table_has_one_line_per_row():
    for kind in ("erratum", "beyond"):
        lines = errata.errata_table(kind=kind).splitlines()
        rows = errata.errata(kind)
        assert len(lines) == 2 + len(rows)
        assert all(
            line.endswith(f"`{e.test_name}` |") for line, e in zip(lines[2:], rows, strict=True)
        )


def test_box_markdown_contains_both_versions():
    e = errata.get("4.6.1-nu")
    md = e.to_markdown()
    assert e.notes_say in md and e.correction in md and e.test_name in md


# ---------------------------------------------------------------- the two kinds, and the swap
def _claim_modules():
    """The errata test modules, as pytest imports them (same module objects, shared caches)."""
    import importlib
    import sys

    course = TESTS / "course"
    if str(course) not in sys.path:
        sys.path.insert(0, str(course))
    return [importlib.import_module(p.stem) for p in sorted(course.glob("test_nb*_errata.py"))]


def _all_claims():
    claims = {}
    for mod in _claim_modules():
        for rid, pairs in getattr(mod, "CLAIMS", {}).items():
            assert rid not in claims, f"{rid}: claims registered twice"
            claims[rid] = pairs
    return claims


CLAIMS = _all_claims()


def test_every_erratum_registers_printed_and_corrected_claims():
    ids = {e.id for e in errata.errata("erratum")}
    assert set(CLAIMS) == ids, (
        f"erratum rows without claims: {sorted(ids - set(CLAIMS))}; "
        f"claims without an erratum row (or on a beyond row): {sorted(set(CLAIMS) - ids)}"
    )


def _verified(printed_value, corrected_value):
    """The erratum's verdict: the printed claim is false and the corrected one true."""
    return printed_value is False and corrected_value is True


@pytest.mark.parametrize("row_id", sorted(CLAIMS))
def test_swap_meta_printed_false_corrected_true_and_swapping_fails(row_id):
    for printed, corrected in CLAIMS[row_id]:
        p, c = printed(), corrected()  # each claim evaluated once
        assert _verified(p, c), f"{row_id}: {printed.__name__} / {corrected.__name__}"
        assert not _verified(c, p), f"{row_id}: swapping the claims still passes"


def test_beyond_rows_are_not_errata():
    for row in errata.errata("beyond"):
        assert row.category == "further" and row.test_name.startswith("test_beyond_")
        assert "Erratum" not in row.to_markdown() and row.title == "Beyond the notes"
    for row in errata.errata("erratum"):
        assert f"**Erratum (notes {row.section})**" in row.to_markdown()
        assert row.title == "Erratum"


def test_every_row_has_a_one_line_verdict():
    for row in errata.all_errata():
        assert row.verdict.strip() and "\n" not in row.verdict, row.id


def test_tables_keep_the_kinds_apart():
    err, beyond = errata.errata_table(kind="erratum"), errata.errata_table(kind="beyond")
    assert len(err.splitlines()) == 2 + len(errata.errata("erratum"))
    assert len(beyond.splitlines()) == 2 + len(errata.errata("beyond"))
    assert not any(f"| {r.id} |" in err for r in errata.errata("beyond"))
    assert not any(f"| {r.id} |" in beyond for r in errata.errata("erratum"))


def test_box_is_a_callout_with_three_labelled_parts_and_a_lecturer_note():
    for row_id, css, labels in [
        ("4.4-lyap-eq", "nlctrl-erratum", ("What the notes say", "The correction", "Why")),
        ("4.6.3-claim", "nlctrl-beyond", ("What the notes show (right)", "Going further")),
    ]:
        row = errata.get(row_id)
        md = row.to_markdown()
        assert md.startswith(f'<div class="nlctrl-callout {css}"') and md.endswith("</div>")
        assert "border-left:6px solid" in md.splitlines()[0]
        assert f"**{row.title} (notes {row.section})**" in md
        for label in labels:
            assert f"**{label}:**" in md
        # the test name is only in the small muted lecturer's line, as a pytest node id
        (note,) = (line for line in md.splitlines() if row.test_name in line)
        assert note.startswith('<p class="nlctrl-lecturer-note"') and "lecturer's note" in note
        assert f"{row.test_id}" in note and (ROOT / row.test_id.split("::")[0]).is_file()
        assert "Checked by the unit test" not in md
    # the other kind's colour: the two boxes differ
    err, beyond = (
        errata.get(i).to_markdown().splitlines()[0] for i in ("4.4-lyap-eq", "4.6.3-claim")
    )
    assert err.split("border-left:")[1][:20] != beyond.split("border-left:")[1][:20]


def test_box_html_wrapper_is_separated_by_blank_lines_so_markdown_and_maths_render():
    """CommonMark (JupyterLab's marked, the book's MyST) ends an HTML block at a blank
    line, so the labels' **bold** and the ``$...$`` maths between the ``<div>`` lines are
    parsed as Markdown; maths stays in the text/markdown form, which JupyterLab typesets."""
    from markdown_it import MarkdownIt

    row = errata.get("4.4-lyap-eq")
    bundle = row._repr_mimebundle_()
    assert set(bundle) == {"text/markdown", "text/plain"}  # no text/html: it would win
    md = bundle["text/markdown"]
    assert "$" in row.notes_say and row.notes_say in md and row.correction in md
    html = MarkdownIt("commonmark").render(md)
    assert "<strong>The correction:</strong>" in html and "**" not in html
    assert html.startswith('<div class="nlctrl-callout nlctrl-erratum"')
    assert (
        bundle["text/plain"].startswith("Erratum (notes 4.4,") and "<" not in bundle["text/plain"]
    )


def test_show_erratum_displays_the_callout_bundle(monkeypatch):
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda *objs, **kw: shown.extend(objs))
    assert errata.show_erratum("4.6.3-claim") is None  # a cell ending with it shows one box
    row = errata.get("4.6.3-claim")
    assert shown == [row] and "nlctrl-beyond" in row._repr_mimebundle_()["text/markdown"]
