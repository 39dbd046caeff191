"""Honest simulation: every run ends, and says how it ended.

All simulations return a :class:`Trajectory` whose ``status`` is one of

``"ok"``
    reached the final time;
``"escaped"``
    a state norm passed ``escape_norm`` (finite escape time or divergence); the
    time is in ``t_escape``;
``"budget"``
    the step budget (``max_steps``) or the wall-clock budget (``max_wall``) ran out;
``"error"``
    the solver failed or produced a non-finite state; ``message`` says why.

scipy's solvers are driven step by step (their public ``OdeSolver`` classes), so
finiteness, escape and budgets are checked after every step, and the default
tolerances are tight (``rtol=1e-8``, ``atol=1e-10``): scipy's own default
``rtol=1e-3`` is visibly wrong on the stiff examples of the course.

Examples
--------
>>> import sympy as sp
>>> from nlctrl_helpers.core.systems import SymbolicSystem
>>> x = sp.Symbol("x")
>>> traj = simulate(SymbolicSystem([x], [-x]), [1.0], 1.0)
>>> traj.status, round(float(traj.x[0, -1]), 6)
('ok', 0.367879)
>>> blowup = simulate(SymbolicSystem([x], [x**2]), [1.0], 2.0)  # escapes at t = 1
>>> blowup.status, round(blowup.t_escape, 3)
('escaped', 1.0)
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy import integrate

from nlctrl_helpers.core._batch_rk import integrate_batch
from nlctrl_helpers.core._validate import BudgetExceeded, finite_array, finite_scalar
from nlctrl_helpers.core.systems import SymbolicSystem

__all__ = ["Trajectory", "simulate", "simulate_batch", "simulate_sampled", "iterate_map"]

_METHODS = {
    "RK23": integrate.RK23,
    "RK45": integrate.RK45,
    "DOP853": integrate.DOP853,
    "Radau": integrate.Radau,
    "BDF": integrate.BDF,
    "LSODA": integrate.LSODA,
}
_STATUSES = ("ok", "escaped", "budget", "error")


@dataclass
class Trajectory:
    """A simulated trajectory and how the simulation ended.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Times (or step indices for discrete-time maps).
    x : numpy.ndarray, shape (n, N) or (n, m, N)
        States along the first axis; a batch of ``m`` runs has a middle axis.
        Entries after a run escaped are NaN.
    state_names : tuple of str
        Names of the state rows.
    outputs : dict of str to numpy.ndarray
        Named outputs (e.g. the control law) along the trajectory, shape (N,)
        or (m, N).
    status : str
        ``"ok"``, ``"escaped"``, ``"budget"`` or ``"error"``.
    message : str
        Human-readable explanation of the status.
    t_escape : float or numpy.ndarray or None
        Escape time (single run) or per-run escape times (NaN where a run did
        not escape).
    escaped : numpy.ndarray of bool or None
        For batches: which runs escaped.
    nfev, nsteps : int
        Right-hand-side evaluations and accepted steps.
    wall_time : float
        Seconds spent.
    method : str
        Integrator used.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x, v = sp.symbols("x v")
    >>> tr = simulate(SymbolicSystem([x, v], [v, -x]), [1.0, 0.0], 3.0)
    >>> tr.ok, tr["v"].shape == tr.t.shape
    (True, True)
    """

    t: np.ndarray
    x: np.ndarray
    state_names: tuple[str, ...]
    outputs: dict[str, np.ndarray] = field(default_factory=dict)
    status: str = "ok"
    message: str = ""
    t_escape: float | np.ndarray | None = None
    escaped: np.ndarray | None = None
    nfev: int = 0
    nsteps: int = 0
    wall_time: float = 0.0
    method: str = ""

    def __post_init__(self):
        if self.status not in _STATUSES:
            raise ValueError(f"status must be one of {_STATUSES}, got {self.status!r}")

    @property
    def ok(self) -> bool:
        """True when the run reached its final time."""
        return self.status == "ok"

    def __getitem__(self, name: str) -> np.ndarray:
        """Return the state or output called ``name``."""
        if name in self.state_names:
            return self.x[self.state_names.index(name)]
        if name in self.outputs:
            return self.outputs[name]
        raise KeyError(
            f"{name!r} is neither a state {list(self.state_names)} "
            f"nor an output {list(self.outputs)}"
        )

    def __repr__(self) -> str:
        shape = "x".join(map(str, self.x.shape))
        extra = f", t_escape={self.t_escape:.4g}" if isinstance(self.t_escape, float) else ""
        return (
            f"<Trajectory {self.status}{extra}: states {list(self.state_names)}, x {shape}, "
            f"{self.nsteps} steps, {1e3 * self.wall_time:.1f} ms>"
        )


# ---------------------------------------------------------------------------- helpers
def _time_grid(t, n_points: int) -> np.ndarray:
    t_arr = np.asarray(t, dtype=float)
    if t_arr.ndim == 0:
        t_final = finite_scalar(t, "t", low=0.0, low_open=True)
        return np.linspace(0.0, t_final, n_points)
    t_arr = finite_array(t, "t", ndim=1)
    if t_arr.size == 2:
        return np.linspace(t_arr[0], t_arr[1], n_points)
    if t_arr.size < 2 or np.any(np.diff(t_arr) <= 0):
        raise ValueError(
            "t must be a final time > 0, a pair (t0, t_final) with t_final > t0, "
            "or a strictly increasing array of times"
        )
    return t_arr


def _check_common(method, rtol, atol, escape_norm, max_steps, max_wall):
    if method not in _METHODS:
        raise ValueError(f"method must be one of {sorted(_METHODS)}, got {method!r}")
    finite_scalar(rtol, "rtol", low=0.0, high=1.0, low_open=True)
    finite_scalar(atol, "atol", low=0.0, low_open=True)
    finite_scalar(escape_norm, "escape_norm", low=0.0, low_open=True)
    if not (isinstance(max_steps, int | np.integer) and max_steps > 0):
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    finite_scalar(max_wall, "max_wall", low=0.0, low_open=True)


def _require_kind(system, kind: str, func: str):
    if not isinstance(system, SymbolicSystem):
        raise ValueError(f"system must be a SymbolicSystem, got {type(system).__name__}")
    if system.kind != kind:
        other = "iterate_map" if kind == "continuous" else "simulate"
        raise ValueError(f"{func} needs a {kind}-time system, got a {system.kind} one; use {other}")


def _input_callable(system, u):
    """Return (constant_u, u_of_t_x) for the system's inputs."""
    if system.n_inputs == 0:
        if u is not None:
            raise ValueError("u was given but the system has no inputs")
        return None, None
    if u is None:
        return np.zeros(system.n_inputs), None
    if callable(u):
        return None, u
    return finite_array(u, "u", shape=(system.n_inputs,)), None


