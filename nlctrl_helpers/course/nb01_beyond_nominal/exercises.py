"""Exercise checkers of notebook 01 (beyond the nominal design, notes section 1).

Each ``check_*`` takes the student's answer and returns a
:class:`~nlctrl_helpers.grading.checks.CheckResult`; the expected answers stay in this
module and are never shown. The symbols a student should use are exported too.

Examples
--------
>>> from nlctrl_helpers.course.nb01_beyond_nominal import exercises as nb01
>>> nb01.check_feedforward_tf(...).answered
False
>>> nb01.check_feedforward_tf(-(nb01.s + nb01.a) * nb01.D / nb01.b).passed
True
"""

from __future__ import annotations

import sympy as sp

from nlctrl_helpers.grading.checks import (
    make_choice_check,
    make_expression_check,
    make_matrix_check,
    make_number_check,
)

__all__ = [
    "check_critical_damping_gain",
    "check_error_matrix",
    "check_feedforward_tf",
    "check_not_rejectable",
    "check_tracking_feedforward",
    "A_TRIM",
    "B_TRIM",
    "K_TRIM",
    "D",
    "a",
    "b",
    "r_k",
    "r_next",
    "s",
]

#: Symbols of exercises 1 and 2.
s = sp.Symbol("s")
a, b = sp.symbols("a b", positive=True)
D = sp.Symbol("D")
r_k, r_next = sp.symbols("r_k r_next", real=True)

# Exercise 1: feedforward for P = b / (s + a), output disturbance D.
check_feedforward_tf = make_expression_check(
    -(s + a) * D / b,
    symbols=(s, a, b, D),
    hints=[
        ((s + a) * D / b, "With this U_ff the disturbance doubles: P U_ff must equal -D."),
        (-b * D / (s + a), "You multiplied D by P; the feedforward divides by P."),
    ],
    name="your U_ff(s)",
    hint="Solve P(s) U_ff(s) = -D(s) for U_ff(s).",
)

# Exercise 2: scalar feedforward for x(k+1) = a x(k) + b u(k) tracking r(k).
check_tracking_feedforward = make_expression_check(
    (r_next - a * r_k) / b,
    symbols=(r_next, r_k, a, b),
    hints=[
        ((r_next - r_k) / b, "Where does the plant's own term a r(k) go?"),
        ((r_k - a * r_next) / b, "Check the time indices: r(k+1) is the target."),
    ],
    name="your u_ff(k)",
    hint="Write r(k+1) = a r(k) + b u_ff(k) and solve for u_ff(k).",
)

#: Model and trim gain of exercise 3.
A_TRIM = [[1.0, 0.1], [0.0, 0.95]]
B_TRIM = [[0.005], [0.1]]
K_TRIM = [[10.0, 5.0]]


def _closed_loop():
    import numpy as np

    return np.array(A_TRIM) - np.array(B_TRIM) @ np.array(K_TRIM)


def _open_plus():
    import numpy as np

    return np.array(A_TRIM) + np.array(B_TRIM) @ np.array(K_TRIM)


# Exercise 3: matrix of the error dynamics with the trim u_fb = -K dx.
check_error_matrix = make_matrix_check(
    _closed_loop(),
    hints=[
        (_open_plus(), "The trim is u_fb = -K dx: mind the sign."),
        (A_TRIM, "The trim changes the error dynamics: include B u_fb."),
    ],
    name="your error-dynamics matrix",
    hint="Substitute u_fb(k) = -K dx(k) into dx(k+1) = A dx(k) + B u_fb(k).",
)

# Exercise 4: outer gain for a critically damped cascade (no motor lag, inner P gain kv).
_M, _C, _KV = 2.0, 0.5, 20.0
check_critical_damping_gain = make_number_check(
    (_C + _KV) ** 2 / (4 * _M * _KV),
    hints=[
        (_KV**2 / (4 * _M * _KV), "Do not forget the drag c in the damping term."),
        (
            (_C + _KV) ** 2 / (4 * _M),
            "The outer gain is multiplied by kv in the characteristic polynomial.",
        ),
    ],
    rtol=1e-3,
    name="your outer gain kp",
    hint="Write the characteristic polynomial m s^2 + (c + kv) s + kv kp; ask for a double root.",
)

# Exercise 5: what a feedback loop cannot reject.
check_not_rejectable = make_choice_check(
    "a constant bias of the speed sensor",
    [
        "a constant headwind force",
        "a constant bias of the speed sensor",
        "a slow change of the vehicle's mass",
    ],
    hints={
        "a constant headwind force": "Look at the 'wind' case: integral action removes a "
        "constant force.",
        "a slow change of the vehicle's mass": "A slow change is a nearly constant model error; "
        "the loop corrects the speed it measures.",
    },
    name="your choice",
    hint="The loop drives the *measured* speed to the reference.",
)
