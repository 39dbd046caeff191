"""Honest simulation: every run ends, and says how it ended.

All simulations return a :class:`Trajectory` whose ``status`` is one of

``"ok"``
    reached the final time, and an a-posteriori check (a re-solve at another
    tolerance) estimates the global error of every state within the requested
    tolerance, ``10 * (atol + rtol * max_t |x_i(t)|)`` (the tolerances bound the
    error per step; a run's global error is typically a few times that); the
    estimate is in ``error_estimate``, how it was made in ``accuracy``;
``"escaped"``
    a finite escape time: the solution blows up at ``t_escape`` (estimated from
    the growth rate, which rises without bound);
``"diverged"``
    the state norm passed the divergence bound ``escape_norm`` (at ``t_bound``)
    and kept growing without a finite escape time (e.g. exponentially);
``"inaccurate"``
    reached the final time, but even re-solved at tighter tolerances the error
    estimate stays above the requested tolerance (``message`` says what to try);
``"budget"``
    the step budget (``max_steps``) or the time budget (``max_wall``; by default
    2 s of CPU time) ran out; ``message`` says where and what to change;
``"error"``
    the right-hand side or the input became non-finite (NaN/inf) at an
    accepted state, a user function raised, or the step size collapsed with the
    state finite; ``message`` says when and which signal.

A large but finite transient (the norm passes ``escape_norm`` and comes back)
is no failure: a run is watched past ``escape_norm`` up to ``escape_norm * 1e6``
and only then classified. Stiff problems (the step of an explicit method held at
its stability limit by a stable Jacobian) are detected and re-solved with
``Radau``; the message says so.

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
>>> simulate(SymbolicSystem([x], [x]), [1.0], 20.0).status  # e^t: no finite escape
'diverged'
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy import integrate

from nlctrl_helpers.core._batch_rk import (
    CODES,
    BatchResult,
    GrowthWatch,
    integrate_batch,
)
from nlctrl_helpers.core._validate import BudgetExceeded, finite_array, finite_scalar
from nlctrl_helpers.core.systems import SymbolicSystem

__all__ = [
    "SOLVER_KEYS",
    "Trajectory",
    "iterate_map",
    "simulate",
    "simulate_batch",
    "simulate_sampled",
    "solver_options",
]

_METHODS = {
    "RK23": integrate.RK23,
    "RK45": integrate.RK45,
    "DOP853": integrate.DOP853,
    "Radau": integrate.Radau,
    "BDF": integrate.BDF,
    "LSODA": integrate.LSODA,
}
_EXPLICIT = ("RK23", "RK45", "DOP853")
_STATUSES = ("ok", "escaped", "diverged", "inaccurate", "budget", "error")
#: per-run statuses of a batch
RUN_STATUSES = ("ok", "escaped", "diverged", "inaccurate", "error", "unfinished")
_MIN_RTOL = 1e-13  # scipy refuses rtol < 100 * eps
_DEFAULT_CPU = 2.0  # the default budget: seconds of this process's CPU time
# "ok" means an estimated global error <= _TOL_FACTOR * (atol + rtol * max_t |x_i|): the
# tolerances bound the local error per step; on the course's examples the global error of
# a run is 0.01-6 times rtol * max|x_i| (measured against rtol=1e-13 references)
_TOL_FACTOR = 10.0


@dataclass
class Trajectory:
    """A simulated trajectory and how the simulation ended.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Times (or step indices for discrete-time maps).
    x : numpy.ndarray, shape (n, N) or (n, m, N)
        States along the first axis; a batch of ``m`` runs has a middle axis.
        Entries after a run stopped early are NaN.
    state_names : tuple of str
        Names of the state rows.
    outputs : dict of str to numpy.ndarray
        Named outputs (e.g. the control law) along the trajectory, shape (N,)
        or (m, N).
    status : str
        ``"ok"``, ``"escaped"``, ``"diverged"``, ``"inaccurate"``, ``"budget"``
        or ``"error"`` (see the module docstring).
    message : str
        Human-readable explanation of the status.
    t_escape : float or numpy.ndarray or None
        Estimated finite escape time (single run) or per-run escape times (NaN
        where a run did not escape).
    escaped : numpy.ndarray of bool or None
        For batches: which runs have a finite escape time. A masked array when
        some runs are unfinished (budget): those are neither escaped nor not.
    run_status : numpy.ndarray of str or None
        For batches: per-run status, one of ``ok, escaped, diverged, inaccurate,
        error, unfinished``.
    t_reached : float or numpy.ndarray or None
        Time each run was integrated to.
    t_bound : float or numpy.ndarray or None
        When the state norm first passed ``escape_norm`` (None/NaN if never).
    error_estimate : float or numpy.ndarray or None
        Estimated largest absolute error of the states (per run for a batch),
        from the a-posteriori check; None/NaN where not checked.
    accuracy : str
        How ``error_estimate`` was obtained.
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
    >>> tr.ok, tr["v"].shape == tr.t.shape, bool(tr.error_estimate < 1e-7)
    (True, True, True)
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
    run_status: np.ndarray | None = None
    t_reached: float | np.ndarray | None = None
    t_bound: float | np.ndarray | None = None
    error_estimate: float | np.ndarray | None = None
    accuracy: str = ""

    def __post_init__(self):
        if self.status not in _STATUSES:
            raise ValueError(f"status must be one of {_STATUSES}, got {self.status!r}")

    @property
    def ok(self) -> bool:
        """True when the run reached its final time within the requested tolerance."""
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
        # no step count or wall time: they are the machine's (``nsteps``, ``wall_time``)
        return f"<Trajectory {self.status}{extra}: states {list(self.state_names)}, x {shape}, " + (
            f"t {self.t[0]:.4g} to {self.t[-1]:.4g}>" if self.t.size else "no times>"
        )


#: the solver keywords of :func:`simulate` a course simulator forwards as ``solver_options``
SOLVER_KEYS = ("method", "rtol", "atol", "max_step", "max_steps", "max_wall", "escape_norm")


