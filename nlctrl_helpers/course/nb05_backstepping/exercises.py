"""Exercise checks of notebook 05 (backstepping, notes 4.6.1-4.6.2).

Each ``check_*`` takes the student's answer and returns a
:class:`~nlctrl_helpers.grading.checks.CheckResult`; the expected answers stay in this
module and are never shown. A check is built on its first call, so importing
this module costs nothing.

The exercise plant for exercises 2 and 3 is ``xi' = xi**3 + xi**2 + eta``,
``eta' = nu`` (symbols ``xi``, ``eta``, ``k1``, ``k2``).

Examples
--------
>>> check_virtual_control(...).answered
False
"""

from __future__ import annotations

import math
from functools import cache

import sympy as sp

from nlctrl_helpers.grading.checks import (
    make_choice_check,
    make_expression_check,
    make_number_check,
)

__all__ = [
    "EFFORT_GAINS",
    "EQUILIBRIUM_OPTIONS",
    "ESCAPE_X0",
    "check_control_law",
    "check_decay_rate",
    "check_equilibrium",
    "check_escape_time",
    "check_initial_effort",
    "check_virtual_control",
]

_XI = sp.Symbol("xi", real=True)
_ETA = sp.Symbol("eta", real=True)
_K1, _K2 = sp.symbols("k1 k2", positive=True)
_F = _XI**3 + _XI**2  # the exercise plant's f(xi)
_TOY_F = _XI**4 + sp.sin(_XI)  # the worked example's f(xi), a likely paste

#: Initial state ``(xi(0), eta(0))`` of the escape-time question (exercise 1).
ESCAPE_X0 = (1.0, 0.0)
#: Gains ``(k1, k2)`` of the initial-effort question (exercise 4).
EFFORT_GAINS = (1.0, 2.0)

#: Options of the equilibrium question (exercise 5).
EQUILIBRIUM_OPTIONS = (
    "(0, 0)",
    "(0, -1)",
    "(0, 1)",
    "there is none: the design needs f(0) = 0",
)


@cache
def _escape_check():
    from nlctrl_helpers.course.nb05_backstepping.ode_checks import escape_time

    xi0, eta0 = ESCAPE_X0
    expected = escape_time(lambda x: x**4 + math.sin(x) + eta0, xi0)
    pure_quartic = 1.0 / (3 * xi0**3)  # xi' = xi^4 alone
    return make_number_check(
        expected,
        hints=[
            (
                pure_quartic,
                "That is the escape time of xi' = xi^4 alone: sin(xi) also pushes xi up.",
            )
        ],
        name="your escape time",
        hint="With nu = 0, eta keeps its initial value: separate variables in "
        "xi' = xi^4 + sin(xi) + eta(0) and integrate from xi(0) to infinity.",
        rtol=1e-3,
    )


@cache
def _phi_check():
    phi = -_F - _K1 * _XI
    return make_expression_check(
        phi,
        symbols=(_XI, _K1),
        hints=[
            (_F - _K1 * _XI, "phi must cancel f(xi): it enters with a minus sign."),
            (-_F, "Cancelling f is not enough: phi also adds a stabilising term -k1*xi."),
            (-_F + _K1 * _XI, "Check the sign of the k1 term: xi' should become -k1*xi."),
            (
                -_TOY_F - _K1 * _XI,
                "That is the worked example's phi, for f = xi^4 + sin(xi); this plant has "
                "f = xi^3 + xi^2.",
            ),
        ],
        name="your virtual control phi(xi)",
    )


def _law(f):
    """Return the backstepping law nu(xi, eta) for xi' = f(xi) + eta."""
    phi = -f - _K1 * _XI
    return -_XI + sp.diff(phi, _XI) * (f + _ETA) - _K2 * (_ETA - phi)


@cache
def _law_check():
    phi = -_F - _K1 * _XI
    phidot = sp.diff(phi, _XI) * (_F + _ETA)
    z = _ETA - phi
    law = _law(_F)
    return make_expression_check(
        law,
        symbols=(_XI, _ETA, _K1, _K2),
        hints=[
            (
                -_XI - phidot - _K2 * z,
                "Check the sign of the phi-dot term: z = eta - phi(xi) gives "
                "z' = nu - phi-dot (the notes print a + here; see the erratum).",
            ),
            (phidot - _K2 * z, "The -xi term is needed: it cancels the cross term xi*z in Vdot."),
            (-_XI - _K2 * z, "The law must also cancel phi-dot, the rate of the virtual control."),
            (
                _law(_TOY_F),
                "That is the worked example's law, for f = xi^4 + sin(xi); redo the steps with "
                "f = xi^3 + xi^2.",
            ),
        ],
        name="your control law nu(xi, eta)",
        hint="Write z' in terms of nu, then choose nu so that xi + z' = -k2*z.",
    )


