"""Live-tuning panels of notebook 01 (beyond the nominal design).

* :func:`disturbance_panel` - the PI speed loop under sensor bias, sensor noise,
  wind and a model error (notes 1.1);
* :func:`sensitivity_panel` - ``|S(j omega)|`` of the speed loop and its response to a
  sinusoidal wind of chosen frequency (notes 1.2.1);
* :func:`feedforward_panel` - transfer-function feedforward with trim: plant,
  model-error fraction, inverse filter and measurement noise (notes 1.2.2);
* :func:`tracking_panel` - state-space feedforward with trim, a vehicle on a
  figure eight (notes 1.2.2);
* :func:`cascade_panel` - single loop vs cascade, inner and outer gains, disturbance
  amplitude and frequency (notes 1.2.3);
* :func:`family_panel` - one fixed design across a range of plant masses or motor
  lags (notes 1.3, 1.4).

Each returns a :class:`~nlctrl_helpers.widgets.panels.Panel` (built with
:func:`~nlctrl_helpers.widgets.builder.panel_from`); ``panel.artists`` is a dict
of the lines that change, so a notebook can check that the plotted data changed.

Examples
--------
>>> panel = sensitivity_panel(backend="image")
>>> panel.set(frequency=5.0)
>>> panel.ok
True
"""

from __future__ import annotations

import numpy as np

from nlctrl_helpers.core._lti import lsim
from nlctrl_helpers.course.nb01_beyond_nominal.architectures import DEFAULT_CASCADE, DEFAULT_PID
from nlctrl_helpers.course.nb01_beyond_nominal.cascade import (
    CascadeGains,
    bandwidths,
    critical_outer_gain,
    vehicle_loop,
)
from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import VEHICLE, sinusoid
from nlctrl_helpers.widgets.builder import lines, panel_from
from nlctrl_helpers.widgets.panels import Panel

__all__ = [
    "cascade_panel",
    "disturbance_panel",
    "family_panel",
    "feedforward_panel",
    "sensitivity_panel",
    "tracking_panel",
]


def _light_log_ticks(*axes):
    """Unlabelled minor ticks at 2 and 5 times each decade on these (log-scaled) axes.

    Matplotlib's default of eight minor ticks per decade doubled the cost of a full
    redraw of a panel with a log axis over several decades (about 0.45 s instead of
    0.25 s on one core) for little visual gain. Call after setting the scale.
    """
    from matplotlib.ticker import LogLocator, NullFormatter

    for axis in axes:
        axis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
        axis.set_minor_formatter(NullFormatter())


def disturbance_panel(*, backend: str = "auto") -> Panel:
    """Speed loop under each disturbance kind; sliders for their sizes.

    Examples
    --------
    >>> p = disturbance_panel(backend="image")
    >>> p.set(bias=0.4)
    >>> round(float(p.artists["sensor bias"].get_ydata()[-1]), 2)
    0.6
    """
    from nlctrl_helpers.course.nb01_beyond_nominal.feedback import disturbance_cases

    t = np.linspace(0.0, 15.0, 751)
    names = ["nominal", "sensor bias", "sensor noise", "wind", "model error"]

    def draw(ax):
        art = lines(ax, names, t)
        ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
        return art

    def update(v, lines):
        cases = disturbance_cases(
            t,
            bias=v["bias"],
            noise_std=v["noise_std"],
            wind_amplitude=v["wind"],
            mass_factor=v["mass_factor"],
        )
        for name, res in zip(names, cases.values(), strict=True):
            lines[name].set_ydata(res.v)

    return panel_from(
        {
            "bias": (0.2, -0.5, 0.5, 0.05),
            "noise_std": (0.05, 0.0, 0.3, 0.01),
            "wind": (1.0, 0.0, 4.0, 0.1),
            "mass_factor": (2.5, 0.25, 6.0, 0.25),
        },
        draw,
        update,
        axes=[
            dict(
                xlabel="t [s]",
                ylabel="true speed v [m/s]",
                ylim=(-0.1, 1.6),
                legend=dict(loc="lower right", ncol=2),
            )
        ],
        title="One PI speed loop, four kinds of disturbance",
        prompt="raise the bias: the loop settles exactly bias away from 1 m/s and never notices;"
        " push mass_factor to 6 and watch the 'same' design slow down and ring.",
        backend=backend,
    )


