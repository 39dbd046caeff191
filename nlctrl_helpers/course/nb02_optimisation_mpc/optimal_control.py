r"""Finite-horizon nonlinear optimal control by single shooting (notes section 2.1).

Problem: for a discrete-time plant ``x[k+1] = f(k, x_k, u_k, p)`` from a given ``x_0``,
choose ``u_0..u_{T-1}`` to minimise

.. math:: J = \sum_{k=0}^{T-1} \left(x_k^\top Q x_k + u_k^\top R u_k\right) + x_T^\top P x_T

subject to input bounds ``u_low <= u_k <= u_high`` and state bounds
``x_low <= x_k <= x_high`` (``k = 1..T``). This is the notes' 2.1 cost with the index
started at 0 (the notes count ``u_1..u_T`` from ``x_1``), plus an optional terminal
cost. The decision variables are the inputs only ("single shooting"): the states follow
by rolling the model out. The exact gradient comes from the adjoint (backward) recursion
on the sympy Jacobians of ``f``, the state-constraint Jacobian from forward sensitivities,
and scipy's SLSQP does the optimisation.

An optimiser can report success at a wrong point, or fail at a right one, so a result
carries its own evidence: scipy's flag, the largest constraint violation, and
:func:`verify_optimality` checks first-order (KKT) stationarity with multipliers found
independently (non-negative least squares) and compares the cost with random feasible
perturbations.

Examples
--------
>>> import sympy as sp
>>> from nlctrl_helpers.core.systems import SymbolicSystem
>>> x, u = sp.symbols("x u")
>>> plant = SymbolicSystem([x], [x + u], inputs=[u], kind="discrete")
>>> res = FiniteHorizonProblem(plant, 3, Q=1.0, R=1.0).solve([1.0])
>>> res.status, round(res.cost, 6)  # x0' P0 x0 from the Riccati recursion: 1.6
('ok', 1.6)
"""

from __future__ import annotations

import time as _time
import warnings
import weakref
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from nlctrl_helpers.core._blas_threads import single_blas_thread
from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core._validate import BudgetExceeded, finite_array, finite_scalar
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import bounds_pair, psd_matrix

__all__ = [
    "FiniteHorizonProblem",
    "OptimalControlResult",
    "OptimalityReport",
    "kkt_residual",
    "verify_optimality",
]

ALIGNMENTS = ("standard", "notes-2.2")
STATUSES = ("ok", "infeasible", "max_iter", "failed", "budget", "error")

_COMPILED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class _NonFinite(Exception):
    """The rollout left the finite numbers."""


def _compile(system: SymbolicSystem):
    """Return ``fn(k, *x, *u, *p) -> [f..., A..., B...]`` (cached per system)."""
    fn = _COMPILED.get(system)
    if fn is None:
        a, b = system.jacobians()
        exprs = list(system.rhs) + list(a) + list(b)
        args = (system.time, *system.states, *system.inputs, *(p.symbol for p in system.params))
        try:
            fn = lambdify(args, exprs, modules="math")
            fn(*[0.1 + 0.01 * i for i in range(len(args))])
        except (NameError, TypeError, AttributeError, KeyError):
            fn = lambdify(args, exprs, modules="numpy")
        except (ArithmeticError, ValueError):
            pass  # singular at the probe point only
        _COMPILED[system] = fn
    return fn


@dataclass
class OptimalControlResult:
    """Solution of a :class:`FiniteHorizonProblem`, with the evidence to trust it.

    Attributes
    ----------
    u : numpy.ndarray, shape (m, T)
        Input sequence ``u_0..u_{T-1}``.
    x : numpy.ndarray, shape (n, T + 1)
        State trajectory ``x_0..x_T`` it produces on the model.
    t : numpy.ndarray, shape (T + 1,)
        Times ``k dt`` if the system has a parameter ``dt``, else step indices.
    cost : float
        The cost ``J`` of ``u``.
    status : str
        ``"ok"`` (converged and feasible), ``"infeasible"`` (constraints violated by
        more than the tolerance), ``"max_iter"``, ``"failed"`` (another solver stop),
        ``"budget"`` (wall-clock budget ran out) or ``"error"`` (the rollout overflowed).
    message : str
        What happened, in words (includes scipy's own message).
    max_violation : float
        Largest violation of an input or state bound (0 when feasible).
    nit, nfev : int
        SLSQP iterations and cost evaluations.
    wall_time : float
        Seconds spent.
    scipy_status : int or None
        SLSQP's exit code.
    multipliers : numpy.ndarray
        SLSQP's multipliers of the state constraints (empty without state bounds).

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x, u = sp.symbols("x u")
    >>> plant = SymbolicSystem([x], [x + u], inputs=[u], kind="discrete")
    >>> res = FiniteHorizonProblem(plant, 2, u_bounds=(-0.1, 0.1)).solve([1.0])
    >>> res.ok, res.u.round(3).tolist()  # u_1 only moves x_2, which is not costed
    (True, [[-0.1, 0.0]])
    """

    u: np.ndarray
    x: np.ndarray
    t: np.ndarray
    cost: float
    status: str
    message: str
    max_violation: float
    nit: int = 0
    nfev: int = 0
    wall_time: float = 0.0
    scipy_status: int | None = None
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def ok(self) -> bool:
        """True when the solver converged to a feasible point."""
        return self.status == "ok"

    def __repr__(self) -> str:
        # no wall time or iteration count: they are the machine's (``wall_time``, ``nit``)
        return (
            f"<OptimalControlResult {self.status}: J={self.cost:.6g}, T={self.u.shape[1]}, "
            f"violation={self.max_violation:.2g}>"
        )


