"""Simulation for live panels: LSODA stepped in Fortran, with simulate's honesty.

* :func:`live_simulate` - one run from one state, fast enough for a slider update.

Examples
--------
>>> import sympy as sp
>>> from nlctrl_helpers.core.systems import SymbolicSystem
>>> x = sp.Symbol("x")
>>> round(float(live_simulate(SymbolicSystem([x], [-x]), [1.0], 1.0).x[0, -1]), 5)
0.36788
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from scipy.integrate import ODEintWarning, odeint

from nlctrl_helpers.core._validate import positive
from nlctrl_helpers.core.simulation import Trajectory, simulate, tolerance_scale

__all__ = ["live_simulate"]


def live_simulate(
    system, x0, horizon, params=None, *, n_points=501, escape_norm=1e6, rtol=1e-6, atol=1e-9
):
    """Simulate from one state with LSODA stepped in Fortran (scipy's ``odeint``), for panels.

    A live panel must answer a slider within 50 ms at every position. There
    :func:`~nlctrl_helpers.core.simulation.simulate`'s DOP853, stepped from Python (12
    evaluations per step), took 0.3-2.7 s for the MIT rule at high gains (5 000 steps);
    LSODA's Adams steps need one or two evaluations each and no Python per step
    (10-40 ms). The statuses mean what they mean for ``simulate``:

    * ``"ok"``: a second solve at 10x looser tolerances agrees with the run within
      ``10 (atol + rtol max|x_i|)`` at every output time (it over-estimates the run's
      error); where it does not, the run is re-solved 10x, 100x and 1000x tighter, each
      checked against the one before, and ``"inaccurate"`` says that none agreed;
    * past ``escape_norm`` the rest of the run is handed to ``simulate`` from the last
      output time inside the bound, which tells a finite escape (``"escaped"``, with
      ``t_escape``) from a divergence without one (``"diverged"``) and from a transient
      that comes back (``"ok"``);
    * ``"error"``: the right-hand side became NaN/inf (or raised a domain error) inside
      the bound, with the time, or LSODA stopped (its message).

    Parameters
    ----------
    system : SymbolicSystem
        A continuous-time system without inputs.
    x0 : array_like, shape (n,)
        Initial state.
    horizon : float
        Final time (from 0), > 0.
    params : mapping, optional
        Parameter values by name (defaults otherwise).
    n_points : int, optional
        Output times, evenly spaced over ``[0, horizon]``.
    escape_norm : float, optional
        The divergence bound (max-abs norm), as for ``simulate``.
    rtol, atol : float, optional
        The requested tolerances.

    Returns
    -------
    Trajectory
        With ``status``, ``message``, ``error_estimate`` and ``accuracy`` as above.

    Raises
    ------
    ValueError
        If the system has inputs, or ``horizon``/``n_points`` are not valid.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.core.systems import SymbolicSystem
    >>> x = sp.Symbol("x")
    >>> tr = live_simulate(SymbolicSystem([x], [x**2]), [1.0], 2.0, escape_norm=1e3)
    >>> tr.status, round(tr.t_escape, 2)   # x = 1/(1 - t) blows up at t = 1
    ('escaped', 1.0)
    >>> live_simulate(SymbolicSystem([x], [x]), [1.0], 20.0, escape_norm=1e3).status
    'diverged'
    """
    if system.n_inputs:
        raise ValueError("live_simulate: system must have no inputs (close the loop first)")
    horizon = positive(horizon, "horizon")
    if not (isinstance(n_points, int | np.integer) and n_points >= 2):
        raise ValueError(f"n_points must be an integer >= 2, got {n_points!r}")
    start = time.perf_counter()
    pvals = system.resolve_params(params)
    g = system.numeric_rhs().bind(None, pvals)
    n = system.n_states
    raised = []

    def rhs(t, x):
        # past the bound the run is handed to simulate: here let it grow like e^t (no
        # overflow, and a field pointing outwards, so the solver crosses the bound cleanly)
        if np.abs(x).max() > escape_norm:
            return x.copy()
        try:
            return g(t, x)
        except (ArithmeticError, ValueError) as exc:  # e.g. math domain error: not finite
            raised.append((t, exc))
            return np.full(n, np.nan)

    def solve(x_start, times, rt, at):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ODEintWarning)
            x, info = odeint(
                rhs, x_start, times, tfirst=True, rtol=rt, atol=at, full_output=True,
                mxstep=20_000,
            )  # fmt: skip
        done = info["message"] == "Integration successful."
        # rows past a failure are not filled: reached = 1 + rows whose output time was reached
        reached = times.size if done else 1 + int(np.argmin(info["tcur"] >= times[1:]))
        last = max(reached - 2, 0)
        return x.T, done, reached, info, int(info["nfe"][last]), int(info["nst"][last])

    t = np.linspace(0.0, float(horizon), n_points)
    x0 = np.asarray(x0, float)
    x, done, reached, info, nfev, nsteps = solve(x0, t, rtol, atol)
    out = ~(np.abs(x) <= escape_norm).all(axis=0)  # past the bound, or not finite
    out[reached:] = True
    first = int(np.argmax(out)) if out.any() else t.size
    if first < t.size and not np.isfinite(x[:, first]).all():
        k = max(first, 1)
        why = f" ({type(raised[0][1]).__name__}: {raised[0][1]})" if raised else ""
        message = (
            f"the right-hand side is not finite (NaN or inf) near t={float(t[k - 1]):.6g}"
            f"{why}: check the model and its parameters there"
        )
        return _trajectory(system, t[:k], x[:, :k], pvals, "error", message, None, nfev,
                           nsteps, start)  # fmt: skip
    if first < t.size and first >= reached and not done:
        message = f"LSODA stopped after t={t[reached - 1]:.6g}: {info['message']}"
        return _trajectory(system, t[:reached], x[:, :reached], pvals, "error", message, None,
                           nfev, nsteps, start)  # fmt: skip

    # ---- accuracy of the part inside the bound: a looser solve over-estimates the error
    k = first if first < t.size else t.size  # columns [0, k) are inside the bound
    check_t = t[:k] if k >= 2 else t[:2]
    est, note, status = None, "", "ok"
    if k >= 2:
        loose, ok_l, reached_l, _, nfev_l, _ = solve(x0, check_t, min(10 * rtol, 0.1), 10 * atol)
        nfev += nfev_l
        est = _max_abs_diff(x[:, :k], loose) if ok_l and reached_l == k else np.full(n, np.inf)
        if np.all(est <= tolerance_scale(x[:, :k], rtol, atol)):
            note = f"estimated error at most {est.max():.2g} (re-solved at rtol={10 * rtol:g})"
        else:
            # re-solve 10x, then 100x tighter, each checked against the one before
            # (max |x_k - x_(k-1)| over-estimates the error of x_k), as simulate does
            prev, off, status = x[:, :k], float(np.max(est)), "inaccurate"
            for tier in (1, 2, 3):
                rk, ak = max(rtol / 10**tier, 1e-13), atol / 10**tier
                tight, ok_t, reached_t, _, nfev_t, _ = solve(x0, check_t, rk, ak)
                nfev += nfev_t
                if not (ok_t and reached_t == k):
                    break
                est = _max_abs_diff(tight, prev)
                prev = tight
                if np.all(est <= tolerance_scale(tight, rtol, atol)):
                    x = x.copy()
                    x[:, :k] = tight
                    status = "ok"
                    note = (
                        f"rtol={rtol:g} alone was not enough (its check was off by {off:.2g}): "
                        f"re-solved at rtol={rk:g}; estimated error at most {est.max():.2g}"
                    )
                    break
            if status == "inaccurate":
                note = (
                    f"inaccurate: estimated error {np.max(est):.2g} above the requested "
                    f"tolerance even re-solved at rtol={rk:g} (the run at rtol={rtol:g} is "
                    "shown)"
                )
    estimate = None if est is None else float(np.max(est))
    message = "reached the final time" + (f"; {note}" if note else "")
    if k == t.size:
        return _trajectory(system, t, x, pvals, status, message, None, nfev, nsteps, start,
                           estimate, note)  # fmt: skip

    # ---- past the bound: simulate tells escape, divergence and a transient apart
    j = max(k - 1, 0)
    tail = simulate(system, x[:, j], t[j:], params, rtol=max(rtol, 1e-10), atol=atol,
                    escape_norm=escape_norm, n_points=t.size - j)  # fmt: skip
    t_all = np.concatenate([t[:j], tail.t])
    x_all = np.hstack([x[:, :j], tail.x])
    status = tail.status if status == "ok" or tail.status != "ok" else status
    message = tail.message
    return _trajectory(system, t_all, x_all, pvals, status, message, tail.t_escape,
                       nfev + tail.nfev, nsteps + tail.nsteps, start, estimate, note,
                       t_bound=tail.t_bound)  # fmt: skip


def _trajectory(system, t, x, pvals, status, message, t_escape, nfev, nsteps, start,
                estimate=None, accuracy="", t_bound=None):  # fmt: skip
    names = list(system.outputs)
    outputs = {}
    if names:
        with np.errstate(invalid="ignore", over="ignore"):
            vals = system.numeric_outputs().flat(t, *x, *pvals)
        outputs = {k: np.broadcast_to(np.asarray(v, float), t.shape).copy()
                   for k, v in zip(names, vals, strict=True)}  # fmt: skip
    return Trajectory(
        t=t, x=x, state_names=system.state_names, outputs=outputs, status=status,
        message=message, t_escape=t_escape, nfev=nfev, nsteps=nsteps,
        wall_time=time.perf_counter() - start, method="LSODA", error_estimate=estimate,
        accuracy=accuracy, t_bound=t_bound,
    )  # fmt: skip


def _max_abs_diff(a, b):
    with np.errstate(all="ignore"):
        return np.abs(a - b).max(axis=-1)  # per state