@dataclass
class _RunResult:
    t: np.ndarray
    y: np.ndarray  # (n, m, N)
    status: str
    message: str
    t_escape: np.ndarray  # (m,)
    nfev: int
    nsteps: int
    # set when status == "handoff": where the shared-step solve stopped
    t_stop: float = 0.0
    y_stop: np.ndarray | None = None
    next_idx: int = 0


def _integrate(
    fun: Callable,
    y0: np.ndarray,
    t_eval: np.ndarray,
    *,
    method: str,
    rtol: float,
    atol: float,
    escape_norm: float,
    max_steps: int,
    max_wall: float,
    jac=None,
    max_step: float = np.inf,
    handoff: bool = False,
) -> _RunResult:
    """Integrate ``dy/dt = fun(t, y)`` for y of shape (n, m), step by step.

    With ``handoff=True`` (batches), the solve stops with status ``"handoff"``
    as soon as some run starts to blow up (the shared step size collapses while
    a run's norm has grown tenfold), so the caller can finish with one step
    size per run.

    ``fun`` receives y of shape (n,) when m == 1 (the fast scalar path) and
    (n, m) otherwise.

    Escape is judged in the max-abs norm. In a batch (m > 1), runs past
    ``escape_norm`` are frozen (zero derivative) so they cannot overflow and
    stall the others. A blow-up faster than the solver can follow (the step
    size collapses to the spacing of doubles before the bound is reached, as
    for ``xdot = x**4``) is recognised by the state norm having grown at least
    a hundredfold: those runs are marked escaped and the others restarted.
    """
    n, m = y0.shape
    y_out = np.full((n, m, t_eval.size), np.nan)
    y_out[:, :, 0] = y0
    t_escape = np.full(m, np.nan)
    frozen = np.zeros(m, dtype=bool)
    norm0 = np.abs(y0).max(axis=0)
    counter = {"nfev": 0}
    deadline = _time.perf_counter() + max_wall
    bad_value = np.full(n * m, np.inf)

    if m == 1:

        def flat_fun(t, yflat):
            counter["nfev"] += 1
            if counter["nfev"] % 64 == 0 and _time.perf_counter() > deadline:
                raise BudgetExceeded(f"wall-clock budget of {max_wall:g} s ran out")
            try:
                return fun(t, yflat)
            except (OverflowError, ZeroDivisionError, ValueError):
                return bad_value  # non-finite: the solver rejects the step

    else:

        def flat_fun(t, yflat):
            counter["nfev"] += 1
            if counter["nfev"] % 64 == 0 and _time.perf_counter() > deadline:
                raise BudgetExceeded(f"wall-clock budget of {max_wall:g} s ran out")
            y = yflat.reshape(n, m)
            dy = np.asarray(fun(t, y), dtype=float).reshape(n, m)
            big = frozen | ~(np.abs(y).max(axis=0) <= escape_norm)
            if big.any():
                dy = dy.copy()
                dy[:, big] = 0.0
            return dy.ravel()

    solver_cls = _METHODS[method]
    kwargs = {"rtol": rtol, "atol": atol, "max_step": max_step}
    if jac is not None and method in ("Radau", "BDF", "LSODA"):
        kwargs["jac"] = jac

    def make_solver(t_start, y_start):
        return solver_cls(flat_fun, t_start, y_start.ravel(), t_eval[-1], **kwargs)

    status, message = "ok", "reached the final time"
    next_idx = 1
    nsteps = 0
    t_reached = t_eval[0]
    h_ref = 0.0
    stop_state = None
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        solver = make_solver(t_eval[0], y0)
        try:
            while solver.status == "running":
                t_old = solver.t
                y_old = solver.y.reshape(n, m).copy()
                step_msg = solver.step()
                if solver.status == "failed" and handoff:
                    status, message = "handoff", "step size collapsed"
                    stop_state = (t_old, y_old)
                    break
                if solver.status == "failed":
                    growth = np.abs(y_old).max(axis=0) / (1.0 + norm0)
                    culprit = ~frozen & (growth >= 100.0)
                    if culprit.any() and "step size" in str(step_msg):
                        t_escape[culprit] = t_old
                        frozen |= culprit
                        if frozen.all():
                            break
                        solver = make_solver(t_old, np.where(frozen, y_old, y_old))
                        continue
                    status = "error"
                    message = f"solver {method} failed at t={t_old:.6g}: {step_msg}"
                    break
                nsteps += 1
                y_now = solver.y.reshape(n, m)
                t_now = solver.t
                if not np.all(np.isfinite(y_now[:, ~frozen])):
                    status, message = "error", f"non-finite state at t={t_now:.6g}"
                    break
                # dense output for the requested times inside (t_old, t_now]
                stop = np.searchsorted(t_eval, t_now, side="right")
                if stop > next_idx:
                    dense = solver.dense_output()
                    vals = dense(t_eval[next_idx:stop]).reshape(n, m, stop - next_idx)
                    y_out[:, :, next_idx:stop] = vals
                    next_idx = stop
                t_reached = t_now
                if handoff:
                    h_now = abs(t_now - t_old)
                    h_ref = max(h_ref, h_now)
                    if h_now < 1e-4 * h_ref:
                        grown = np.abs(y_now).max(axis=0) >= 10.0 * (1.0 + norm0)
                        if (grown & ~frozen).any():
                            status, message = "handoff", "a run is blowing up"
                            stop_state = (t_now, y_now.copy())
                            break
                newly = ~frozen & ~(np.abs(y_now).max(axis=0) <= escape_norm)
                if newly.any():
                    t_escape[newly] = t_now
                    frozen |= newly
                    if frozen.all():
                        break
                if nsteps >= max_steps:
                    raise BudgetExceeded(f"step budget of {max_steps} steps ran out")
                if _time.perf_counter() > deadline:
                    raise BudgetExceeded(f"wall-clock budget of {max_wall:g} s ran out")
        except BudgetExceeded as exc:
            status, message = "budget", f"{exc} at t={t_reached:.6g}"
    if status == "handoff":
        t_stop, y_stop = stop_state
        return _RunResult(
            t_eval,
            y_out,
            status,
            message,
            t_escape,
            counter["nfev"],
            nsteps,
            t_stop=float(t_stop),
            y_stop=np.asarray(y_stop, float).reshape(n, m),
            next_idx=next_idx,
        )
    # NaN after the escape time (the frozen values are not a solution)
    for j in np.flatnonzero(frozen):
        y_out[:, j, t_eval > t_escape[j]] = np.nan
    if status != "ok":
        y_out[:, :, next_idx:] = np.nan
    elif frozen.any():
        status = "escaped"
        message = (
            f"{int(frozen.sum())} of {m} run(s) escaped (state norm past {escape_norm:g}, or "
            f"a blow-up faster than the solver can follow); first at "
            f"t={np.nanmin(t_escape):.6g}"
        )
    return _RunResult(t_eval, y_out, status, message, t_escape, counter["nfev"], nsteps)