class FiniteHorizonProblem:
    r"""A finite-horizon optimal control problem on a discrete-time nonlinear plant.

    Parameters
    ----------
    system : SymbolicSystem
        Discrete-time plant (``kind="discrete"``) with at least one input.
    horizon : int
        Number of inputs ``T >= 1``.
    Q : array_like, optional
        State weight: scalar, diagonal entries or ``(n, n)`` matrix, positive semidefinite.
    R : array_like, optional
        Input weight, positive definite.
    P : array_like, optional
        Terminal weight on ``x_T``, positive semidefinite (none by default).
    u_bounds, x_bounds : tuple (low, high), optional
        Bounds on every input ``u_k`` and on the predicted states ``x_1..x_T``; each side a
        number, one number per entry, or ``None``; use ``+-inf`` for a free entry.
    params : mapping, optional
        Model parameter values by name (the model used for prediction).
    cost_alignment : {"standard", "notes-2.2"}, optional
        ``"standard"``: the cost above, in which the first input ``u_0`` (the one MPC
        applies) is weighted. ``"notes-2.2"``: the receding-horizon cost as printed in
        notes 2.2, :math:`\sum_{\ell=1}^{T} g(x_\ell, u_\ell)` (``+ x_T'Px_T``), in
        which ``u_0`` is not weighted; its last input ``u_T`` affects no costed state,
        so its optimum is ``0`` and it is left out. Kept to demonstrate erratum
        ``2.2-applied-input-unweighted``; do not use it for design.

    Examples
    --------
    >>> from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
    >>> prob = FiniteHorizonProblem(inverted_pendulum(), 20, Q=[1, 0.1], R=0.1,
    ...                             u_bounds=(-3, 3))
    >>> res = prob.solve([0.2, 0.0])
    >>> res.ok, bool(np.all(np.abs(res.u) <= 3 + 1e-9)), res.x.shape
    (True, True, (2, 21))
    """

    def __init__(
        self,
        system: SymbolicSystem,
        horizon: int,
        Q=1.0,
        R=1.0,
        P=None,
        *,
        u_bounds=None,
        x_bounds=None,
        params: Mapping[str, float] | None = None,
        cost_alignment: str = "standard",
    ):
        if not isinstance(system, SymbolicSystem):
            raise ValueError(f"system must be a SymbolicSystem, got {type(system).__name__}")
        if system.kind != "discrete":
            raise ValueError(
                "system must be discrete-time (kind='discrete'): x[k+1] = f(k, x, u, p); "
                f"got kind={system.kind!r} (discretise it first)"
            )
        if system.n_inputs < 1:
            raise ValueError("system must have at least one input to optimise")
        if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
            raise ValueError(f"horizon must be an integer >= 1, got {horizon!r}")
        if cost_alignment not in ALIGNMENTS:
            raise ValueError(f"cost_alignment must be one of {ALIGNMENTS}, got {cost_alignment!r}")
        self.system = system
        self.horizon = int(horizon)
        n, m = system.n_states, system.n_inputs
        self.n_states, self.n_inputs = n, m
        self.Q = psd_matrix(Q, "Q", n, strict=False)
        self.R = psd_matrix(R, "R", m, strict=True)
        self.P = np.zeros((n, n)) if P is None else psd_matrix(P, "P", n, strict=False)
        self.u_bounds = (
            (np.full(m, -np.inf), np.full(m, np.inf))
            if u_bounds is None
            else bounds_pair(u_bounds, "u_bounds", m)
        )
        self.x_bounds = (
            (np.full(n, -np.inf), np.full(n, np.inf))
            if x_bounds is None
            else bounds_pair(x_bounds, "x_bounds", n)
        )
        self.params = dict(params or {})
        self._pvals = tuple(float(v) for v in system.resolve_params(self.params))
        self.cost_alignment = cost_alignment
        self._fn = _compile(system)
        T = self.horizon
        if cost_alignment == "standard":
            self._qw = np.r_[np.ones(T), 0.0]
            self._rw = np.ones(T)
        else:
            self._qw = np.r_[0.0, np.ones(T)]
            self._rw = np.r_[0.0, np.ones(T - 1)]
        self._P_end = self._qw[T] * self.Q + self.P
        names = [p.name for p in system.params]
        self.dt = self._pvals[names.index("dt")] if "dt" in names else None
        lo, hi = self.x_bounds
        self._x_lo_idx = np.flatnonzero(np.isfinite(lo))
        self._x_hi_idx = np.flatnonzero(np.isfinite(hi))

    @classmethod
    def from_sympy(
        cls,
        system: SymbolicSystem,
        horizon: int,
        running_cost,
        terminal_cost=0,
        constraints=(),
        *,
        params: Mapping[str, float] | None = None,
        cost_alignment: str = "standard",
    ) -> FiniteHorizonProblem:
        r"""Build the problem from its formulas: sympy costs and bounds in the plant's symbols.

        Parameters
        ----------
        system, horizon
            As for the constructor.
        running_cost : sympy expression
            ``g(x, u) = x'Qx + u'Ru`` in ``system.states`` and ``system.inputs``: a quadratic
            form (every term of degree two, numeric coefficients, no ``x``-``u`` cross terms).
            ``Q`` and ``R`` are read off as half its Hessian.
        terminal_cost : sympy expression, optional
            ``V_f(x_T) = x'Px`` in the states (``0``: none).
        constraints : sequence of sympy relations, optional
            Each ``Abs(v) <= c``, ``v <= c`` or ``v >= c`` with ``v`` a state or an input and
            ``c`` a number: bounds on every input ``u_0..u_{T-1}`` and on the predicted states
            ``x_1..x_T``. Several bounds on one side of a variable: the tightest counts.
        params, cost_alignment
            As for the constructor.

        Returns
        -------
        FiniteHorizonProblem
            The same problem as the constructor with the weights and bounds read off.

        Examples
        --------
        >>> from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
        >>> pend = inverted_pendulum()
        >>> theta, omega = pend.states
        >>> (u,) = pend.inputs
        >>> prob = FiniteHorizonProblem.from_sympy(
        ...     pend, 20, theta**2 + omega**2 / 10 + u**2 / 10, 0, [sp.Abs(u) <= 3, omega >= -1]
        ... )
        >>> prob.Q.tolist(), prob.R.tolist(), prob.u_bounds[1].tolist(), prob.x_bounds[0].tolist()
        ([[1.0, 0.0], [0.0, 0.1]], [[0.1]], [3.0], [-inf, -1.0])
        >>> FiniteHorizonProblem.from_sympy(pend, 20, theta**2 + u)
        Traceback (most recent call last):
        ...
        ValueError: running_cost must be a quadratic form x'Qx + u'Ru (every term of degree 2), got theta**2 + u
        """  # noqa: E501
        if not isinstance(system, SymbolicSystem):
            raise ValueError(f"system must be a SymbolicSystem, got {type(system).__name__}")
        states, inputs = list(system.states), list(system.inputs)
        n = len(states)
        H = _quadratic_form(running_cost, states + inputs, "running_cost", "x'Qx + u'Ru")
        if np.any(H[:n, n:] != 0):
            raise ValueError(
                "running_cost must not couple states and inputs (no x'Su cross terms), got "
                f"{sp.sympify(running_cost)}"
            )
        P = _quadratic_form(terminal_cost, states, "terminal_cost", "x'Px")
        u_bounds, x_bounds = _bounds_from_relations(constraints, states, inputs)
        return cls(
            system,
            horizon,
            Q=H[:n, :n],
            R=H[n:, n:],
            P=P if P.any() else None,
            u_bounds=u_bounds,
            x_bounds=x_bounds,
            params=params,
            cost_alignment=cost_alignment,
        )

    def __repr__(self) -> str:
        return (
            f"<FiniteHorizonProblem {self.system.name or 'plant'}: T={self.horizon}, "
            f"n={self.n_states}, m={self.n_inputs}, alignment={self.cost_alignment}>"
        )

    def replace(self, **changes) -> FiniteHorizonProblem:
        """Return a copy with some constructor arguments changed (e.g. ``horizon=10``).

        Examples
        --------
        >>> from nlctrl_helpers.course.nb02_optimisation_mpc import discrete_plants
        >>> inverted_pendulum = discrete_plants.inverted_pendulum
        >>> FiniteHorizonProblem(inverted_pendulum(), 5).replace(horizon=8).horizon
        8
        """
        args = {
            "system": self.system,
            "horizon": self.horizon,
            "Q": self.Q,
            "R": self.R,
            "P": self.P,
            "u_bounds": self.u_bounds,
            "x_bounds": self.x_bounds,
            "params": self.params,
            "cost_alignment": self.cost_alignment,
        }
        unknown = set(changes) - set(args)
        if unknown:
            raise ValueError(f"unknown argument(s) {sorted(unknown)}; allowed: {sorted(args)}")
        args.update(changes)
        return FiniteHorizonProblem(args.pop("system"), args.pop("horizon"), **args)

    # ------------------------------------------------------------------ evaluation
    def _check_x0(self, x0) -> np.ndarray:
        return finite_array(x0, "x0", shape=(self.n_states,))

    def _check_u(self, U, name: str = "U") -> np.ndarray:
        U = finite_array(U, name, ndim=(1, 2))
        if U.ndim == 1 and self.n_inputs == 1:
            U = U[None, :]
        if U.shape != (self.n_inputs, self.horizon):
            raise ValueError(
                f"{name} must have shape ({self.n_inputs}, {self.horizon}) (inputs x steps), "
                f"got {U.shape}"
            )
        return U

    def _roll(self, x0: np.ndarray, U: np.ndarray, jac: bool):
        """Roll the model out; with ``jac`` also return the Jacobians ``A_k``, ``B_k``.

        The loop works on Python floats (the lambdified ``math`` function is several
        times faster on them than numpy on tiny arrays); arrays are built once at the end.
        """
        n, m, T = self.n_states, self.n_inputs, self.horizon
        fn, pv = self._fn, self._pvals
        x = [float(v) for v in x0]
        inputs = U.T.tolist()
        rows = []
        k = 0
        try:
            for k in range(T):
                out = fn(k, *x, *inputs[k], *pv)
                rows.append(out)
                x = out[:n]
        except (OverflowError, ValueError, ZeroDivisionError, TypeError) as exc:
            raise _NonFinite(f"the model rollout failed at step {k}: {exc}") from None
        arr = np.array(rows, dtype=float)
        finite = np.isfinite(arr[:, :n]).all(axis=1)
        if not finite.all():
            first = int(np.argmin(finite)) + 1
            raise _NonFinite(f"the model rollout became non-finite at step {first}")
        X = np.empty((n, T + 1))
        X[:, 0] = x0
        X[:, 1:] = arr[:, :n].T
        if not jac:
            return X, None, None
        As = arr[:, n : n + n * n].reshape(T, n, n)
        Bs = arr[:, n + n * n :].reshape(T, n, m)
        return X, As, Bs

    def rollout(self, x0, U) -> np.ndarray:
        """States ``x_0..x_T`` of the model under the inputs ``U``.

        Parameters
        ----------
        x0 : array_like, shape (n,)
        U : array_like, shape (m, T)

        Returns
        -------
        numpy.ndarray, shape (n, T + 1)

        Examples
        --------
        >>> import sympy as sp
        >>> from nlctrl_helpers.core.systems import SymbolicSystem
        >>> x, u = sp.symbols("x u")
        >>> prob = FiniteHorizonProblem(SymbolicSystem([x], [2 * x + u], inputs=[u],
        ...                                            kind="discrete"), 2)
        >>> prob.rollout([1.0], [[0.0, -1.0]]).tolist()
        [[1.0, 2.0, 3.0]]
        """
        return self._evaluate(x0, U, lambda X, U: X)

    def _evaluate(self, x0, U, measure, *, jac: bool = False, blown_up=None):
        """Check ``x0`` and ``U``, roll the model out and return ``measure(X, U[, As, Bs])``.

        A rollout that fails or leaves the finite numbers returns ``blown_up`` if it
        is given (``inf`` for a cost or a violation) and raises ``ValueError`` if not.
        """
        x0, U = self._check_x0(x0), self._check_u(U)
        try:
            X, As, Bs = self._roll(x0, U, jac=jac)
        except _NonFinite as exc:
            if blown_up is None:
                raise ValueError(str(exc)) from None
            return blown_up
        return measure(X, U, As, Bs) if jac else measure(X, U)

    def guess_from_feedback(self, x0, law) -> np.ndarray:
        """Return the inputs a feedback law would apply on the model, clipped to the bounds.

        Single shooting on an unstable plant can fail from a zero initial guess (the
        predicted states run far away and the solver cannot find its way back to the
        feasible set); the rollout of a stabilising law such as LQR is a far better start.

        Parameters
        ----------
        x0 : array_like, shape (n,)
        law : callable
            ``law(k, x) -> u`` of shape ``(m,)``, e.g.
            :func:`~.linear_quadratic.linear_feedback`.

        Returns
        -------
        numpy.ndarray, shape (m, T)

        Examples
        --------
        >>> import sympy as sp
        >>> from nlctrl_helpers.core.systems import SymbolicSystem
        >>> x, u = sp.symbols("x u")
        >>> prob = FiniteHorizonProblem(SymbolicSystem([x], [x + u], inputs=[u],
        ...                                            kind="discrete"), 3, u_bounds=(-0.3, 0.3))
        >>> prob.guess_from_feedback([1.0], lambda k, x: -0.5 * x).round(6).tolist()
        [[-0.3, -0.3, -0.2]]
        """
        x = self._check_x0(x0).copy()
        lo, hi = self.u_bounds
        U = np.empty((self.n_inputs, self.horizon))
        for k in range(self.horizon):
            uk = finite_array(law(k, x.copy()), "law(k, x)", ndim=(0, 1)).reshape(-1)
            if uk.shape != (self.n_inputs,):
                raise ValueError(f"law(k, x) must return {self.n_inputs} input value(s)")
            U[:, k] = np.clip(uk, lo, hi)
            try:
                out = self._fn(k, *x.tolist(), *U[:, k].tolist(), *self._pvals)
            except (OverflowError, ValueError, ZeroDivisionError) as exc:
                raise ValueError(f"the model rollout failed at step {k}: {exc}") from None
            x = np.array(out[: self.n_states], dtype=float)
        return U

    def _cost_of(self, X: np.ndarray, U: np.ndarray) -> float:
        T = self.horizon
        Xs = X[:, :T]
        state = np.einsum("ik,ij,jk->k", Xs, self.Q, Xs) @ self._qw[:T]
        inputs = np.einsum("ik,ij,jk->k", U, self.R, U) @ self._rw
        return float(state + inputs + X[:, T] @ self._P_end @ X[:, T])

    def cost(self, x0, U) -> float:
        """Return the cost ``J`` of the inputs ``U`` from ``x0`` (constraints not included).

        Examples
        --------
        >>> import sympy as sp
        >>> from nlctrl_helpers.core.systems import SymbolicSystem
        >>> x, u = sp.symbols("x u")
        >>> prob = FiniteHorizonProblem(SymbolicSystem([x], [x + u], inputs=[u],
        ...                                            kind="discrete"), 1, Q=1, R=2, P=3)
        >>> prob.cost([1.0], [[-0.5]])  # 1 + 2*0.25 + 3*0.25
        2.25
        """
        return self._evaluate(x0, U, self._cost_of, blown_up=float("inf"))

    def _gradient_of(self, X, U, As, Bs) -> np.ndarray:
        """Adjoint recursion: ``lam_T = 2 P x_T``, ``lam_k = 2 q_k Q x_k + A_k' lam_{k+1}``."""
        T = self.horizon
        QX = 2.0 * (self.Q @ X[:, :T]) * self._qw[:T]
        lam = 2.0 * (self._P_end @ X[:, T])
        lams = np.empty((T, self.n_states))  # lams[k] = lam_{k+1}
        for k in range(T - 1, -1, -1):
            lams[k] = lam
            lam = QX[:, k] + lam @ As[k]
        return 2.0 * (self.R @ U) * self._rw + np.einsum("kim,ki->mk", Bs, lams)

    def gradient(self, x0, U) -> np.ndarray:
        """Exact gradient ``dJ/dU`` by the adjoint recursion, shape ``(m, T)``.

        Examples
        --------
        >>> import sympy as sp
        >>> from nlctrl_helpers.core.systems import SymbolicSystem
        >>> x, u = sp.symbols("x u")
        >>> prob = FiniteHorizonProblem(SymbolicSystem([x], [x + u], inputs=[u],
        ...                                            kind="discrete"), 1, Q=1, R=2, P=3)
        >>> prob.gradient([1.0], [[-0.5]]).tolist()  # 2*2*u + 2*3*(x0 + u)
        [[1.0]]
        """
        return self._evaluate(x0, U, self._gradient_of, jac=True)

    def _state_constraints(self, X, As=None, Bs=None):
        """Values ``c >= 0`` of the state bounds on ``x_1..x_T`` and, with jacobians, dc/dz.

        Rows: every lower bound for k = 1..T (k-major), then every upper bound.
        ``z`` stacks ``u_0, u_1, ...``; the sensitivities ``S_k = dx_k/dz`` follow
        ``S_{k+1} = A_k S_k + B_k E_k`` (only the first ``(k+1) m`` columns are non-zero).
        """
        lo, hi = self.x_bounds
        il, ih = self._x_lo_idx, self._x_hi_idx
        Xf = X[:, 1:]
        c = np.concatenate([(Xf[il] - lo[il, None]).T.ravel(), (hi[ih, None] - Xf[ih]).T.ravel()])
        if As is None:
            return c, None
        n, m, T = self.n_states, self.n_inputs, self.horizon
        S = np.zeros((n, T * m))
        jac_lo = np.zeros((T, il.size, T * m))
        jac_hi = np.zeros((T, ih.size, T * m))
        for k in range(T):
            width = (k + 1) * m
            if k:
                S[:, : k * m] = As[k] @ S[:, : k * m]
            S[:, k * m : width] = Bs[k]
            jac_lo[k, :, :width] = S[il, :width]
            jac_hi[k, :, :width] = -S[ih, :width]
        return c, np.concatenate([jac_lo.reshape(-1, T * m), jac_hi.reshape(-1, T * m)])

    def constraint_violation(self, x0, U) -> float:
        """Largest violation of an input or state bound by ``U`` from ``x0`` (0 if feasible).

        Examples
        --------
        >>> import sympy as sp
        >>> from nlctrl_helpers.core.systems import SymbolicSystem
        >>> x, u = sp.symbols("x u")
        >>> prob = FiniteHorizonProblem(SymbolicSystem([x], [x + u], inputs=[u],
        ...                                            kind="discrete"), 1,
        ...                             u_bounds=(-1, 1), x_bounds=(-0.5, 0.5))
        >>> prob.constraint_violation([1.0], [[0.25]])  # x1 = 1.25 > 0.5
        0.75
        """
        return self._evaluate(x0, U, self._violation, blown_up=float("inf"))

    def _violation(self, X, U) -> float:
        lo, hi = self.u_bounds
        viol = [0.0, float(np.max(lo[:, None] - U)), float(np.max(U - hi[:, None]))]
        c, _ = self._state_constraints(X)
        if c.size:
            viol.append(float(np.max(-c)))
        return max(viol)

    # ------------------------------------------------------------------ solving
    def solve(
        self,
        x0,
        U0=None,
        *,
        max_iter: int = 200,
        max_wall: float = 30.0,
        tol: float = 1e-10,
        feas_tol: float = 1e-6,
        kkt_tol: float = 1e-5,
    ) -> OptimalControlResult:
        """Minimise ``J`` with SLSQP from the initial guess ``U0`` (zeros by default).

        Parameters
        ----------
        x0 : array_like, shape (n,)
            Initial state.
        U0 : array_like, shape (m, T), optional
            Initial guess (clipped into the input bounds); MPC passes the shifted
            previous solution (warm start).
        max_iter : int, optional
            Iteration limit of SLSQP.
        max_wall : float, optional
            Wall-clock budget in seconds; when it runs out the best feasible iterate is
            returned with status ``"budget"``.
        tol : float, optional
            SLSQP's ``ftol``.
        feas_tol : float, optional
            Largest constraint violation accepted as feasible.
        kkt_tol : float, optional
            SLSQP sometimes stops with "positive directional derivative" at a point that
            is already optimal to working precision; such a stop counts as ``"ok"`` only
            if the independent KKT residual (:func:`kkt_residual`) is below this.

        Returns
        -------
        OptimalControlResult

        Examples
        --------
        >>> import sympy as sp
        >>> from nlctrl_helpers.core.systems import SymbolicSystem
        >>> x, u = sp.symbols("x u")
        >>> prob = FiniteHorizonProblem(SymbolicSystem([x], [x + u], inputs=[u],
        ...                                            kind="discrete"), 1, Q=1, R=1, P=1)
        >>> res = prob.solve([2.0])
        >>> res.status, round(float(res.u[0, 0]), 6)  # u0 = -x0/2
        ('ok', -1.0)
        """
        from scipy.optimize import minimize

        x0 = self._check_x0(x0)
        if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 1:
            raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
        max_wall = finite_scalar(max_wall, "max_wall", low=0.0, low_open=True)
        tol = finite_scalar(tol, "tol", low=0.0, low_open=True)
        feas_tol = finite_scalar(feas_tol, "feas_tol", low=0.0)
        kkt_tol = finite_scalar(kkt_tol, "kkt_tol", low=0.0)
        n, m, T = self.n_states, self.n_inputs, self.horizon
        lo, hi = self.u_bounds
        U0 = np.zeros((m, T)) if U0 is None else self._check_u(U0, "U0")
        z0 = np.clip(U0, lo[:, None], hi[:, None]).T.ravel()
        start = _time.perf_counter()
        counts = {"nfev": 0}
        best = {"J": np.inf, "z": None}
        state_cons = bool(self._x_lo_idx.size or self._x_hi_idx.size)

        memo: dict = {}

        def point(z):
            """Rollout, cost and constraint values at z (memoised); derivatives on demand."""
            if "z" in memo and np.array_equal(memo["z"], z):
                return memo
            if _time.perf_counter() - start > max_wall:
                raise BudgetExceeded
            U = z.reshape(T, m).T
            X, As, Bs = self._roll(x0, U, jac=True)
            J = self._cost_of(X, U)
            c = self._state_constraints(X)[0] if state_cons else np.zeros(0)
            counts["nfev"] += 1
            if J < best["J"] and (not c.size or c.min() >= -feas_tol):
                best.update(J=J, z=z.copy())
            memo.clear()
            memo.update(z=z.copy(), U=U, X=X, As=As, Bs=Bs, J=J, c=c)
            return memo

        def cost(z):
            return point(z)["J"]

        def grad(z):
            p = point(z)
            if "grad" not in p:
                p["grad"] = self._gradient_of(p["X"], p["U"], p["As"], p["Bs"]).T.ravel()
            return p["grad"]

        def cons(z):
            return point(z)["c"]

        def cons_jac(z):
            p = point(z)
            if "cjac" not in p:
                p["cjac"] = self._state_constraints(p["X"], p["As"], p["Bs"])[1]
            return p["cjac"]

        constraints = [{"type": "ineq", "fun": cons, "jac": cons_jac}] if state_cons else []
        bounds = [(lo[j], hi[j]) for _ in range(T) for j in range(m)]
        bounds = [(None if np.isinf(a) else a, None if np.isinf(b) else b) for a, b in bounds]
        scipy_status, nit, multipliers = None, 0, np.zeros(0)
        try:
            with single_blas_thread():  # tiny subproblems: BLAS threads only cost time
                with warnings.catch_warnings():
                    # scipy < 1.12 warns when an SLSQP step leaves the bounds and is
                    # clipped back; the result (and its check below) is the same
                    warnings.filterwarnings(
                        "ignore", "Values in x were outside bounds", RuntimeWarning
                    )
                    res = minimize(
                        cost,
                        z0,
                        jac=grad,
                        method="SLSQP",
                        bounds=bounds,
                        constraints=constraints,
                        options={"maxiter": max_iter, "ftol": tol},
                    )
            z = np.clip(res.x, np.tile(lo, T), np.tile(hi, T))
            scipy_status, nit = int(res.status), int(res.nit)
            multipliers = np.asarray(getattr(res, "multipliers", np.zeros(0)), dtype=float)
            status, message = None, str(res.message)
        except BudgetExceeded:
            z = best["z"] if best["z"] is not None else z0
            status = "budget"
            message = f"wall-clock budget of {max_wall:g} s ran out (best feasible iterate kept)"
        except _NonFinite as exc:
            z = z0
            status, message = "error", str(exc)
        U = z.reshape(T, m).T.copy()
        try:
            X = self._roll(x0, U, jac=False)[0]
            J = self._cost_of(X, U)
            violation = self._violation(X, U)
        except _NonFinite as exc:
            X = np.full((n, T + 1), np.nan)
            J, violation = float("inf"), float("inf")
            status, message = "error", str(exc)
        if status is None:
            if violation > feas_tol:
                status = "infeasible"
                message = f"constraints violated by {violation:.3g} ({message})"
            elif scipy_status == 0:
                status = "ok"
            elif scipy_status == 9:
                status = "max_iter"
                message = f"iteration limit {max_iter} reached ({message})"
            elif scipy_status == 8 and kkt_residual(self, x0, U)[0] <= kkt_tol:
                status = "ok"
                message = f"{message}; accepted: KKT residual below {kkt_tol:g}"
            else:
                status = "failed"
        steps = np.arange(T + 1, dtype=float)
        return OptimalControlResult(
            u=U,
            x=X,
            t=steps * self.dt if self.dt is not None else steps,
            cost=J,
            status=status,
            message=message,
            max_violation=max(0.0, violation),
            nit=nit,
            nfev=counts["nfev"],
            wall_time=_time.perf_counter() - start,
            scipy_status=scipy_status,
            multipliers=multipliers,
        )


