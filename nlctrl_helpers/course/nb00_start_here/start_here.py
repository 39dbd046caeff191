"""The small examples of ``00_start_here``: a panel that proves widgets work, a first exercise.

Examples
--------
>>> panel = oscillator_panel(backend="image")
>>> panel.ok
True
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

__all__ = ["damped_oscillator", "oscillator_panel"]

_x, _v = sp.symbols("x v")
ZETA = Parameter("zeta", 0.2, 0.0, 2.0, 0.01, description="damping ratio")
OMEGA = Parameter("omega", 2.0, 0.5, 5.0, 0.05, description="natural frequency", unit="rad/s")


def damped_oscillator() -> SymbolicSystem:
    """Return ``x'' + 2 zeta omega x' + omega^2 x = 0`` as a two-state system.

    Examples
    --------
    >>> damped_oscillator().state_names
    ('x', 'v')
    """
    z, w = ZETA.symbol, OMEGA.symbol
    return SymbolicSystem(
        [_x, _v], [_v, -2 * z * w * _v - w**2 * _x], params=[ZETA, OMEGA], name="oscillator"
    )


def oscillator_panel(backend: str = "auto"):
    """Build the start-here panel: sliders for damping and frequency, response redrawn in place.

    Parameters
    ----------
    backend : {"auto", "ipympl", "image"}
        How the figure is shown (see :class:`nlctrl_helpers.widgets.panels.Panel`).

    Returns
    -------
    nlctrl_helpers.widgets.panels.Panel
        The panel; display it as the last expression of a cell.

    Examples
    --------
    >>> p = oscillator_panel(backend="image")
    >>> p.set(zeta=1.0); p.ok
    True
    """
    from nlctrl_helpers.widgets.builder import panel_from

    system = damped_oscillator()
    t = np.linspace(0.0, 10.0, 400)

    def draw(ax_t, ax_p):
        (line_x,) = ax_t.plot(t, np.zeros_like(t), label="position x")
        (line_v,) = ax_t.plot(t, np.zeros_like(t), label="velocity v", alpha=0.7)
        ax_t.legend(loc="upper right")
        (phase,) = ax_p.plot([], [])
        return {"x": line_x, "v": line_v, "phase": phase}

    def update(values, artists):
        traj = simulate(system, [1.0, 0.0], t, values, rtol=1e-6, atol=1e-9)
        if traj.ok:
            artists["x"].set_data(traj.t, traj["x"])
            artists["v"].set_data(traj.t, traj["v"])
            artists["phase"].set_data(traj["x"], traj["v"])
        return traj

    return panel_from(
        [ZETA, OMEGA],
        draw,
        update,
        axes=[
            dict(
                xlabel="time t [s]",
                ylabel="state",
                title="response from x(0) = 1",
                ylim=(-2.5, 2.5),
            ),
            dict(
                xlabel="x",
                ylabel="v [1/s]",
                title="phase plane",
                xlim=(-1.2, 1.2),
                ylim=(-5.5, 5.5),
            ),
        ],
        title="Damped oscillator",
        prompt="set zeta to 1 (critical damping), then to 0: what happens to the spiral?",
        backend=backend,
    )