def _finish_per_run(fun, res: _RunResult, t_eval, remaining_wall: float, common) -> _RunResult:
    """Continue a handed-over batch with one step size per run (see ``simulate_batch``)."""
    live = np.isnan(res.t_escape)
    cols = np.flatnonzero(live)
    rest = t_eval[res.next_idx :]
    grid = np.concatenate([[res.t_stop], rest])
    y_out = res.y.copy()

    def sub(tt, yy, idx):
        return fun(tt, yy, cols[idx])

    y2, status, message, t_esc2, nfev, iters = integrate_batch(
        sub, res.y_stop[:, cols], grid, max_wall=max(remaining_wall, 0.01), **common
    )
    y_out[:, cols, res.next_idx :] = y2[:, :, 1:]
    t_escape = res.t_escape.copy()
    t_escape[cols] = t_esc2
    for j in np.flatnonzero(~live):
        y_out[:, j, t_eval > t_escape[j]] = np.nan
    if status == "ok" and (~np.isnan(t_escape)).any():
        status = "escaped"
        message = (
            f"{int((~np.isnan(t_escape)).sum())} of {t_escape.size} run(s) escaped; first at "
            f"t={np.nanmin(t_escape):.6g}"
        )
    return _RunResult(t_eval, y_out, status, message, t_escape, res.nfev + nfev, res.nsteps + iters)