def solver_options(options: Mapping | None = None, /, **defaults) -> dict:
    """Return the solver keywords for :func:`simulate`: ``defaults`` updated by ``options``.

    Course simulators take one ``solver_options`` mapping (as python-control's
    ``solve_ivp_kwargs``) instead of re-listing ``method``, ``rtol``, ... in every
    signature; this checks its keys (those of :data:`SOLVER_KEYS`) and merges it
    over the simulator's own defaults. The values are checked by :func:`simulate`.

    Parameters
    ----------
    options : mapping, optional
        What the caller passed, e.g. ``{"rtol": 1e-6, "method": "Radau"}``.
    **defaults
        The simulator's defaults (keys of :data:`SOLVER_KEYS` too).

    Returns
    -------
    dict
        Keyword arguments for :func:`simulate` / :func:`simulate_batch`.

    Raises
    ------
    ValueError
        If ``options`` is not a mapping or has a key outside :data:`SOLVER_KEYS`.

    Examples
    --------
    >>> solver_options({"rtol": 1e-6}, rtol=1e-8, atol=1e-12)
    {'rtol': 1e-06, 'atol': 1e-12}
    >>> solver_options({"tol": 1e-6})
    Traceback (most recent call last):
    ...
    ValueError: solver_options has unknown key 'tol'; allowed: method, rtol, atol, max_step, max_steps, max_wall, escape_norm
    """  # noqa: E501
    if options is None:
        options = {}
    if not isinstance(options, Mapping):
        raise ValueError(
            f"solver_options must be a mapping such as {{'rtol': 1e-6}}, got "
            f"{type(options).__name__}: {options!r}"
        )
    for key in (*defaults, *options):
        if key not in SOLVER_KEYS:
            raise ValueError(
                f"solver_options has unknown key {key!r}; allowed: {', '.join(SOLVER_KEYS)}"
            )
    return {**defaults, **options}


# ---------------------------------------------------------------------------- helpers
def _check_n_points(n_points) -> int:
    if isinstance(n_points, bool) or not isinstance(n_points, int | np.integer) or n_points < 2:
        raise ValueError(f"n_points must be an integer >= 2, got {n_points!r}")
    return int(n_points)


def _time_grid(t, n_points) -> np.ndarray:
    n_points = _check_n_points(n_points)
    if isinstance(t, str | bytes | bool):
        raise ValueError(f"t must be a final time, a pair (t0, t_final) or an array, got {t!r}")
    t_arr = np.asarray(t, dtype=float) if not isinstance(t, Mapping) else None
    if t_arr is None or t_arr.dtype.kind not in "f":
        raise ValueError(f"t must be a final time, a pair (t0, t_final) or an array, got {t!r}")
    if t_arr.ndim == 0:
        t_final = finite_scalar(t, "t", low=0.0, low_open=True)
        return np.linspace(0.0, t_final, n_points)
    t_arr = finite_array(t, "t", ndim=1)
    if t_arr.size == 2:
        if not t_arr[1] > t_arr[0]:
            raise ValueError(
                f"t as a pair (t0, t_final) needs t_final > t0, got {tuple(t_arr.tolist())}; "
                "backward integration is not supported"
            )
        return np.linspace(t_arr[0], t_arr[1], n_points)
    if t_arr.size < 2 or np.any(np.diff(t_arr) <= 0):
        raise ValueError(
            "t must be a final time > 0, a pair (t0, t_final) with t_final > t0, "
            "or a strictly increasing array of times"
        )
    return t_arr


def _clock(max_wall):
    """Return ``(clock, budget)``: the default ``max_wall=None`` counts CPU time.

    A run's own work does not grow when other jobs share the machine, so the
    default budget (2 s) is measured with ``time.process_time``: a hopeless run
    stops after 2 s of work on a quiet machine, and a loaded one does not cut a
    good run short. An explicit ``max_wall`` is wall-clock seconds.
    """
    if max_wall is None:
        return _time.process_time, _DEFAULT_CPU
    return _time.perf_counter, float(max_wall)


def _budget_name(clock) -> str:
    return "wall-clock budget" if clock is _time.perf_counter else "CPU-time budget"


@dataclass(frozen=True)
class _Options:
    """The checked solver keywords of one call (see :func:`_check_common`)."""

    method: str
    rtol: float
    atol: float
    escape_norm: float
    max_steps: int
    max_wall: float | None
    max_step: float


def _check_common(
    method, rtol, atol, escape_norm, max_steps, max_wall, max_step=np.inf
) -> _Options:
    if not isinstance(method, str) or method not in _METHODS:
        raise ValueError(f"method must be one of {sorted(_METHODS)}, got {method!r}")
    finite_scalar(rtol, "rtol", low=0.0, high=1.0, low_open=True)
    finite_scalar(atol, "atol", low=0.0, low_open=True)
    finite_scalar(escape_norm, "escape_norm", low=0.0, low_open=True)
    if isinstance(max_steps, bool) or not (
        isinstance(max_steps, int | np.integer) and max_steps > 0
    ):
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    if max_wall is not None:
        finite_scalar(max_wall, "max_wall", low=0.0, low_open=True)
    if not (isinstance(max_step, float | int) and max_step == np.inf):
        finite_scalar(max_step, "max_step (a step size > 0, or inf)", low=0.0, low_open=True)
    return _Options(method, rtol, atol, escape_norm, max_steps, max_wall, max_step)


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


class _Stop(Exception):
    """Ends a run at once with a status and a message."""

    def __init__(self, status: str, message: str):
        super().__init__(message)
        self.status, self.message = status, message


class _NonFinite(Exception):
    pass


