"""Exercise checks of notebook 02 (optimal control and MPC, notes 2.1-2.2).

Each ``check_*`` takes the student's answer and returns a
:class:`~nlctrl_helpers.grading.checks.CheckResult`; the expected answers stay in this module and
are never shown. A check is built on its first call, so importing this module costs nothing.

1. :func:`check_closed_loop_factor` - scalar receding horizon by hand: the closed-loop
   factor of ``x+ = 1.2 x + u`` under MPC with ``T = 2``, ``g = x^2 + 10 u^2``.
2. :func:`check_min_horizon` - the shortest horizon that stabilises the pendulum without a
   terminal cost, for the heavier input weight ``R = 1`` (``Q = I``; the notebook shows
   ``R = 0.1``).
3. :func:`check_horizon_cost` - write the cost ``J(x0, U)`` with the right index alignment.
4. :func:`check_printed_cost_effect` - what the input weight does under the cost as printed.

Examples
--------
>>> check_min_horizon(...).answered
False
"""

from __future__ import annotations

from functools import cache

import numpy as np

from nlctrl_helpers.grading.checks import make_choice_check, make_function_check, make_number_check

__all__ = [
    "MIN_HORIZON_R",
    "PRINTED_COST_OPTIONS",
    "check_closed_loop_factor",
    "check_horizon_cost",
    "check_min_horizon",
    "check_printed_cost_effect",
    "horizon_cost_problem",
]

#: Options of exercise 4.
PRINTED_COST_OPTIONS = (
    "the applied input gets smaller in magnitude",
    "the applied input gets larger in magnitude",
    "the applied input does not change",
)

_A, _B, _R = 1.2, 1.0, 20.0  # exercise 1

#: Input weight of exercise 2.
MIN_HORIZON_R = 1.0


def _scalar_lqr_gain(a, b, q, r):
    """Infinite-horizon LQR gain of ``x+ = a x + b u``, cost ``q x^2 + r u^2`` (scalar DARE).

    The DARE ``p = q + a^2 p - a^2 b^2 p^2 / (r + b^2 p)`` is the quadratic
    ``b^2 p^2 + (r - q b^2 - a^2 r) p - q r = 0``; its positive root gives
    ``k = a b p / (r + b^2 p)``. Closed form instead of python-control, whose import takes seconds.

    Examples
    --------
    >>> round(_scalar_lqr_gain(1.0, 1.0, 1.0, 1.0), 6)  # p = golden ratio, k = p / (1 + p)
    0.618034
    """
    lin = r - q * b**2 - a**2 * r
    p = (-lin + np.sqrt(lin**2 + 4 * b**2 * q * r)) / (2 * b**2)
    return float(a * b * p / (r + b**2 * p))


@cache
def _factor_check():
    k0 = _A * _B / (_R + _B**2)  # Riccati with P_2 = 0: P_1 = Q = 1, K_0 = a b P_1 / (r + b^2 P_1)
    return make_number_check(
        _A - _B * k0,
        hints=[
            (_A, "That is the open loop: with T = 2 the first input moves x_1, which is costed."),
            (
                0.0,
                "Zero is the dead-beat answer of the cost as printed in notes 2.2, which does "
                "not weigh the applied input (see the erratum box).",
            ),
            (
                _A - _B * _scalar_lqr_gain(_A, _B, 1.0, _R),
                "That is the infinite-horizon LQR loop: the horizon here is only T = 2.",
            ),
        ],
        name="your closed-loop factor",
        hint="Minimise x0^2 + r u0^2 + x1^2 + r u1^2 with x1 = a x0 + b u0: u1 = 0, and "
        "setting dJ/du0 = 0 gives u0 = -K0 x0; the factor is a - b K0.",
        rtol=1e-4,
    )


def check_closed_loop_factor(answer):
    """Check the closed-loop factor of the horizon-2 receding-horizon law (exercise 1).

    Parameters
    ----------
    answer : float
        The number ``lambda`` with ``x[k+1] = lambda x_k`` under MPC.

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_closed_loop_factor(1.2).passed
    False
    """
    return _factor_check()(answer)