def sensitivity_panel(*, backend: str = "auto") -> Panel:
    """``|S(j omega)|`` of the PI speed loop and its response to a sinusoidal wind.

    Examples
    --------
    >>> p = sensitivity_panel(backend="image")
    >>> p.set(kp=20.0)
    >>> p.ok
    True
    """
    from nlctrl_helpers.course.nb01_beyond_nominal.feedback import (
        pi_controller,
        sensitivity_functions,
        sensitivity_peak,
        simulate_loop,
        speed_loop,
        speed_plant,
    )

    omega = np.logspace(-2, 3, 400)
    t = np.linspace(0.0, 20.0, 1001)

    def draw(ax1, ax2):
        s_line = ax1.loglog(omega, np.ones_like(omega), label="|S(jw)|")[0]
        marker = ax1.plot([1.0], [1.0], "o", color="tab:red", label="wind frequency")[0]
        ax1.axhline(1.0, color="0.5", lw=0.8, ls="--")
        ax1.set_ylim(1e-3, 5.0)  # after loglog, which sets the scales
        _light_log_ticks(ax1.xaxis, ax1.yaxis)
        v_line = ax2.plot(t, np.zeros_like(t), label="with PI feedback")[0]
        open_line = ax2.plot(t, np.zeros_like(t), "--", label="open loop")[0]
        return {"S": s_line, "marker": marker, "v": v_line, "open": open_line}

    def update(v, art):
        P_u, P_w = speed_plant()
        _, S, _ = sensitivity_functions(P_u, pi_controller(v["kp"], v["ki"]))
        art["S"].set_ydata(np.abs(np.asarray(S(1j * omega))).reshape(-1))
        w_dist = v["frequency"]
        art["marker"].set_data([w_dist], [abs(complex(S(1j * w_dist)))])
        wind = sinusoid(t, 1.0, w_dist)
        art["v"].set_ydata(simulate_loop(speed_loop(v["kp"], v["ki"]), t, w=wind).v)

        art["open"].set_ydata(lsim(P_w, t, wind)[0])
        ms, wm = sensitivity_peak(S)
        return f"peak |S| = {ms:.2f} at {wm:.2g} rad/s"

    return panel_from(
        {
            "kp": (8.0, 0.5, 40.0, 0.5),
            "ki": (4.0, 0.0, 40.0, 0.5),
            "frequency": (0.5, 0.05, 50.0, 0.05),
        },
        draw,
        update,
        axes=[
            dict(xlabel="omega [rad/s]", ylabel="|S(j omega)|", legend=True),
            dict(xlabel="t [s]", ylabel="speed error v [m/s]", legend=True),
        ],
        title="What a feedback loop can and cannot reject",
        prompt="slide the wind frequency up past about 8 rad/s, where |S| > 1: the loop now "
        "amplifies the wind (more speed error than open loop); back at 0.5 rad/s raise kp to 20: "
        "|S| drops around 1 rad/s while its peak grows from 1.13 to 1.27 (the waterbed).",
        backend=backend,
    )