@dataclass
class _Single:
    """One run of :func:`_integrate`."""

    y: np.ndarray  # (n, N), NaN where not reached
    status: str  # ok, escaped, diverged, budget, error
    message: str
    reached: bool
    t_reached: float
    t_escape: float = math.nan
    t_bound: float = math.nan
    nfev: int = 0
    nsteps: int = 0
    peak: float = 0.0
    dense: list = field(default_factory=list)  # (t_end, interpolant) of steps with outputs
    note: str = ""  # e.g. the switch to an implicit method
    steps: tuple = ()  # (t (k,), y (n, k)): the end points of the accepted steps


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
    deadline: float,
    clock: Callable = _time.perf_counter,
    jac=None,
    max_step: float = np.inf,
    describe: Callable | None = None,
    detect_stiff: bool = False,
    record: str = "",
) -> _Single:
    """Integrate one run ``dy/dt = fun(t, y)``, y of shape (n,), step by step.

    ``fun`` may raise ``OverflowError``/``ZeroDivisionError``/``ValueError``
    (math-module fast path): treated as a non-finite value at a trial point.
    A non-finite derivative at an *accepted* state ends the run at once with
    status ``"error"`` (``describe(t, y)`` names the signal). Past
    ``escape_norm`` the run is watched up to :func:`escape_cap`, then classified
    (finite escape or divergence). With ``detect_stiff`` (explicit methods) a
    step held at the stability limit of a stable Jacobian switches to Radau
    from there (``_Single.note`` says so). Every 256 steps the steps still needed
    at the current step size are estimated: a run that would need more than 100x
    its remaining ``max_steps`` stops at once with status ``"budget"`` and says so.

    ``record="dense"`` keeps the interpolant of every step that holds output
    times (``_Single.dense``); ``record="steps"`` keeps every step's end point
    (``_Single.steps``): the accuracy check compares one run's end points with the
    other's interpolants, so it needs no dense output of its own.
    """
    n = y0.size
    N = t_eval.size
    t0, tf = float(t_eval[0]), float(t_eval[-1])
    budget_name = _budget_name(clock)
    y_out = np.full((n, N), np.nan)
    y_out[:, 0] = y0
    norm0 = float(np.abs(y0).max())
    watch = GrowthWatch(1, escape_norm)
    one = np.zeros(1, dtype=int)
    watching = False
    dense_parts: list = []
    step_t: list = []
    step_y: list = []
    counter = [0]
    explicit = method in _EXPLICIT

    def safe(t, y):
        try:
            with np.errstate(all="ignore"):
                out = np.asarray(fun(t, y), dtype=float)
        except (OverflowError, ZeroDivisionError, ValueError, FloatingPointError):
            return None
        return out if np.all(np.isfinite(out)) else None

    def why(t, y):
        if describe is not None:
            text = describe(t, y)
            if text:
                return text
        return (
            f"the right-hand side is not finite at t={t:.6g}, x={np.array2string(y, precision=4)}"
        )

    bad_value = np.full(n, np.inf)

    def explicit_fun(t, y):
        counter[0] += 1
        if counter[0] % 64 == 0 and clock() > deadline:
            raise BudgetExceeded(budget_name)
        try:
            return fun(t, y)
        except (OverflowError, ZeroDivisionError, ValueError):
            return bad_value  # non-finite: the solver rejects the step

    def implicit_fun(t, y):
        counter[0] += 1
        if counter[0] % 16 == 0 and clock() > deadline:
            raise BudgetExceeded(budget_name)
        out = safe(t, y)
        if out is None:
            raise _NonFinite
        return out

    def solver_for(meth):
        kw = {"rtol": rtol, "atol": atol, "max_step": max_step}
        if jac is not None and meth in ("Radau", "BDF", "LSODA"):
            kw["jac"] = jac
        return _METHODS[meth], kw, explicit_fun if meth in _EXPLICIT else implicit_fun

    solver_cls, kwargs, flat_fun = solver_for(method)
    stiff_note = ""

    status, message = "ok", "reached the final time"
    next_idx = 1
    nsteps = 0
    t_reached, y_reached = t0, y0.copy()
    t_escape = math.nan
    peak = norm0
    mark_t, mark_n = t0, 0
    pred_t = t0
    h_last = 0.0

    def classify(t_now):
        esc, T = watch.classify(one, np.array([t_now]))
        return bool(esc[0]), float(T[0])

    def collapse(t_old, y_old, text):
        nonlocal status, message, t_escape
        r = float(np.abs(y_old).max())
        if r >= 100.0 * (1.0 + norm0) or watching:
            esc, T = classify(t_old)
            t_escape = max(T, t_old) if esc else t_old
            status = "escaped"
        else:
            status = "error"
            probe = ""
            if describe is not None:
                for dt in (1e-12, 1e-9, 1e-6):  # name the signal that is undefined just past
                    try:
                        probe = describe(t_old + dt * max(1.0, abs(t_old)), y_old)
                    except _Stop as exc:
                        probe = exc.message
                    if probe:
                        text = f"{text}; just past t={t_old:.6g}: {probe}"
                        break
            message = (
                f"solver {method} failed: its step size collapsed at t={t_old:.6g} with the "
                f"state finite (x={np.array2string(y_old, precision=4)}): the right-hand side "
                f"is undefined (non-finite) or not smooth just past there ({text})"
            )

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        try:
            if safe(t0, y0) is None:
                raise _Stop("error", why(t0, y0))
            solver = solver_cls(flat_fun, t0, y0.copy(), tf, **kwargs)
            shrink = 0
            while solver.status == "running":
                t_old, y_old = solver.t, solver.y.copy()
                try:
                    step_msg = solver.step()
                except _NonFinite:
                    # a trial point outside the domain, or the accepted state itself?
                    if safe(t_old, y_old) is None:
                        raise _Stop("error", why(t_old, y_old)) from None
                    shrink += 1
                    h_try = (h_last or (tf - t0) * 1e-3) * 0.25**shrink
                    if h_try < 10 * np.spacing(max(abs(t_old), 1.0)):
                        collapse(t_old, y_old, "non-finite values at trial points")
                        break
                    solver = solver_cls(flat_fun, t_old, y_old, tf, first_step=h_try, **kwargs)
                    continue
                if solver.status == "failed":
                    collapse(t_old, y_old, str(step_msg))
                    break
                shrink = 0
                nsteps += 1
                y_now = solver.y
                t_now = solver.t
                if explicit and not np.all(np.isfinite(solver.f)):
                    raise _Stop("error", why(t_now, y_now))
                if not np.all(np.isfinite(y_now)):
                    raise _Stop("error", why(t_old, y_old))
                # dense output for the requested times inside (t_old, t_now]
                stop = np.searchsorted(t_eval, t_now, side="right")
                if stop > next_idx:
                    interp = solver.dense_output()
                    y_out[:, next_idx:stop] = interp(t_eval[next_idx:stop])
                    next_idx = stop
                    if record == "dense":
                        dense_parts.append((t_now, interp))
                if record == "steps":
                    step_t.append(t_now)
                    step_y.append(y_now.copy())
                h_last = t_now - t_old
                t_reached, y_reached = t_now, y_now
                r_new = float(np.abs(y_now).max())
                peak = max(peak, r_new)
                if watching or r_new > escape_norm:
                    watching = True
                    r_old = float(np.abs(y_old).max())
                    capped = watch.update(
                        one, np.array([r_old]), np.array([r_new]), h_last, np.array([t_now])
                    )
                    if capped[0]:
                        esc, T = classify(t_now)
                        if esc:
                            status, t_escape = "escaped", T
                        else:
                            status = "diverged"
                        break
                if nsteps >= max_steps:
                    raise BudgetExceeded(f"step budget of {max_steps} steps")
                if clock() > deadline:
                    raise BudgetExceeded(budget_name)
                if detect_stiff and nsteps - mark_n >= 256:
                    h_mean = (t_now - mark_t) / (nsteps - mark_n)
                    mark_t, mark_n = t_now, nsteps
                    if (tf - t_now) / h_mean > 5000:
                        text = _stiffness(fun, jac, t_now, y_now, h_mean)
                        if text:
                            # go on from here with an implicit method (no restart from t0)
                            stiff_note = f"{text}: switched from {method} to Radau there"
                            method, explicit, detect_stiff = "Radau", False, False
                            solver_cls, kwargs, flat_fun = solver_for(method)
                            solver = solver_cls(flat_fun, t_now, y_now.copy(), tf, **kwargs)
                            continue
                if nsteps % 256 == 0:
                    # hopeless at 100x the budget even if the steps grew: stop now, say why
                    h_mean = (t_now - pred_t) / 256  # the progress of the last 256 steps
                    pred_t = t_now
                    need = (tf - t_now) / h_mean if r_new <= 10 * (1 + norm0) else 0.0
                    if need > 100 * (max_steps - nsteps):
                        raise BudgetExceeded(
                            f"step budget of {max_steps} steps cannot reach the final time "
                            f"(about {need:.2g} more steps at the recent h={h_mean:.2g})"
                        )
        except BudgetExceeded as exc:
            status = "budget"
            message = f"{exc} ran out at t={t_reached:.6g} (of {tf:g})"
        except _Stop as exc:
            status, message = exc.status, exc.message
    t_bound = float(watch.t_bound[0])
    last = (float(watch.L_last[0]), float(watch.R_last[0]))
    reached = status == "ok" or (status == "diverged" and next_idx >= N)
    if status == "ok" and float(np.abs(y_reached).max()) > escape_norm:
        status = "diverged"  # still past the bound at the final time: not a transient
    if status == "diverged" and next_idx >= N:
        message = (
            f"diverged: the state norm passed the divergence bound escape_norm="
            f"{escape_norm:g} at t={t_bound:.6g} and is still past it at the final time "
            f"(norm {float(np.abs(y_reached).max()):.3g}, growth rate {last[1]:.3g}/s)"
        )
    elif status == "diverged":
        message = (
            f"diverged: the state norm passed the divergence bound escape_norm="
            f"{escape_norm:g} at t={t_bound:.6g} and grew without a finite escape time "
            f"(growth rate {last[1]:.3g}/s, norm {10 ** last[0]:.3g} at t={t_reached:.6g})"
        )
    elif status == "escaped":
        message = (
            f"escaped: a finite escape time, the state blows up at t={t_escape:.6g} "
            f"(estimated from the growth rate; norm {np.abs(y_reached).max():.3g} "
            f"at t={t_reached:.6g})"
        )
    elif status == "ok" and peak > escape_norm:
        message = (
            f"reached the final time after a large transient (peak norm {peak:.3g}, past "
            f"escape_norm={escape_norm:g} from t={t_bound:.6g}, then back)"
        )
    if not reached:
        y_out[:, next_idx:] = np.nan
    return _Single(
        y_out,
        status,
        message,
        reached,
        float(t_reached),
        float(t_escape),
        float(t_bound),
        counter[0],
        nsteps,
        peak,
        dense=dense_parts,
        steps=(np.array(step_t), np.array(step_y).T if step_y else np.empty((n, 0))),
        note=stiff_note,
    )


