"""One fixed design, many plants: the family of responses behind notes 1.3 and 1.4.

A nominal design is tuned for one parameter value; the real plant may have
another, or drift. :func:`response_family` applies the same controller to a
range of plant parameters and returns every response with a stability flag,
the picture that motivates adaptive control (re-tune as the plant changes)
and robust control (one design that is good enough for the whole range).

Examples
--------
>>> import numpy as np
>>> from nlctrl_helpers.course.nb01_beyond_nominal.cascade import CascadeGains, vehicle_loop
>>> t = np.linspace(0.0, 5.0, 501)
>>> fam = response_family(
...     lambda m: vehicle_loop("cascade", CascadeGains(50.0, 100.0, 2.0), mass=m),
...     [1.0, 2.0, 8.0], t)
>>> fam.stable.tolist()
[True, True, True]
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._lti import lsim
from nlctrl_helpers.core._validate import finite_array, finite_scalar

__all__ = ["Family", "response_family"]


@dataclass(frozen=True)
class Family:
    """Responses of one design across plant parameter values.

    Attributes
    ----------
    values : numpy.ndarray, shape (M,)
        Parameter values.
    t : numpy.ndarray, shape (N,)
        Time in s.
    outputs : numpy.ndarray, shape (M, N)
        The chosen output for each value; NaN once ``|y|`` passes the bound
        (an unstable member).
    stable : numpy.ndarray of bool, shape (M,)
        All closed-loop poles in the open left half-plane.
    max_real_pole : numpy.ndarray, shape (M,)
        Largest real part of the closed-loop poles (the decay rate when < 0).

    Examples
    --------
    >>> f = Family(np.ones(1), np.arange(2.0), np.zeros((1, 2)), np.ones(1, bool), -np.ones(1))
    >>> bool(f.stable.all())
    True
    """

    values: np.ndarray
    t: np.ndarray
    outputs: np.ndarray
    stable: np.ndarray
    max_real_pole: np.ndarray


def response_family(
    build: Callable,
    values,
    t,
    *,
    input_index: int = 0,
    output_index: int = 0,
    bound: float = 100.0,
) -> Family:
    """Step response of ``build(value)`` for every value.

    Parameters
    ----------
    build : callable
        ``build(value) -> control.StateSpace``: the closed loop with the plant
        parameter set to ``value`` (and the controller unchanged).
    values : array_like, shape (M,)
        Parameter values.
    t : array_like, shape (N,)
        Evenly spaced time grid in s.
    input_index, output_index : int
        Which input gets the unit step and which output is returned.
    bound : float
        Outputs beyond ``|y| > bound`` are replaced by NaN from there on.

    Returns
    -------
    Family

    Examples
    --------
    >>> import control
    >>> fam = response_family(lambda a: control.ss([[-a]], [[a]], [[1.0]], [[0.0]]),
    ...                       [1.0, -1.0], np.linspace(0.0, 3.0, 301))
    >>> fam.stable.tolist(), round(float(fam.outputs[0, -1]), 3)  # 1 - exp(-3)
    ([True, False], 0.95)
    """
    if not callable(build):
        raise ValueError("build must be a callable value -> control.StateSpace")
    values = finite_array(values, "values", ndim=1)
    t = finite_array(t, "t", ndim=1)
    lim = finite_scalar(bound, "bound", low=0.0, low_open=True)
    outs, stable, rate = [], [], []
    for v in values:
        sys = build(float(v))
        if not (0 <= input_index < sys.ninputs and 0 <= output_index < sys.noutputs):
            raise ValueError(
                f"input_index must be in [0, {sys.ninputs - 1}] and output_index in "
                f"[0, {sys.noutputs - 1}]"
            )
        poles = np.linalg.eigvals(np.asarray(sys.A)) if sys.nstates else np.array([-np.inf])
        U = np.zeros((sys.ninputs, t.size))
        U[input_index] = 1.0
        with np.errstate(over="ignore", invalid="ignore"):
            y = lsim(sys, t, U)
        y = y[output_index].copy()
        bad = ~(np.abs(y) <= lim)
        if bad.any():
            y[np.argmax(bad) :] = np.nan
        outs.append(y)
        rate.append(float(np.max(poles.real)))
        stable.append(rate[-1] < 0)
    return Family(values, t, np.array(outs), np.array(stable), np.array(rate))
