"""Live-tuning panels of notebook 04 (Lyapunov stability), one per major example.

* :func:`concepts_panel` - pick an example and the initial radius ``delta``: the
  epsilon-delta picture of stability, attractivity and exponential decay.
* :func:`pendulum_panel` - damped pendulum and the weighted candidate of
  :func:`~.stability_examples.pendulum_lyapunov`: level sets, the
  region where ``Vdot`` is positive or nearly zero, trajectories.
* :func:`cubic_panel` - cubic oscillator: the sign ``sigma`` and the weight of
  ``V = x1^2 + w2 x2^2``.
* :func:`region_panel` - reversed Van der Pol: the linearisation's Lyapunov
  ellipse where ``V`` provably decreases, against the true basin boundary.
* :func:`discrete_panel` - ``x[k+1] = [[lam, h], [0, lam]] x[k]``: ``||x_k||``
  against ``x_k'Px_k``.

Each function returns a :class:`~nlctrl_helpers.widgets.panels.Panel` (built with
:func:`~nlctrl_helpers.widgets.builder.panel_from`); drive it
headlessly with ``panel.set(...)`` and read ``panel.ok``.

Examples
--------
>>> panel = cubic_panel(backend="image")
>>> panel.set(sigma=0.5)
>>> panel.ok, panel.status.startswith("sigma > 0")
(True, True)
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp
from matplotlib.patches import Patch

from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core.lyapunov import (
    decrease_region_estimate,
    lie_derivative,
    solve_continuous_lyapunov,
)
from nlctrl_helpers.core.simulation import simulate_batch
from nlctrl_helpers.course.nb04_lyapunov.regions import level_set_lines, limit_cycle
from nlctrl_helpers.course.nb04_lyapunov.stability_examples import (
    X1,
    X2,
    cubic_oscillator,
    damped_oscillator,
    damped_pendulum,
    harmonic_oscillator,
    pendulum_lyapunov,
    reversed_van_der_pol,
    van_der_pol,
    vinograd,
)
from nlctrl_helpers.widgets.builder import panel_from
from nlctrl_helpers.widgets.panels import Panel
from nlctrl_helpers.widgets.plots import legend_outside, plot_phase_portrait

__all__ = ["concepts_panel", "pendulum_panel", "cubic_panel", "region_panel", "discrete_panel"]

_POS_COLOR = (0.85, 0.15, 0.1, 0.35)
_FLAT_COLOR = (0.95, 0.75, 0.1, 0.35)
_DPI = 80
# a phase portrait fills its axes: the legend goes above them, off the data
_LEGEND_ABOVE = dict(frameon=False, handlelength=1.5, columnspacing=1.0)


def _circle(radius: float, n: int, phase: float = 0.3) -> np.ndarray:
    th = phase + np.linspace(0, 2 * np.pi, n, endpoint=False)
    return radius * np.vstack([np.cos(th), np.sin(th)])


def _field_update(pp, f) -> None:
    """Recompute the normalised quiver arrows of a phase portrait in place."""
    q = pp.field
    X = np.vstack([np.ravel(q.X), np.ravel(q.Y)])
    F = f(X)
    speed = np.hypot(F[0], F[1])
    speed = np.where(speed == 0, 1.0, speed)
    q.set_UVC(F[0] / speed, F[1] / speed)


def _sign_image(ax, xlim, ylim, n=121):
    g1, g2 = np.meshgrid(np.linspace(*xlim, n), np.linspace(*ylim, n))
    img = ax.imshow(np.zeros((n, n, 4)), extent=(*xlim, *ylim), origin="lower",
                    interpolation="nearest", aspect="auto", zorder=0)  # fmt: skip
    return img, g1, g2


def _sign_rgba(vdot, g1, g2, flat_tol=0.02):
    rate = vdot / np.maximum(g1**2 + g2**2, 1e-12)
    rgba = np.zeros((*g1.shape, 4))
    rgba[rate > 0] = _POS_COLOR
    rgba[(rate <= 0) & (rate > -flat_tol)] = _FLAT_COLOR
    return rgba


def _portrait(ax, system, xlim, ylim, n_traj, labels, units):
    f = system.numeric_rhs()
    p0 = system.param_defaults
    X0 = np.zeros((2, n_traj)) + 0.1
    pp = plot_phase_portrait(lambda X: f(0.0, X, None, p0), xlim, ylim,
                             trajectories=[X0[:, [i, i]] for i in range(n_traj)],
                             ax=ax, labels=labels, units=units, legend=False,
                             density=17)  # fmt: skip
    img, g1, g2 = _sign_image(ax, xlim, ylim)
    (levels,) = ax.plot([], [], color="tab:blue", linewidth=1.0, label="V level sets")
    pos = Patch(color=_POS_COLOR, label="Vdot > 0")
    flat = Patch(color=_FLAT_COLOR, label="Vdot ~ 0 (> -0.02 |x|^2)")
    legend_outside(ax, "above", handles=[levels, pos, flat], **_LEGEND_ABOVE)
    return {"pp": pp, "f": f, "img": img, "g": (g1, g2), "levels": levels,
            "xlim": xlim, "ylim": ylim}  # fmt: skip


def _portrait_artists(art):
    pp = art["pp"]
    return [pp.field, art["img"], art["levels"], *pp.dynamic_artists]


def _portrait_update(art, system, params, V_num, Vdot_num, X0, t_final, levels):
    f = art["f"]
    _field_update(art["pp"], lambda X: f(0.0, X, None, params))
    g1, g2 = art["g"]
    with np.errstate(all="ignore"):
        art["img"].set_data(_sign_rgba(Vdot_num(g1, g2), g1, g2))
    art["levels"].set_data(*level_set_lines(V_num, art["xlim"], art["ylim"], levels))
    tr = simulate_batch(system, X0, t_final, params, method="RK45", rtol=1e-5, atol=1e-8,
                        escape_norm=50.0, n_points=300)  # fmt: skip
    art["pp"].set_trajectories(tr.x, tr.escaped)
    return tr


def pendulum_panel(backend: str = "auto") -> Panel:
    """Panel: damped pendulum with the weighted candidate ``V`` (sliders ``a, b, p12``).

    Red: ``Vdot > 0``; yellow: ``Vdot`` nearly zero relative to ``||x||^2`` (the
    energy's ``Vdot = -b x2^2`` vanishes on the whole axis ``x2 = 0``).

    Examples
    --------
    >>> panel = pendulum_panel(backend="image")
    >>> panel.set(p12=0.25)
    >>> panel.ok, "negative definite" in panel.status
    (True, True)
    """
    system = damped_pendulum()
    p12 = sp.Symbol("p12", real=True)
    V = pendulum_lyapunov(p12)
    Vdot = sp.expand(lie_derivative(V, system))
    syms = [X1, X2, *sp.symbols("a b", positive=True), p12]
    V_fn, Vdot_fn = lambdify(syms, V), lambdify(syms, Vdot)
    xlim, ylim = (-2 * np.pi, 2 * np.pi), (-3.0, 3.0)
    X0 = np.vstack([np.linspace(-5.5, 5.5, 8), np.tile([2.5, -2.5], 4)])

    def draw(ax):
        art = _portrait(ax, system, xlim, ylim, X0.shape[1], ("angle x1", "rate x2"),
                        ("rad", "rad/s"))  # fmt: skip
        return {"art": art, "dyn": _portrait_artists(art)}

    def update(v, artists):
        a, b, w = v["a"], v["b"], v["p12"]
        params = {"a": a, "b": b}
        _portrait_update(artists["art"], system, params,
                         lambda g1, g2: V_fn(g1, g2, a, b, w),
                         lambda g1, g2: Vdot_fn(g1, g2, a, b, w),
                         X0, 20.0, a * np.array([0.1, 0.5, 1.0, 1.5, 2.0]))  # fmt: skip
        if w == 0:
            return "p12 = 0: V is the energy, Vdot = -b x2^2 is only negative semidefinite"
        if w < b:
            return f"0 < p12 < b: Vdot is negative definite near 0 (|x1| < pi); b = {b:g}"
        return f"p12 >= b = {b:g}: P is not positive definite and Vdot > 0 somewhere"

    return panel_from({"a": system.parameter("a"), "b": system.parameter("b"),
                       "p12": (0.0, 0.0, 2.0, 0.05)}, draw, update,
                      axes=[dict()],
                      title="Pendulum: energy vs a weighted Lyapunov candidate",
                      prompt="Start at p12 = 0 (yellow band on x2 = 0: Vdot only semidefinite); "
                      "raise p12 below b, then past b.",
                      backend=backend, dpi=_DPI, figsize=(7.0, 4.2))  # fmt: skip


def cubic_panel(backend: str = "auto") -> Panel:
    """Panel: cubic oscillator with ``V = x1^2 + w2 x2^2`` (sliders ``sigma, w2``).

    Examples
    --------
    >>> panel = cubic_panel(backend="image")
    >>> panel.set(w2=2.0)
    >>> panel.ok
    True
    """
    system = cubic_oscillator()
    w2, s = sp.Symbol("w2", positive=True), sp.Symbol("sigma", real=True)
    V = X1**2 + w2 * X2**2
    Vdot = sp.expand(lie_derivative(V, system))
    V_fn, Vdot_fn = lambdify([X1, X2, s, w2], V), lambdify([X1, X2, s, w2], Vdot)
    xlim = ylim = (-1.5, 1.5)
    X0 = _circle(1.2, 6)

    def draw(ax):
        art = _portrait(ax, system, xlim, ylim, X0.shape[1], ("x1", "x2"), (None, None))
        return {"art": art, "dyn": _portrait_artists(art)}

    def update(v, artists):
        sig, w = v["sigma"], v["w2"]
        tr = _portrait_update(artists["art"], system, {"sigma": sig},
                              lambda g1, g2: V_fn(g1, g2, sig, w),
                              lambda g1, g2: Vdot_fn(g1, g2, sig, w),
                              X0, 15.0, [0.1, 0.4, 0.9, 1.6])  # fmt: skip
        if tr.status not in ("ok", "escaped"):
            return tr
        word = "sigma < 0: GAS" if sig < 0 else "sigma > 0: unstable" if sig > 0 else "centre"
        cross = "" if w == 1 else "; w2 != 1 adds an indefinite x1*x2 term to Vdot"
        return word + cross

    return panel_from({"sigma": system.parameter("sigma"), "w2": (1.0, 0.2, 3.0, 0.05)},
                      draw, update, axes=[dict()],
                      title="Cubic oscillator: linearisation is a centre",
                      prompt="Move w2 away from 1 and watch Vdot turn positive near the origin; "
                      "then flip sigma to +0.5.", backend=backend, dpi=_DPI,
                      figsize=(5.5, 4.6))  # fmt: skip


def region_panel(backend: str = "auto") -> Panel:
    """Panel: linearisation-based decrease region vs the basin (sliders ``mu, q``).

    ``Q = diag(1, q)`` in ``A'P + PA = -Q``; the ellipse ``x'Px <= c`` is the
    largest sampled level set on which the *nonlinear* ``Vdot`` is negative,
    the red curve the Van der Pol limit cycle that bounds the true basin.

    Examples
    --------
    >>> panel = region_panel(backend="image")
    >>> panel.set(q=2.0)
    >>> panel.ok, panel.status.startswith("c =")
    (True, True)
    """
    system, cycle_system = reversed_van_der_pol(), van_der_pol()
    X0 = _circle(2.6, 8, phase=0.2)
    lim = (-3.5, 3.5)

    @functools.lru_cache(maxsize=64)
    def by_mu(mu):
        """Compute what depends on mu only (q moves the ellipse): cycle, trajectories."""
        params = {"mu": mu}
        settle = min(60.0, 12.0 / mu)  # the cycle attracts at a rate ~ mu
        cyc = limit_cycle(cycle_system, [2.0, 0.0], params, t_settle=settle, t_window=20.0,
                          n_points=int(40 * (settle + 20.0)), fast=True)  # fmt: skip
        tr = simulate_batch(system, X0, 10.0, params, method="RK45", rtol=1e-4, atol=1e-7,
                            escape_norm=10.0, n_points=200)  # fmt: skip
        return cyc, tr

    def draw(ax):
        f = system.numeric_rhs()
        pp = plot_phase_portrait(lambda X: f(0.0, X, None, system.param_defaults), lim, lim,
                                 trajectories=[X0[:, [i, i]] for i in range(X0.shape[1])],
                                 ax=ax, legend=False, density=17)  # fmt: skip
        (cyc,) = ax.plot([], [], color="tab:purple", linewidth=2.0, label="basin boundary")
        (ell,) = ax.plot([], [], color="tab:green", linewidth=2.0, label="V <= c (sampled)")
        (zero,) = ax.plot([], [], ":", color="k", linewidth=1.0, label="Vdot = 0")
        legend_outside(ax, "above", handles=[cyc, ell, zero], **_LEGEND_ABOVE)
        return {"pp": pp, "f": f, "cyc": cyc, "ell": ell, "zero": zero,
                "dyn": [pp.field, cyc, ell, zero, *pp.dynamic_artists]}  # fmt: skip

    def update(v, art):
        mu, q = v["mu"], v["q"]
        params = {"mu": mu}
        _field_update(art["pp"], lambda X: art["f"](0.0, X, None, params))
        A = np.array([[0.0, -1.0], [1.0, -mu]])
        P = solve_continuous_lyapunov(A, np.diag([1.0, q]))
        est = decrease_region_estimate(system, P, params, radius=4.0, n_directions=200)
        art["ell"].set_data(*est.boundary(200))
        fn = art["f"]

        def vdot(g1, g2):
            X = np.vstack([g1.ravel(), g2.ravel()])
            F = fn(0.0, X, None, params)
            return (2 * np.einsum("im,ij,jm->m", X, P, F)).reshape(g1.shape)

        art["zero"].set_data(*level_set_lines(vdot, lim, lim, [0.0], n_grid=121))
        cyc, tr = by_mu(mu)
        art["cyc"].set_data(*cyc)
        art["pp"].set_trajectories(tr.x, tr.escaped)
        return f"c = {est.c:.3g} (sampled estimate, limited by {est.limited_by})"

    return panel_from({"mu": system.parameter("mu"), "q": (1.0, 0.1, 10.0, 0.1)}, draw,
                      update, axes=[dict()],
                      title="Where the linearisation's V still decreases (sampled)",
                      prompt="Change q: the estimated ellipse changes shape but never fills the "
                      "basin; raise mu and watch both change.", backend=backend, dpi=_DPI,
                      figsize=(5.5, 4.8))  # fmt: skip


def discrete_panel(backend: str = "auto") -> Panel:
    """Panel: ``x[k+1] = [[lam, h], [0, lam]] x[k]``, ``||x_k||`` against ``V_k = x_k'Px_k``.

    Examples
    --------
    >>> panel = discrete_panel(backend="image")
    >>> panel.set(h=0.0)
    >>> panel.ok, panel.status.startswith("||A|| =")
    (True, True)
    """
    from nlctrl_helpers.core.lyapunov import solve_discrete_lyapunov

    k = np.arange(41)

    def draw(ax):
        (n_line,) = ax.semilogy(k, np.ones_like(k, dtype=float), "o-", markersize=3,
                                label="||x_k|| / ||x_0||")  # fmt: skip
        (v_line,) = ax.semilogy(k, np.ones_like(k, dtype=float), "s-", markersize=3,
                                label="V_k / V_0,  V = x'Px")  # fmt: skip
        (r_line,) = ax.semilogy(k, np.ones_like(k, dtype=float), "--", color="0.4",
                                label="lambda_A^k (the notes' bound)")  # fmt: skip
        ax.set_ylim(1e-8, 1e2)  # after semilogy, which sets the scale
        return [n_line, v_line, r_line]

    def update(v, lines):
        lam, h = v["lam"], v["h"]
        A = np.array([[lam, h], [0.0, lam]])
        x = np.array([0.0, 1.0])
        xs = [x]
        for _ in k[1:]:
            xs.append(A @ xs[-1])
        xs = np.array(xs).T
        lines[0].set_ydata(np.linalg.norm(xs, axis=0))
        lines[2].set_ydata(abs(lam) ** k + 0.0)
        gain = np.linalg.norm(A, 2)
        if abs(lam) < 1:
            P = solve_discrete_lyapunov(A, np.eye(2))
            V = np.einsum("ik,ij,jk->k", xs, P, xs)
            lines[1].set_data(k, V / V[0])
            return f"||A|| = {gain:.3g}, lambda_A = {abs(lam):.3g}: V decreases at every step"
        lines[1].set_data([], [])
        return f"||A|| = {gain:.3g}, lambda_A = {abs(lam):.3g} >= 1: no P exists, unstable"

    return panel_from({"lam": (0.8, 0.0, 1.1, 0.01), "h": (2.0, 0.0, 5.0, 0.1)}, draw, update,
                      axes=[dict(xlabel="step k", ylabel="relative size",
                                 title="x[k+1] = A x[k],  A = [[lam, h], [0, lam]]",
                                 legend=dict(loc="lower left"))],
                      title="Discrete time: the norm can grow while V = x'Px falls",
                      prompt="Set h = 0 (normal A: the notes' bound holds), then raise h.",
                      backend=backend, dpi=_DPI, figsize=(6.0, 3.8))  # fmt: skip


_CONCEPTS = {
    "harmonic oscillator (stable, not attractive)": (harmonic_oscillator, 20.0),
    "damped oscillator (exponentially stable)": (damped_oscillator, 20.0),
    "cubic oscillator, sigma = -1 (asymptotically, not exponentially)": (cubic_oscillator, 40.0),
    "Vinograd (attractive, NOT stable)": (vinograd, 40.0),
}


def concepts_panel(backend: str = "auto") -> Panel:
    """Panel: pick an example and the initial radius ``delta``; watch ``||x(t)||``.

    Examples
    --------
    >>> panel = concepts_panel(backend="image")
    >>> panel.set(delta=0.05)
    >>> panel.ok, panel.status.startswith("max ||x(t)||")
    (True, True)
    """
    n = 8

    def draw(ax1, ax2):
        lines = [ax1.plot([], [], linewidth=1.0)[0] for _ in range(n)]
        norms = [ax2.semilogy([], [], linewidth=1.0)[0] for _ in range(n)]
        (ball,) = ax1.plot([], [], "k--", linewidth=1.0, label="||x0|| = delta")
        ax1.set_aspect("equal", adjustable="datalim")
        ax2.set_ylim(1e-4, 3.0)  # after semilogy, which sets the scale
        return {"lines": lines, "norms": norms, "ball": ball, "ax1": ax1, "ax2": ax2,
                "dyn": [*lines, *norms, ball]}  # fmt: skip

    systems = {}  # example -> its system, built once (building one lambdifies its model)

    def update(v, art):
        make, t_final = _CONCEPTS[v["example"]]
        if v["example"] not in systems:
            systems[v["example"]] = make()
        system = systems[v["example"]]
        delta = v["delta"]
        X0 = _circle(delta, n, phase=2.5)
        tr = simulate_batch(system, X0, t_final, method="RK45", rtol=1e-6, atol=1e-10,
                            n_points=250)  # fmt: skip
        if tr.status != "ok":
            return tr
        for i in range(n):
            art["lines"][i].set_data(tr.x[0, i], tr.x[1, i])
            art["norms"][i].set_data(tr.t, np.linalg.norm(tr.x[:, i], axis=0))
        art["ball"].set_data(*_circle(delta, 100, 0.0)[:, list(range(100)) + [0]])
        art["ax2"].set_xlim(0, t_final)
        peak = float(np.max(np.linalg.norm(tr.x, axis=0)))
        return f"max ||x(t)|| = {peak:.3g} from ||x0|| = {delta:g}"

    return panel_from({"delta": (0.3, 0.01, 1.0, 0.01)}, draw, update,
                      axes=[dict(xlabel="x1", ylabel="x2", legend=dict(loc="lower right")),
                            dict(xlabel="t [s]", ylabel="||x(t)||")],
                      choices={"example": list(_CONCEPTS)},
                      title="Stability concepts: start at radius delta, watch ||x(t)||",
                      prompt="Pick Vinograd and shrink delta: the excursion does not shrink.",
                      backend=backend, dpi=_DPI, figsize=(9.0, 3.8))  # fmt: skip
