"""One place that turns sympy expressions into fast numeric functions.

``sympy.lambdify(..., cse=True)`` in sympy < 1.13 names its temporaries
``x0, x1, ...``; states called ``x1, x2`` (common in this course) are then
silently shadowed inside the generated code and the numbers are wrong; and
sympy <= 1.13.0 prints ``Min``/``Max`` in forms that fail on arrays. Every module lambdifies
through :func:`lambdify` here, which avoids both.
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


def lambdify(args, exprs, modules="numpy"):
    """Return ``sympy.lambdify(args, exprs, modules, cse=...)`` with clash-free temporaries."""
    if modules == "numpy":
        modules = [_NUMPY_FIXES, "numpy"]
        exprs = _swap_min_max(exprs)
    return sp.lambdify(args, exprs, modules=modules, cse=_cse)