def _evaluate_outputs(system, t, x, u_const, u_fn, pvals):
    """Evaluate the outputs along (t, x); x of shape (n, N) or (n, m, N)."""
    out_fn = system.numeric_outputs()
    if out_fn is None:
        return {}
    names = list(system.outputs)
    raw = out_fn.flat
    batch = x.ndim == 3
    xx = x if not batch else x.transpose(0, 2, 1)  # (n, N, m)
    with np.errstate(invalid="ignore", over="ignore"):
        if u_fn is None:
            uvals = () if u_const is None else tuple(u_const)
            tt = t if not batch else t[:, None]
            vals = raw(tt, *xx, *uvals, *pvals)
            res = {
                name: np.broadcast_to(np.asarray(v, float), xx.shape[1:]).copy()
                for name, v in zip(names, vals, strict=True)
            }
        else:
            res = {name: np.full(xx.shape[1:], np.nan) for name in names}
            for i, ti in enumerate(t):
                xi = xx[:, i]
                if not np.all(np.isfinite(xi)):
                    continue
                vals = raw(ti, *xi, *np.asarray(u_fn(ti, xi), float), *pvals)
                for name, v in zip(names, vals, strict=True):
                    res[name][i] = v
    if batch:
        res = {k: v.T for k, v in res.items()}  # (m, N)
    return res


