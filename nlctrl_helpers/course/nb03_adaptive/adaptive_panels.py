"""Live-tuning panels of notebook 03 (adaptive control).

* :func:`scheduling_panel` - the gain-scheduled pitch loop during the manoeuvre.
* :func:`mrac_panel` - first-order MRAC (notes 3.2.4 and the version with ``r``).
* :func:`second_order_panel` - MIT rule, Lyapunov law, filtered gradient and
  least squares on the plant of notes 3.3.1.

A run that escapes is still drawn up to its escape time (that is the lesson),
and the status line says so.

Examples
--------
>>> panel = mrac_panel(backend="image")
>>> panel.set(gamma=5.0); panel.ok
True
"""

from __future__ import annotations

import numpy as np

from nlctrl_helpers.core.live import live_simulate
from nlctrl_helpers.widgets.builder import panel_from
from nlctrl_helpers.widgets.plots import legend_outside, plot_time_response

__all__ = ["mrac_panel", "scheduling_panel", "second_order_panel"]

_CONTROLLERS = {
    "schedule, interpolated": ("interpolate", 2.0),
    "schedule, switched": ("switch", 2.0),
    "fixed, designed at 2 kPa": ("fixed", 2.0),
    "fixed, designed at 40 kPa": ("fixed", 40.0),
}