def _toy_initial_law(printed: bool) -> float:
    (xi, eta), (k1, k2) = (1.8, 7.4), EFFORT_GAINS
    z = eta + xi**4 + math.sin(xi) + k1 * xi
    rest = -xi - (4 * xi**3 + math.cos(xi) + k1) * (z - k1 * xi)
    return rest / (1 + k2) if printed else rest - k2 * z


@cache
def _effort_check():
    return make_number_check(
        _toy_initial_law(printed=False),
        hints=[
            (
                _toy_initial_law(printed=True),
                "That is what the law printed in the notes (with -k2*nu) gives; the law needs "
                "-k2*z.",
            )
        ],
        name="your initial control effort nu(0)",
        hint="Evaluate z(0) = eta(0) - phi(xi(0)) first, then the law (4.33) with -k2*z.",
        rtol=1e-4,
    )


@cache
def _equilibrium_check():
    return make_choice_check(
        "(0, -1)",
        EQUILIBRIUM_OPTIONS,
        hints={
            "(0, 0)": "Evaluate xi' = f(xi) + eta at the origin: is it zero?",
            "(0, 1)": "At the equilibrium z = eta - phi(0) = 0: what is phi(0) for f = cos(xi)?",
            EQUILIBRIUM_OPTIONS[3]: "xi -> 0 and z -> 0 still hold: in (xi, z) the closed loop "
            "is the same linear system. Where is that point in (xi, eta)?",
        },
        name="your equilibrium",
    )


@cache
def _decay_check():
    return make_number_check(
        2.0,
        hints=[
            (1.0, "That is the rate of |z|; V is quadratic in z, so its rate is twice as large."),
            (6.0, "The bound must hold for every z: the weakest gain decides."),
            (12.0, "The bound must hold for every z: the weakest gain decides."),
        ],
        name="your decay rate",
        hint="Bound Vdot = -(k1 z1^2 + k2 z2^2 + k3 z3^2) by a multiple of V = |z|^2 / 2.",
        rtol=1e-6,
    )


def check_escape_time(answer):
    """Exercise 1: the open-loop escape time from ``ESCAPE_X0`` with ``nu = 0``, in seconds.

    Examples
    --------
    >>> check_escape_time(...).answered
    False
    """
    return _escape_check()(answer)


def check_virtual_control(answer):
    """Exercise 2: ``phi(xi)`` for ``xi' = xi**3 + xi**2 + eta`` (symbols ``xi``, ``k1``).

    Examples
    --------
    >>> import sympy as sp
    >>> xi = sp.Symbol("xi")
    >>> check_virtual_control(xi**3 + xi**2).passed
    False
    """
    return _phi_check()(answer)


def check_control_law(answer):
    """Exercise 3: the backstepping law ``nu(xi, eta)`` for ``xi' = xi**3 + xi**2 + eta``.

    Examples
    --------
    >>> check_control_law(...).answered
    False
    """
    return _law_check()(answer)


def check_initial_effort(answer):
    """Exercise 4: ``nu(0)`` from the notes' ``x0 = (1.8, 7.4)`` with gains ``EFFORT_GAINS``.

    Examples
    --------
    >>> check_initial_effort(0.0).passed
    False
    """
    return _effort_check()(answer)


def check_equilibrium(answer):
    """Exercise 5: where the closed loop settles for ``f = cos(xi)`` (one of the options).

    Examples
    --------
    >>> check_equilibrium("(0, 0)").passed
    False
    """
    return _equilibrium_check()(answer)


def check_decay_rate(answer):
    """Exercise 6: the rate ``lam`` in ``V(t) <= V(0) exp(-lam t)`` for gains ``(1, 2, 3)``.

    Examples
    --------
    >>> check_decay_rate(...).answered
    False
    """
    return _decay_check()(answer)
