"""One place that turns sympy expressions into fast numeric functions.

``sympy.lambdify(..., cse=True)`` in sympy < 1.13 names its temporaries
``x0, x1, ...``; states called ``x1, x2`` (common in this course) are then
silently shadowed inside the generated code and the numbers are wrong;
sympy <= 1.13.0 prints ``Min``/``Max`` in forms that fail on arrays; and an argument whose
name is also a name of the generated code (a parameter called ``e`` or ``pi`` next to ``E``
or ``pi`` in the expression, or one called ``sin`` or ``sqrt``) shadows the constant or
function: ``e`` then reads the parameter, a silently wrong answer. Every module lambdifies
through :func:`lambdify` here, which avoids all three: the argument symbols are renamed to
private names before printing.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp


def _maximum(*args):
    return functools.reduce(np.maximum, args)


def _minimum(*args):
    return functools.reduce(np.minimum, args)


# sympy's numpy printing of Min/Max changed across releases (amin((a, b), axis=0) before
# 1.13, amin(asarray([a, b]), axis=0) in 1.13.0, numpy.minimum later); the first two fail
# when a scalar meets an array. Min/Max are swapped for these undefined functions before
# printing, which every release prints by name, and bound to broadcasting reductions.
_MAX = sp.Function("nl_maximum")
_MIN = sp.Function("nl_minimum")
_NUMPY_FIXES = {"nl_maximum": _maximum, "nl_minimum": _minimum}


def _swap_min_max(exprs):
    if isinstance(exprs, list | tuple):
        return type(exprs)(_swap_min_max(e) for e in exprs)
    if isinstance(exprs, sp.Basic | sp.MatrixBase):
        return exprs.replace(sp.Max, _MAX).replace(sp.Min, _MIN)
    return exprs


def _cse(exprs):
    return sp.cse(exprs, symbols=sp.numbered_symbols("_cse_tmp"), list=False)


@functools.cache
def _printed_names() -> frozenset:
    """Names the generated code may read: numpy's, math's, builtins' and the fixes'."""
    import builtins
    import math

    return (
        frozenset(dir(np))
        | frozenset(dir(math))
        | frozenset(dir(builtins))
        | {
            *_NUMPY_FIXES,
            "E",
            "I",
            "numpy",
            "math",
            "mpmath",
            "sympy",
        }
    )


def _private_args(args, exprs):
    """Rename arguments named like the generated code's names (``e``, ``pi``, ``sin``, ...).

    They become ``_nlarg<i>``, so no argument shadows a printed name.

    Only clashing arguments are renamed: rebuilding an expression is slow in sympy.
    """
    flat = list(args) if isinstance(args, list | tuple) else [args]
    if not all(isinstance(a, sp.Symbol) for a in flat):
        return args, exprs  # nested or matrix arguments: leave them to sympy
    reserved = _printed_names()
    mapping = {a: sp.Dummy(f"_nlarg{i}") for i, a in enumerate(flat) if a.name in reserved}
    if not mapping:
        return args, exprs

    def sub(e):
        if isinstance(e, list | tuple):
            return type(e)(sub(v) for v in e)
        if isinstance(e, sp.Basic | sp.MatrixBase):
            return e.xreplace(mapping)
        return e

    new_args = [mapping.get(a, a) for a in flat]
    return (new_args if isinstance(args, list | tuple) else new_args[0]), sub(exprs)


def lambdify(args, exprs, modules="numpy"):
    """Return ``sympy.lambdify(args, exprs, modules, cse=...)``, safe against name clashes.

    Examples
    --------
    >>> import sympy as sp
    >>> e, x = sp.symbols("e x")  # a parameter called e next to Euler's number
    >>> f = lambdify([x, e], sp.E - x + e, modules="math")
    >>> round(f(1.0, 0.5), 6) == round(2.718281828 - 0.5, 6)
    True
    """
    if modules == "numpy":
        modules = [_NUMPY_FIXES, "numpy"]
        exprs = _swap_min_max(exprs)
    args, exprs = _private_args(args, exprs)
    return sp.lambdify(args, exprs, modules=modules, cse=_cse, dummify=False)