def _estimates_panel(params, update, t0, outputs, estimates, ylabel, **panel_kwargs):
    """Build a panel of outputs (left) and estimates with their (dashed) true values (right).

    ``estimates`` lists the estimated quantities' labels, then as many true-value labels;
    the artists are the lines of ``outputs`` and then of ``estimates``.
    """

    def draw(ax1, ax2):
        zeros = np.zeros((len(outputs) + len(estimates), t0.size))
        _, _, out = plot_time_response(ax1, t0, zeros[: len(outputs)], outputs, legend=False)
        _, _, est = plot_time_response(ax2, t0, zeros[len(outputs) :], estimates, legend=False)
        for line in est[len(estimates) // 2 :]:
            line.set_linestyle("--")
        ax2.set_ylabel(ylabel)
        for ax in (ax1, ax2):  # beside the axes: the oscillating outputs fill them
            legend_outside(ax)
        return [*out, *est]

    return panel_from(params, draw, update, axes=[{}, {}], figsize=(8.5, 3.2), **panel_kwargs)


def _note(tr) -> str | None:
    if tr.status == "escaped":
        return f"diverged: escaped at t = {tr.t_escape:.2f} s"
    if tr.status == "diverged":
        return f"diverged: past the escape bound at t = {tr.t_bound:.2f} s"
    if tr.status == "ok" and getattr(tr, "t_bound", None) is not None:
        return (
            f"large transient: past the escape bound at t = {tr.t_bound:.2f} s, then back "
            f"(peak |x| = {np.nanmax(np.abs(tr.x)):.3g})"
        )
    return None


def _estimates_note(tr, error: str, estimates: dict, window: float = 10.0) -> str:
    """Say what the adaptation did: converged, not converged, or estimates diverging.

    ``error`` names the tracking-error output; ``estimates`` maps each estimated output to
    its true value. The verdict reads the last ``window`` seconds: the largest tracking
    error there (below 0.02 counts as converged), and how far each estimate ends from its
    true value (within 2 % of the true values' size). An estimate more
    than ten times the size of the true values has run off (the run is bounded only
    because the simulation stops): the status says the estimates diverge.

    Examples
    --------
    >>> class Run(dict):  # a Trajectory's interface: status, t and tr[name]
    ...     status, t = "ok", np.linspace(0.0, 30.0, 31)
    >>> tr = Run(e=0 * Run.t, k=3 + 0 * Run.t)
    >>> _estimates_note(tr, "e", {"k": 3.0})
    'converged: k = 3.00 (true 3.00); tracking error 0.0e+00 at the end'
    >>> tr["k"] = -800 * Run.t / 30
    >>> _estimates_note(tr, "e", {"k": 3.0})[:40]
    'estimates DIVERGE: k = -800.00 (true 3.0'
    """
    escaped = _note(tr)
    if escaped:
        return escaped
    late = tr.t >= tr.t[-1] - window
    e_end = float(np.max(np.abs(tr[error][late])))
    ends = {name: float(tr[name][-1]) for name in estimates}
    size = 1.0 + max(abs(v) for v in estimates.values())
    drift = max(float(np.max(np.abs(tr[name]))) for name in estimates)
    off = max(abs(ends[name] - true) for name, true in estimates.items())
    where = ", ".join(f"{n} = {ends[n]:.2f} (true {v:.2f})" for n, v in estimates.items())
    tail = f"; tracking error {e_end:.1e} at the end"
    if drift > 10.0 * size:
        return f"estimates DIVERGE: {where}{tail}"
    if e_end < 0.02 and off < 0.02 * size:
        return f"converged: {where}{tail}"
    if e_end < 0.02:
        return f"tracking error -> 0, estimates NOT converged: {where}{tail}"
    return f"NOT converged within {tr.t[-1]:.0f} s: {where}{tail}"


def scheduling_panel(**panel_kwargs):
    """Panel: gain scheduling during the dive-and-accelerate manoeuvre.

    Sliders: transition time ``T_tr``, air-data lag ``tau_s``, control
    effectiveness ``eta`` and command amplitude ``A``; dropdown: controller.

    Examples
    --------
    >>> panel = scheduling_panel(backend="image")
    >>> panel.set(controller="fixed, designed at 2 kPa"); panel.status
    'diverged: past the escape bound at t = 12.20 s'
    """
    from nlctrl_helpers.course.nb03_adaptive.gain_scheduling import (
        fly,
        scheduling_parameters,
        tracking_rms,
    )

    t0 = np.linspace(0, 20, 401)

    def draw(ax1, ax2):
        _, _, lines = plot_time_response(
            ax1, t0, np.zeros((3, t0.size)), ["theta", "desired theta_m", "command"], "rad"
        )
        lines[2].set_linestyle(":")
        ax1.set_ylabel("pitch [rad]")
        ax1.set_xlabel("")  # the shared time axis is labelled once, below
        # one row above the +-0.05 rad curves, never over them
        ax1.legend(loc="upper center", ncol=3, fontsize="small", frameon=False)
        _, _, (q_line,) = plot_time_response(ax2, t0, np.zeros(t0.size), ["qbar"], "kPa")
        ax3 = ax2.twinx()
        (kp_line,) = ax3.plot(t0, np.zeros(t0.size), color="tab:red", label="kp")
        ax3.set_ylabel("kp [rad/rad]", color="tab:red")
        ax3.set_ylim(-0.3, 2.2)  # fixed limits, see below
        return [*lines, q_line, kp_line]

    def update(values, artists):
        mode, fixed_at = _CONTROLLERS[values["controller"]]
        params = {k: values[k] for k in ("T_tr", "tau_s", "eta", "A")}
        tr = fly(mode, fixed_at, params)
        th, thm, ref, q_line, kp_line = artists
        for line, key in ((th, "theta"), (thm, "theta_m"), (ref, "theta_ref")):
            line.set_data(tr.t, tr[key])
        q_line.set_data(tr.t, tr["qbar"])
        kp_line.set_data(tr.t, tr["kp"])
        e = np.abs(tr["e"][np.isfinite(tr["e"])])
        return _note(tr) or (
            f"tracking error theta - theta_m: rms {tracking_rms(tr):.4f} rad, "
            f"peak {e.max():.3f} rad"
        )

    return panel_from(
        scheduling_parameters(),
        draw,
        update,
        # Fixed limits that hold every case (qbar runs 1.9 -> 30 kPa in every manoeuvre, kp
        # lies between its 40 kPa and 2 kPa designs): switching controller then redraws
        # only the lines, and the curves stay comparable.
        axes=[dict(ylim=(-0.15, 0.15)), dict(ylim=(0.0, 32.0))],
        subplots=dict(nrows=2, sharex=True),
        choices={"controller": list(_CONTROLLERS)},
        title="Gain scheduling: pitch loop in a dive",
        prompt="pick 'fixed, designed at 2 kPa' and watch it diverge once the aircraft is fast; "
        "then set T_tr = 0.5 s and tau_s = 1 s with the interpolated schedule.",
        figsize=(8.0, 4.5),
        **panel_kwargs,
    )


def mrac_panel(**panel_kwargs):
    """Panel: first-order MRAC, reference off (the notes) or on (beyond the notes).

    Examples
    --------
    >>> panel = mrac_panel(backend="image")
    >>> panel.set(reference="sine"); panel.ok
    True
    """
    from nlctrl_helpers.core.simulation import simulate
    from nlctrl_helpers.course.nb03_adaptive.mrac import first_order_mrac, first_order_parameters

    t0 = np.linspace(0, 30, 301)

    def update(values, artists):
        ref = values["reference"]
        system = first_order_mrac(ref)
        params = {p.name: values[p.name] for p in first_order_parameters()}
        x0 = [0.5, 0.0, 0.0] + ([0.0] if ref != "none" else [])
        tr = simulate(system, x0, 30.0, params, n_points=301, escape_norm=1e4)
        x, xm, k, ell, ks, ls = artists
        x.set_data(tr.t, tr["x"])
        xm.set_data(tr.t, tr["x_m"])
        k.set_data(tr.t, tr["k"])
        if ref == "none":
            ell.set_data([], [])  # the notes' example has no feedforward gain
        else:
            ell.set_data(tr.t, tr["l"])
        ell.set_visible(ref != "none")
        ks.set_data(tr.t, np.full(tr.t.size, values["a"] + values["a_m"]))
        ls.set_data(tr.t, np.full(tr.t.size, values["a_m"]))
        truth = {"k": values["a"] + values["a_m"]}
        if ref != "none":
            truth["l"] = values["a_m"]
        return _estimates_note(tr, "e", truth)

    return _estimates_panel(
        first_order_parameters(),
        update,
        t0,
        ["x", "x_m"],
        ["k", "l", "k* = a + a_m", "l* = a_m"],
        "gains",
        choices={"reference": ["none", "step", "sine", "square"]},
        title="MRAC of xdot = a x + u",
        prompt="with reference 'none' k stops short of k* while the error dies out; switch to "
        "'sine' and k, l head for k*, l* (raise gamma to 5 and they get there within 30 s). "
        "Try A = 0 with 'sine': no excitation, no convergence.",
        **panel_kwargs,
    )


_LAWS = ("MIT rule", "Lyapunov", "filtered gradient", "least squares")


def _second_order_run(law: str, reference: str, params: dict, horizon: float = 60.0):
    key = (law, reference, tuple(sorted(params.items())), horizon)
    if key not in _RUNS:
        if len(_RUNS) > 64:
            _RUNS.clear()
        _RUNS[key] = _second_order_simulation(law, reference, params, horizon)
    return _RUNS[key]


_RUNS: dict = {}


def _second_order_simulation(law, reference, params, horizon):
    from nlctrl_helpers.course.nb03_adaptive.filtered_gradient import (
        filtered_gradient_system,
        initial_state,
    )
    from nlctrl_helpers.course.nb03_adaptive.mit_rule import mit_rule_system
    from nlctrl_helpers.course.nb03_adaptive.mrac import second_order_lyapunov_mrac

    if law == "MIT rule":
        system = mit_rule_system(reference)
    elif law == "Lyapunov":
        system = second_order_lyapunov_mrac(reference)
    else:
        system = filtered_gradient_system(
            reference, "gradient" if law == "filtered gradient" else "least_squares"
        )
    x0 = (
        initial_state(system, p0=params["gamma"]) if law in _LAWS[2:] else np.zeros(system.n_states)
    )
    return live_simulate(system, x0, horizon, params, n_points=601, escape_norm=1e3)


def second_order_panel(**panel_kwargs):
    """Panel: four adaptive laws on ``ydd = -a1 yd - a2 y + u`` (notes 3.3).

    Examples
    --------
    >>> panel = second_order_panel(backend="image")
    >>> panel.set(law="Lyapunov", gamma=20.0); panel.ok
    True
    """
    from nlctrl_helpers.course.nb03_adaptive.mit_rule import second_order_parameters

    t0 = np.linspace(0, 60, 601)

    def update(values, artists):
        params = {p.name: values[p.name] for p in second_order_parameters()}
        tr = _second_order_run(values["law"], values["reference"], params)
        y, ym, t1, t2, s1, s2 = artists
        for line, key in ((y, "y"), (ym, "ym"), (t1, "theta1"), (t2, "theta2")):
            line.set_data(tr.t, tr[key])
        s1.set_data(tr.t, np.full(tr.t.size, values["a1"] - 2))
        s2.set_data(tr.t, np.full(tr.t.size, values["a2"] - 1))
        return _estimates_note(tr, "e", {"theta1": values["a1"] - 2, "theta2": values["a2"] - 1})

    return _estimates_panel(
        second_order_parameters(),
        update,
        t0,
        ["y", "y_m"],
        ["theta1", "theta2", "theta1* = a1 - 2", "theta2* = a2 - 1"],
        "parameters",
        choices={"law": list(_LAWS), "reference": ["sine", "square", "step"]},
        title="Adaptive laws for ydd = -a1 yd - a2 y + u",
        prompt="MIT rule: push gamma past 8 (A = 1) and the parameters stop converging; at "
        "gamma = 20 they run away, and at A = 3 and gamma = 40 the loop escapes. Switch the law "
        "to 'Lyapunov' at the same gamma.",
        **panel_kwargs,
    )