# ---------------------------------------------------------------------- verification
def _active_gradients(problem: FiniteHorizonProblem, x0, U, active_tol: float):
    """Gradients (rows, w.r.t. z = u_0..u_{T-1} stacked) of the active constraints c >= 0."""
    n_z = problem.horizon * problem.n_inputs
    z = U.T.ravel()
    lo, hi = problem.u_bounds
    lo_z, hi_z = np.tile(lo, problem.horizon), np.tile(hi, problem.horizon)
    rows = []
    eye = np.eye(n_z)
    for i in range(n_z):
        if np.isfinite(lo_z[i]) and z[i] - lo_z[i] <= active_tol * (1 + abs(lo_z[i])):
            rows.append(eye[i])
        if np.isfinite(hi_z[i]) and hi_z[i] - z[i] <= active_tol * (1 + abs(hi_z[i])):
            rows.append(-eye[i])
    X, As, Bs = problem._roll(x0, U, jac=True)
    c, cj = problem._state_constraints(X, As, Bs)
    if c.size:
        lo_x, hi_x = problem.x_bounds
        T = problem.horizon
        # c holds the lower-bound rows (k-major), then the upper-bound rows (k-major)
        scale = np.concatenate(
            [
                np.tile(1 + np.abs(lo_x[problem._x_lo_idx]), T),
                np.tile(1 + np.abs(hi_x[problem._x_hi_idx]), T),
            ]
        )
        rows.extend(cj[i] for i in np.flatnonzero(c <= active_tol * scale))
    G = np.array(rows) if rows else np.zeros((0, n_z))
    return X, As, Bs, G


