"""A clear message when a notebook cell runs before the cell that sets it up.

A student who opens a notebook and runs a panel or exercise cell first (or after a
kernel restart) gets ``NameError: name 'x0' is not defined``, which does not say what
to do. :func:`install_cell_order_guard` registers an IPython custom exception handler
for :class:`NameError` that adds the remedy to the error's message::

    NameError: name 'x0' is not defined. If `x0` is set up in a cell above, run the
    notebook from the top (Run > Run All Cells) or run the cells above this one first;
    otherwise check its spelling.

The error keeps its type and traceback (it is still a failed cell); only a
``NameError`` raised by the notebook's own code (code whose globals are the
notebook's namespace: a cell, or a function defined in one) gets the note, so a
``NameError`` inside a library shows unchanged, and every other exception is left to
IPython. Importing a course folder (``from nlctrl_helpers.course import nb05_... as
nb``) installs the guard; outside IPython (plain Python, scripts, tests) it does
nothing.

The guard cannot help the import cell itself: before it runs, nothing of the package
is loaded, so ``nb.check_x(...)`` in a fresh kernel still gives the plain
``NameError: name 'nb' is not defined``.

Examples
--------
>>> run_first_note("x0")
'If `x0` is set up in a cell above, run the notebook from the top (Run > Run All Cells) or run the cells above this one first; otherwise check its spelling.'
"""  # noqa: E501

from __future__ import annotations

import sys

__all__ = ["install_cell_order_guard", "run_first_note"]

#: attribute set on the shell once the guard is installed (so it is installed once)
_MARK = "_nlctrl_cell_order_guard"


def run_first_note(name: str) -> str:
    """Return the sentence added to a notebook's ``NameError`` for the undefined ``name``.

    Examples
    --------
    >>> run_first_note("panel").startswith("If `panel` is set up in a cell above")
    True
    """
    return (
        f"If `{name}` is set up in a cell above, run the notebook from the top "
        "(Run > Run All Cells) or run the cells above this one first; otherwise check "
        "its spelling."
    )


def _current_shell():
    ipython = sys.modules.get("IPython")  # never import IPython: not in IPython, no shell
    return None if ipython is None else ipython.get_ipython()


def install_cell_order_guard(shell=None) -> bool:
    """Register the ``NameError`` note with the running IPython shell.

    Parameters
    ----------
    shell : IPython.core.interactiveshell.InteractiveShell, optional
        The shell; by default the running one, if any.

    Returns
    -------
    bool
        True if the guard is installed (now or before); False outside IPython, or if
        another custom exception handler is already registered (it is left alone).

    Examples
    --------
    >>> class Shell:  # a stand-in for IPython's shell
    ...     custom_exceptions = ()
    ...     def set_custom_exc(self, exc_tuple, handler):
    ...         self.custom_exceptions = exc_tuple
    >>> shell = Shell()
    >>> install_cell_order_guard(shell), shell.custom_exceptions
    (True, (<class 'NameError'>,))
    """
    shell = _current_shell() if shell is None else shell
    if shell is None or not hasattr(shell, "set_custom_exc"):
        return False
    if getattr(shell, _MARK, False):
        return True
    if tuple(getattr(shell, "custom_exceptions", ())):
        return False  # somebody else's handler: do not replace it
    shell.set_custom_exc((NameError,), _name_error_handler)
    setattr(shell, _MARK, True)
    return True


def _raised_by_notebook_code(shell, tb) -> bool:
    """Whether the innermost frame of ``tb`` runs in the notebook's namespace."""
    if tb is None:
        return False
    while tb.tb_next is not None:
        tb = tb.tb_next
    return tb.tb_frame.f_globals is shell.user_global_ns


def _name_error_handler(shell, etype, value, tb, tb_offset=None):
    name = getattr(value, "name", None)
    if (
        isinstance(name, str)
        and name
        and len(value.args) == 1
        and isinstance(value.args[0], str)
        and _raised_by_notebook_code(shell, tb)
    ):
        value.args = (f"{value.args[0]}. {run_first_note(name)}",)
    # IPython ignores a custom handler's return value at run time: show it ourselves
    shell.showtraceback((etype, value, tb), tb_offset=tb_offset)
    return None
