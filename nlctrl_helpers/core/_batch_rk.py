"""Dormand-Prince 5(4) with one adaptive step size per trajectory, vectorised over a batch.

scipy's solvers integrate one state vector with one step size. Stacking a batch
into one vector makes the hardest trajectory set the step for all, its error
norm averages over all runs (one run's error then grows with the batch size),
and a single trajectory blowing up drags hundreds of others through thousands of
tiny steps. Here every column keeps its own time, step size, tolerances and error
norm; each iteration advances all active columns at once with numpy (per-column
arrays and masks, no Python loop over runs), and a column that escapes, diverges
or fails simply stops: the working arrays are compacted to the active columns
only when one stops. The Butcher tableau, error weights and dense-output
polynomial are scipy's own (``scipy.integrate.RK45.A/B/C/E/P``), so the numbers
match scipy's RK45 step for step.

How a column ends (``codes``): see :data:`CODES`. Past ``escape_norm`` a column
is watched, not stopped (:class:`GrowthWatch`): it goes on while it stays below
``escape_norm * 1e6`` (a large but finite transient comes back and is simply
integrated). The growth rate decides between a finite escape (the rate itself
rising steeply, like r^(1/p), over two consecutive decades of the norm, as for
``xdot = x**2``; the escape time is extrapolated) and, at that cap, a divergence
(exponential growth, no finite escape time).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import RK45

_A, _B, _C, _E, _P = RK45.A, RK45.B, RK45.C, RK45.E, RK45.P
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERR_EXP = -1.0 / (RK45.error_estimator_order + 1)
_PT = np.ascontiguousarray(_P.T)  # (4, 7): dense-output coefficients per stage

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
    ``(is_escape, T_estimate)`` (arrays).
    """
    with np.errstate(all="ignore"):
        dL = np.asarray(L_last, float) - np.asarray(L_ref, float)
        valid = (np.asarray(rate_ref) > 0) & (np.asarray(rate_last) > 0) & (dL >= 0.5)
        inv_p = np.where(valid, (np.log10(rate_last) - np.log10(rate_ref)) / dL, 0.0)
        escape = valid & (inv_p >= 0.25)
        T = np.where(escape, t_last + 1.0 / np.where(escape, inv_p, 1.0) / rate_last, np.nan)
    return escape, T


class GrowthWatch:
    """The growth watch of ``m`` runs past ``escape_norm`` (one mechanism for single and batch).

    :meth:`update` is called after accepted steps with the old and new max-abs norms;
    it returns which runs reached the cap (or grew superexponentially over two
    decades) and must be classified with :meth:`classify`.
    """

    def __init__(self, m: int, escape_norm: float):
        self.escape_norm = escape_norm
        self.cap = escape_cap(escape_norm)
        self.decade = np.full(m, -1000.0)
        self.L_prev = np.full(m, np.nan)
        self.R_prev = np.full(m, np.nan)
        self.L_cur = np.full(m, np.nan)
        self.R_cur = np.full(m, np.nan)
        self.L_last = np.full(m, np.nan)
        self.R_last = np.zeros(m)
        self.supers = np.zeros(m, dtype=int)
        self.t_bound = np.full(m, np.nan)  # when the norm first passed escape_norm
        self.peak = np.zeros(m)

    def update(self, cols, r_old, r_new, h, t_new):
        """Record accepted steps of runs ``cols``; return the mask of runs to classify."""
        self.peak[cols] = np.maximum(self.peak[cols], r_new)
        over = r_new > self.escape_norm
        watched = ~np.isnan(self.t_bound[cols])
        if not (over.any() or watched.any()):
            return np.zeros(cols.size, dtype=bool)
        with np.errstate(all="ignore"):
            rate = np.where((r_old > 0) & (r_new > 0), (np.log(r_new) - np.log(r_old)) / h, 0.0)
            L = np.log10(r_new)
        self.R_last[cols] = rate
        back = watched & ~over  # came back below the bound: a transient so far
        self.L_last[cols[back]] = np.where(r_new[back] > 0, L[back], -300.0)
        self.R_last[cols[back]] = -1.0
        if over.any():
            oc = cols[over]
            first = np.isnan(self.t_bound[oc])
            self.t_bound[oc[first]] = t_new[over][first]
            Lo = L[over]
            self.L_last[oc] = Lo
            new_dec = np.floor(Lo) > self.decade[oc]
            nd = oc[new_dec]
            self.L_prev[nd], self.R_prev[nd] = self.L_cur[nd], self.R_cur[nd]
            self.L_cur[nd], self.R_cur[nd] = Lo[new_dec], rate[over][new_dec]
            self.decade[nd] = np.floor(Lo[new_dec])
            esc_d, _ = classify_growth(
                self.L_prev[nd], self.R_prev[nd], self.L_cur[nd], self.R_cur[nd], 0.0
            )
            self.supers[nd] = np.where(esc_d, self.supers[nd] + 1, 0)
        return ~(r_new < self.cap) | (self.supers[cols] >= 2)

    def classify(self, cols, t_now):
        """Return ``(is_escape, T_estimate)`` for runs ``cols`` at times ``t_now``."""
        use_cur = (self.L_last[cols] - self.L_cur[cols]) >= 0.5
        L_ref = np.where(use_cur, self.L_cur[cols], self.L_prev[cols])
        R_ref = np.where(use_cur, self.R_cur[cols], self.R_prev[cols])
        return classify_growth(L_ref, R_ref, self.L_last[cols], self.R_last[cols], t_now)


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


