"""Every public function and class of the package has a numpydoc docstring with an example.

Like python-control's docstring test: the rule is enforced, not hoped for. The examples
themselves run under ``pytest --doctest-modules nlctrl_helpers`` (part of ``make test``).
"""

import importlib
import inspect
import pkgutil

import pytest

import nlctrl_helpers


def public_modules():
    names = []
    for info in pkgutil.walk_packages(nlctrl_helpers.__path__, "nlctrl_helpers."):
        leaf = info.name.rsplit(".", 1)[-1]
        if not leaf.startswith("_"):
            names.append(info.name)
    return sorted(names)


def public_objects(module):
    exported = getattr(module, "__all__", None)
    for name, obj in vars(module).items():
        if name.startswith("_"):
            continue
        if exported is not None and name not in exported:
            continue
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        if getattr(obj, "__module__", None) != module.__name__:
            continue  # imported from elsewhere
        yield name, obj


@pytest.mark.parametrize("module_name", public_modules())
def test_public_api_has_docstrings_with_examples(module_name):
    module = importlib.import_module(module_name)
    assert module.__doc__ and module.__doc__.strip(), f"{module_name} has no module docstring"
    problems = []
    for name, obj in public_objects(module):
        doc = inspect.getdoc(obj) or ""
        if not doc:
            problems.append(f"{name}: no docstring")
        elif "Examples\n--------" not in doc:
            problems.append(f"{name}: no Examples section")
    assert not problems, f"{module_name}: " + "; ".join(problems)
