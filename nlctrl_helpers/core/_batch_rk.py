"""Dormand-Prince 5(4) with one adaptive step size per trajectory, vectorised over a batch.

scipy's solvers integrate one state vector with one step size. Stacking a batch
into one vector makes the hardest trajectory set the step for all, and a single
trajectory blowing up (finite escape time) then drags hundreds of others through
thousands of tiny steps. Here every column keeps its own time and step size; each
iteration advances all active columns at once with numpy, and a column that
escapes or fails simply stops. The Butcher tableau, error weights and dense-output
polynomial are scipy's own (``scipy.integrate.RK45.A/B/C/E/P``), so the numbers
match scipy's RK45 step for step.
"""

from __future__ import annotations

import time as _time

import numpy as np
from scipy.integrate import RK45

_A, _B, _C, _E, _P = RK45.A, RK45.B, RK45.C, RK45.E, RK45.P
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERR_EXP = -1.0 / (RK45.error_estimator_order + 1)


def integrate_batch(
    fun, y0, t_eval, *, rtol, atol, escape_norm, max_steps, max_wall, max_step=np.inf
):
    """Integrate ``dY/dt = fun(t, Y)`` for ``Y`` of shape (n, m), one step size per column.

    ``fun(t, Y, idx)`` receives ``t`` as an array of shape (k,) (one time per
    column), ``Y`` of shape (n, k) and the indices ``idx`` (k,) of those columns.
    Returns ``(y_out, status, message, t_escape, nfev, iterations)`` with ``y_out``
    of shape (n, m, N) (NaN after a column stopped).
    """
    n, m = y0.shape
    N = t_eval.size
    t0, tf = float(t_eval[0]), float(t_eval[-1])
    y_out = np.full((n, m, N), np.nan)
    y_out[:, :, 0] = y0
    t = np.full(m, t0)
    y = y0.astype(float).copy()
    t_escape = np.full(m, np.nan)
    failed = np.zeros(m, dtype=bool)
    active = np.ones(m, dtype=bool)
    next_idx = np.ones(m, dtype=int)
    norm0 = np.abs(y0).max(axis=0)
    nfev = 0
    deadline = _time.perf_counter() + max_wall

    def f(tt, yy, cols):
        nonlocal nfev
        nfev += yy.shape[1]
        with np.errstate(all="ignore"):
            out = np.asarray(fun(tt, yy, cols), dtype=float)
        return np.broadcast_to(out, yy.shape) if out.shape != yy.shape else out

    everyone = np.arange(m)
    k1 = f(t, y, everyone)
    # initial step, as scipy's select_initial_step (order 5)
    scale = atol + rtol * np.abs(y)
    d0 = np.sqrt(np.mean((y / scale) ** 2, axis=0))
    d1 = np.sqrt(np.mean((k1 / scale) ** 2, axis=0))
    h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / np.maximum(d1, 1e-300))
    y1 = y + h0 * k1
    d2 = np.sqrt(np.mean(((f(t + h0, y1, everyone) - k1) / scale) ** 2, axis=0)) / h0
    dd = np.maximum(d1, d2)
    h1 = np.where(dd <= 1e-15, np.maximum(1e-6, h0 * 1e-3), (0.01 / np.maximum(dd, 1e-300)) ** 0.2)
    h = np.minimum(np.minimum(100 * h0, h1), np.minimum(max_step, tf - t0))
    h = np.where(np.isfinite(h) & (h > 0), h, 1e-6)

    status, message = "ok", "reached the final time"
    iterations = 0
    K = np.empty((7, n, m))
    while active.any():
        iterations += 1
        if iterations > max_steps:
            status, message = "budget", f"step budget of {max_steps} steps ran out"
            break
        if _time.perf_counter() > deadline:
            status, message = "budget", f"wall-clock budget of {max_wall:g} s ran out"
            break
        idx = np.flatnonzero(active)
        ti, yi, hi = t[idx], y[:, idx], np.minimum(h[idx], tf - t[idx])
        Ki = K[:, :, idx]
        Ki[0] = k1[:, idx]
        for s in range(1, 6):
            dy = np.tensordot(_A[s, :s], Ki[:s], axes=(0, 0)) * hi
            Ki[s] = f(ti + _C[s] * hi, yi + dy, idx)
        y_new = yi + hi * np.tensordot(_B, Ki[:6], axes=(0, 0))
        Ki[6] = f(ti + hi, y_new, idx)
        err_vec = hi * np.tensordot(_E, Ki, axes=(0, 0))
        with np.errstate(all="ignore"):
            sc = atol + rtol * np.maximum(np.abs(yi), np.abs(y_new))
            err = np.sqrt(np.mean((err_vec / sc) ** 2, axis=0))
        good = np.isfinite(err) & np.all(np.isfinite(y_new), axis=0)
        accept = good & (err <= 1.0)
        with np.errstate(all="ignore"):
            factor = np.where(
                err == 0, _MAX_FACTOR, np.clip(_SAFETY * err**_ERR_EXP, _MIN_FACTOR, _MAX_FACTOR)
            )
        factor = np.where(good, factor, _MIN_FACTOR)
        factor = np.where(accept, factor, np.minimum(factor, 1.0))
        h_next = hi * factor
        # columns whose step collapsed: an escape if the state grew a hundredfold, else an error
        tiny = ~accept & (h_next < 10 * np.spacing(np.maximum(np.abs(ti), 1.0)))
        if tiny.any():
            grown = np.abs(yi).max(axis=0) >= 100.0 * (1.0 + norm0[idx])
            esc = idx[tiny & grown]
            bad = idx[tiny & ~grown]
            t_escape[esc] = t[esc]
            failed[bad] = True
            active[idx[tiny]] = False
        h[idx] = np.minimum(h_next, max_step)
        acc = idx[accept]
        if acc.size:
            a_local = np.flatnonzero(accept)
            t_old = t[acc].copy()
            h_acc = hi[a_local]
            t_new = t_old + h_acc
            # dense output at the requested times inside (t_old, t_new]
            stop = np.searchsorted(t_eval, t_new, side="right")
            stop = np.where(t_new >= tf - 1e-12 * max(1.0, abs(tf)), N, stop)
            Q = np.einsum("snk,sp->npk", Ki[:, :, a_local], _P)  # (n, 4, k)
            y_old_acc = yi[:, a_local]
            count = np.maximum(stop - next_idx[acc], 0)
            total = int(count.sum())
            if total:
                # every (column, output time) pair of this step at once
                sel = np.repeat(np.arange(acc.size), count)
                offset = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
                out_idx = next_idx[acc][sel] + offset
                x = (t_eval[out_idx] - t_old[sel]) / h_acc[sel]
                p = x[None, :] ** np.arange(1, 5)[:, None]  # (4, P): x, x^2, x^3, x^4
                vals = y_old_acc[:, sel] + h_acc[sel] * np.einsum("npk,pk->nk", Q[:, :, sel], p)
                y_out[:, acc[sel], out_idx] = vals
            next_idx[acc] = np.maximum(next_idx[acc], stop)
            t[acc] = t_new
            y[:, acc] = y_new[:, a_local]
            k1[:, acc] = Ki[6][:, a_local]
            finished = acc[t_new >= tf - 1e-12 * max(1.0, abs(tf))]
            active[finished] = False
            escaped_now = acc[~(np.abs(y_new[:, a_local]).max(axis=0) <= escape_norm)]
            if escaped_now.size:
                t_escape[escaped_now] = t[escaped_now]
                active[escaped_now] = False
    # NaN after each column's escape or failure
    stopped = ~np.isnan(t_escape) | failed
    for j in np.flatnonzero(stopped | active):
        t_stop = t_escape[j] if not np.isnan(t_escape[j]) else t[j]
        y_out[:, j, t_eval > t_stop] = np.nan
    if status == "ok":
        if failed.any():
            status = "error"
            message = (
                f"{int(failed.sum())} of {m} run(s) failed: the step size collapsed without the "
                "state growing (non-finite or undefined right-hand side?)"
            )
        elif (~np.isnan(t_escape)).any():
            status = "escaped"
            message = (
                f"{int((~np.isnan(t_escape)).sum())} of {m} run(s) escaped (state norm past "
                f"{escape_norm:g}, or a blow-up faster than the solver can follow); first at "
                f"t={np.nanmin(t_escape):.6g}"
            )
    return y_out, status, message, t_escape, nfev, iterations