# ---------------------------------------------------------------------------- public API
def simulate(
    system: SymbolicSystem,
    x0,
    t,
    params: Mapping[str, float] | None = None,
    *,
    u=None,
    method: str = "DOP853",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    escape_norm: float = 1e6,
    max_steps: int = 100_000,
    max_wall: float = 30.0,
    max_step: float = np.inf,
    n_points: int = 501,
) -> Trajectory:
    """Simulate a continuous-time system from one initial state.

    Parameters
    ----------
    system : SymbolicSystem
        A continuous-time system.
    x0 : array_like, shape (n,)
        Initial state.
    t : float, pair, or array
        Final time (from 0), ``(t0, t_final)``, or the increasing output times.
    params : mapping, optional
        Parameter values by name (defaults otherwise; each checked against its range).
    u : array_like or callable, optional
        For systems with inputs: a constant input ``(n_inputs,)`` or ``u(t, x)``.
    method : str
        One of ``RK23, RK45, DOP853, Radau, BDF, LSODA`` (scipy). Radau, BDF and
        LSODA get the exact Jacobian from sympy when ``u`` is not a callable.
    rtol, atol : float
        Tolerances (tight by default).
    escape_norm : float
        Norm beyond which the run counts as escaped.
    max_steps : int
        Step budget.
    max_wall : float
        Wall-clock budget in seconds: the run ends with status ``"budget"``
        rather than hang. The default (30 s) only catches runaway runs; a live
        panel passes a much smaller one. Results never depend on it unless it
        runs out, and then the status says so.
    max_step : float
        Largest step the solver may take.
    n_points : int
        Number of output times when ``t`` is a final time or a pair.

    Returns
    -------
    Trajectory
        With ``x`` of shape (n, N); after an escape, ``t`` and ``x`` end at the
        escape time.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem, Parameter
    >>> x = sp.Symbol("x")
    >>> a = Parameter("a", 1.0, 0.1, 5.0)
    >>> tr = simulate(SymbolicSystem([x], [-a.symbol * x], params=[a]), [2.0], 1.0, {"a": 2.0})
    >>> round(float(tr.x[0, -1]), 8) == round(2 * float(np.exp(-2.0)), 8)
    True
    """
    _require_kind(system, "continuous", "simulate")
    _check_common(method, rtol, atol, escape_norm, max_steps, max_wall)
    x0 = finite_array(x0, "x0", shape=(system.n_states,))
    t_eval = _time_grid(t, n_points)
    pvals = system.resolve_params(params)
    u_const, u_fn = _input_callable(system, u)
    nf = system.numeric_rhs()
    start = _time.perf_counter()
    if u_fn is None:
        g = nf.bind(u_const, pvals)
        jac = None
        if method in ("Radau", "BDF", "LSODA"):
            jg = system.numeric_jacobian().bind(u_const, pvals)

            def jac(t_, y):
                return jg(t_, y)

    else:
        raw = nf._fn

        def g(t_, x):
            return np.asarray(raw(t_, *x, *np.asarray(u_fn(t_, x), float), *pvals), float)

        jac = None
    res = _integrate(
        g,
        x0[:, None],
        t_eval,
        method=method,
        rtol=rtol,
        atol=atol,
        escape_norm=escape_norm,
        max_steps=max_steps,
        max_wall=max_wall,
        jac=jac,
        max_step=max_step,
    )
    t_out, x_out = res.t, res.y[:, 0, :]
    t_escape = None
    if res.status == "escaped":
        t_escape = float(res.t_escape[0])
        keep = t_out < t_escape
        last = x_out[:, keep][:, -1:] if keep.any() else x0[:, None]
        t_out = np.append(t_out[keep], t_escape)
        x_out = np.hstack([x_out[:, keep], last * np.nan])
        res.message = (
            f"the state escaped at t={t_escape:.6g} (norm past {escape_norm:g}, or growing "
            "faster than the solver can follow): a finite escape time or a divergence"
        )
    elif res.status != "ok":
        keep = np.all(np.isfinite(x_out), axis=0)
        t_out, x_out = t_out[keep], x_out[:, keep]
    outputs = _evaluate_outputs(system, t_out, x_out, u_const, u_fn, pvals)
    return Trajectory(
        t=t_out,
        x=x_out,
        state_names=system.state_names,
        outputs=outputs,
        status=res.status,
        message=res.message,
        t_escape=t_escape,
        nfev=res.nfev,
        nsteps=res.nsteps,
        wall_time=_time.perf_counter() - start,
        method=method,
    )


