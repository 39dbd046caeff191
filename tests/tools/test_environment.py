import importlib.metadata

from nlctrl_helpers.tools import environment


def test_report_finds_installed_versions():
    rep = environment.environment_report()
    assert rep.python_ok
    assert rep.versions["numpy"] == importlib.metadata.version("numpy")
    assert rep.ok, rep.problems


def test_missing_and_old_packages_are_problems(monkeypatch):
    real = importlib.metadata.version

    def fake(name):
        if name == "ipympl":
            raise importlib.metadata.PackageNotFoundError(name)
        if name == "sympy":
            return "1.5"
        return real(name)

    monkeypatch.setattr(environment.importlib.metadata, "version", fake)
    rep = environment.environment_report()
    assert not rep.ok
    text = " ".join(rep.problems)
    assert "ipympl is not installed" in text and "Change Kernel" in text
    assert "sympy 1.5 is older than 1.13" in text
    assert "| ipympl | missing |" in rep.to_markdown()


def test_version_tuple_handles_suffixes():
    assert environment._version_tuple("0.10.2") == (0, 10, 2)
    assert environment._version_tuple("2.1.0rc1") == (2, 1, 0)
    assert environment._version_tuple("1.26.4") > environment._version_tuple("1.9")


def test_required_versions_are_pyprojects_lower_bounds():
    import pathlib
    import re

    text = (pathlib.Path(__file__).resolve().parents[2] / "pyproject.toml").read_text()
    bounds = dict(re.findall(r'^\s+"([a-z]+)>=([0-9.]+)",', text, flags=re.M))
    for name, version in environment.REQUIRED.items():
        assert bounds.get(name) == version, (name, version, bounds.get(name))