def _initial_step(f, t, y, k1, rtol, atol, span, max_step, cols):
    """Scipy's ``select_initial_step`` (order 5), per column."""
    scale = atol + rtol * np.abs(y)
    d0 = np.sqrt(np.mean((y / scale) ** 2, axis=0))
    d1 = np.sqrt(np.mean((k1 / scale) ** 2, axis=0))
    h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / np.maximum(d1, 1e-300))
    h0 = np.minimum(h0, span)
    d2 = np.sqrt(np.mean(((f(t + h0, y + h0 * k1, cols) - k1) / scale) ** 2, axis=0)) / h0
    dd = np.maximum(d1, d2)
    h1 = np.where(dd <= 1e-15, np.maximum(1e-6, h0 * 1e-3), (0.01 / np.maximum(dd, 1e-300)) ** 0.2)
    h = np.minimum(np.minimum(100 * h0, h1), np.minimum(max_step, span))
    return np.where(np.isfinite(h) & (h > 0), h, 1e-6 * max(span, 1e-300))


class _DenseOutput:
    """Dense output of accepted steps, buffered and evaluated in large vectorised passes.

    Every accepted step of column ``j`` that contains output times adds its
    polynomial (scipy's RK45 one, ``y + x (Q0 + x (Q1 + x (Q2 + x Q3)))`` with ``h``
    folded into ``Q``); :meth:`flush` evaluates all buffered (column, output time)
    pairs at once and writes them into ``y_flat`` (n, m * N). Evaluating once per
    many steps instead of once per step is most of the batch's speed.
    """

    _LIMIT = 2_000_000  # buffered floats before a flush

    def __init__(self, y_flat, t_eval, grid_cat):
        self.y_flat, self.t_eval, self.grid_cat = y_flat, t_eval, grid_cat
        self.N = t_eval.size
        self.parts: list = []
        self.size = 0

    def add(self, cols, t, h, y, Kf, nxt, count, gid):
        n, k = y.shape
        C = np.empty((5, n, k))
        C[0] = y
        C[1:] = (_PT @ Kf).reshape(4, n, k) * h
        if not count.all():
            sel = np.flatnonzero(count)
            cols, t, h, nxt, count, C = (
                cols[sel],
                t[sel],
                h[sel],
                nxt[sel],
                count[sel],
                C[:, :, sel],
            )
            gid = None if gid is None else gid[sel]
        self.parts.append((cols, t, h, nxt, count, C, gid))
        self.size += C.size + int(count.sum()) * (n + 4)
        if self.size > self._LIMIT:
            self.flush()

    def flush(self):
        if not self.parts:
            return
        cols, t, h, nxt, count = (np.concatenate([p[i] for p in self.parts]) for i in range(5))
        C = np.concatenate([p[5] for p in self.parts], axis=2)  # (5, n, S)
        gid = None if self.grid_cat is None else np.concatenate([p[6] for p in self.parts])
        self.parts, self.size = [], 0
        n, S = C.shape[1], C.shape[2]
        total = int(count.sum())
        sel = np.repeat(np.arange(S), count)
        pos = np.repeat(nxt - np.cumsum(count) + count, count) + np.arange(total)
        N = self.N
        idx = pos if gid is None else self.grid_cat[pos + np.where(gid[sel] == 0, 0, N)]
        x = (self.t_eval[idx] - t[sel]) / h[sel]
        G = C.reshape(5 * n, S).take(sel, axis=1).reshape(5, n, total)
        vals = G[4] * x
        for q in (3, 2, 1):
            vals += G[q]
            vals *= x
        vals += G[0]
        flat = cols[sel] * N + idx
        for i in range(n):
            self.y_flat[i].put(flat, vals[i])