def simulate_batch(
    system: SymbolicSystem,
    X0,
    t,
    params: Mapping[str, float] | None = None,
    *,
    u=None,
    method: str = "auto",
    rtol: float = 1e-6,
    atol: float = 1e-8,
    escape_norm: float = 1e6,
    max_steps: int = 100_000,
    max_wall: float = 30.0,
    max_step: float = np.inf,
    n_points: int = 201,
) -> Trajectory:
    """Simulate many initial states at once, vectorised over the batch.

    The ``method`` chooses how:

    ``"auto"`` (default)
        scipy's RK45 on the stacked batch with one shared step size (fastest for
        smooth batches), handing over to ``"DP45"`` from the current state as
        soon as some run starts to blow up.
    ``"DP45"``
        Dormand-Prince 5(4) (scipy's RK45 tableau) with **one adaptive step size
        per run**, all runs advanced together with numpy: a run that escapes
        stops on its own and does not slow the others down.
    ``"RK45"``, ``"DOP853"``, ...
        a scipy method on the stacked batch with one shared step size, set by the
        hardest run (slow when runs escape).

    Parameters
    ----------
    system : SymbolicSystem
        A continuous-time system.
    X0 : array_like, shape (n, m)
        One initial state per column.
    t, params, u, method, rtol, atol, escape_norm, max_steps, max_wall, max_step, n_points
        As in :func:`simulate`; ``u`` may only be a constant here (shape
        ``(n_inputs,)`` or ``(n_inputs, m)``). The default tolerances are looser
        (``rtol=1e-6``) because a phase portrait needs picture accuracy.

    Returns
    -------
    Trajectory
        ``x`` of shape (n, m, N) with NaN after escapes, ``escaped`` (m,) and
        ``t_escape`` (m,) arrays; ``status`` is ``"escaped"`` if any run escaped.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x = sp.Symbol("x")
    >>> tr = simulate_batch(SymbolicSystem([x], [x**2]), [[-1.0, 0.5, 1.0]], 1.5)
    >>> tr.escaped.tolist(), tr.status
    ([False, False, True], 'escaped')
    """
    _require_kind(system, "continuous", "simulate_batch")
    _check_common(
        "RK45" if method in ("DP45", "auto") else method,
        rtol,
        atol,
        escape_norm,
        max_steps,
        max_wall,
    )
    X0 = finite_array(X0, "X0", ndim=2)
    if X0.shape[0] != system.n_states:
        raise ValueError(
            f"X0 must have shape ({system.n_states}, m) (one initial state per column), "
            f"got {X0.shape}"
        )
    if callable(u):
        raise ValueError("simulate_batch takes a constant u only; close the loop symbolically")
    m = X0.shape[1]
    if system.n_inputs and u is not None:
        u_arr = finite_array(u, "u")
        if u_arr.shape not in ((system.n_inputs,), (system.n_inputs, m)):
            raise ValueError(
                f"u must have shape ({system.n_inputs},) or ({system.n_inputs}, {m}), "
                f"got {u_arr.shape}"
            )
        u_const = u_arr
    else:
        u_const, _ = _input_callable(system, u)
    t_eval = _time_grid(t, n_points)
    pvals = system.resolve_params(params)
    g = system.numeric_rhs().bind(u_const, pvals)
    start = _time.perf_counter()
    if u_const is not None and np.ndim(u_const) == 2:
        raw, u_rows = system.numeric_rhs()._fn, np.asarray(u_const)

        def fun(tt, yy, cols):
            return np.array(np.broadcast_arrays(*raw(tt, *yy, *u_rows[:, cols], *pvals)))

    else:

        def fun(tt, yy, cols):
            return g(tt, yy)

    common = dict(
        rtol=rtol, atol=atol, escape_norm=escape_norm, max_steps=max_steps, max_step=max_step
    )
    if method == "DP45":
        res = _RunResult(t_eval, *integrate_batch(fun, X0, t_eval, max_wall=max_wall, **common))
    else:
        res = _integrate(
            g,
            X0,
            t_eval,
            method="RK45" if method == "auto" else method,
            max_wall=max_wall,
            handoff=method == "auto",
            **common,
        )
        if res.status == "handoff":
            res = _finish_per_run(
                fun, res, t_eval, max_wall - (_time.perf_counter() - start), common
            )
    escaped = ~np.isnan(res.t_escape)
    outputs = {}
    if system.outputs and (u_const is None or np.ndim(u_const) == 1):
        outputs = _evaluate_outputs(system, res.t, res.y, u_const, None, pvals)
    return Trajectory(
        t=res.t,
        x=res.y,
        state_names=system.state_names,
        outputs=outputs,
        status=res.status,
        message=res.message,
        t_escape=res.t_escape,
        escaped=escaped,
        nfev=res.nfev,
        nsteps=res.nsteps,
        wall_time=_time.perf_counter() - start,
        method=method,
    )


