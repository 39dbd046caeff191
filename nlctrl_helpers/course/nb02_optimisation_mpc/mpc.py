"""Model predictive control as a receding horizon (notes section 2.2).

At every step ``k`` the controller measures ``x_k``, solves the finite-horizon problem
of :class:`~.optimal_control.FiniteHorizonProblem` from ``x_k``, applies
only the first input ``u_k = u_0^*``, and repeats one step later with the horizon shifted.
The previous solution, shifted by one step (its last input repeated), is the initial
guess of the next solve ("warm start").

* :func:`run_mpc` - the closed loop, with an optional plant that differs from the
  prediction model (model mismatch) and additive disturbances; returns an
  :class:`MPCResult` with the solve time, iterations and solver status of every step.
* :func:`solve_time_study` - the notes' "key downside" measured: solve time per step as
  the horizon and the state dimension grow (on
  :func:`~.discrete_plants.spring_chain`).

Examples
--------
>>> from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
>>> from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import FiniteHorizonProblem
>>> prob = FiniteHorizonProblem(inverted_pendulum(), 10, Q=1.0, R=0.1, u_bounds=(-5, 5))
>>> res = run_mpc(prob, [0.3, 0.0], 30)
>>> res.status, bool(abs(res.x[0, -1]) < 0.01), bool(abs(res.u).max() <= 5)
('ok', True, True)
"""

from __future__ import annotations

import time as _time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import FiniteHorizonProblem

__all__ = ["MPCResult", "run_mpc", "solve_time_study"]


