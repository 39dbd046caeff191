"""Indirect adaptive control of ``xdot = a x + u``: identify the plant, then design.

The plant is controlled by a computer with period ``h`` (zero-order hold). Its
exact sampled model is ``x[k+1] = alpha x[k] + beta u[k]`` with
``alpha = e^{a h}``, ``beta = (e^{a h} - 1)/a`` (:func:`zoh_first_order`).
At every sample the :class:`IndirectMRAC` controller

1. **identifies**: updates ``(alpha, beta)`` by recursive least squares from
   the last sample ``(x[k-1], u[k-1]) -> x[k]``;
2. **designs** from the estimate (certainty equivalence): the input that would
   make the next state follow the sampled reference model
   ``xm[k+1] = alpha_m xm[k] + (1 - alpha_m) r[k]``, ``alpha_m = e^{-a_m h}``:
   ``u[k] = ((alpha_m - alpha_hat) x[k] + (1 - alpha_m) r[k]) / beta_hat``.

The plant's pole follows from the estimate, ``a_hat = ln(alpha_hat) / h`` - a
direct scheme never gives it.

Examples
--------
>>> alpha, beta = zoh_first_order(1.0, 0.1)
>>> round(alpha, 6), round(beta, 6)
(1.105171, 0.105171)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import REFERENCE_KINDS, T, reference_signal
from nlctrl_helpers.course.nb03_adaptive.estimation import RecursiveLeastSquares

__all__ = ["IndirectMRAC", "first_order_plant", "simulate_indirect", "zoh_first_order"]


def zoh_first_order(a, period) -> tuple[float, float]:
    """Exact zero-order-hold model ``(alpha, beta)`` of ``xdot = a x + u``.

    Examples
    --------
    >>> zoh_first_order(0.0, 0.5)  # an integrator: beta = h
    (1.0, 0.5)
    """
    a = finite_scalar(a, "a")
    h = positive(period, "period")
    alpha = float(np.exp(a * h))
    beta = h if a == 0 else float(np.expm1(a * h) / a)
    return alpha, beta


def first_order_plant() -> SymbolicSystem:
    """Return the plant ``xdot = a x + u`` with input ``u`` and parameter ``a``.

    Examples
    --------
    >>> first_order_plant().rhs[0]
    a*x + u
    """
    from nlctrl_helpers.course.nb03_adaptive.mrac import first_order_parameters

    x, u = sp.symbols("x u", real=True)
    a = first_order_parameters()[0]
    return SymbolicSystem([x], [a.symbol * x + u], inputs=[u], params=[a], time=T, name="plant")


class IndirectMRAC:
    """Sampled-data indirect adaptive controller (RLS identification + model matching).

    Call it as ``controller(t_k, x_k) -> u_k``, the interface of
    :func:`~nlctrl_helpers.core.simulation.simulate_sampled`.

    Parameters
    ----------
    period : float
        Sampling period ``h`` > 0.
    a_m : float
        Reference-model pole is at ``-a_m`` (> 0).
    reference : callable
        ``r(t)``, evaluated at the sample times.
    a_guess : float, optional
        Prior guess of ``a``; the initial estimate is its exact sampled model.
    p0 : float, optional
        Initial RLS covariance scale.
    forgetting : float, optional
        RLS forgetting factor in ``(0, 1]``.
    beta_min : float, optional
        Smallest ``|beta_hat|`` used in the design (avoids division by ~0).

    Attributes
    ----------
    rls : RecursiveLeastSquares
    history : dict of list
        ``t``, ``alpha``, ``beta``, ``a_hat``, ``u``, ``xm`` at every sample.

    Examples
    --------
    >>> ctrl = IndirectMRAC(0.1, 2.0, lambda t: 1.0)
    >>> u0 = ctrl(0.0, np.array([0.0]))
    >>> round(float(u0[0]), 6)  # (1 - e^{-0.2}) / 0.1 for x = 0, r = 1, a_guess = 0
    1.812692
    """

    def __init__(
        self,
        period: float,
        a_m: float,
        reference: Callable[[float], float],
        *,
        a_guess: float = 0.0,
        p0: float = 1e4,
        forgetting: float = 1.0,
        beta_min: float = 1e-3,
    ):
        self.period = positive(period, "period")
        self.a_m = positive(a_m, "a_m")
        if not callable(reference):
            raise ValueError("reference must be a callable r(t)")
        self.reference = reference
        self.alpha_m = float(np.exp(-self.a_m * self.period))
        self.beta_min = positive(beta_min, "beta_min")
        self.rls = RecursiveLeastSquares(
            2, theta0=zoh_first_order(a_guess, self.period), p0=p0, forgetting=forgetting
        )
        self._last = None
        self._xm = None
        self.history: dict[str, list] = {k: [] for k in ("t", "alpha", "beta", "a_hat", "u", "xm")}

    @property
    def a_hat(self) -> float:
        """Estimated continuous-time pole ``ln(alpha_hat)/h`` (NaN if ``alpha_hat <= 0``).

        Examples
        --------
        >>> round(IndirectMRAC(0.1, 1.0, lambda t: 0.0, a_guess=0.7).a_hat, 12)
        0.7
        """
        alpha = self.rls.theta[0]
        return float(np.log(alpha) / self.period) if alpha > 0 else float("nan")

    def __call__(self, t, x) -> np.ndarray:
        """Identify from the last sample, then return the designed input ``u_k``."""
        x = float(finite_array(x, "x", shape=(1,))[0])
        r = float(self.reference(t))
        if self._last is not None:
            self.rls.update(self._last, x)
            self._xm = self.alpha_m * self._xm + (1 - self.alpha_m) * self._r_last
        else:
            self._xm = x
        alpha, beta = self.rls.theta
        if abs(beta) < self.beta_min:
            beta = self.beta_min if beta >= 0 else -self.beta_min
        u = ((self.alpha_m - alpha) * x + (1 - self.alpha_m) * r) / beta
        self._last = np.array([x, u])
        self._r_last = r
        for key, value in zip(
            self.history,
            (t, self.rls.theta[0], self.rls.theta[1], self.a_hat, u, self._xm),
            strict=True,
        ):
            self.history[key].append(float(value))
        return np.array([u])


def simulate_indirect(
    params: dict | None = None,
    reference: str = "sine",
    *,
    t_final: float = 30.0,
    period: float = 0.1,
    x0: float = 0.0,
    a_guess: float = 0.0,
    p0: float = 1e4,
):
    """Simulate the plant under :class:`IndirectMRAC` (parameters as in ``first_order_mrac``).

    Parameters
    ----------
    params : dict, optional
        ``a, a_m, A, omega`` (defaults of
        :func:`~.mrac.first_order_parameters`; ``gamma`` is ignored).
    reference : {"none", "step", "sine", "square"}
        Reference type.
    t_final, period : float, optional
        Horizon and sampling period.
    x0, a_guess, p0 : float, optional
        Initial state, prior guess of ``a`` and RLS covariance scale.

    Returns
    -------
    trajectory : Trajectory
        From :func:`~nlctrl_helpers.core.simulation.simulate_sampled`.
    controller : IndirectMRAC
        With its ``history`` of estimates.

    Examples
    --------
    >>> tr, ctrl = simulate_indirect({"a": 1.0}, "sine", t_final=20.0)
    >>> tr.ok, abs(ctrl.a_hat - 1.0) < 1e-4
    (True, True)
    """
    from nlctrl_helpers.core.simulation import simulate_sampled
    from nlctrl_helpers.course.nb03_adaptive.mrac import first_order_mrac

    if reference not in REFERENCE_KINDS:
        raise ValueError(f"reference must be one of {REFERENCE_KINDS}, got {reference!r}")
    system = first_order_mrac("step")
    values = dict(zip((p.name for p in system.params), system.resolve_params(params), strict=True))
    r_expr = reference_signal(reference, values["A"], values["omega"])
    r_fn = sp.lambdify(T, r_expr, modules="math")
    ctrl = IndirectMRAC(period, values["a_m"], r_fn, a_guess=a_guess, p0=p0)
    tr = simulate_sampled(
        first_order_plant(), ctrl, [x0], t_final, period, {"a": values["a"]}, points_per_period=3
    )
    return tr, ctrl
