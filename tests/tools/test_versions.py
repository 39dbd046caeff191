import pathlib
import sys

from packaging.requirements import Requirement

from nlctrl_helpers.tools import versions

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: pytest depends on tomli there
    import tomli as tomllib

ROOT = pathlib.Path(__file__).resolve().parents[2]
LOCK = (ROOT / "requirements.txt").read_text()


def test_environment_table_lock_rows_are_generated_from_the_lock():
    md = (ROOT / "environment.md").read_text()
    rows = [line for line in md.splitlines() if line.startswith("| lock |")]
    assert rows == versions.lock_rows(LOCK, "3.11"), "run `make lock` (it rewrites the rows)"


def test_lock_pins_every_declared_dependency_within_its_bounds_on_every_python():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = [Requirement(r) for r in project["dependencies"]]
    for extra in ("test", "browser"):
        wanted += [Requirement(r) for r in project["optional-dependencies"][extra]]
    pins = versions.lock_pins(LOCK)
    for python in ("3.10", "3.11", "3.12", "3.13"):
        chosen = versions.pins_for_python(pins, python)
        for req in wanted:
            name = versions._canon(req.name)
            assert name in chosen, f"{name} missing from the lock for Python {python}"
            assert req.specifier.contains(chosen[name]), (name, chosen[name], str(req.specifier))


def test_every_pin_has_a_hash_and_nothing_is_unpinned():
    lines = [line for line in LOCK.splitlines() if line.strip() and not line.startswith("#")]
    heads = [line for line in lines if not line.startswith(" ")]
    assert heads, "empty lock"
    for line in heads:
        assert "==" in line and line.rstrip().endswith("\\"), f"unpinned or unhashed: {line}"
    assert len(versions.lock_pins(LOCK)) == len(heads)
    assert LOCK.count("--hash=sha256:") >= len(heads)


def test_record_replaces_a_row_and_keeps_the_lock_rows():
    md = f"intro\n{versions.BEGIN}\n{versions.END}\noutro\n"
    md = versions.update_table(md, lock=versions.lock_rows(LOCK, "3.11"))
    first = versions.update_table(md, record=("newest", "3.11.7", {"numpy": "2.4.6"}, "ok"))
    second = versions.update_table(first, record=("newest", "3.11.7", {"numpy": "2.5.0"}, "ok"))
    newest = [line for line in second.splitlines() if line.startswith("| newest |")]
    assert len(newest) == 1 and "| 2.5.0 |" in newest[0]
    assert [r for r in second.splitlines() if r.startswith("| lock |")] == versions.lock_rows(
        LOCK, "3.11"
    )
    assert second.startswith("intro\n") and second.endswith("outro\n")


def test_missing_markers_are_named():
    try:
        versions.update_table("no table here", record=("newest", "3.11", {}, "ok"))
    except ValueError as exc:
        assert "markers" in str(exc) and "markdown" in str(exc)
    else:
        raise AssertionError("no error for a page without the markers")
