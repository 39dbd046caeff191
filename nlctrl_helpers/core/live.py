"""Simulation for live panels: LSODA stepped in Fortran, the same escape rule as simulate.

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
from nlctrl_helpers.core.simulation import Trajectory

__all__ = ["live_simulate"]


def live_simulate(
    system, x0, horizon, params=None, *, n_points=501, escape_norm=1e6, rtol=1e-6, atol=1e-9
):
    """Simulate from one state with LSODA stepped in Fortran (scipy's ``odeint``), for panels.

    A live panel must answer a slider within 50 ms at every position. There
    :func:`~nlctrl_helpers.core.simulation.simulate`'s DOP853, stepped from Python (12
    evaluations per step), took 0.3-2.7 s for the MIT rule at high gains (5 000 steps);
    LSODA's Adams steps need one or two evaluations each and no Python per step
    (10-40 ms). Same escape rule as ``simulate``: a state past ``escape_norm`` in the
    max-abs norm ends the run; its time is located on a fine grid (1/100 of an output
    interval). No wall-clock budget: what a panel shows never depends on the machine's load.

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
        Norm beyond which the run counts as escaped.
    rtol, atol : float, optional
        LSODA's tolerances.

    Returns
    -------
    Trajectory
        Status ``"ok"``, ``"escaped"`` (``t`` and ``x`` end at the escape time, as with
        ``simulate``) or ``"error"`` (LSODA's message; ``t`` ends where it stopped).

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
    >>> tr.status, round(tr.t_escape, 2)   # x = 1/(1 - t) passes 1e3 at t = 0.999
    ('escaped', 1.0)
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
        # past the bound the run has escaped: let it grow like e^t (no overflow, and a
        # field pointing outwards on both sides, so the solver crosses the bound cleanly)
        if np.abs(x).max() > escape_norm:
            return x.copy()
        try:
            return g(t, x)
        except (ArithmeticError, ValueError) as exc:  # e.g. math domain error: not finite
            raised.append((t, exc))
            return np.full(n, np.nan)

    def solve(x_start, times):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ODEintWarning)
            x, info = odeint(
                rhs, x_start, times, tfirst=True, rtol=rtol, atol=atol, full_output=True,
                mxstep=20_000,
            )  # fmt: skip
        return x.T, info

    t = np.linspace(0.0, float(horizon), n_points)
    x, info = solve(np.asarray(x0, float), t)
    done = info["message"] == "Integration successful."
    # rows past a failure are not filled: reached = 1 + rows whose output time was reached
    reached = t.size if done else 1 + int(np.argmin(info["tcur"] >= t[1:]))
    last = max(reached - 2, 0)
    nfev, nsteps = int(info["nfe"][last]), int(info["nst"][last])
    out = ~(np.abs(x) <= escape_norm).all(axis=0)  # past the bound, or not finite
    out[reached:] = True
    first = int(np.argmax(out)) if out.any() else t.size
    status, message, t_escape = "ok", "reached the final time", None
    if first < t.size and (first < reached or done):
        # escaped between t[first - 1] and t[first]: find where, on a fine grid
        first = max(first, 1)
        fine = np.linspace(t[first - 1], t[first], 101)
        xf, info_f = solve(x[:, first - 1], fine)
        nfev += int(info_f["nfe"][-1])
        past = ~(np.abs(xf) <= escape_norm).all(axis=0)
        j = int(np.argmax(past)) if past.any() else None
        t_escape = float(fine[j] if j is not None else t[first])
        bad = xf[:, j] if j is not None else x[:, first]
        if not np.isfinite(bad).all() and not (np.abs(bad[np.isfinite(bad)]) > escape_norm).any():
            # NaN/inf inside the bound: the right-hand side is not finite there (no escape)
            status, t_escape = "error", None
            k = int(np.sum(t < fine[j if j is not None else -1]))
            why = f" ({type(raised[0][1]).__name__}: {raised[0][1]})" if raised else ""
            message = (
                f"the right-hand side is not finite (NaN or inf) near t={float(t[k - 1]):.6g}"
                f"{why}: check the model and its parameters there"
            )
            t, x = t[:k], x[:, :k]
            return _trajectory(system, t, x, pvals, status, message, None, nfev, nsteps, start)
        status = "escaped"
        message = f"the state escaped at t={t_escape:.6g} (norm past {escape_norm:g})"
        keep = t < t_escape
        t, x = np.append(t[keep], t_escape), np.hstack([x[:, keep], np.full((n, 1), np.nan)])
    elif not done:
        status, message = "error", f"LSODA stopped after t={t[reached - 1]:.6g}: {info['message']}"
        t, x = t[:reached], x[:, :reached]
    return _trajectory(system, t, x, pvals, status, message, t_escape, nfev, nsteps, start)


def _trajectory(system, t, x, pvals, status, message, t_escape, nfev, nsteps, start):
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
        wall_time=time.perf_counter() - start, method="LSODA",
    )  # fmt: skip