def _stiffness(fun, jac, t, y, h_mean) -> str:
    """Say why the run is stiff, or return "".

    Stiff: the step of an explicit method at its stability limit, ``h * max|eig| > 1``,
    with no eigenvalue in the right half-plane dominating.
    """
    J = _fd_jacobian(fun, t, y)  # cheap; never builds the sympy Jacobian here
    if J is None:
        return ""
    try:
        lam = np.linalg.eigvals(J)
    except np.linalg.LinAlgError:
        return ""
    rho = float(np.max(np.abs(lam)))
    if not np.isfinite(rho) or rho * h_mean <= 1.0 or np.max(lam.real) > 0.1 * rho:
        return ""
    return (
        f"stiff at t={t:.4g}: the explicit step is held near h={h_mean:.2g} by an eigenvalue "
        f"of size {rho:.3g} of the (stable) Jacobian"
    )


def _fd_jacobian(fun, t, y):
    """Forward-difference Jacobian of ``fun`` at (t, y); None if not finite there."""
    try:
        with np.errstate(all="ignore"):
            f0 = np.asarray(fun(t, y), float)
            n = y.size
            J = np.empty((f0.size, n))
            for j in range(n):
                h = 1e-7 * max(1.0, abs(y[j]))
                yp = y.copy()
                yp[j] += h
                J[:, j] = (np.asarray(fun(t, yp), float) - f0) / h
    except (OverflowError, ZeroDivisionError, ValueError, FloatingPointError):
        return None
    return J if np.all(np.isfinite(J)) else None


def _jacobian_at(fun, jac, t, y):
    if jac is not None:
        J = jac(t, y)  # the guarded Jacobian: exact, else finite differences
        if J is not None and np.all(np.isfinite(J)):
            return J
    return _fd_jacobian(fun, t, y)


def _guarded_jacobian(exact, fun):
    """Return the exact Jacobian, with a finite-difference fallback where it is not finite.

    The sympy Jacobian of a right-hand side with a removable singularity (e.g.
    ``sin(z)/z`` has ``cos z/z - sin z/z**2``) is 0/0 there; the right-hand side
    itself is guarded (limits), so differencing it gives the right matrix.
    """

    def jac(t, y):
        J = None
        if exact is not None:
            try:
                with np.errstate(all="ignore"):
                    J = exact(t, y)
                    J = None if J is None else np.asarray(J, float)
            except (OverflowError, ZeroDivisionError, ValueError, FloatingPointError):
                J = None
        if J is None or not np.all(np.isfinite(J)):
            J2 = _fd_jacobian(fun, t, y)
            if J2 is None:
                # central differences step over a singular point
                J2 = _central_jacobian(fun, t, y)
            J = J2
        return J

    return jac


def _central_jacobian(fun, t, y):
    n = y.size
    J = np.zeros((n, n))
    for j in range(n):
        h = 1e-6 * max(1.0, abs(y[j]))
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        try:
            with np.errstate(all="ignore"):
                col = (np.asarray(fun(t, yp), float) - np.asarray(fun(t, ym), float)) / (2 * h)
        except (OverflowError, ZeroDivisionError, ValueError, FloatingPointError):
            col = np.zeros(n)
        J[:, j] = np.where(np.isfinite(col), col, 0.0)
    return J


# ------------------------------------------------------------------ accuracy check
def _check_grid(N: int) -> np.ndarray:
    return np.unique(np.linspace(0, N - 1, min(N, 41)).round().astype(int))


def tolerance_scale(y, rtol, atol):
    """Return the error allowed per state: ``10 (atol + rtol max_t |x_i|)`` (y of shape (n, N)).

    What "ok" promises for every state of a run (the tolerances bound the error per
    step; a run's global error is typically a few times that).

    Examples
    --------
    >>> tolerance_scale(np.array([[1.0, -2.0], [0.0, 0.5]]), 1e-6, 1e-9)
    array([2.001e-05, 5.010e-06])
    """
    with np.errstate(all="ignore"):
        return _TOL_FACTOR * (atol + rtol * np.nanmax(np.abs(y), axis=-1))


def _max_diff(a, b):
    with np.errstate(all="ignore"):
        return np.abs(a - b).max(axis=-1)  # per state


def _agree_escape(a: _Single, b: _Single) -> bool:
    ta, tb = a.t_escape, b.t_escape
    return a.status == b.status == "escaped" and abs(ta - tb) <= 1e-3 * max(abs(ta), 1e-3) + 1e-9


