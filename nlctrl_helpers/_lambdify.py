"""One place that turns sympy expressions into fast numeric functions.

``sympy.lambdify(..., cse=True)`` in sympy < 1.13 names its temporaries
``x0, x1, ...``; states called ``x1, x2`` (common in this course) are then
silently shadowed inside the generated code and the numbers are wrong. Every
module lambdifies through :func:`lambdify` here, whose temporaries cannot clash.
"""

from __future__ import annotations

import sympy as sp


def _cse(exprs):
    return sp.cse(exprs, symbols=sp.numbered_symbols("_cse_tmp"))


def lambdify(args, exprs, modules="numpy"):
    """Return ``sympy.lambdify(args, exprs, modules, cse=...)`` with clash-free temporaries."""
    return sp.lambdify(args, exprs, modules=modules, cse=_cse)