def simulate_sampled(
    plant: SymbolicSystem,
    controller: Callable,
    x0,
    t_final: float,
    period: float,
    params: Mapping[str, float] | None = None,
    *,
    method: str = "DOP853",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    escape_norm: float = 1e6,
    max_wall: float = 30.0,
    points_per_period: int = 5,
) -> Trajectory:
    """Continuous plant, discrete controller with a zero-order hold of period ``period``.

    At each sample time ``t_k = k * period`` the controller sees the state and
    returns the input, which is held constant until ``t_{k+1}``.

    Parameters
    ----------
    plant : SymbolicSystem
        Continuous-time system with inputs.
    controller : callable
        ``controller(t_k, x_k) -> u_k`` with ``u_k`` of shape (n_inputs,).
    x0 : array_like, shape (n,)
        Initial state.
    t_final : float
        Final time.
    period : float
        Sampling period ``T > 0``.
    params : mapping, optional
        Plant parameter values.
    method, rtol, atol, escape_norm, max_wall
        As in :func:`simulate`.
    points_per_period : int
        Output points per period (the last one is the next sample).

    Returns
    -------
    Trajectory
        States on a fine grid; ``outputs`` holds the held inputs by input name.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x, u = sp.symbols("x u")
    >>> tr = simulate_sampled(SymbolicSystem([x], [u], inputs=[u]),
    ...                       lambda t, x: -x, [1.0], 1.0, 0.5)
    >>> round(float(tr.x[0, -1]), 6)  # x_{k+1} = (1 - T) x_k with T = 0.5
    0.25
    """
    _require_kind(plant, "continuous", "simulate_sampled")
    if plant.n_inputs == 0:
        raise ValueError("plant must have inputs for a sampled-data simulation")
    if not callable(controller):
        raise ValueError("controller must be a callable controller(t_k, x_k) -> u_k")
    _check_common(method, rtol, atol, escape_norm, 10**9, max_wall)
    x0 = finite_array(x0, "x0", shape=(plant.n_states,))
    t_final = finite_scalar(t_final, "t_final", low=0.0, low_open=True)
    period = finite_scalar(period, "period", low=0.0, high=t_final, low_open=True)
    if not (isinstance(points_per_period, int) and points_per_period >= 2):
        raise ValueError(f"points_per_period must be an integer >= 2, got {points_per_period!r}")
    pvals = plant.resolve_params(params)
    nf = plant.numeric_rhs()
    n_periods = int(np.ceil(t_final / period - 1e-9))
    start = _time.perf_counter()
    deadline = start + max_wall
    ts, xs, us = [np.array([0.0])], [x0[:, None]], []
    x_k = x0
    status, message, nfev, nsteps, t_escape = "ok", "reached the final time", 0, 0, None
    for k in range(n_periods):
        t_k = k * period
        t_next = min((k + 1) * period, t_final)
        try:
            u_k = finite_array(
                controller(t_k, x_k.copy()), "controller output", shape=(plant.n_inputs,)
            )
        except Exception as exc:  # the controller is user code: report, do not crash
            status, message = "error", f"controller failed at t={t_k:.6g}: {exc}"
            break
        grid = np.linspace(t_k, t_next, points_per_period)
        remaining = deadline - _time.perf_counter()
        if remaining <= 0:
            status, message = (
                "budget",
                f"wall-clock budget of {max_wall:g} s ran out at t={t_k:.6g}",
            )
            break
        res = _integrate(
            nf.bind(u_k, pvals),
            x_k[:, None],
            grid,
            method=method,
            rtol=rtol,
            atol=atol,
            escape_norm=escape_norm,
            max_steps=100_000,
            max_wall=remaining,
        )
        nfev += res.nfev
        nsteps += res.nsteps
        seg = res.y[:, 0, 1:]
        ts.append(grid[1:])
        xs.append(seg)
        us.append(np.repeat(u_k[:, None], grid.size - 1, axis=1))
        if res.status != "ok":
            status, message = res.status, res.message
            if res.status == "escaped":
                t_escape = float(res.t_escape[0])
            break
        x_k = seg[:, -1]
    t_out = np.concatenate(ts)
    x_out = np.hstack(xs)
    u_out = (
        np.hstack([np.full((plant.n_inputs, 1), np.nan), *us])
        if us
        else np.full((plant.n_inputs, 1), np.nan)
    )
    # the input at each output time is the one held over the interval ending there;
    # at t=0 it is the first sample's input
    if us:
        u_out[:, 0] = us[0][:, 0]
    outputs = {str(name): u_out[i] for i, name in enumerate(plant.inputs)}
    return Trajectory(
        t=t_out,
        x=x_out,
        state_names=plant.state_names,
        outputs=outputs,
        status=status,
        message=message,
        t_escape=t_escape,
        nfev=nfev,
        nsteps=nsteps,
        wall_time=_time.perf_counter() - start,
        method=method,
    )


