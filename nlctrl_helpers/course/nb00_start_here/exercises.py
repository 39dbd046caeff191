"""Checker of the start-here exercise.

Examples
--------
>>> import sympy as sp
>>> x = sp.Symbol("x", real=True)
>>> check_vdot_cubic(-x**4).passed
True
"""

import sympy as sp

from nlctrl_helpers.grading.checks import make_expression_check

__all__ = ["check_vdot_cubic"]

_x = sp.Symbol("x", real=True)

#: Vdot of V = x**2/2 along xdot = -x**3
check_vdot_cubic = make_expression_check(
    -(_x**4),
    symbols=[_x],
    hints=[
        (_x**4, "Check the sign: V decreases along this system."),
        (-(_x**3), "Vdot = V'(x) * xdot: did you forget the factor V'(x) = x?"),
        (-(_x**4) / 2, "V'(x) is x, not x/2."),
    ],
    name="Vdot",
)
