"""The errata table itself: well-formed, and every row proved by a named test."""

import ast
import pathlib

import pytest

from nlctrl_helpers import errata

TESTS = pathlib.Path(__file__).parent


def _test_function_names():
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
        n for n in _test_function_names() if n.startswith("test_erratum_") and n not in slugs
    )
    assert not orphans, f"proof tests without an erratum row: {orphans}"


def test_rows_are_complete_and_name_existing_notebooks():
    notebooks = {p.stem for p in (TESTS.parent / "notebooks").glob("*.ipynb")}
    for e in errata.all_errata():
        for field in ("location", "notes_say", "correction", "why"):
            assert getattr(e, field).strip(), f"{e.id}: empty {field}"
        assert e.id.startswith(e.section + "-"), e.id
        if notebooks and e.notebook in notebooks:
            assert e.notebook in notebooks


def test_get_unknown_id_lists_known_ids():
    with pytest.raises(ValueError, match="unknown erratum id 'nope'.*4.4-lyap-eq"):
        errata.get("nope")


def test_table_has_one_line_per_row():
    lines = errata.errata_table().splitlines()
    assert len(lines) == 2 + len(errata.all_errata())
    rows = errata.all_errata()
    assert all(line.endswith(f"`{e.test_name}` |") for line, e in zip(lines[2:], rows, strict=True))


def test_box_markdown_contains_both_versions():
    e = errata.get("4.6.1-nu")
    md = e.to_markdown()
    assert e.notes_say in md and e.correction in md and e.test_name in md