def iterate_map(
    system: SymbolicSystem,
    x0,
    n_steps: int,
    params: Mapping[str, float] | None = None,
    *,
    u=None,
    escape_norm: float = 1e6,
    max_wall: float = 30.0,
) -> Trajectory:
    """Iterate a discrete-time map ``x[k+1] = f(k, x[k], u[k], p)``.

    Parameters
    ----------
    system : SymbolicSystem
        A discrete-time system.
    x0 : array_like, shape (n,) or (n, m)
        Initial state, or one initial state per column.
    n_steps : int
        Number of steps.
    params : mapping, optional
        Parameter values by name.
    u : array_like or callable, optional
        Constant input, or ``u(k, x) -> (n_inputs,)`` (single run only).
    escape_norm, max_wall : float
        Escape bound and wall-clock budget.

    Returns
    -------
    Trajectory
        ``t`` holds the step indices ``0..n_steps`` (fewer if the run ended early).

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x = sp.Symbol("x")
    >>> tr = iterate_map(SymbolicSystem([x], [x / 2], kind="discrete"), [1.0], 3)
    >>> tr.x[0].tolist()
    [1.0, 0.5, 0.25, 0.125]
    """
    _require_kind(system, "discrete", "iterate_map")
    if not (isinstance(n_steps, int | np.integer) and n_steps >= 1):
        raise ValueError(f"n_steps must be an integer >= 1, got {n_steps!r}")
    finite_scalar(escape_norm, "escape_norm", low=0.0, low_open=True)
    finite_scalar(max_wall, "max_wall", low=0.0, low_open=True)
    x0 = finite_array(x0, "x0", ndim=(1, 2))
    if x0.shape[0] != system.n_states:
        raise ValueError(f"x0 must have shape ({system.n_states},) or ({system.n_states}, m)")
    batch = x0.ndim == 2
    X = x0 if batch else x0[:, None]
    m = X.shape[1]
    pvals = system.resolve_params(params)
    u_const, u_fn = _input_callable(system, u)
    if u_fn is not None and batch:
        raise ValueError("a callable u is only supported for a single initial state")
    nf = system.numeric_rhs()
    g = nf.bind(u_const, pvals) if u_fn is None else None
    # with a callable input: bind the parameters once, pass u per step (scalar fast path)
    step_fn = nf._fn_scalar if nf._fn_scalar is not None else nf._fn
    pfloat = [float(v) for v in pvals]
    out = np.full((system.n_states, m, n_steps + 1), np.nan)
    out[:, :, 0] = X
    escaped = np.zeros(m, dtype=bool)
    k_escape = np.full(m, np.nan)
    us = []
    status, message = "ok", f"iterated {n_steps} steps"
    start = _time.perf_counter()
    last = 0
    for k in range(n_steps):
        if u_fn is None:
            with np.errstate(over="ignore", invalid="ignore"):
                nxt = g(k, X)
        else:
            uk = finite_array(u_fn(k, X[:, 0].copy()), "u(k, x)", shape=(system.n_inputs,))
            us.append(uk)
            with np.errstate(over="ignore", invalid="ignore"):
                nxt = np.asarray(step_fn(float(k), *X[:, 0].tolist(), *uk.tolist(), *pfloat), float)
        nxt = np.asarray(nxt, float).reshape(X.shape)
        nxt[:, escaped] = np.nan
        with np.errstate(invalid="ignore"):
            norms = np.sqrt(np.sum(nxt**2, axis=0))
        newly = ~escaped & ~(norms <= escape_norm)
        if newly.any():
            escaped |= newly
            k_escape[newly] = k + 1
            nxt[:, newly] = np.nan
        out[:, :, k + 1] = nxt
        X = nxt
        last = k + 1
        if escaped.all():
            break
        if _time.perf_counter() - start > max_wall:
            status, message = "budget", f"wall-clock budget of {max_wall:g} s ran out at k={k + 1}"
            break
    if escaped.any() and status == "ok":
        status = "escaped"
        message = (
            f"{int(escaped.sum())} of {m} run(s) passed the escape norm {escape_norm:g} "
            "or became non-finite"
        )
    steps = np.arange(last + 1, dtype=float)
    out = out[:, :, : last + 1]
    outputs = {}
    if us:
        u_arr = np.array(us).T
        u_arr = np.hstack([u_arr, np.full((system.n_inputs, 1), np.nan)])
        outputs = {str(name): u_arr[i] for i, name in enumerate(system.inputs)}
    return Trajectory(
        t=steps,
        x=out if batch else out[:, 0, :],
        state_names=system.state_names,
        outputs=outputs,
        status=status,
        message=message,
        t_escape=k_escape if batch else (None if not escaped[0] else float(k_escape[0])),
        escaped=escaped if batch else None,
        nsteps=last,
        wall_time=_time.perf_counter() - start,
        method="map",
    )