def kkt_residual(problem: FiniteHorizonProblem, x0, U, *, active_tol: float = 1e-6):
    r"""First-order (KKT) stationarity residual of ``U``, with its own multipliers.

    At a local minimum with active constraints ``c_i(U) >= 0`` the gradient satisfies
    :math:`\nabla J = \sum_i \mu_i \nabla c_i` with :math:`\mu_i \ge 0`. The multipliers
    are found here by non-negative least squares over the constraints active at ``U``
    (within ``active_tol``), independently of the solver that produced ``U``.

    Parameters
    ----------
    problem : FiniteHorizonProblem
    x0 : array_like, shape (n,)
    U : array_like, shape (m, T)
    active_tol : float, optional
        Relative distance to a bound within which a constraint counts as active.

    Returns
    -------
    residual : float
        :math:`\|\nabla J - G^\top\mu\|_\infty / \max(1, \|\nabla J\|_\infty)`.
    multipliers : numpy.ndarray
        The multipliers :math:`\mu \ge 0` of the active constraints.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x, u = sp.symbols("x u")
    >>> prob = FiniteHorizonProblem(SymbolicSystem([x], [x + u], inputs=[u],
    ...                                            kind="discrete"), 1, P=1)
    >>> res = prob.solve([2.0])
    >>> kkt_residual(prob, [2.0], res.u)[0] < 1e-8, kkt_residual(prob, [2.0], [[0.0]])[0]
    (True, 1.0)
    """
    from scipy.optimize import nnls

    x0, U = problem._check_x0(x0), problem._check_u(U)
    active_tol = finite_scalar(active_tol, "active_tol", low=0.0)
    try:
        X, As, Bs, G = _active_gradients(problem, x0, U, active_tol)
    except _NonFinite as exc:
        raise ValueError(str(exc)) from None
    g = problem._gradient_of(X, U, As, Bs).T.ravel()
    if G.shape[0]:
        mu, _ = nnls(G.T, g)
        r = g - G.T @ mu
    else:
        mu, r = np.zeros(0), g
    return float(np.max(np.abs(r)) / max(1.0, float(np.max(np.abs(g))))), mu