def feedforward_panel(*, backend: str = "auto") -> Panel:
    """Feedforward with feedback trim, transfer-function form (output disturbance).

    Examples
    --------
    >>> p = feedforward_panel(backend="image")
    >>> p.set(model_error=0.5)
    >>> p.ok
    True
    """
    import control

    from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import sensor_noise, wind
    from nlctrl_helpers.course.nb01_beyond_nominal.feedforward import (
        approximate_inverse,
        example_plant,
        feedforward_response,
    )

    t = np.linspace(0.0, 20.0, 2001)
    # PI trims C = k (1 + 1/s); the RHP-zero plant tolerates only a gentle one
    trims = {"first order": 2.0, "second order": 1.0, "RHP zero": 0.5}

    def draw(ax):
        art = lines(ax, ["no control (d)", "feedback only", "feedforward only"], t)
        art["feedforward + trim"] = ax.plot(t, np.zeros_like(t), lw=2.2, label="ff + trim")[0]
        return art

    def update(v, lines):
        d = wind(t, 0.0, 1.0, v["frequency"], seed=2) * np.minimum(t, 1.0) ** 2
        dm = d + sensor_noise(t, v["noise_std"], seed=3)
        kind = v["plant"]
        Q = approximate_inverse(example_plant(kind), v["tau"])
        C = control.tf([trims[kind], trims[kind]], [1.0, 0.0])
        res = feedforward_response(example_plant(kind, v["model_error"]), C, t, d, dm, Q=Q)
        for key, y in zip(lines, (d, res.x_fb, res.x_ff, res.x_ff_fb), strict=True):
            lines[key].set_ydata(y)
        rms = [float(np.sqrt(np.mean(y**2))) for y in (res.x_fb, res.x_ff, res.x_ff_fb)]
        return "RMS x: feedback {:.3f}, feedforward {:.3f}, ff + trim {:.3f}".format(*rms)

    return panel_from(
        {
            "model_error": (0.0, -0.5, 1.0, 0.05),
            "tau": (0.05, 0.005, 1.0, 0.005),
            "noise_std": (0.0, 0.0, 0.2, 0.01),
            "frequency": (1.0, 0.1, 5.0, 0.1),
        },
        draw,
        update,
        axes=[
            dict(
                xlabel="t [s]",
                ylabel="output x",
                ylim=(-1.5, 1.5),
                legend=dict(loc="upper right", ncol=2),
            )
        ],
        choices={"plant": ["first order", "second order", "RHP zero"]},
        title="Feedforward with feedback trim: X = P U + D",
        prompt="set model_error to 0.5: feedforward alone leaves half of d (x = -0.5 d), the "
        "trim removes most of it; add noise_std 0.1 and shrink tau: the inverse turns the noise "
        "into a chattering input and every feedforward output gets noisier; pick 'RHP zero' "
        "with model_error and noise_std back at 0: the mirrored inverse falls short.",
        backend=backend,
    )


