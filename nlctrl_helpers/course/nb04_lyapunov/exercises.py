"""Exercise checks of notebook 04 (Lyapunov stability, notes 4.1-4.5).

Each check takes the student's answer and says whether it is right, with a
hint, without ever showing the expected answer.

=======================  =====================================================
``check_vdot``           ``Vdot`` of ``V = x1^2 + x2^2`` along
                         ``x1' = -x1 + x2, x2' = -x1 - x2^3`` (sympy, in x1, x2)
``check_class``          class of ``phi(r) = ln(1 + r)`` (choice)
``check_stability_type`` stability type of ``x' = -x - x^3`` (choice)
``check_lyapunov_P``     ``P`` with ``A'P + PA = -I`` for ``A = [[0, 1], [-2, -3]]``
``check_jacobian``       Jacobian of the damped pendulum at ``(pi, 0)``, in ``a, b``
``check_first_step``     ``||x_1||`` for ``A = STEP_A = [[0.5, 3], [0, 0.5]]``, ``x_0 = (0, 1)``
=======================  =====================================================

Examples
--------
>>> check_first_step(...).answered
False
>>> check_first_step(0.5).passed
False
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from nlctrl_helpers.grading.checks import (
    make_choice_check,
    make_expression_check,
    make_matrix_check,
    make_number_check,
)

__all__ = [
    "check_vdot",
    "check_class",
    "check_stability_type",
    "check_lyapunov_P",
    "check_jacobian",
    "check_first_step",
    "EXERCISE_A",
    "STEP_A",
    "CLASS_OPTIONS",
    "STABILITY_OPTIONS",
]

_x1, _x2 = sp.symbols("x1 x2", real=True)
_a, _b = sp.symbols("a b", positive=True)

#: The matrix of the Lyapunov-equation exercise.
EXERCISE_A = np.array([[0.0, 1.0], [-2.0, -3.0]])
#: The non-normal matrix of the one-step exercise (``x_0 = (0, 1)``).
STEP_A = np.array([[0.5, 3.0], [0.0, 0.5]])

check_vdot = make_expression_check(
    -2 * _x1**2 - 2 * _x2**4,
    symbols=(_x1, _x2),
    hints=[
        (
            -2 * _x1**2 + 4 * _x1 * _x2 - 2 * _x2**4,
            "The cross terms x1*x2 cancel: check the signs.",
        ),
        (-(_x1**2) - _x2**4, "dV/dx1 = 2 x1: keep the factor 2."),
    ],
    name="your Vdot",
    hint="Vdot = dV/dx1 * f1 + dV/dx2 * f2; expand and collect.",
)

CLASS_OPTIONS = ["class K-infinity", "class K but not K-infinity", "class L", "none of these"]

check_class = make_choice_check(
    "class K-infinity",
    CLASS_OPTIONS,
    hints={
        "class K but not K-infinity": "Is ln(1 + r) bounded? It grows slowly, but take the "
        "limit r -> infinity.",
        "class L": "Class L functions decrease; this one starts at 0.",
        "none of these": "Check the three conditions of class K: value at 0, continuity, "
        "strict increase.",
    },
    name="your class",
)

STABILITY_OPTIONS = [
    "unstable",
    "stable but not attractive",
    "asymptotically stable but not exponentially stable",
    "exponentially stable",
]

check_stability_type = make_choice_check(
    "exponentially stable",
    STABILITY_OPTIONS,
    hints={
        "asymptotically stable but not exponentially stable": "Unlike x' = -x^3, this system "
        "has a linear term: with V = x^2, Vdot = -2 x^2 - 2 x^4 <= -2 V.",
        "stable but not attractive": "Does x(t) tend to 0? V = x^2 has Vdot = -2 x^2 - 2 x^4.",
        "unstable": "V = x^2 decreases along every solution.",
    },
    name="your choice",
)

check_lyapunov_P = make_matrix_check(
    np.array([[1.25, 0.25], [0.25, 0.25]]),
    rtol=1e-6,
    atol=1e-9,
    hints=[
        (
            np.array([[1.0, -0.5], [-0.5, 0.5]]),
            "That solves A P + P A' = -I: the transpose belongs on the left, A'P + PA = -I.",
        ),
    ],
    name="your P",
    hint="Write P = [[p1, p2], [p2, p3]], expand A'P + PA = -I entry by entry and solve the "
    "three linear equations.",
)

check_jacobian = make_matrix_check(
    sp.Matrix([[0, 1], [_a, -_b]]),
    symbols=(_a, _b),
    hints=[
        (
            sp.Matrix([[0, 1], [-_a, -_b]]),
            "That is the Jacobian at the hanging position (0, 0); at x1 = pi, cos(x1) = -1.",
        ),
        (
            sp.Matrix([[0, _a], [1, -_b]]),
            "That is the transpose: row i holds the derivatives of x_i'.",
        ),
    ],
    name="your Jacobian",
    hint="Differentiate each right-hand side by x1 and by x2, then set x1 = pi, x2 = 0.",
)

check_first_step = make_number_check(
    float(np.linalg.norm(STEP_A @ [0.0, 1.0])),
    hints=[(0.5, "0.5 is lambda_A * ||x_0||, the notes' bound, not ||A x_0||.")],
    name="your ||x_1||",
    hint="Compute x_1 = A x_0, then its Euclidean norm.",
)
