"""`import nlctrl_helpers` is fast: python-control and matplotlib load only when needed."""

import subprocess
import sys


def run(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)


def test_import_does_not_load_heavy_modules():
    out = run(
        "import sys, nlctrl_helpers\n"
        "heavy = [m for m in ('control', 'matplotlib', 'ipywidgets', 'scipy.integrate')"
        " if m in sys.modules]\n"
        "print(','.join(heavy))"
    ).stdout.strip()
    assert out == ""


def test_public_names_resolve_lazily():
    out = run(
        "import sys, nlctrl_helpers as nh\n"
        "nh.SymbolicSystem\n"
        "print('control' in sys.modules, 'nlctrl_helpers.core.systems' in sys.modules)"
    ).stdout.split()
    assert out == ["False", "True"]


def test_unknown_attribute_raises_attribute_error():
    import nlctrl_helpers

    try:
        nlctrl_helpers.no_such_thing  # noqa: B018
    except AttributeError as exc:
        assert "no_such_thing" in str(exc)
    else:  # pragma: no cover - the test fails here
        raise AssertionError("expected AttributeError")


def test_every_public_name_resolves():
    import nlctrl_helpers as nh

    for name in nh._PUBLIC:
        assert callable(getattr(nh, name)), name
