"""Live-tuning panels of notebook 02: an optimal input sequence, and MPC against LQR.

* :func:`optimal_control_panel` - horizon, input weight and input bound of one
  finite-horizon problem on the inverted pendulum; every change re-solves (a few ms) and
  re-checks optimality.
* :func:`mpc_panel` - the same sliders plus a terminal-cost switch for a receding-horizon
  run; a run takes a fraction of a second, so it starts on a Run button with a progress
  bar. The saturated LQR response is drawn for comparison.

Both are :class:`~nlctrl_helpers.widgets.panels.Panel` objects built with
:func:`~nlctrl_helpers.widgets.builder.panel_from`; the model is
:func:`~.discrete_plants.inverted_pendulum` with ``Q = diag(1, q_omega)``.

Examples
--------
>>> panel = optimal_control_panel(backend="image")
>>> panel.set(u_max=2.0)
>>> panel.ok, float(abs(panel.artists["u"].get_ydata()).max()) <= 2.0 + 1e-9
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["mpc_panel", "optimal_control_panel"]

_SLIDERS = {
    "T": (25.0, 1.0, 60.0, 1.0),
    "r": (0.1, 0.01, 2.0, 0.01),
    "u_max": (5.0, 1.0, 15.0, 0.5),
}


#: SLSQP ``ftol`` of the optimal-control panel: the solver's default (1e-10) stopped on the
#: flat cost of long horizons with a KKT residual of 8e-5 (T = 25, r = 0.1); this costs a
#: few more iterations (milliseconds) and meets the check's 1e-5 up to T = 30.
_TIGHT_FTOL = 1e-14


@dataclass(frozen=True)
class _Outcome:
    status: str
    message: str


def _pendulum_lqr(q_omega: float, r: float):
    from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import inverted_pendulum
    from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import lqr

    pend = inverted_pendulum()
    A, B = pend.linearize([0.0, 0.0])
    K, P = lqr(A, B, np.diag([1.0, q_omega]), r)
    return pend, K, P


def _axes(x_label: str, x_title: str, u_title: str) -> list[dict]:
    """Describe the axes of both panels: states (left), input (right).

    The legends go beside the axes: inside, the moving curves and the bounds ran under them.
    """
    legend = "right"
    return [
        dict(xlabel="t [s]", ylabel=x_label, title=x_title, grid=True, legend=legend),
        dict(xlabel="t [s]", ylabel="u [N m]", title=u_title, grid=True, legend=legend),
    ]


def optimal_control_panel(x0=(0.4, 0.0), *, q_omega: float = 1.0, backend: str = "auto"):
    """Panel: the optimal input sequence and state trajectory of one finite-horizon problem.

    Parameters
    ----------
    x0 : pair of float, optional
        Initial angle [rad] and rate [rad/s] of the pendulum.
    q_omega : float, optional
        State weight on the rate (the angle weight is 1).
    backend : {"auto", "ipympl", "image"}, optional
        Figure backend of the panel.

    Returns
    -------
    Panel
        Sliders ``T`` (horizon), ``r`` (input weight), ``u_max`` (input bound); artists
        ``"theta"``, ``"omega"``, ``"u"``, ``"u_high"``, ``"u_low"``.

    Examples
    --------
    >>> panel = optimal_control_panel(backend="image")
    >>> panel.set(T=10)
    >>> panel.ok, len(panel.artists["u"].get_ydata())  # T inputs, the last repeated (steps)
    (True, 11)
    """
    from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import linear_feedback
    from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import (
        FiniteHorizonProblem,
        verify_optimality,
    )
    from nlctrl_helpers.widgets.builder import panel_from

    x0 = np.asarray(x0, dtype=float)

    def draw(ax_x, ax_u):
        return {
            "theta": ax_x.plot([], [], "o-", ms=3, label="theta [rad]")[0],
            "omega": ax_x.plot([], [], "o-", ms=3, label="omega [rad/s]")[0],
            "u": ax_u.step([], [], where="post", color="tab:green", label="u*")[0],
            "u_high": ax_u.plot([], [], "k--", lw=1, label="bounds")[0],
            "u_low": ax_u.plot([], [], "k--", lw=1)[0],
        }

    def update(values, art):
        T, r, u_max = int(round(values["T"])), values["r"], values["u_max"]
        pend, K, _ = _pendulum_lqr(q_omega, r)
        prob = FiniteHorizonProblem(pend, T, Q=[1.0, q_omega], R=r, u_bounds=(-u_max, u_max))
        guess = prob.guess_from_feedback(x0, linear_feedback(K, (-u_max, u_max)))
        # SLSQP's default ftol stops on a flat cost: at T >= 20 the KKT residual was ~1e-4
        res = prob.solve(x0, guess, tol=_TIGHT_FTOL)
        if not res.ok:
            return res
        report = verify_optimality(prob, x0, res.u, n_samples=10)
        uncertified = ""
        if not report.passed:
            lower = not report.min_cost_increase >= -1e-9 * (1.0 + abs(res.cost))
            if report.max_violation > 1e-6 or lower:
                return _Outcome("failed", f"optimality not verified: {report.message}")
            # feasible and no perturbation lowers the cost, but the gradient is not small:
            # single shooting over a long horizon of an unstable plant is ill-conditioned
            uncertified = " (too large: NOT certified optimal)"
        t = res.t
        art["theta"].set_data(t, res.x[0])
        art["omega"].set_data(t, res.x[1])
        art["u"].set_data(t, np.r_[res.u[0], res.u[0, -1]])
        art["u_high"].set_data([t[0], t[-1]], [u_max, u_max])
        art["u_low"].set_data([t[0], t[-1]], [-u_max, -u_max])
        return f"J* = {res.cost:.4g}; KKT residual {report.kkt_residual:.0e}{uncertified}"

    return panel_from(
        _SLIDERS,
        draw,
        update,
        axes=_axes("state", "optimal predicted states", "optimal input sequence"),
        title="Finite-horizon optimal control of the inverted pendulum",
        prompt="lower u_max to 2 and watch the input ride its bound while the pendulum falls; "
        "back at u_max = 5, raise r to 2: the torque barely changes (holding the pendulum up "
        "needs it), only the final angle grows; drop T to 3 and the plan gives up on the end "
        "of the horizon.",
        backend=backend,
        figsize=(9.0, 3.2),
    )


def mpc_panel(x0=(0.4, 0.0), n_steps: int = 50, *, q_omega: float = 1.0, backend: str = "auto"):
    """Panel: receding-horizon control of the pendulum against saturated LQR (Run button).

    Parameters
    ----------
    x0 : pair of float, optional
        Initial angle [rad] and rate [rad/s].
    n_steps : int, optional
        Closed-loop steps per run.
    q_omega : float, optional
        State weight on the rate.
    backend : {"auto", "ipympl", "image"}, optional
        Figure backend of the panel.

    Returns
    -------
    Panel
        Button-mode panel (``live=False``): ``set(...)`` then ``run()``. Sliders ``T``,
        ``r``, ``u_max``; checkbox ``terminal_cost`` (the DARE solution as ``P``). Artists
        ``"theta"``, ``"theta_lqr"``, ``"u"``, ``"u_lqr"``, ``"u_high"``, ``"u_low"``.

    Examples
    --------
    >>> panel = mpc_panel(n_steps=10, backend="image")
    >>> panel.set(T=4.0, terminal_cost=True)
    >>> panel.run()
    >>> panel.ok, len(panel.artists["theta"].get_ydata())
    (True, 11)
    """
    from nlctrl_helpers.core.simulation import iterate_map
    from nlctrl_helpers.course.nb02_optimisation_mpc.linear_quadratic import linear_feedback
    from nlctrl_helpers.course.nb02_optimisation_mpc.mpc import run_mpc
    from nlctrl_helpers.course.nb02_optimisation_mpc.optimal_control import FiniteHorizonProblem
    from nlctrl_helpers.widgets.builder import panel_from

    x0 = np.asarray(x0, dtype=float)
    sliders = dict(_SLIDERS, T=(5.0, 1.0, 30.0, 1.0))

    def draw(ax_x, ax_u):
        return {
            "theta": ax_x.plot([], [], color="tab:blue", label="MPC")[0],
            "theta_lqr": ax_x.plot([], [], "--", color="tab:gray", label="LQR, saturated")[0],
            "u": ax_u.step([], [], where="post", color="tab:blue", label="MPC")[0],
            "u_lqr": ax_u.step([], [], "--", where="post", color="tab:gray", label="LQR")[0],
            "u_high": ax_u.plot([], [], "k:", lw=1, label="bounds")[0],
            "u_low": ax_u.plot([], [], "k:", lw=1)[0],
        }

    def update(values, art, progress=None):
        T, r, u_max = int(round(values["T"])), values["r"], values["u_max"]
        pend, K, P = _pendulum_lqr(q_omega, r)
        law = linear_feedback(K, (-u_max, u_max))
        prob = FiniteHorizonProblem(
            pend,
            T,
            Q=[1.0, q_omega],
            R=r,
            P=P if values["terminal_cost"] else None,
            u_bounds=(-u_max, u_max),
        )
        res = run_mpc(
            prob, x0, n_steps, initial_guess=prob.guess_from_feedback(x0, law), progress=progress
        )
        if not res.ok:
            return res
        ref = iterate_map(pend, x0, n_steps, u=law)
        t = res.t
        art["theta"].set_data(t, res.x[0])
        art["theta_lqr"].set_data(t[: ref.x.shape[1]], ref.x[0])
        art["u"].set_data(t, np.r_[res.u[0], res.u[0, -1]])
        u_lqr = ref["u"][:-1]
        art["u_lqr"].set_data(t[: u_lqr.size + 1], np.r_[u_lqr, u_lqr[-1]])
        art["u_high"].set_data([t[0], t[-1]], [u_max, u_max])
        art["u_low"].set_data([t[0], t[-1]], [-u_max, -u_max])
        end = float(np.abs(res.x[:, -1]).max())
        verdict = "stabilised" if end < 1e-2 else "NOT stabilised"
        peak = float(np.abs(res.u).max())
        return (
            f"{verdict}: max |x| at the end {end:.2g}; closed-loop cost {res.cost:.3g}; "
            f"peak |u| {peak:.2g} (limit {u_max:g})"
        )

    return panel_from(
        sliders,
        draw,
        update,
        axes=_axes("theta [rad]", "closed-loop angle", "applied input"),
        choices={"terminal_cost": False},
        live=False,
        title="MPC (receding horizon) vs saturated LQR",
        prompt="set T = 4 and Run: the pendulum falls; tick terminal_cost and Run again. "
        "Then untick it and find the shortest T that still brings it up within the 3 s shown.",
        backend=backend,
        figsize=(9.0, 3.2),
    )