@dataclass
class MPCResult:
    """A receding-horizon closed-loop run and how every solve went.

    Attributes
    ----------
    t : numpy.ndarray, shape (N + 1,)
        Times ``k dt`` (or step indices if the model has no ``dt`` parameter).
    x : numpy.ndarray, shape (n, N + 1)
        Plant states ``x_0..x_N``.
    u : numpy.ndarray, shape (m, N)
        Applied inputs ``u_0..u_{N-1}``.
    solve_time : numpy.ndarray, shape (N,)
        Seconds spent in each solve.
    nit : numpy.ndarray, shape (N,)
        SLSQP iterations of each solve.
    step_status : tuple of str
        Status of each solve (see :class:`~.optimal_control.OptimalControlResult`).
    status : str
        ``"ok"`` (every solve succeeded), ``"failed"`` (some solve did not: the message
        says which and how), ``"escaped"`` (the state left ``escape_norm``) or
        ``"budget"`` (total wall-clock budget ran out).
    message : str
        Summary in words.
    cost : float
        Closed-loop cost ``sum_k x_k'Qx_k + u_k'Ru_k`` over the applied steps.
    max_violation : float
        Largest violation of the problem's input and state bounds along the run.
    predictions : list of numpy.ndarray
        Predicted state trajectories ``(n, T + 1)`` of each solve (if kept).
    state_names : tuple of str
        Names of the state rows.

    Examples
    --------
    >>> from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
    >>> from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import FiniteHorizonProblem
    >>> res = run_mpc(FiniteHorizonProblem(inverted_pendulum(), 5), [0.1, 0.0], 3)
    >>> res.x.shape, res.u.shape, len(res.step_status)
    ((2, 4), (1, 3), 3)
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    solve_time: np.ndarray
    nit: np.ndarray
    step_status: tuple[str, ...]
    status: str
    message: str
    cost: float
    max_violation: float
    predictions: list = field(default_factory=list)
    state_names: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """True when every solve succeeded and the run reached its last step."""
        return self.status == "ok"

    def __repr__(self) -> str:
        # no solve times or iteration counts: they are the machine's (see ``solve_time``)
        return (
            f"<MPCResult {self.status}: {self.u.shape[1]} steps, cost {self.cost:.4g}, "
            f"violation {self.max_violation:.2g}>"
        )


def _disturbance(disturbance, n: int, n_steps: int) -> Callable[[int], np.ndarray]:
    if disturbance is None:
        zero = np.zeros(n)
        return lambda k: zero
    if callable(disturbance):

        def w(k):
            return finite_array(disturbance(k), "disturbance(k)", shape=(n,))

        return w
    arr = finite_array(disturbance, "disturbance", ndim=2)
    if arr.shape != (n, n_steps):
        raise ValueError(
            f"disturbance must be a callable k -> (n,) or an array of shape ({n}, {n_steps}) "
            f"(states x steps), got {arr.shape}"
        )
    return lambda k: arr[:, k]


def run_mpc(
    problem: FiniteHorizonProblem,
    x0,
    n_steps: int,
    *,
    plant: SymbolicSystem | None = None,
    plant_params: Mapping[str, float] | None = None,
    disturbance=None,
    warm_start: bool = True,
    initial_guess=None,
    max_iter: int = 100,
    max_wall_step: float = 2.0,
    max_wall: float = 60.0,
    escape_norm: float = 1e6,
    keep_predictions: bool = False,
    progress: Callable[[float], None] | None = None,
) -> MPCResult:
    """Run receding-horizon control: solve, apply the first input, shift, repeat.

    Parameters
    ----------
    problem : FiniteHorizonProblem
        The finite-horizon problem solved at every step; its system and ``params`` are
        the controller's prediction model.
    x0 : array_like, shape (n,)
        Initial plant state.
    n_steps : int
        Number of closed-loop steps ``N >= 1``.
    plant : SymbolicSystem, optional
        The "true" plant (discrete, same states and inputs); the model by default.
    plant_params : mapping, optional
        Parameters of the plant (the model's ``params`` by default when ``plant`` is not
        given): set e.g. ``{"a": 12.0}`` to create model mismatch.
    disturbance : callable or array_like, optional
        Additive disturbance ``w_k`` on the next state, ``x[k+1] = f(x_k, u_k) + w_k``:
        a function ``k -> (n,)`` or an array of shape ``(n, N)``.
    warm_start : bool, optional
        Start each solve from the shifted previous solution (``True``) or from zeros.
    initial_guess : array_like, shape (m, T), optional
        Initial guess of the first solve (zeros by default), e.g.
        :meth:`~.optimal_control.FiniteHorizonProblem.guess_from_feedback`.
    max_iter : int, optional
        SLSQP iteration limit per solve.
    max_wall_step, max_wall : float, optional
        Wall-clock budgets in seconds per solve and for the whole run.
    escape_norm : float, optional
        Stop with status ``"escaped"`` when ``|x_k|`` exceeds this.
    keep_predictions : bool, optional
        Store each solve's predicted state trajectory.
    progress : callable, optional
        ``progress(fraction)`` after every step (for a panel's progress bar).

    Returns
    -------
    MPCResult

    Examples
    --------
    >>> from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
    >>> from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import FiniteHorizonProblem
    >>> prob = FiniteHorizonProblem(inverted_pendulum(), 10, R=0.1, u_bounds=(-5, 5))
    >>> res = run_mpc(prob, [0.3, 0.0], 30, plant_params={"a": 12.0})  # heavier plant
    >>> res.ok, bool(abs(res.x[0, -1]) < 0.05)
    (True, True)
    """
    if not isinstance(problem, FiniteHorizonProblem):
        raise ValueError(f"problem must be a FiniteHorizonProblem, got {type(problem).__name__}")
    x0 = finite_array(x0, "x0", shape=(problem.n_states,))
    if isinstance(n_steps, bool) or not isinstance(n_steps, int | np.integer) or n_steps < 1:
        raise ValueError(f"n_steps must be an integer >= 1, got {n_steps!r}")
    max_wall_step = finite_scalar(max_wall_step, "max_wall_step", low=0.0, low_open=True)
    max_wall = finite_scalar(max_wall, "max_wall", low=0.0, low_open=True)
    escape_norm = finite_scalar(escape_norm, "escape_norm", low=0.0, low_open=True)
    if plant is None:
        plant = problem.system
        if plant_params is None:
            plant_params = problem.params
    if not isinstance(plant, SymbolicSystem) or plant.kind != "discrete":
        raise ValueError("plant must be a discrete-time SymbolicSystem")
    if (plant.n_states, plant.n_inputs) != (problem.n_states, problem.n_inputs):
        raise ValueError(
            f"plant must have {problem.n_states} states and {problem.n_inputs} inputs like "
            f"the model, got {plant.n_states} and {plant.n_inputs}"
        )
    p_plant = plant.resolve_params(plant_params)
    step = plant.numeric_rhs()
    w = _disturbance(disturbance, problem.n_states, int(n_steps))
    n, m, T = problem.n_states, problem.n_inputs, problem.horizon
    lo, hi = problem.u_bounds

    X = np.full((n, n_steps + 1), np.nan)
    X[:, 0] = x0
    U = np.full((m, n_steps), np.nan)
    times, iters, statuses, preds = [], [], [], []
    guess = None if initial_guess is None else problem._check_u(initial_guess, "initial_guess")
    status, message = "ok", ""
    start = _time.perf_counter()
    done = 0
    for k in range(n_steps):
        res = problem.solve(X[:, k], guess, max_iter=max_iter, max_wall=max_wall_step)
        times.append(res.wall_time)
        iters.append(res.nit)
        statuses.append(res.status)
        if keep_predictions:
            preds.append(res.x.copy())
        plan = res.u
        if not np.all(np.isfinite(plan)):  # rollout error: fall back on the shifted plan
            plan = guess if guess is not None else np.zeros((m, T))
        plan = np.clip(plan, lo[:, None], hi[:, None])
        U[:, k] = plan[:, 0]
        guess = np.hstack([plan[:, 1:], plan[:, -1:]]) if warm_start else None
        with np.errstate(over="ignore", invalid="ignore"):
            nxt = np.asarray(step.bind(U[:, k], p_plant)(k, X[:, k]), dtype=float) + w(k)
        done = k + 1
        if progress is not None:
            progress(done / n_steps)
        if not np.all(np.isfinite(nxt)) or np.linalg.norm(nxt) > escape_norm:
            status = "escaped"
            message = f"the state left |x| <= {escape_norm:g} at step {k + 1}"
            break
        X[:, k + 1] = nxt
        if _time.perf_counter() - start > max_wall and k + 1 < n_steps:
            status = "budget"
            message = f"the wall-clock budget of {max_wall:g} s ran out after {k + 1} steps"
            break
    X, U = X[:, : done + 1], U[:, :done]
    failed = [i for i, s in enumerate(statuses) if s != "ok"]
    if failed:
        counts = ", ".join(f"{s} x{c}" for s, c in Counter(statuses[i] for i in failed).items())
        note = (
            f"{len(failed)} of {len(statuses)} solves did not succeed ({counts}), first at "
            f"step {failed[0]}; there the solver's last iterate, clipped to the input bounds, "
            "was applied"
        )
        message = f"{message}; {note}" if message else note
        if status == "ok":
            status = "failed"
    if status == "ok":
        message = f"{done} steps, every solve converged to a feasible point"
    Xf = X[:, np.all(np.isfinite(X), axis=0)]
    cost = float(
        np.einsum("ik,ij,jk->", X[:, :done], problem.Q, X[:, :done])
        + np.einsum("ik,ij,jk->", U, problem.R, U)
    )
    viol = [0.0]
    if U.size:
        viol += [float(np.max(lo[:, None] - U)), float(np.max(U - hi[:, None]))]
    xlo, xhi = problem.x_bounds
    if Xf.shape[1] > 1:
        viol += [float(np.max(xlo[:, None] - Xf[:, 1:])), float(np.max(Xf[:, 1:] - xhi[:, None]))]
    steps = np.arange(done + 1, dtype=float)
    return MPCResult(
        t=steps * problem.dt if problem.dt is not None else steps,
        x=X,
        u=U,
        solve_time=np.array(times),
        nit=np.array(iters, dtype=int),
        step_status=tuple(statuses),
        status=status,
        message=message,
        cost=cost,
        max_violation=max(viol),
        predictions=preds,
        state_names=problem.system.state_names,
    )


def solve_time_study(
    horizons: Sequence[int] = (5, 10, 20),
    n_masses: Sequence[int] = (1, 2, 4),
    *,
    n_steps: int = 5,
    R: float = 0.1,
    u_max: float = 1.0,
    warm_start: bool = True,
    progress: Callable[[float], None] | None = None,
) -> list[dict]:
    """Median MPC solve time per step as the horizon and the state dimension grow.

    For each horizon ``T`` and chain length ``N`` (``2N`` states,
    :func:`~.discrete_plants.spring_chain`) a short MPC run of ``n_steps``
    steps starts from every mass displaced by 0.5 m, with weights ``Q = I``, ``R`` and
    ``|u| <= u_max``. Times depend on the machine: compare rows, not absolute values.

    Parameters
    ----------
    horizons : sequence of int
        Horizons to time.
    n_masses : sequence of int
        Chain lengths (the state dimension is twice this).
    n_steps : int, optional
        Closed-loop steps per run (the first, cold-started solve is included).
    R : float, optional
        Input weight.
    u_max : float, optional
        Input bound.
    warm_start : bool, optional
        Start each solve from the shifted previous plan (the default), or from zero.
    progress : callable, optional
        ``progress(fraction)`` after each run.

    Returns
    -------
    list of dict
        One row per (horizon, size): ``horizon``, ``n_states``, ``n_decisions``
        (``T m``), ``median_ms``, ``max_ms``, ``mean_iterations``, ``all_ok``.

    Examples
    --------
    >>> rows = solve_time_study([3], [1], n_steps=2)
    >>> sorted(rows[0]), rows[0]["n_states"]
    (['all_ok', 'horizon', 'max_ms', 'mean_iterations', 'median_ms', 'n_decisions', 'n_states'], 2)
    """  # noqa: E501
    from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import spring_chain

    horizons, n_masses = list(horizons), list(n_masses)
    if not horizons or not n_masses:
        raise ValueError("horizons and n_masses must each contain at least one value")
    rows = []
    total, done = len(horizons) * len(n_masses), 0
    for N in n_masses:
        chain = spring_chain(N)
        x0 = np.r_[np.full(N, 0.5), np.zeros(N)]
        for T in horizons:
            prob = FiniteHorizonProblem(chain, T, Q=1.0, R=R, u_bounds=(-u_max, u_max))
            res = run_mpc(prob, x0, n_steps, warm_start=warm_start)
            rows.append(
                {
                    "horizon": int(T),
                    "n_states": 2 * N,
                    "n_decisions": int(T) * chain.n_inputs,
                    "median_ms": 1e3 * float(np.median(res.solve_time)),
                    "max_ms": 1e3 * float(np.max(res.solve_time)),
                    "mean_iterations": float(np.mean(res.nit)),
                    "all_ok": res.ok,
                }
            )
            done += 1
            if progress is not None:
                progress(done / total)
    return rows