def tracking_panel(*, backend: str = "auto") -> Panel:
    """Build the panel of a planar vehicle on a figure eight (state-space feedforward, trim).

    Examples
    --------
    >>> p = tracking_panel(backend="image")
    >>> p.set(mass_error=0.0)
    >>> p.ok
    True
    """
    from nlctrl_helpers.course.nb01_beyond_nominal.tracking import (
        curve_reference,
        feedforward_inputs,
        planar_vehicle,
        track_reference,
        trim_gain,
    )

    period, n = 0.1, 200

    def draw(ax1, ax2):
        ref = ax1.plot([0.0], [0.0], "k--", lw=1, label="reference")[0]
        ff = ax1.plot([0.0], [0.0], label="feedforward only")[0]
        both = ax1.plot([0.0], [0.0], lw=2, label="feedforward + trim")[0]
        k = period * np.arange(n + 1)
        e_ff = ax2.plot(k, np.ones(n + 1), label="feedforward only")[0]
        e_both = ax2.plot(k, np.ones(n + 1), label="ff + trim")[0]
        _light_log_ticks(ax2.yaxis)
        return {"ref": ref, "ff": ff, "both": both, "e_ff": e_ff, "e_both": e_both}

    def update(v, art):
        A, B = planar_vehicle(period)
        r = curve_reference(period, n, lap_time=v["lap_time"])
        plan = feedforward_inputs(A, B, r)
        A_t, B_t = planar_vehicle(period, mass=VEHICLE["mass"] * (1 + v["mass_error"]))
        x0 = r[:, 0] + np.array([v["offset"], 0.0, -v["offset"], 0.0])
        alone = track_reference(A_t, B_t, r, plan.u_ff, x0=x0)
        trimmed = track_reference(A_t, B_t, r, plan.u_ff, trim_gain(A, B, q=v["q"]), x0=x0)
        art["ref"].set_data(r[0], r[2])
        art["ff"].set_data(alone.trajectory.x[0], alone.trajectory.x[2])
        art["both"].set_data(trimmed.trajectory.x[0], trimmed.trajectory.x[2])
        art["e_ff"].set_ydata(np.maximum(alone.position_error, 1e-5))
        art["e_both"].set_ydata(np.maximum(trimmed.position_error, 1e-5))
        return trimmed.trajectory

    return panel_from(
        {
            "mass_error": (0.3, -0.5, 1.0, 0.05),
            "q": (10.0, 0.1, 200.0, 0.1),
            "lap_time": (20.0, 6.0, 40.0, 1.0),
            "offset": (0.5, 0.0, 2.0, 0.1),
        },
        draw,
        update,
        axes=[
            dict(
                xlabel="x [m]",
                ylabel="y [m]",
                xlim=(-9, 9),
                ylim=(-6, 6),
                aspect="equal",
                legend=dict(loc="lower left"),
            ),
            dict(
                xlabel="t [s]",
                ylabel="position error [m]",
                yscale="log",
                ylim=(1e-4, 10),
                legend=True,
            ),
        ],
        title="x(k+1) = A x + B u: feedforward with feedback trim",
        prompt="set mass_error to 0: feedforward alone is almost perfect (but never fixes the "
        "offset); raise it to 1 and lower lap_time: the trim has to work, and larger q helps.",
        backend=backend,
        figsize=(9.0, 3.8),
    )


def cascade_panel(*, backend: str = "auto") -> Panel:
    """Single loop vs cascade: reference step and disturbance response side by side.

    Examples
    --------
    >>> p = cascade_panel(backend="image")
    >>> p.set(kp=10.0)
    >>> "ratio" in p.status
    True
    """
    from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import wind

    t = np.linspace(0.0, 12.0, 1201)
    z = np.zeros_like(t)
    single = vehicle_loop("single", DEFAULT_PID)

    def draw(*axes):
        out = {}
        for ax, what in zip(axes, ("step", "dist"), strict=True):
            out[f"{what} single"] = ax.plot(t, z, label="single-loop PID")[0]
            out[f"{what} cascade"] = ax.plot(t, z, lw=2, label="cascade")[0]
        return out

    def update(v, art):
        gains = CascadeGains(v["kv"], 2.0 * v["kv"], v["kp"])
        casc = vehicle_loop("cascade", gains)
        w = wind(t, 0.0, v["amplitude"], v["frequency"], seed=1)
        for name, loop in (("single", single), ("cascade", casc)):
            step = lsim(loop, t, np.vstack([np.ones_like(t), z, z, z, z]))
            dist = lsim(loop, t, np.vstack([z, w, z, z, z]))
            art[f"step {name}"].set_ydata(np.clip(step[0], -10, 10))
            art[f"dist {name}"].set_ydata(np.clip(dist[0], -10, 10))
        if np.max(np.linalg.eigvals(casc.A).real) >= 0:
            # a position the slider reaches: the growing response is the lesson, shown
            # (clipped, it leaves the fixed axes) with the reason instead of an error
            kc = critical_outer_gain(gains.kv, gains.kiv)
            return (
                f"unstable cascade at kp = {v['kp']:g} 1/s, kv = {v['kv']:g}: the outer loop "
                f"is too fast for this inner loop (stable only for kp < {kc:.1f}); its "
                "response grows out of the plot"
            )
        b = bandwidths(gains)
        return f"bandwidth ratio inner/outer = {b['ratio']:.1f} (inner {b['inner']:.1f} rad/s)"

    return panel_from(
        {
            "kv": (DEFAULT_CASCADE.kv, 5.0, 150.0, 1.0),
            "kp": (DEFAULT_CASCADE.kp, 0.2, 20.0, 0.1),
            "amplitude": (1.0, 0.0, 4.0, 0.1),
            "frequency": (1.0, 0.1, 10.0, 0.1),
        },
        draw,
        update,
        axes=[
            dict(
                xlabel="t [s]", ylabel="position p [m] (step of 1 m)", ylim=(-0.1, 1.6), legend=True
            ),
            dict(
                xlabel="t [s]",
                ylabel="position error [m] under wind",
                ylim=(-0.02, 0.02),
                legend=True,
            ),
        ],
        title="Cascade (PI speed inside P position) vs one PID on position",
        prompt="raise the outer gain kp towards 10: the ratio falls below 2 and the step rings "
        "(the loops couple); past about 17 the cascade is unstable. Then lower kv and see "
        "the wind error grow.",
        backend=backend,
        figsize=(9.0, 3.6),
    )