def _difference(ref: _Single, other: _Single, idx) -> tuple[np.ndarray, int]:
    """Per-state ``max |ref - other|`` and the number of times compared.

    Where ``other`` recorded its step end points and ``ref`` the interpolants of
    its steps, ``ref`` is interpolated at ``other``'s end points (no dense output
    needed for ``other``); else both are compared on the output times ``idx``.
    """
    t_c, y_c = other.steps if other.steps else ((), None)
    if not len(t_c):
        return _max_diff(ref.y[:, idx], other.y), idx.size  # other ran on t_eval[idx]
    ends = np.array([t for t, _ in ref.dense])
    seg = np.searchsorted(ends, t_c, side="left")
    diff = np.zeros(y_c.shape[0])
    count = 0
    for j in np.unique(seg[seg < ends.size]):
        interp = ref.dense[j][1]
        mask = (seg == j) & (t_c >= interp.t_min)
        with np.errstate(all="ignore"):
            diff = np.fmax(diff, np.abs(interp(t_c[mask]) - y_c[:, mask]).max(axis=1, initial=0))
        count += int(mask.sum())
    return (diff if count else np.full(y_c.shape[0], np.inf)), count


def _checked(run, t_eval, rtol, atol):
    """Solve with ``run(rtol, atol, times, record) -> _Single`` and check it a posteriori.

    The check is a second solve at 10x *looser* tolerances, without dense output:
    the main run keeps the interpolant of each step and is compared with the loose
    run at every step end point of the latter (its final state included; where the
    main run took many steps between output times, the loose run outputs 41 of the
    output times instead). Under tolerance proportionality the loose run's error is
    about 10x the main run's, so ``max |x - x'|`` *over*-estimates the main run's
    error: "ok" when it is within the requested tolerance. A looser solve takes
    fewer steps than a tighter one, which keeps the check cheap.

    Otherwise the run is re-solved 10x, 100x and then 1000x tighter, each checked
    against the one before (``max |x_k - x_{k-1}|`` over-estimates the error of ``x_k``);
    the first that agrees is returned, else the run at the requested tolerance, as
    ``"inaccurate"``.
    Returns ``(result, status, note, error_estimate)``.
    """
    main = run(rtol, atol, t_eval, "dense")
    if main.status not in ("ok", "diverged", "escaped") or (
        main.status == "diverged" and not main.reached
    ):
        return main, main.status, "", math.nan
    idx = _check_grid(t_eval.size)
    by_steps = len(main.dense) >= 0.5 * main.nsteps
    r1, a1 = min(rtol * 10, 0.1), atol * 10
    if by_steps:
        c1 = run(r1, a1, t_eval[[0, -1]], "steps")
    else:
        c1 = run(r1, a1, t_eval[idx])
    if c1.status == "budget":
        return main, "budget", "the accuracy check ran out of time", math.nan
    if main.status == "escaped":
        if _agree_escape(main, c1):
            return main, "escaped", "", math.nan
    elif main.reached and c1.status == main.status and c1.reached:
        est, count = _difference(main, c1, idx)
        if np.all(est <= tolerance_scale(main.y, rtol, atol)):
            note = (
                f"estimated error at most {est.max():.2g} (max |x - x'| over {count} times, "
                f"x' re-solved at the looser rtol={r1:g}) within 10 (atol + rtol max|x_i|)"
            )
            return main, main.status, note, float(est.max())
    # the main run is off: re-solve 10x, then 100x tighter, each checked against the last
    prev, off = main, _difference(main, c1, idx)[0].max() if main.reached else math.inf
    est = np.array([math.inf])
    for k in (1, 2, 3):
        rk, ak = max(rtol / 10**k, _MIN_RTOL), atol / 10**k
        ck = run(rk, ak, t_eval, "dense")
        if ck.status == "budget":
            return prev, "budget", "the accuracy check ran out of time", math.nan
        if ck.status == "escaped" and _agree_escape(prev, ck):
            return ck, "escaped", f"(re-solved at rtol={rk:g})", math.nan
        if not (ck.status == prev.status and ck.reached and prev.reached):
            prev = ck
            continue
        est = _max_diff(ck.y, prev.y)
        if np.all(est <= tolerance_scale(ck.y, rtol, atol)):
            note = (
                f"rtol={rtol:g} alone was not enough (its check was off by {off:.2g}): "
                f"re-solved at rtol={rk:g}; estimated error at most {est.max():.2g}"
            )
            return ck, ck.status, note, float(est.max())
        prev = ck
    if prev.status in ("ok", "diverged") and prev.reached:
        # no tier agreed with the one before: none is certified, so the run at the requested
        # tolerance is returned (a tighter one is not better on a sensitive path)
        note = (
            f"inaccurate: estimated error {est.max():.2g} above the requested tolerance even "
            f"re-solved at rtol={rk:g} (the run at rtol={rtol:g} is returned); try "
            "method='Radau', a smaller max_step, or a shorter horizon"
        )
        return (main if main.reached else prev), "inaccurate", note, float(est.max())
    return prev, prev.status, f"(the status of the re-solve at rtol={rk:g})", math.nan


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


