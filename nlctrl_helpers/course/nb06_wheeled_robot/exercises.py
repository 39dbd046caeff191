"""Checkers of the exercises of notebook 06 (wheeled robot, notes 4.6.3).

The expected answers are defined here and never printed.

Examples
--------
>>> check_critical_gain(...).answered
False
"""

import math

import numpy as np
import sympy as sp

from nlctrl_helpers.grading.checks import (
    make_choice_check,
    make_expression_check,
    make_function_check,
    make_number_check,
)

__all__ = [
    "CRITICAL_GAIN_DATA",
    "check_critical_gain",
    "check_turn_law",
    "check_turn_rate_function",
    "check_vdot_zero_set",
    "check_z2dot",
]

_z1 = sp.Symbol("z1", positive=True)
_z2, _z3, _u1 = sp.symbols("z2 z3 u1", real=True)
_gamma, _k, _h = sp.symbols("gamma k h", positive=True)

#: Exercise 1: d/dt atan2(y, x) along the unicycle, in polar coordinates
check_z2dot = make_expression_check(
    -_u1 * sp.sin(_z3) / _z1,
    symbols=[_z1, _z2, _z3, _u1],
    hints=[
        (_u1 * sp.sin(_z3) / _z1, "Check the sign: z3 = z2 - theta, so sin(theta - z2) = -sin z3."),
        (-_u1 * sp.sin(_z3), "The angle of a point moves faster the closer it is: divide by z1."),
        (-_u1 * sp.cos(_z3) / _z1, "Only the velocity component across the radius turns z2."),
    ],
    name="your z2_dot",
)

_cs = sp.cos(_z3) * sp.sin(_z3) / _z3
#: Exercise 2: the turn law that makes Vdot = -lambda gamma (z1 cos z3)^2 - k z3^2
check_turn_law = make_expression_check(
    _k * _z3 + _gamma * (_z3 + _h * _z2) * _cs,
    symbols=[_z2, _z3, _gamma, _k, _h],
    hints=[
        (_k * _z3 + _gamma * (_z3 + _z2) * _cs, "The z2 term of V carries the weight h."),
        (
            _k * _z3 + (_z3 + _h * _z2) * _cs,
            "The cancelled terms come from u1 = -gamma z1 cos z3.",
        ),
        (
            _z3 + _gamma * (_z3 + _h * _z2) * _cs,
            "The -k z3^2 of Vdot needs a k z3 in ut.",
        ),
        (_k * _z3 - _gamma * (_z3 + _h * _z2) * _cs, "Check the sign of the cancelling term."),
    ],
    name="your turn law u_t",
)

#: Exercise 3 data: gains gamma and h given, k for critical damping of the angle loop
CRITICAL_GAIN_DATA = {"gamma": 1.5, "h": 2.0}
_g, _hh = CRITICAL_GAIN_DATA["gamma"], CRITICAL_GAIN_DATA["h"]
check_critical_gain = make_number_check(
    2 * _g * math.sqrt(_hh),
    hints=[
        (2 * _g * _hh, "The constant term of s^2 + k s + gamma^2 h is gamma^2 h: take its root."),
        (2 * math.sqrt(_hh), "The constant term is gamma^2 h, not h."),
        (_g * math.sqrt(_hh), "A double root of s^2 + k s + c needs k^2 = 4c."),
    ],
    name="your gain k",
    rtol=1e-4,
)

#: Exercise 4: where does Vdot = -(z1 cos z3)^2 - z3^2 vanish?
check_vdot_zero_set = make_choice_check(
    "on the line z1 = 0, z3 = 0 (any z2)",
    [
        "only at z = 0",
        "on the line z1 = 0, z3 = 0 (any z2)",
        "on the plane z3 = 0 (any z1, z2)",
        "where cos z3 = 0",
    ],
    hints={
        "only at z = 0": "Try z = (0, 1, 0): what is Vdot there?",
        "on the plane z3 = 0 (any z1, z2)": "At z3 = 0 the first term is -z1^2: is it zero?",
        "where cos z3 = 0": "There the first term vanishes, but the second is -z3^2 != 0.",
    },
    name="the zero set of Vdot",
)


def _reference_turn_rate(z2, z3):
    return z3 + (z2 + z3) * math.cos(z3) * (math.sin(z3) / z3 if z3 != 0 else 1.0)


def _zero_at_origin(z2, z3):  # a typical slip: sin(z3)/z3 taken as 0 at z3 = 0
    return z3 + (z2 + z3) * math.cos(z3) * (math.sin(z3) / z3 if z3 != 0 else 0.0)


#: Exercise 5: the notes' turn law as a Python function that also works at z3 = 0
check_turn_rate_function = make_function_check(
    _reference_turn_rate,
    [(0.5, 0.3), (-1.0, 2.0), (2.0, -0.7), (1.0, 0.0), (-0.4, 1e-12), (3.0, -3.1)],
    rtol=1e-9,
    atol=1e-12,
    hints=[(_zero_at_origin, "At z3 = 0 use the limit of sin(z3)/z3 (it is 1).")],
    name="your turn_rate function",
)

# the hint functions must differ from the reference where they are meant to
assert not np.isclose(_zero_at_origin(1.0, 0.0), _reference_turn_rate(1.0, 0.0))