@dataclass(frozen=True)
class OptimalityReport:
    """Evidence that an input sequence is a (local) optimum.

    Attributes
    ----------
    kkt_residual : float
        Relative first-order stationarity residual (see :func:`kkt_residual`).
    max_violation : float
        Largest constraint violation.
    min_cost_increase : float
        Smallest ``J(U + dU) - J(U)`` over the feasible random perturbations (negative:
        a better feasible point was found).
    n_feasible : int
        How many of the perturbations were feasible.
    n_samples : int
        How many were tried.
    passed : bool
        All three tests passed.
    message : str
        A one-line summary.

    Examples
    --------
    >>> OptimalityReport(1e-9, 0.0, 1e-7, 40, 40, True, "ok").passed
    True
    """

    kkt_residual: float
    max_violation: float
    min_cost_increase: float
    n_feasible: int
    n_samples: int
    passed: bool
    message: str


def verify_optimality(
    problem: FiniteHorizonProblem,
    x0,
    U,
    *,
    n_samples: int = 30,
    scales=(1e-1, 1e-2, 1e-3),
    seed: int = 0,
    kkt_tol: float = 1e-5,
    feas_tol: float = 1e-6,
) -> OptimalityReport:
    """Check a candidate optimum: KKT residual, feasibility, and random feasible perturbations.

    Each perturbation ``U + s * D`` (``D`` standard normal, ``s`` in ``scales`` times
    ``max(1, max|U|)``) is clipped into the input bounds and kept if it satisfies the state
    bounds; at a local minimum none of them may have a lower cost (up to rounding).

    Parameters
    ----------
    problem : FiniteHorizonProblem
    x0 : array_like, shape (n,)
    U : array_like, shape (m, T)
        The candidate, e.g. ``result.u``.
    n_samples : int, optional
        Perturbations per scale.
    scales : sequence of float, optional
        Relative perturbation sizes.
    seed : int, optional
        Seed of the random perturbations (deterministic by default).
    kkt_tol, feas_tol : float, optional
        Tolerances of the stationarity and feasibility tests.

    Returns
    -------
    OptimalityReport

    Examples
    --------
    >>> from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
    >>> prob = FiniteHorizonProblem(inverted_pendulum(), 10, u_bounds=(-2, 2))
    >>> res = prob.solve([0.3, 0.0])
    >>> verify_optimality(prob, [0.3, 0.0], res.u).passed
    True
    >>> verify_optimality(prob, [0.3, 0.0], 0.5 * res.u).passed
    False
    """
    x0, U = problem._check_x0(x0), problem._check_u(U)
    if isinstance(n_samples, bool) or not isinstance(n_samples, int) or n_samples < 1:
        raise ValueError(f"n_samples must be an integer >= 1, got {n_samples!r}")
    scales = [finite_scalar(s, "scales", low=0.0, low_open=True) for s in scales]
    kkt_tol = finite_scalar(kkt_tol, "kkt_tol", low=0.0)
    feas_tol = finite_scalar(feas_tol, "feas_tol", low=0.0)
    rng = np.random.default_rng(seed)
    J0 = problem.cost(x0, U)
    violation = problem.constraint_violation(x0, U)
    residual, _ = kkt_residual(problem, x0, U)
    lo, hi = problem.u_bounds
    size = max(1.0, float(np.max(np.abs(U))))
    increases, tried = [], 0
    for s in scales:
        for _ in range(n_samples):
            tried += 1
            V = np.clip(U + s * size * rng.standard_normal(U.shape), lo[:, None], hi[:, None])
            if problem.constraint_violation(x0, V) <= feas_tol:
                increases.append(problem.cost(x0, V) - J0)
    min_inc = float(min(increases)) if increases else float("nan")
    rounding = 1e-9 * (1.0 + abs(J0))
    ok_kkt = residual <= kkt_tol
    ok_feas = violation <= feas_tol
    ok_pert = bool(increases) and min_inc >= -rounding
    passed = ok_kkt and ok_feas and ok_pert
    parts = [
        f"KKT residual {residual:.1e} ({'ok' if ok_kkt else 'too large'})",
        f"violation {violation:.1e} ({'ok' if ok_feas else 'infeasible'})",
        f"{len(increases)}/{tried} feasible perturbations, smallest cost change "
        f"{min_inc:+.2e} ({'none lower' if ok_pert else 'a lower cost exists'})",
    ]
    return OptimalityReport(
        kkt_residual=residual,
        max_violation=violation,
        min_cost_increase=min_inc,
        n_feasible=len(increases),
        n_samples=tried,
        passed=passed,
        message="; ".join(parts),
    )