def family_panel(*, backend: str = "auto") -> Panel:
    """One fixed design across a range of plant parameters (a family of step responses).

    Examples
    --------
    >>> p = family_panel(backend="image")
    >>> p.set(spread=4.0)
    >>> p.ok
    True
    """
    from nlctrl_helpers.course.nb01_beyond_nominal.uncertainty import response_family

    t = np.linspace(0.0, 6.0, 401)
    n = 5

    def draw(*axes):
        out = {}
        for ax, name in zip(axes, ("single", "cascade"), strict=True):
            for i, label in enumerate(_MEMBERS):
                out[f"{name} {i}"] = ax.plot(
                    t, np.zeros_like(t), color=f"C{i}", lw=1.2, label=label
                )[0]
        return out

    def update(v, art):
        factors = np.geomspace(1.0 / v["spread"], v["spread"], n)
        param = v["parameter"]
        nominal = VEHICLE["mass"] if param == "mass" else VEHICLE["actuator_lag"]
        unstable = []
        for name, gains in (("single", DEFAULT_PID), ("cascade", DEFAULT_CASCADE)):
            fam = response_family(
                lambda x, g=gains, s=name: vehicle_loop(s, g, **{_KW[param]: x}),
                nominal * factors,
                t,
            )
            for i in range(n):
                art[f"{name} {i}"].set_ydata(np.clip(np.nan_to_num(fam.outputs[i], nan=5.0), -5, 5))
            unstable.append(int((~fam.stable).sum()))
        return (
            f"{param} x {factors[0]:.2g} ... x {factors[-1]:.2g}: unstable members "
            f"single {unstable[0]}/{n}, cascade {unstable[1]}/{n}"
        )

    return panel_from(
        {"spread": (2.0, 1.0, 10.0, 0.25)},
        draw,
        update,
        axes=[
            dict(
                xlabel="t [s]",
                title="single design",
                ylim=(-0.2, 2.0),
                ylabel="position p [m] (1 m step)",
            ),
            dict(
                xlabel="t [s]",
                title="cascade design",
                ylim=(-0.2, 2.0),
                # beside the axes, never over the responses
                legend=dict(
                    title="parameter", loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8
                ),
            ),
        ],
        subplots=dict(sharey=True),
        choices={"parameter": ["mass", "actuator lag"]},
        title="A fixed nominal design on plants it was not designed for",
        prompt="spread the mass by a factor 8: the PID loses stability at both ends, the "
        "cascade does not; switch to 'actuator lag': the PID breaks first (already at spread 3, "
        "on the slow motor), the cascade only past spread 5.",
        backend=backend,
        figsize=(9.0, 3.6),
    )


_KW = {"mass": "mass", "actuator lag": "actuator_lag"}
#: legend of the family panel: member i has factor spread ** (i / 2 - 1)
_MEMBERS = ("x 1/spread", "x 1/sqrt(spread)", "nominal", "x sqrt(spread)", "x spread")
