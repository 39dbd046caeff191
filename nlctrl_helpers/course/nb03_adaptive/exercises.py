"""Exercise checks of notebook 03 (adaptive control, notes section 3).

Each ``check_*`` is called with the student's answer and never shows the
expected one.

Examples
--------
>>> print(check_threshold_scaling(...))
… You have not answered yet: replace the `...` with your gain and run the cell again.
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
    "a1",
    "a2",
    "check_filtered_input",
    "check_ideal_parameters",
    "check_ldot",
    "check_lyapunov_conclusion",
    "check_schedule_gain",
    "check_threshold_scaling",
    "e",
    "gamma",
    "r",
    "s",
]

a1, a2, e, r = sp.symbols("a1 a2 e r", real=True)
gamma = sp.Symbol("gamma", positive=True)
s = sp.Symbol("s")

#: Exercise 1: the list ``[theta1*, theta2*]`` in terms of ``a1, a2``.
check_ideal_parameters = make_matrix_check(
    [a1 - 2, a2 - 1],
    symbols=(a1, a2),
    hints=[
        (
            [a1 - 2, a1 - 1],
            "The second entry copies the notes; match the coefficient of y, not of y-dot.",
        ),
        ([2 - a1, 1 - a2], "Check the signs: theta enters the plant with a plus."),
    ],
    name="your vector [theta1*, theta2*]",
)

#: Exercise 2: the update law of the feedforward gain ``l`` (MRAC with a reference input).
check_ldot = make_expression_check(
    -gamma * e * r,
    symbols=(gamma, e, r),
    hints=[(gamma * e * r, "Check the sign: it has to cancel +e*ltilde*r in Vdot.")],
    name="your law for ldot",
)

#: Exercise 3: what ``Vdot = -a_m e1^2 <= 0`` proves.
check_lyapunov_conclusion = make_choice_check(
    "e1 -> 0 and k stays bounded, but k need not converge to k*",
    [
        "k -> k* from every initial condition",
        "e1 -> 0 and k stays bounded, but k need not converge to k*",
        "the equilibrium (e1, ktilde) = (0, 0) is exponentially stable",
        "nothing, because Vdot is only negative semi-definite",
    ],
    hints={
        "k -> k* from every initial condition": "Vdot is zero on the whole line e1 = 0, "
        "whatever ktilde is. Run the panel with the reference off.",
        "the equilibrium (e1, ktilde) = (0, 0) is exponentially stable": "Exponential "
        "stability would need Vdot <= -c V; here Vdot has no ktilde term.",
        "nothing, because Vdot is only negative semi-definite": "Semi-definite still gives "
        "boundedness, and Barbalat's lemma gives more.",
    },
    name="your choice",
)

#: Exercise 4: MIT-rule threshold at twice the reference amplitude, if it is 8 at A = 1.
check_threshold_scaling = make_number_check(
    2.0,
    hints=[(4.0, "Amplitude enters squared."), (16.0, "Larger amplitude makes it worse.")],
    name="your gain",
    rtol=1e-3,
)

#: Exercise 5: the proportional gain ``kp`` of the design at ``qbar = 10 kPa``.
check_schedule_gain = make_number_check(
    0.2,
    hints=[
        (0.7, "A sign error: m_alpha = -0.5 is negative, and it enters the formula with its sign."),
        (0.45, "You left out m_alpha (it is negative: -0.5)."),
        (0.4, "Check the formula: the whole bracket is divided by m_delta."),
        (-0.24955, "qbar enters in kPa: use 10, not 10 000."),
    ],
    name="your gain kp",
    rtol=1e-3,
)

#: Exercise 6: the filter that gives ``u_f`` from ``u`` (a transfer function in ``s``).
check_filtered_input = make_expression_check(
    1 / (s + 1) ** 2,
    symbols=(s,),
    hints=[(-1 / (s + 1) ** 2, "That is the sign the notes print: redo the division.")],
    name="your transfer function",
)