def _rhs_for(system, u_const, u_fn, pvals):
    """Return ``(g, describe, raw_g)`` for one run: g(t, x) (fast), describe(t, x) -> str."""
    nf = system.numeric_rhs()
    raw = nf.flat
    n_in = system.n_inputs
    names = system.state_names
    p_tuple = tuple(pvals)

    def call_u(t_, x):
        try:
            val = u_fn(t_, x.copy())
        except Exception as exc:  # user code: report its text, never crash
            raise _Stop(
                "error", f"the input u(t, x) raised {type(exc).__name__}: {exc} at t={t_:.6g}"
            ) from exc
        try:
            arr = np.asarray(val, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise _Stop("error", f"the input u(t, x) returned {val!r} at t={t_:.6g}") from None
        if arr.size != n_in:
            raise _Stop(
                "error",
                f"the input u(t, x) must return {n_in} value(s) (shape ({n_in},)), got "
                f"{np.shape(val)} at t={t_:.6g}",
            )
        return arr

    if u_fn is None:
        g = nf.bind(u_const, p_tuple)
        uvals = () if u_const is None else tuple(np.asarray(u_const, float))
    else:

        def g(t_, x):
            return np.asarray(raw(t_, *x, *call_u(t_, x), *p_tuple), float)

    def describe(t_, x):
        xs = np.array2string(np.asarray(x), precision=4)
        if u_fn is not None:
            uu = call_u(t_, x)
            if not np.all(np.isfinite(uu)):
                return f"the input u(t, x) is not finite at t={t_:.6g}: u={uu}, x={xs}"
            uv = tuple(uu)
        else:
            uv = uvals
        with np.errstate(all="ignore"):
            try:
                vals = [float(v) for v in raw(t_, *x, *uv, *p_tuple)]
            except (TypeError, ValueError, ArithmeticError) as exc:
                return f"the right-hand side raised {type(exc).__name__}: {exc} at t={t_:.6g}"
        bad = [(nm, v) for nm, v in zip(names, vals, strict=True) if not math.isfinite(v)]
        if bad:
            nm, v = bad[0]
            return f"the right-hand side d{nm}/dt = {v} is not finite at t={t_:.6g}, x={xs}"
        return ""

    return g, describe, call_u


def _budget_hint(opts: _Options) -> str:
    wall = opts.max_wall
    now = f"{_DEFAULT_CPU:g} s of CPU time" if wall is None else f"{wall:g} s"
    return (
        f"; to go further pass a larger max_wall (now {now}) or max_steps (now "
        f"{opts.max_steps}), a shorter t, a looser rtol, or method='Radau' if the system is stiff"
    )


def _solve_single(system, x0, t_eval, pvals, u_const, u_fn, opts: _Options, deadline, clock):
    """One checked run. Returns ``(single, status, message, estimate, note, method)``."""
    g, describe, call_u = _rhs_for(system, u_const, u_fn, pvals)
    exact = None
    if u_fn is None:
        built = []

        def exact(t_, y):
            # built on first use (implicit methods, stiffness probe); finite differences
            # where sympy cannot print the Jacobian
            if not built:
                try:
                    built.append(system.numeric_jacobian().bind(u_const, tuple(pvals)))
                except Exception:  # noqa: BLE001 - any printing failure: fall back
                    built.append(None)
            return None if built[0] is None else built[0](t_, y)

    jac = _guarded_jacobian(exact, g)

    def make_run(meth, stiff_ok):
        def run(rt, at, times, record=""):
            return _integrate(
                g,
                x0,
                times,
                method=meth,
                rtol=rt,
                atol=at,
                escape_norm=opts.escape_norm,
                max_steps=opts.max_steps,
                deadline=deadline,
                clock=clock,
                jac=jac,
                max_step=opts.max_step,
                describe=describe,
                detect_stiff=stiff_ok and meth in _EXPLICIT,
                record=record,
            )

        return run

    res, status, note, est = _checked(make_run(opts.method, True), t_eval, opts.rtol, opts.atol)
    prefix = f"{res.note}; " if res.note else ""
    method = "Radau" if res.note else opts.method
    if status == "budget":
        if res.status != "budget":
            message = f"reached the final time, but {note}" + _budget_hint(opts)
        else:
            message = res.message + _budget_hint(opts)
    elif status == "inaccurate":
        message = note
    else:
        message = res.message + (f"; {note}" if note else "")
    return res, status, prefix + message, est, note, method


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
    max_wall: float | None = None,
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
        Final time (from 0), ``(t0, t_final)`` with ``t_final > t0``, or the
        increasing output times.
    params : mapping, optional
        Parameter values, keyed by name, sympy symbol or :class:`Parameter`
        (defaults otherwise; each checked against its range).
    u : array_like or callable, optional
        For systems with inputs: a constant input ``(n_inputs,)`` or ``u(t, x)``
        returning ``(n_inputs,)``. An exception or a NaN from ``u`` ends the run
        with status ``"error"`` and says so.
    method : str
        One of ``RK23, RK45, DOP853, Radau, BDF, LSODA`` (scipy). Radau, BDF and
        LSODA get the exact Jacobian from sympy when ``u`` is not a callable
        (finite differences where it is not finite, and for a callable ``u``).
        An explicit method on a stiff problem is replaced by Radau (the message
        says so).
    rtol, atol : float
        Tolerances (tight by default). ``ok`` means the estimated error of every
        state is below ``atol + rtol * max_t |x_i(t)|``.
    escape_norm : float
        Divergence bound: past it the run is watched (up to ``escape_norm * 1e6``)
        and, if it keeps growing, classified as a finite escape or a divergence;
        a transient that comes back is integrated.
    max_steps : int
        Step budget.
    max_wall : float or None
        Budget in wall-clock seconds; by default (None) 2 s of this process's CPU
        time, which a loaded machine does not eat into (accuracy check included):
        the run ends with status ``"budget"`` rather than hang, and the message
        says what to change. Results never depend on it unless it runs out.
    max_step : float
        Largest step the solver may take (``inf`` by default).
    n_points : int
        Number of output times (>= 2) when ``t`` is a final time or a pair.

    Returns
    -------
    Trajectory
        With ``x`` of shape (n, N); after an escape, ``t`` and ``x`` end at the
        escape time; ``error_estimate`` and ``accuracy`` from the check.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem, Parameter
    >>> x = sp.Symbol("x")
    >>> a = Parameter("a", 1.0, 0.1, 5.0)
    >>> tr = simulate(SymbolicSystem([x], [-a.symbol * x], params=[a]), [2.0], 1.0, {"a": 2.0})
    >>> round(float(tr.x[0, -1]), 8) == round(2 * float(np.exp(-2.0)), 8)
    True
    >>> simulate(SymbolicSystem([x], [-x]), [1.0], 1.0, u=None, max_step=0.1).status
    'ok'
    """
    _require_kind(system, "continuous", "simulate")
    opts = _check_common(method, rtol, atol, escape_norm, max_steps, max_wall, max_step)
    x0 = finite_array(x0, "x0", shape=(system.n_states,))
    t_eval = _time_grid(t, n_points)
    pvals = system.resolve_params(params)
    u_const, u_fn = _input_callable(system, u)
    system.numeric_rhs()  # built (once per system) outside the budget
    start = _time.perf_counter()
    clock, budget = _clock(max_wall)
    if u_fn is not None:
        _check_u_shape(system, u_fn, t_eval[0], x0)
    res, status, message, est, note, method_used = _solve_single(
        system, x0, t_eval, pvals, u_const, u_fn, opts, clock() + budget, clock
    )
    t_out, x_out = t_eval, res.y
    t_escape = None
    if status == "escaped":
        t_escape = float(res.t_escape)
        keep = (t_out < t_escape) & np.all(np.isfinite(x_out), axis=0)
        last = x_out[:, keep][:, -1:] if keep.any() else x0[:, None]
        t_out = np.append(t_out[keep], t_escape)
        x_out = np.hstack([x_out[:, keep], last * np.nan])
    elif not res.reached:
        keep = np.all(np.isfinite(x_out), axis=0)
        t_out, x_out = t_out[keep], x_out[:, keep]
    outputs = _evaluate_outputs(system, t_out, x_out, u_const, u_fn, pvals)
    return Trajectory(
        t=t_out,
        x=x_out,
        state_names=system.state_names,
        outputs=outputs,
        status=status,
        message=message,
        t_escape=t_escape,
        nfev=res.nfev,
        nsteps=res.nsteps,
        wall_time=_time.perf_counter() - start,
        method=method_used,
        t_reached=res.t_reached,
        t_bound=None if math.isnan(res.t_bound) else res.t_bound,
        error_estimate=None if math.isnan(est) else est,
        accuracy=note,
    )


def _check_u_shape(system, u_fn, t0, x0):
    """Check that a callable input returns one value per input, before integrating."""
    try:
        val = u_fn(float(t0), x0.copy())
    except Exception:  # reported with its text by the run itself
        return
    try:
        arr = np.asarray(val, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"u(t, x) must return numbers, got {val!r}") from None
    if arr.size != system.n_inputs or arr.ndim > 1:
        raise ValueError(
            f"u(t, x) must return an array of shape ({system.n_inputs},) (one value per input "
            f"{list(map(str, system.inputs))}), got shape {arr.shape}"
        )


def _batch_fun(system, u_const, pvals, m):
    g = system.numeric_rhs().bind(
        u_const if u_const is None or np.ndim(u_const) == 1 else None, tuple(pvals)
    )
    if u_const is not None and np.ndim(u_const) == 2:
        raw, u_rows = system.numeric_rhs().flat, np.asarray(u_const)
        p_tuple = tuple(pvals)

        def fun(tt, yy, cols):
            return np.array(np.broadcast_arrays(*raw(tt, *yy, *u_rows[:, cols], *p_tuple)))

    else:

        def fun(tt, yy, cols):
            return g(tt, yy)

    return fun


def _take(res: BatchResult, cols: np.ndarray) -> BatchResult:
    """Return the runs ``cols`` of a batch result, renumbered 0..k-1."""
    where = {int(j): i for i, j in enumerate(cols)}
    return BatchResult(
        res.y[:, cols],
        res.codes[cols],
        res.reached[cols],
        res.t_reached[cols],
        res.t_escape[cols],
        res.t_bound[cols],
        {where[j]: text for j, text in res.messages.items() if j in where},
        res.nfev,
        res.iterations,
        res.budget_message,
    )


def _batch_checked(fun, X0, t_eval, rtol, atol, common):
    """Per-run DP45 with the per-run accuracy check of :func:`_checked`, vectorised.

    Every run is integrated twice in one :func:`integrate_batch` call, at the
    requested tolerances and at 10x tighter ones (per-column tolerance arrays; the
    check columns output only the 41 check times), so the check costs arithmetic,
    not a second pass of per-step overhead: ``max |x - x'|`` estimates each run's
    error (the tight run is the more accurate one). Tighter, not looser as for
    :func:`simulate`: DP45's global error at 10x looser tolerances is often above
    the requested tolerance (about 40% of the runs of a pendulum portrait), which
    would send those runs to a re-solve. Runs whose estimate is above the requested
    tolerance (or whose two solves end differently) are re-solved 100x tighter and
    checked against the 10x solve.
    """
    n, m = X0.shape

    def run(rt, at, cols, **coarse):
        def sub(tt, yy, idx):
            return fun(tt, yy, cols[idx])

        return integrate_batch(sub, X0[:, cols], t_eval, rtol=rt, atol=at, **common, **coarse)

    everyone = np.arange(m)
    idx = _check_grid(t_eval.size)
    r1, a1 = max(rtol / 10, _MIN_RTOL), atol / 10
    both = run(
        np.repeat([rtol, r1], m),
        np.repeat([atol, a1], m),
        np.concatenate([everyone, everyone]),
        coarse=np.repeat([False, True], m),
        coarse_idx=idx,
    )
    main, c1 = _take(both, everyone), _take(both, everyone + m)
    y = main.y.copy()
    codes = main.codes.copy()
    reached = main.reached.copy()
    t_escape, t_bound, t_reached = main.t_escape.copy(), main.t_bound.copy(), main.t_reached.copy()
    messages = dict(main.messages)
    status = np.array([CODES[c] for c in codes], dtype=object)
    est = np.full(m, np.nan)
    nfev = both.nfev
    budget_message = both.budget_message
    # escaped runs are not checked here (their escape time is an estimate, and per-run
    # steps cannot report a false escape caused by other runs)
    cand = ((codes == 1) | (codes == 3)) & reached
    d = _max_diff(y[:, :, idx], c1.y[:, :, idx])  # (n, m): estimates each run's error
    within = np.all(d <= tolerance_scale(y, rtol, atol), axis=0)
    good = cand & (c1.codes == codes) & c1.reached & within
    est[good] = d.max(axis=0)[good]
    unchecked = cand & (c1.codes == 0)
    status[unchecked] = "unfinished"
    pending = cand & ~good & ~unchecked
    cols = np.flatnonzero(pending)
    if cols.size:
        # off: re-solve those runs 100x tighter, checked against the 10x solve
        ck = run(max(rtol / 100, _MIN_RTOL), atol / 100, cols)
        nfev += ck.nfev
        d = _max_diff(ck.y[:, :, idx], c1.y[:, cols][:, :, idx])
        same = (ck.codes == c1.codes[cols]) & ck.reached & c1.reached[cols]
        agree = same & np.all(d <= tolerance_scale(ck.y, rtol, atol), axis=0)
        y[:, cols] = ck.y
        codes[cols], reached[cols] = ck.codes, ck.reached
        t_escape[cols], t_bound[cols], t_reached[cols] = ck.t_escape, ck.t_bound, ck.t_reached
        status[cols] = [CODES[c] for c in ck.codes]
        est[cols] = np.where(same, d.max(axis=0), np.nan)
        for j_local, j in enumerate(cols):
            if j_local in ck.messages:
                messages[int(j)] = ck.messages[j_local]
        pending[cols] = ~agree & ck.reached & np.isin(ck.codes, (1, 3))
        budget_message = budget_message or ck.budget_message
    status[np.flatnonzero(pending)] = "inaccurate"
    return (
        y,
        status,
        t_escape,
        t_bound,
        t_reached,
        est,
        messages,
        nfev,
        both.iterations,
        budget_message,
    )


def _name_runs(cols, m) -> str:
    shown = ", ".join(str(int(j)) for j in cols[:8])
    more = ", ..." if cols.size > 8 else ""
    return f"run{'s' if cols.size > 1 else ''} {shown}{more} ({cols.size} of {m})"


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
    max_wall: float | None = None,
    max_step: float = np.inf,
    n_points: int = 201,
) -> Trajectory:
    """Simulate many initial states at once, with the error controlled per run.

    The ``method`` chooses how:

    ``"auto"`` (default), ``"DP45"`` or ``"RK45"``
        Dormand-Prince 5(4) (scipy's RK45 tableau) with **one adaptive step size
        and one error norm per run**, all runs advanced together with numpy: a
        run's accuracy does not depend on the rest of the batch, and a run that
        escapes or fails stops on its own without slowing the others.
    ``"DOP853"``, ``"Radau"``, ...
        the scipy method run by run, exactly as :func:`simulate` (slower).

    Every run gets the a-posteriori accuracy check of :func:`simulate`.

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
        ``x`` of shape (n, m, N) with NaN after a run stopped; per-run arrays
        ``run_status`` (``ok, escaped, diverged, inaccurate, error, unfinished``),
        ``escaped``, ``t_escape``, ``t_bound``, ``t_reached`` and
        ``error_estimate``; ``status`` summarises (the worst run) and
        ``message`` names the runs that did not end ``ok``.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x = sp.Symbol("x")
    >>> tr = simulate_batch(SymbolicSystem([x], [x**2]), [[-1.0, 0.5, 1.0]], 1.5)
    >>> tr.escaped.tolist(), tr.status, tr.run_status.tolist()
    ([False, False, True], 'escaped', ['ok', 'ok', 'escaped'])
    """
    _require_kind(system, "continuous", "simulate_batch")
    if not isinstance(method, str) or method not in ("auto", "DP45", *_METHODS):
        raise ValueError(
            f"method must be one of {['auto', 'DP45', *sorted(_METHODS)]}, got {method!r}"
        )
    per_run = method in ("DP45", "auto", "RK45")
    opts = _check_common(
        "RK45" if per_run else method, rtol, atol, escape_norm, max_steps, max_wall, max_step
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
    system.numeric_rhs()  # built (once per system) outside the budget
    start = _time.perf_counter()
    clock, budget = _clock(max_wall)
    deadline = clock() + budget
    if per_run:
        fun = _batch_fun(system, u_const, pvals, m)
        common = dict(
            escape_norm=escape_norm,
            max_steps=max_steps,
            max_step=max_step,
            deadline=deadline,
            clock=clock,
        )
        (y, status, t_escape, t_bound, t_reached, est, messages, nfev, nsteps, budget_message) = (
            _batch_checked(fun, X0, t_eval, rtol, atol, common)
        )
    else:
        y = np.full((system.n_states, m, t_eval.size), np.nan)
        status = np.array(["unfinished"] * m, dtype=object)
        t_escape, t_bound, est = np.full(m, np.nan), np.full(m, np.nan), np.full(m, np.nan)
        t_reached = np.full(m, float(t_eval[0]))
        messages, nfev, nsteps, budget_message = {}, 0, 0, ""
        for j in range(m):
            if clock() > deadline:
                budget_message = f"{_budget_name(clock)} ran out"
                break
            uj = u_const if u_const is None or np.ndim(u_const) == 1 else u_const[:, j]
            res, st, msg, e, _, _ = _solve_single(
                system, X0[:, j], t_eval, pvals, uj, None, opts, deadline, clock
            )
            y[:, j] = res.y
            if st == "escaped":
                y[:, j, t_eval > res.t_escape] = np.nan
            status[j] = "unfinished" if st == "budget" else st
            t_escape[j] = res.t_escape if st == "escaped" else np.nan
            t_bound[j], t_reached[j], est[j] = res.t_bound, res.t_reached, e
            nfev, nsteps = nfev + res.nfev, max(nsteps, res.nsteps)
            if st == "error":
                messages[j] = msg
            if st == "budget":
                budget_message = msg
    status = np.asarray(status, dtype=object)
    run_status = status.astype(str)
    escaped = run_status == "escaped"
    unfinished = run_status == "unfinished"
    if unfinished.any():
        escaped = np.ma.MaskedArray(escaped, mask=unfinished)
    t_escape = np.where(run_status == "escaped", t_escape, np.nan)
    parts = []
    for kind in ("error", "unfinished", "inaccurate", "escaped", "diverged"):
        cols = np.flatnonzero(run_status == kind)
        if not cols.size:
            continue
        text = f"{_name_runs(cols, m)} {kind}"
        if kind == "escaped":
            text += f" (finite escape time; first at t={np.nanmin(t_escape[cols]):.6g})"
        elif kind == "diverged":
            text += (
                f" (norm past escape_norm={escape_norm:g}, first at "
                f"t={np.nanmin(t_bound[cols]):.6g}, growing without a finite escape time)"
            )
        elif kind == "error":
            text += f": run {int(cols[0])}: {messages.get(int(cols[0]), 'failed')}"
        elif kind == "unfinished":
            text += (
                f" ({budget_message or 'budget ran out'}; reached t={t_reached[cols].min():.6g} "
                f"of {t_eval[-1]:g}{_budget_hint(opts)})"
            )
        elif kind == "inaccurate":
            text += (
                " (the error estimate stays above the requested tolerance even re-solved "
                "tighter; try a smaller max_step or simulate(..., method='Radau'))"
            )
        parts.append(text)
    overall = "ok"
    for kind, st in (
        ("error", "error"),
        ("unfinished", "budget"),
        ("inaccurate", "inaccurate"),
        ("escaped", "escaped"),
        ("diverged", "diverged"),
    ):
        if (run_status == kind).any():
            overall = st
            break
    if overall == "ok":
        with np.errstate(all="ignore"):
            worst = np.nanmax(est) if np.isfinite(est).any() else np.nan
        message = f"all {m} runs reached the final time; largest estimated error {worst:.2g}"
    else:
        message = "; ".join(parts)
    outputs = {}
    if system.outputs and (u_const is None or np.ndim(u_const) == 1):
        outputs = _evaluate_outputs(system, t_eval, y, u_const, None, pvals)
    return Trajectory(
        t=t_eval,
        x=y,
        state_names=system.state_names,
        outputs=outputs,
        status=overall,
        message=message,
        t_escape=t_escape,
        escaped=escaped,
        nfev=nfev,
        nsteps=nsteps,
        wall_time=_time.perf_counter() - start,
        method="DP45" if per_run else method,
        run_status=run_status,
        t_reached=t_reached,
        t_bound=t_bound,
        error_estimate=est,
        accuracy="per run: re-solved at 10x (and where needed 100x) tighter tolerances",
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
            x_k,
            grid,
            method=method,
            rtol=rtol,
            atol=atol,
            escape_norm=escape_norm,
            max_steps=100_000,
            deadline=deadline,
        )
        nfev += res.nfev
        nsteps += res.nsteps
        seg = res.y[:, 1:]
        ts.append(grid[1:])
        xs.append(seg)
        us.append(np.repeat(u_k[:, None], grid.size - 1, axis=1))
        if res.status != "ok":
            status, message = res.status, res.message
            if res.status == "escaped":
                t_escape = float(res.t_escape)
            if not res.reached:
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
    step_fn = nf.scalar if nf.scalar is not None else nf.flat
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
