"""One place that turns sympy expressions into fast numeric functions.

``sympy.lambdify(..., cse=True)`` in sympy < 1.13 names its temporaries
``x0, x1, ...``; states called ``x1, x2`` (common in this course) are then
silently shadowed inside the generated code and the numbers are wrong; and it
prints ``Min``/``Max`` in a form that fails on arrays. Every module lambdifies
through :func:`lambdify` here, which avoids both.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp


def _amin(args, axis=0):
    return functools.reduce(np.minimum, args)


def _amax(args, axis=0):
    return functools.reduce(np.maximum, args)


# sympy < 1.13 prints Min/Max for numpy as amin((a, b), axis=0), which fails when a
# scalar meets an array; these broadcast first (newer sympy prints numpy.minimum).
_NUMPY_FIXES = {"amin": _amin, "amax": _amax}


def _cse(exprs):
    return sp.cse(exprs, symbols=sp.numbered_symbols("_cse_tmp"), list=False)


def lambdify(args, exprs, modules="numpy"):
    """Return ``sympy.lambdify(args, exprs, modules, cse=...)`` with clash-free temporaries."""
    if modules == "numpy":
        modules = [_NUMPY_FIXES, "numpy"]
    return sp.lambdify(args, exprs, modules=modules, cse=_cse)
