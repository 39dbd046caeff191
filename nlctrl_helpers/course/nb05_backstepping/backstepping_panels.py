"""Live-tuning panels of the backstepping notebook (05): gains, initial state, actuator limit.

* :func:`response_panel` - sliders for the gains (and optionally the initial
  state) of a backstepping closed loop; redraws the states, the error
  coordinates ``z`` and the control effort.
* :func:`saturation_panel` - the toy closed loop with the control clipped to
  ``|nu| <= u_max``: below the peak effort the state can escape in finite time.

Examples
--------
>>> from nlctrl_helpers.course.nb05_backstepping.backstepping import toy_design
>>> panel = response_panel(toy_design(), x0_ranges=[(-2.5, 2.5), (-15.0, 15.0)],
...                        backend="image")
>>> panel.set(k1=0.5)
>>> panel.ok, sorted(panel.values)
(True, ['eta0', 'k1', 'k2', 'xi0'])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar
from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb05_backstepping.backstepping import (
    NOTES_GAINS,
    NOTES_T_FINAL,
    NOTES_X0,
    BacksteppingDesign,
    saturate,
)
from nlctrl_helpers.widgets.builder import lines, panel_from
from nlctrl_helpers.widgets.panels import Panel

__all__ = ["response_panel", "saturation_panel"]

# outside the axes, on the right: the curves fill the plots, a legend inside sits on them
_LEGEND = "right"


def _parts(design):
    """Return the closed loop, z output names and the effort's name of a design or chain."""
    if isinstance(design, BacksteppingDesign):
        return design.closed_loop(), [str(design.z)], str(design.nu)
    cl = design.closed_loop()
    return cl, [str(s) for s in design.z_symbols], str(design.input)