@cache
def _min_horizon():
    from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
    from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import horizon_stability

    A, B = inverted_pendulum().linearize([0.0, 0.0])
    horizons = list(range(1, 61))
    rho = horizon_stability(A, B, np.eye(2), MIN_HORIZON_R, horizons)
    return horizons[int(np.argmax(rho < 1))]


@cache
def _horizon_check():
    t_min = _min_horizon()
    return make_number_check(
        t_min,
        hints=[
            (t_min - 1, "Almost: at that horizon the spectral radius is still above 1."),
            (t_min + 1, "That horizon stabilises, but so does a shorter one."),
        ],
        name="your horizon",
        hint="Compute horizon_stability(A, B, Q, R, range(1, 31)) with R = 1 for the "
        "linearised pendulum and look for the first spectral radius below 1.",
        rtol=1e-9,
        atol=1e-9,
    )


def check_min_horizon(answer):
    """Check the shortest stabilising horizon without terminal cost, for R = 1 (exercise 2).

    Parameters
    ----------
    answer : int
        The horizon ``T``.

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_min_horizon(1).passed
    False
    """
    return _horizon_check()(answer)


@cache
def horizon_cost_problem():
    """Return the problem of exercise 3: pendulum, ``T = 5``, ``Q = diag(1, 0.1)``, ``R = 0.1``.

    Returns
    -------
    FiniteHorizonProblem
        Use its ``rollout(x0, U)`` inside your cost function.

    Examples
    --------
    >>> horizon_cost_problem().horizon
    5
    """
    from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
    from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import FiniteHorizonProblem

    return FiniteHorizonProblem(inverted_pendulum(), 5, Q=[1.0, 0.1], R=0.1)


@cache
def _cost_check():
    prob = horizon_cost_problem()
    notes = prob.replace(cost_alignment="notes-2.2")
    rng = np.random.default_rng(2)
    samples = [
        (rng.uniform(-0.5, 0.5, size=2), rng.uniform(-2.0, 2.0, size=(1, 5))) for _ in range(4)
    ]

    def with_final_state(x0, U):
        X = prob.rollout(x0, U)
        return float(prob.cost(x0, U) + X[:, 5] @ prob.Q @ X[:, 5])

    return make_function_check(
        prob.cost,
        samples,
        hints=[
            (
                notes.cost,
                "That is the cost as printed in notes 2.2 (sum from l = 1): it leaves out the "
                "input u_0 that MPC applies. Start the sum at k = 0.",
            ),
            (
                with_final_state,
                "x_T has no running cost here (no terminal weight): the sum runs to T - 1.",
            ),
        ],
        name="your cost function",
        hint="J = sum over k = 0..T-1 of x_k' Q x_k + u_k' R u_k, with X = rollout(x0, U) "
        "(X has T + 1 columns x_0..x_T, U has T columns).",
        rtol=1e-8,
    )


def check_horizon_cost(answer_fn):
    """Check a function ``cost(x0, U)`` for the problem of exercise 3.

    Parameters
    ----------
    answer_fn : callable
        ``cost(x0, U) -> float`` with ``x0`` of shape ``(2,)`` and ``U`` of shape ``(1, 5)``.

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_horizon_cost(lambda x0, U: 0.0).passed
    False
    """
    return _cost_check()(answer_fn)


@cache
def _printed_check():
    return make_choice_check(
        PRINTED_COST_OPTIONS[2],
        PRINTED_COST_OPTIONS,
        hints={
            PRINTED_COST_OPTIONS[0]: "That is what the corrected cost does. In the printed "
            "cost, which term weighs u_k?",
            PRINTED_COST_OPTIONS[1]: "Look at which terms of the printed sum contain u_k at all.",
        },
        name="your choice",
    )


def check_printed_cost_effect(answer):
    """Check the concept question on the cost as printed in notes 2.2 (exercise 4).

    Parameters
    ----------
    answer : str
        One of :data:`PRINTED_COST_OPTIONS` (or its letter ``"a"``, ``"b"``, ``"c"``).

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_printed_cost_effect("a").passed
    False
    """
    return _printed_check()(answer)
