"""Dormand-Prince 5(4) with one adaptive step size per trajectory, vectorised over a batch.

scipy's solvers integrate one state vector with one step size. Stacking a batch
into one vector makes the hardest trajectory set the step for all, its error
norm averages over all runs (one run's error then grows with the batch size),
and a single trajectory blowing up drags hundreds of others through thousands of
tiny steps. Here every column keeps its own time, step size and error norm; each
iteration advances all active columns at once with numpy, and a column that
escapes, diverges or fails simply stops. The Butcher tableau, error weights and
dense-output polynomial are scipy's own (``scipy.integrate.RK45.A/B/C/E/P``), so
the numbers match scipy's RK45 step for step.

How a column ends (``codes``): see :data:`CODES`. Past ``escape_norm`` a column
is watched, not stopped: it goes on while it stays below ``escape_norm * 1e6``
(a large but finite transient comes back and is simply integrated). The growth
rate decides between a finite escape (the rate itself rising steeply, like
r^(1/p), over two consecutive decades of the norm, as for ``xdot = x**2``; the
escape time is extrapolated) and, at that cap, a divergence (exponential growth,
no finite escape time).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import RK45

_A, _B, _C, _E, _P = RK45.A, RK45.B, RK45.C, RK45.E, RK45.P
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERR_EXP = -1.0 / (RK45.error_estimator_order + 1)

#: how a run ended: 0 unfinished (budget), 1 ok, 2 escaped, 3 diverged, 4 error
CODES = ("unfinished", "ok", "escaped", "diverged", "error")
CAP_FACTOR = 1e6  # watched past escape_norm up to escape_norm * CAP_FACTOR
_MAX_CAP = 1e150


def escape_cap(escape_norm: float) -> float:
    """Return the norm at which a watched run is stopped and classified."""
    return min(escape_norm * CAP_FACTOR, max(_MAX_CAP, escape_norm))


def classify_growth(L_ref, rate_ref, L_last, rate_last, t_last):
    """Finite escape or divergence, from the growth rate at two norms.

    ``L`` are log10 of the state norm, ``rate`` the growth rate d(ln r)/dt there.
    For a finite escape, r ~ (T - t)^-p and the rate p / (T - t) rises like
    r^(1/p); for exponential divergence it stays flat. Returns
    ``(is_escape, T_estimate)`` (arrays or scalars).
    """
    with np.errstate(all="ignore"):
        dL = np.asarray(L_last, float) - np.asarray(L_ref, float)
        valid = (np.asarray(rate_ref) > 0) & (np.asarray(rate_last) > 0) & (dL >= 0.5)
        inv_p = np.where(valid, (np.log10(rate_last) - np.log10(rate_ref)) / dL, 0.0)
        escape = valid & (inv_p >= 0.25)
        T = np.where(escape, t_last + 1.0 / np.where(escape, inv_p, 1.0) / rate_last, np.nan)
    return escape, T


@dataclass
class BatchResult:
    """What :func:`integrate_batch` returns (all per-column arrays have shape (m,))."""

    y: np.ndarray  # (n, m, N), NaN after a column stopped
    codes: np.ndarray  # index into CODES
    reached: np.ndarray  # bool: integrated up to the final time
    t_reached: np.ndarray
    t_escape: np.ndarray  # NaN unless escaped
    t_bound: np.ndarray  # when the norm first passed escape_norm (NaN if never)
    messages: dict  # column -> why it stopped (errors)
    nfev: int
    iterations: int
    budget_message: str = ""


def integrate_batch(
    fun, y0, t_eval, *, rtol, atol, escape_norm, max_steps, deadline, max_step=np.inf
) -> BatchResult:
    """Integrate ``dY/dt = fun(t, Y)`` for ``Y`` of shape (n, m), one step size per column.

    ``fun(t, Y, idx)`` receives ``t`` as an array of shape (k,) (one time per
    column), ``Y`` of shape (n, k) and the indices ``idx`` (k,) of those columns.
    ``deadline`` is a ``time.perf_counter()`` value.
    """
    n, m = y0.shape
    N = t_eval.size
    t0, tf = float(t_eval[0]), float(t_eval[-1])
    tf_tol = 1e-12 * max(1.0, abs(tf))
    cap = escape_cap(escape_norm)
    y_out = np.full((n, m, N), np.nan)
    y_out[:, :, 0] = y0
    t = np.full(m, t0)
    y = y0.astype(float).copy()
    codes = np.zeros(m, dtype=int)
    reached = np.zeros(m, dtype=bool)
    t_escape = np.full(m, np.nan)
    t_bound = np.full(m, np.nan)
    messages: dict = {}
    active = np.ones(m, dtype=bool)
    next_idx = np.ones(m, dtype=int)
    norm0 = np.abs(y0).max(axis=0)
    # growth watch: decade-entry samples (log10 norm, rate) and the last step's
    decade = np.full(m, -1000.0)
    L_prev = np.full(m, np.nan)
    R_prev = np.full(m, np.nan)
    L_cur = np.full(m, np.nan)
    R_cur = np.full(m, np.nan)
    L_last = np.full(m, np.nan)
    R_last = np.zeros(m)
    supers = np.zeros(m, dtype=int)  # consecutive decades of superexponential growth
    nfev = 0

    def f(tt, yy, cols):
        nonlocal nfev
        nfev += yy.shape[1]
        with np.errstate(all="ignore"):
            out = np.asarray(fun(tt, yy, cols), dtype=float)
        return np.broadcast_to(out, yy.shape) if out.shape != yy.shape else out

    def stop_error(cols, what):
        for j in cols:
            messages[int(j)] = what(int(j))
        codes[cols] = 4
        active[cols] = False

    def nonfinite_text(j, tj, deriv):
        bad = [i for i in range(n) if not np.isfinite(deriv[i])]
        return (
            f"the right-hand side is not finite ({deriv[bad[0]]:g} in row {bad[0]}) at "
            f"t={tj:.6g}, x={np.array2string(y[:, j], precision=4)}"
        )

    def classify(cols, t_now):
        use_cur = (L_last[cols] - L_cur[cols]) >= 0.5
        L_ref = np.where(use_cur, L_cur[cols], L_prev[cols])
        R_ref = np.where(use_cur, R_cur[cols], R_prev[cols])
        return classify_growth(L_ref, R_ref, L_last[cols], R_last[cols], t_now)

    everyone = np.arange(m)
    with np.errstate(all="ignore"):
        k1 = np.array(f(t, y, everyone))
    bad0 = ~np.all(np.isfinite(k1), axis=0)
    if bad0.any():
        stop_error(np.flatnonzero(bad0), lambda j: nonfinite_text(j, t0, k1[:, j]))
        k1[:, bad0] = 0.0
    # initial step, as scipy's select_initial_step (order 5)
    with np.errstate(all="ignore"):
        scale = atol + rtol * np.abs(y)
        d0 = np.sqrt(np.mean((y / scale) ** 2, axis=0))
        d1 = np.sqrt(np.mean((k1 / scale) ** 2, axis=0))
        h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / np.maximum(d1, 1e-300))
        h0 = np.minimum(h0, tf - t0)
        y1 = y + h0 * k1
        d2 = np.sqrt(np.mean(((f(t + h0, y1, everyone) - k1) / scale) ** 2, axis=0)) / h0
        dd = np.maximum(d1, d2)
        h1 = np.where(
            dd <= 1e-15, np.maximum(1e-6, h0 * 1e-3), (0.01 / np.maximum(dd, 1e-300)) ** 0.2
        )
        h = np.minimum(np.minimum(100 * h0, h1), np.minimum(max_step, tf - t0))
    h = np.where(np.isfinite(h) & (h > 0), h, 1e-6 * max(tf - t0, 1e-300))

    budget_message = ""
    iterations = 0
    K = np.empty((7, n, m))
    while active.any():
        iterations += 1
        if iterations > max_steps:
            budget_message = f"step budget of {max_steps} steps ran out"
            break
        if _time.perf_counter() > deadline:
            budget_message = "wall-clock budget ran out"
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
        with np.errstate(all="ignore"):
            err_vec = hi * np.tensordot(_E, Ki, axes=(0, 0))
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
            cols = idx[tiny]
            grown = (np.abs(yi[:, tiny]).max(axis=0) >= 100.0 * (1.0 + norm0[cols])) | ~np.isnan(
                t_bound[cols]
            )
            esc = cols[grown]
            if esc.size:
                is_esc, T = classify(esc, t[esc])
                t_escape[esc] = np.where(is_esc, np.maximum(T, t[esc]), t[esc])
                codes[esc] = 2
                active[esc] = False
            stop_error(
                cols[~grown],
                lambda j: (
                    f"the step size collapsed at t={t[j]:.6g} with the state finite "
                    f"(x={np.array2string(y[:, j], precision=4)}): the right-hand side is "
                    "undefined or not smooth just past there (e.g. sqrt of a negative number)"
                ),
            )
        h[idx] = np.minimum(h_next, max_step)
        acc = idx[accept]
        if acc.size:
            a_local = np.flatnonzero(accept)
            t_old = t[acc].copy()
            h_acc = hi[a_local]
            t_new = t_old + h_acc
            # dense output at the requested times inside (t_old, t_new]
            stop = np.searchsorted(t_eval, t_new, side="right")
            stop = np.where(t_new >= tf - tf_tol, N, stop)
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
            y_acc = y_new[:, a_local]
            y[:, acc] = y_acc
            k1[:, acc] = Ki[6][:, a_local]
            # growth watch
            with np.errstate(all="ignore"):
                r_old = np.abs(y_old_acc).max(axis=0)
                r_new = np.abs(y_acc).max(axis=0)
                rate = np.where(
                    (r_old > 0) & (r_new > 0), (np.log(r_new) - np.log(r_old)) / h_acc, 0.0
                )
            R_last[acc] = rate
            over = r_new > escape_norm
            if over.any():
                oc = acc[over]
                first = np.isnan(t_bound[oc])
                t_bound[oc[first]] = t_new[over][first]
                with np.errstate(divide="ignore"):
                    L = np.log10(r_new[over])
                L_last[oc] = L
                new_dec = np.floor(L) > decade[oc]
                nd = oc[new_dec]
                L_prev[nd], R_prev[nd] = L_cur[nd], R_cur[nd]
                L_cur[nd], R_cur[nd] = L[new_dec], rate[over][new_dec]
                decade[nd] = np.floor(L[new_dec])
                esc_d, _ = classify_growth(L_prev[nd], R_prev[nd], L_cur[nd], R_cur[nd], 0.0)
                supers[nd] = np.where(esc_d, supers[nd] + 1, 0)
            # the derivative at the accepted state must be finite
            bad = ~np.all(np.isfinite(Ki[6][:, a_local]), axis=0)
            if bad.any():
                stop_error(acc[bad], lambda j: nonfinite_text(j, t[j], k1[:, j]))
            capped = active[acc] & (~(r_new < cap) | (supers[acc] >= 2))
            if capped.any():
                cc = acc[capped]
                is_esc, T = classify(cc, t[cc])
                codes[cc] = np.where(is_esc, 2, 3)
                t_escape[cc[is_esc]] = T[is_esc]
                active[cc] = False
            finished = acc[active[acc] & (t_new >= tf - tf_tol)]
            if finished.size:
                reached[finished] = True
                # still past the bound at the final time: diverged, not a transient
                past = r_new[np.isin(acc, finished)] > escape_norm
                codes[finished] = np.where(past, 3, 1)
                active[finished] = False
    # NaN after each column's stop
    for j in np.flatnonzero(~reached):
        t_stop = t_escape[j] if codes[j] == 2 else t[j]
        y_out[:, j, t_eval > t_stop] = np.nan
    return BatchResult(
        y_out,
        codes,
        reached,
        t.copy(),
        t_escape,
        t_bound,
        messages,
        nfev,
        iterations,
        budget_message,
    )
