"""Lazy re-exports for the course folders' ``__init__`` modules.

A course folder re-exports what its notebook uses, so the notebook needs one import
line; the names are imported only when the notebook first uses them, which keeps
``import nlctrl_helpers.course.nbNN_...`` as light as ``import nlctrl_helpers``.

Examples
--------
>>> getattr_, dir_, all_ = attach("nlctrl_helpers", {".core.symbolic": ["check_identity"]})
>>> getattr_("check_identity").__name__, all_
('check_identity', ['check_identity'])
"""

from __future__ import annotations

import importlib


def attach(package: str, exports: dict[str, list[str]]):
    """Return ``__getattr__``, ``__dir__`` and ``__all__`` for a package with lazy names.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : dict
        Module (absolute, or relative to ``package``) -> the names it provides.

    Examples
    --------
    >>> getattr_, _, _ = attach("nlctrl_helpers", {".core.symbolic": ["check_identity"]})
    >>> getattr_("nope")
    Traceback (most recent call last):
    ...
    AttributeError: module 'nlctrl_helpers' has no attribute 'nope'
    """
    where = {name: module for module, names in exports.items() for name in names}
    if len(where) != sum(len(names) for names in exports.values()):
        raise ValueError(f"{package}: a name is exported twice")

    def __getattr__(name: str):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(where[name], package), name)
        setattr(importlib.import_module(package), name, value)
        return value

    def __dir__():
        return sorted(set(vars(importlib.import_module(package))) | set(where))

    return __getattr__, __dir__, sorted(where)