def _quadratic_form(expr, variables, name: str, form: str) -> np.ndarray:
    """Symmetric ``W`` with ``expr = v'Wv`` (``v = variables``); ``ValueError`` naming ``name``."""
    try:
        expr = sp.sympify(expr)
    except (sp.SympifyError, TypeError) as exc:
        raise ValueError(f"{name} must be a sympy expression, got {expr!r}") from exc
    if not isinstance(expr, sp.Expr):
        raise ValueError(f"{name} must be a sympy expression, got {expr!r}")
    extra = expr.free_symbols - set(variables)
    if extra:
        raise ValueError(
            f"{name} may use only {[str(v) for v in variables]} (numeric weights), got "
            f"{sorted(map(str, extra))}"
        )
    k = len(variables)
    if expr == 0:
        return np.zeros((k, k))
    poly = sp.Poly(sp.expand(expr), *variables) if expr.is_polynomial(*variables) else None
    if poly is None or any(sum(m) != 2 for m in poly.monoms()):
        raise ValueError(
            f"{name} must be a quadratic form {form} (every term of degree 2), got {expr}"
        )
    return np.array(sp.hessian(expr, variables) / 2, dtype=float)


def _bounds_from_relations(constraints, states, inputs):
    """``(u_bounds, x_bounds)`` from relations ``Abs(v) <= c``, ``v <= c``, ``v >= c``."""
    index = {v: ("u", i) for i, v in enumerate(inputs)} | {
        v: ("x", i) for i, v in enumerate(states)
    }
    lo = {"u": np.full(len(inputs), -np.inf), "x": np.full(len(states), -np.inf)}
    hi = {"u": np.full(len(inputs), np.inf), "x": np.full(len(states), np.inf)}
    if isinstance(constraints, sp.Basic):
        constraints = [constraints]
    for j, rel in enumerate(constraints):
        what = f"constraints[{j}]"
        if rel is sp.true or rel is sp.false or isinstance(rel, bool):
            raise ValueError(
                f"{what} is already {rel} (sympy decided it without the variable); write it as "
                "v <= c, v >= c or Abs(v) <= c with c a number that makes sense for v"
            )
        if not isinstance(rel, sp.LessThan | sp.GreaterThan):
            raise ValueError(
                f"{what} must be a relation v <= c, v >= c or Abs(v) <= c, got {rel!r}"
            )
        small, big = rel.lts, rel.gts
        number = {e: bool(e.is_number and e.is_extended_real) for e in (small, big)}
        if isinstance(small, sp.Abs) and small.args[0] in index and number[big]:
            var, low, high = small.args[0], -big, big
        elif small in index and number[big]:
            var, low, high = small, -sp.oo, big
        elif big in index and number[small]:
            var, low, high = big, small, sp.oo
        else:
            raise ValueError(
                f"{what} must bound one state or input by a number (v <= c, v >= c or "
                f"Abs(v) <= c), got {rel}"
            )
        kind, i = index[var]
        lo[kind][i] = max(lo[kind][i], float(low))
        hi[kind][i] = min(hi[kind][i], float(high))
    for var, (kind, i) in index.items():
        if not lo[kind][i] <= hi[kind][i]:
            raise ValueError(
                f"constraints leave no feasible value of {var}: "
                f"{lo[kind][i]:g} <= {var} <= {hi[kind][i]:g}"
            )
    return (lo["u"], hi["u"]), (lo["x"], hi["x"])