def response_panel(
    design,
    x0: Sequence[float] = NOTES_X0,
    t_final: float = NOTES_T_FINAL,
    *,
    x0_ranges: Sequence[tuple[float, float]] | None = None,
    gains: Sequence[Parameter] | None = None,
    ylims: Sequence[tuple[float, float] | None] | None = None,
    n_points: int = 301,
    title: str = "",
    prompt: str = "",
    backend: str = "auto",
) -> Panel:
    """Build a panel with gain (and initial-state) sliders: states, ``z`` and control effort.

    Parameters
    ----------
    design : BacksteppingDesign or ChainDesign
        The design to simulate (symbolic gains become sliders).
    x0 : sequence of float
        Initial state (the default slider values when ``x0_ranges`` is given).
    t_final : float
        Simulated time in seconds.
    x0_ranges : sequence of (low, high), optional
        One range per state: adds sliders ``<state>0`` for the initial state.
    gains : sequence of Parameter, optional
        Slider metadata of the gains (default 5 in [0.1, 20]).
    ylims : sequence of three (low, high) or None, optional
        Home vertical ranges of the states, ``z`` and effort plots (``None``:
        fit the data). The view always contains its home range, so slider
        moves whose curves stay inside it only redraw the lines (a fast blit,
        no rescale); curves that leave it widen the view, which shrinks back
        to the home range when they return.
    n_points : int
        Output points of each simulation.
    title, prompt : str
        Heading and "Try this" text of the panel.
    backend : str
        Panel backend (``"auto"``, ``"ipympl"`` or ``"image"``).

    Returns
    -------
    Panel
        Its ``artists`` dict maps each state, each ``z`` and the effort name to
        its line.

    Examples
    --------
    >>> import sympy as sp
    >>> from nlctrl_helpers.course.nb05_backstepping.backstepping import backstep_chain
    >>> x1, x2, x3, u = sp.symbols("x1 x2 x3 u", real=True)
    >>> chain = backstep_chain([x1**2, 0, 0], [x1, x2, x3], u)
    >>> panel = response_panel(chain, [0.5, 0.0, 0.0], 4.0, backend="image")
    >>> sorted(panel.artists)
    ['u', 'x1', 'x2', 'x3', 'z1', 'z2', 'z3']
    """
    cl = design.closed_loop(gains) if gains is not None else _parts(design)[0]
    _, z_names, effort = _parts(design)
    names = list(cl.state_names)
    x0 = finite_array(x0, "x0", shape=(len(names),))
    t_final = finite_scalar(t_final, "t_final", low=0.0, low_open=True)
    sliders = list(cl.params)
    ic_names = []
    if x0_ranges is not None:
        if len(x0_ranges) != len(names):
            raise ValueError(f"x0_ranges must give one (low, high) per state ({len(names)})")
        for name, value, (low, high) in zip(names, x0, x0_ranges, strict=True):
            # default step: 1/100 of the range, finer when x(0) is off that grid
            sliders.append(Parameter(f"{name}0", float(value), low, high, description=f"{name}(0)"))
            ic_names.append(f"{name}0")
    gain_names = [p.name for p in cl.params]
    homes = [None] * 3 if ylims is None else list(ylims)
    if len(homes) != 3:
        raise ValueError("ylims must give three entries (states, z, effort), each (low, high)")
    for i, home in enumerate(homes):
        if home is not None:
            low, high = (finite_scalar(v, f"ylims[{i}]") for v in home)
            if not low < high:
                raise ValueError(f"ylims[{i}]: low ({low:g}) must be < high ({high:g})")
            homes[i] = (low, high)

    def draw(*axes):
        t = np.linspace(0.0, t_final, n_points)
        for ax, home in zip(axes, homes, strict=True):
            if home is not None:  # an invisible line spanning the home range: autoscaling keeps it
                ax.plot([0.0, t_final], home, color="none", linestyle="none", label="_home")
        return {
            **lines(axes[0], names, t),
            **lines(axes[1], z_names, t),
            **lines(axes[2], [effort], t, color="tab:red"),
        }

    def update(values, art):
        start = [values[n] for n in ic_names] if ic_names else x0
        params = {n: values[n] for n in gain_names}
        tr = simulate(cl, start, t_final, params, rtol=1e-7, atol=1e-9, n_points=n_points)
        if not tr.ok:
            return tr
        for n, line in art.items():
            line.set_data(tr.t, tr[n])
        i = int(np.argmax(np.abs(tr[effort])))
        return f"peak |{effort}| = {abs(tr[effort][i]):.4g} at t = {tr.t[i]:.2f} s"

    return panel_from(
        sliders,
        draw,
        update,
        axes=[
            dict(ylabel="states", grid=True, legend=_LEGEND),
            dict(ylabel="z", grid=True, legend=_LEGEND),
            dict(ylabel=f"effort {effort}", xlabel="t [s]", grid=True, legend=_LEGEND),
        ],
        subplots=dict(nrows=3, sharex=True),
        title=title,
        prompt=prompt,
        backend=backend,
        figsize=(8.0, 5.5),
    )