def integrate_batch(
    fun,
    y0,
    t_eval,
    *,
    rtol,
    atol,
    escape_norm,
    max_steps,
    deadline,
    max_step=np.inf,
    coarse=None,
    coarse_idx=None,
    clock=_time.perf_counter,
) -> BatchResult:
    """Integrate ``dY/dt = fun(t, Y)`` for ``Y`` of shape (n, m), one step size per column.

    ``fun(t, Y, idx)`` receives ``t`` as an array of shape (k,) (one time per
    column), ``Y`` of shape (n, k) and the indices ``idx`` (k,) of those columns.
    ``rtol`` and ``atol`` are scalars or arrays of shape (m,) (one tolerance per
    column). ``deadline`` is a ``clock()`` value (``time.perf_counter`` by default).
    The columns where
    ``coarse`` (bool, shape (m,)) is true get outputs only at ``t_eval[coarse_idx]``
    (indices that include the first and the last time): an accuracy check needs no
    more, and dense output is most of the cost of a step.
    """
    n, m = y0.shape
    N = t_eval.size
    t0, tf = float(t_eval[0]), float(t_eval[-1])
    tf_tol = 1e-12 * max(1.0, abs(tf))
    span = tf - t0
    y_out = np.full((n, m, N), np.nan)
    y_out[:, :, 0] = y0
    y_flat = y_out.reshape(n, m * N)
    if coarse is None:
        gid = grid_cat = t_coarse = None
    else:
        coarse_idx = np.asarray(coarse_idx, dtype=int)
        gid = np.asarray(coarse, dtype=int)
        grid_cat = np.concatenate([np.arange(N), coarse_idx])
        t_coarse = t_eval[coarse_idx]
    dense = _DenseOutput(y_flat, t_eval, grid_cat)
    codes = np.zeros(m, dtype=int)
    reached = np.zeros(m, dtype=bool)
    t_escape = np.full(m, np.nan)
    t_end = np.full(m, t0)
    messages: dict = {}
    watch = GrowthWatch(m, escape_norm)
    norm0 = np.abs(y0).max(axis=0)
    watch.peak[:] = norm0
    rtol_all = np.broadcast_to(np.asarray(rtol, float), (m,))
    atol_all = np.broadcast_to(np.asarray(atol, float), (m,))
    nfev = 0

    def f(tt, yy, cc):
        nonlocal nfev
        nfev += yy.shape[1]
        out = np.asarray(fun(tt, yy, cc), dtype=float)
        return np.broadcast_to(out, yy.shape) if out.shape != yy.shape else out

    def describe(j, tj, yj, deriv):
        bad = int(np.flatnonzero(~np.isfinite(deriv))[0])
        return (
            f"the right-hand side is not finite ({deriv[bad]:g} in row {bad}) at "
            f"t={tj:.6g}, x={np.array2string(yj, precision=4)}"
        )

    # working arrays of the active columns (compacted when a column stops)
    cols = np.arange(m)
    t = np.full(m, t0)
    y = y0.astype(float).copy()
    nxt = np.ones(m, dtype=int)
    t_mark = np.full(m, t0)
    rt, at = rtol_all.copy(), atol_all.copy()
    budget_message = ""
    iterations = 0
    with np.errstate(all="ignore"):
        k1 = np.array(f(t, y, cols))
        h = _initial_step(f, t, y, k1, rt, at, span, max_step, cols)
        stop = ~np.all(np.isfinite(k1), axis=0)  # columns ending now (set below)
        for j in np.flatnonzero(stop):
            messages[int(j)] = describe(j, t0, y[:, j], k1[:, j])
        codes[stop] = 4
        while True:
            if stop.any():
                keep = ~stop
                t_end[cols[stop]] = t[stop]
                cols, t, y, nxt, k1, h = (
                    cols[keep],
                    t[keep],
                    y[:, keep],
                    nxt[keep],
                    k1[:, keep],
                    h[keep],
                )
                rt, at = rt[keep], at[keep]
                gid = None if gid is None else gid[keep]
            if not cols.size:
                break
            iterations += 1
            if iterations > max_steps:
                budget_message = f"step budget of {max_steps} steps ran out"
                break
            # every column hopeless at 100x the budget (even if steps grew), none blowing
            # up (a blow-up is classified, not cut short): stop now and say why
            if iterations % 64 == 0:
                mean_h = (t - t_mark[cols]) / 64  # the progress of the last 64 iterations
                t_mark[cols] = t
                calm = np.all(np.abs(y).max(axis=0) <= 10 * (1 + norm0[cols]))
                need = float(np.min((tf - t) / mean_h)) if calm else 0.0
                if need > 100 * (max_steps - iterations):
                    budget_message = (
                        f"step budget of {max_steps} steps cannot reach the final time "
                        f"(about {need:.2g} more steps at the recent step sizes)"
                    )
                    break
            if clock() > deadline:
                budget_message = (
                    "wall-clock budget ran out"
                    if clock is _time.perf_counter
                    else "CPU-time budget ran out"
                )
                break
            k = cols.size
            hi = np.minimum(h, tf - t)
            K = np.empty((7, n, k))
            K[0] = k1
            Kf = K.reshape(7, n * k)
            for s in range(1, 6):
                dy = (_A[s, :s] @ Kf[:s]).reshape(n, k)
                K[s] = f(t + _C[s] * hi, y + hi * dy, cols)
            y_new = y + hi * (_B @ Kf[:6]).reshape(n, k)
            t_new = t + hi
            K[6] = f(t_new, y_new, cols)
            err_vec = hi * (_E @ Kf).reshape(n, k)
            absy = np.abs(y)
            abs_new = np.abs(y_new)
            sc = at + rt * np.maximum(absy, abs_new)
            err = np.sqrt(np.mean((err_vec / sc) ** 2, axis=0))
            good = np.isfinite(err) & np.isfinite(abs_new).all(axis=0)
            accept = good & (err <= 1.0)
            factor = np.where(
                err == 0, _MAX_FACTOR, np.clip(_SAFETY * err**_ERR_EXP, _MIN_FACTOR, _MAX_FACTOR)
            )
            factor = np.where(good, factor, _MIN_FACTOR)
            factor = np.where(accept, factor, np.minimum(factor, 1.0))
            h_next = np.minimum(hi * factor, max_step)
            stop = np.zeros(k, dtype=bool)
            all_acc = bool(accept.all())
            if not all_acc:
                # a collapsed step: an escape if the state grew a hundredfold, else an error
                tiny = ~accept & (h_next < 10 * np.spacing(np.maximum(np.abs(t), 1.0)))
                if tiny.any():
                    for i in np.flatnonzero(tiny):
                        j = int(cols[i])
                        if absy[:, i].max() >= 100.0 * (1.0 + norm0[j]) or not np.isnan(
                            watch.t_bound[j]
                        ):
                            is_esc, T = watch.classify(cols[i : i + 1], t[i : i + 1])
                            t_escape[j] = max(T[0], t[i]) if is_esc[0] else t[i]
                            codes[j] = 2
                        else:
                            codes[j] = 4
                            messages[j] = (
                                f"the step size collapsed at t={t[i]:.6g} with the state finite "
                                f"(x={np.array2string(y[:, i], precision=4)}): the right-hand "
                                "side is undefined or not smooth just past there (e.g. sqrt of "
                                "a negative number)"
                            )
                    stop |= tiny
            h = h_next
            if not accept.any():
                continue
            # dense output at the requested times inside (t, t_new] of the accepted columns
            done = t_new >= tf - tf_tol
            if coarse is None:
                last = np.searchsorted(t_eval, t_new, side="right")
                last[done] = N
            else:
                last = np.where(
                    gid == 0,
                    np.searchsorted(t_eval, t_new, side="right"),
                    np.searchsorted(t_coarse, t_new, side="right"),
                )
                last[done] = np.where(gid[done] == 0, N, t_coarse.size)
            count = np.where(accept, np.maximum(last - nxt, 0), 0)
            if count.any():
                dense.add(cols, t, hi, y, Kf, nxt, count, gid)
            r_old = absy.max(axis=0)
            r_new = abs_new.max(axis=0)
            if all_acc:
                nxt = np.maximum(nxt, last)
                t, y, k1 = t_new, y_new, K[6]
            else:
                nxt = np.where(accept, np.maximum(nxt, last), nxt)
                t = np.where(accept, t_new, t)
                y = np.where(accept, y_new, y)
                k1 = np.where(accept, K[6], k1)
            # the derivative at the accepted state must be finite
            bad = accept & ~np.isfinite(k1).all(axis=0)
            for i in np.flatnonzero(bad):
                j = int(cols[i])
                codes[j] = 4
                messages[j] = describe(j, t[i], y[:, i], k1[:, i])
            stop |= bad
            # growth watch past escape_norm
            a = np.flatnonzero(accept & ~stop)
            capped = watch.update(cols[a], r_old[a], r_new[a], hi[a], t_new[a])
            if capped.any():
                ci = a[capped]
                is_esc, T = watch.classify(cols[ci], t[ci])
                codes[cols[ci]] = np.where(is_esc, 2, 3)
                t_escape[cols[ci[is_esc]]] = T[is_esc]
                stop[ci] = True
            finished = accept & ~stop & done
            if finished.any():
                fc = cols[finished]
                reached[fc] = True
                # still past the bound at the final time: diverged, not a transient
                codes[fc] = np.where(r_new[finished] > escape_norm, 3, 1)
                stop |= finished
    t_end[cols] = t
    dense.flush()
    # NaN after each column's stop
    for j in np.flatnonzero(~reached):
        t_stop = t_escape[j] if codes[j] == 2 else t_end[j]
        y_out[:, j, t_eval > t_stop] = np.nan
    return BatchResult(
        y_out,
        codes,
        reached,
        t_end,
        t_escape,
        watch.t_bound,
        messages,
        nfev,
        iterations,
        budget_message,
    )