def saturation_panel(
    design: BacksteppingDesign,
    x0: Sequence[float] = NOTES_X0,
    t_final: float = 1.0,
    *,
    gains: dict | None = None,
    u_max: Parameter | None = None,
    system: SymbolicSystem | None = None,
    n_points: int = 401,
    xi_limits: tuple[float, float] = (-1.0, 6.0),
    title: str = "",
    prompt: str = "",
    backend: str = "auto",
) -> Panel:
    """Build a panel of the toy closed loop with ``|nu| <= u_max``: state, effort, escape.

    Parameters
    ----------
    design : BacksteppingDesign
        The two-state design; its law is clipped with
        :func:`~.backstepping.saturate`.
    x0 : sequence of float
        Initial state.
    t_final : float
        Simulated time in seconds.
    gains : dict, optional
        Gain values by name (default the notes' ``k1 = k2 = 5``).
    u_max : Parameter, optional
        Slider of the actuator limit (default 800 in [50, 2000]).
    system : SymbolicSystem, optional
        The saturated closed loop, if it is already built (e.g. with
        :func:`~.backstepping.saturate` in a notebook): it is used
        as is, so its compiled functions are shared and not built again. Its
        only parameter is the limit; ``u_max``, if given, must have its name.
    n_points : int
        Output points.
    xi_limits : tuple of float
        Fixed vertical range of the ``xi`` plot (an escaping state leaves it).
    title, prompt, backend
        As in :class:`~nlctrl_helpers.widgets.panels.Panel`.

    Returns
    -------
    Panel
        ``artists`` holds the lines ``"xi"``, ``"nu"`` and ``"escape"`` (a
        vertical line at the escape time, hidden when the state does not
        escape); the unlimited response is drawn once, dashed, for comparison.

    Examples
    --------
    >>> from nlctrl_helpers.course.nb05_backstepping.backstepping import toy_design
    >>> panel = saturation_panel(toy_design(), backend="image")
    >>> panel.set(u_max=300.0)
    >>> panel.ok, panel.status.startswith("escaped")
    (True, True)
    """
    gains = dict(NOTES_GAINS if gains is None else gains)
    t_final = finite_scalar(t_final, "t_final", low=0.0, low_open=True)
    closed = design.closed_loop()  # the same system on every call: compiled once
    if system is None:
        limit = u_max or Parameter(
            "u_max", 800.0, 50.0, 2000.0, step=10.0, description="actuator limit |nu| <= u_max"
        )
        law = saturate(closed.subs(gains).outputs[str(design.nu)], limit.symbol)
        sat = design.open_loop().close_loop({design.nu: law}, params=[limit])
    else:
        if len(system.params) != 1:
            raise ValueError(
                "system must have exactly one parameter, the actuator limit; "
                f"got {[p.name for p in system.params]}"
            )
        limit = u_max or system.params[0]
        if limit.name != system.params[0].name:
            raise ValueError(
                f"u_max is named {limit.name!r} but the system's limit is {system.params[0].name!r}"
            )
        sat = system
    try:
        free = simulate(
            closed, x0, t_final, {str(k): v for k, v in gains.items()}, n_points=n_points
        )
    except ValueError:  # gains outside the slider ranges: substitute them instead
        free = simulate(closed.subs(gains), x0, t_final, n_points=n_points)

    def draw(ax_x, ax_u):
        art = {
            "xi": ax_x.plot(free.t, free["xi"], color="tab:blue", label="xi (limited)")[0],
            "escape": ax_x.axvline(0.0, color="tab:red", ls=":", label="escape"),
            "nu": ax_u.plot(free.t, free["nu"], color="tab:red", label="nu (limited)")[0],
        }
        ax_x.plot(free.t, free["xi"], color="0.6", ls="--", label="xi without limit")
        ax_u.plot(free.t, free["nu"], color="0.6", ls="--", label="nu without limit")
        return art

    def update(values, art):
        tr = simulate(sat, x0, t_final, {limit.name: values[limit.name]}, n_points=n_points)
        if tr.status not in ("ok", "escaped"):
            return tr
        keep = np.isfinite(tr["xi"])
        art["xi"].set_data(tr.t[keep], tr["xi"][keep])
        art["nu"].set_data(tr.t[keep], tr["nu"][keep])
        if tr.status == "escaped":
            art["escape"].set_xdata([tr.t_escape, tr.t_escape])
            art["escape"].set_visible(True)
            return f"escaped at t = {tr.t_escape:.4f} s: the limited control cannot hold xi"
        art["escape"].set_visible(False)
        return f"converges: xi(T) = {tr['xi'][-1]:.2e}"

    return panel_from(
        [limit],
        draw,
        update,
        axes=[
            dict(ylabel="xi", ylim=xi_limits, grid=True, legend=_LEGEND),
            dict(ylabel="control effort nu", xlabel="t [s]", grid=True, legend=_LEGEND),
        ],
        subplots=dict(nrows=2, sharex=True),
        title=title,
        prompt=prompt,
        backend=backend,
        figsize=(8.0, 4.5),
    )
