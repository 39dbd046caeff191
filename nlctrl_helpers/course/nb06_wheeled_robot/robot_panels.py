"""Live panels of notebook 06 (wheeled robot, notes 4.6.3).

* :func:`steering_panel` - start pose and gains; the path (with heading
  arrows) and the polar coordinates are redrawn.
* :func:`limits_noise_panel` - a digital controller with input limits
  (clipped or scaled) and noisy measurements; several noise realisations.

Examples
--------
>>> panel = steering_panel(backend="image")
>>> panel.set(k=3.0); panel.ok
True
"""

from __future__ import annotations

import numpy as np

from nlctrl_helpers.core.systems import Parameter
from nlctrl_helpers.course.nb06_wheeled_robot.robot_plots import draw_goal, draw_path
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import to_polar
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_sim import (
    LIMIT_PARAMS,
    pose_error,
    simulate_robot,
    simulate_sampled_robot,
)
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import GAIN_PARAMS
from nlctrl_helpers.widgets.builder import panel_from

__all__ = ["START_PARAMS", "NOISE_PARAMS", "limits_noise_panel", "steering_panel"]

#: Start pose sliders (heading in degrees for the lecturer's convenience).
START_PARAMS = (
    Parameter("x0", -2.0, -3.0, 3.0, 0.1, description="start x", unit="m"),
    Parameter("y0", 1.0, -3.0, 3.0, 0.1, description="start y", unit="m"),
    Parameter("theta0_deg", 0.0, -180.0, 180.0, 5.0, description="start heading", unit="deg"),
)
#: Measurement noise and parking radius sliders.
NOISE_PARAMS = (
    Parameter("sigma", 0.0, 0.0, 0.1, 0.002, description="position noise (std)", unit="m"),
    Parameter("r_park", 0.0, 0.0, 0.3, 0.01, description="parking radius", unit="m"),
)
_REACH = 4.5  # z1 never grows, so every path stays within the start distance <= 3 sqrt(2)
_T_FINAL = 20.0
# Fixed subplot positions (those constrained layout finds for these figures): the axis
# limits never change, so the layout need not be recomputed, and the one full draw of a
# panel costs about half as much without the layout engine.
_STEERING_GRID = {"left": 0.04, "right": 0.98, "bottom": 0.114, "top": 0.94, "wspace": 0.139}
_NOISE_GRID = {"left": 0.068, "right": 0.99, "bottom": 0.119, "top": 0.936, "wspace": 0.168}
# the two kinds of axes of both panels (descriptions for panel_from)
_PLANE = dict(xlabel="x [m]", ylabel="y [m]", aspect="equal", grid=True)
_TIME = dict(xlabel="time t [s]", grid=True)


def _pose0(values) -> np.ndarray:
    return np.array([values["x0"], values["y0"], np.deg2rad(values["theta0_deg"])])


def steering_panel(backend: str = "auto", *, t_final: float = _T_FINAL):
    """Panel: start pose and gains; path with heading arrows and ``z1, z2, z3`` redrawn.

    Each update simulates the Cartesian closed loop
    (:func:`~.unicycle_sim.simulate_robot`).

    Parameters
    ----------
    backend : {"auto", "ipympl", "image"}
        How the figure is shown.
    t_final : float, optional
        Simulated time [s].

    Returns
    -------
    nlctrl_helpers.widgets.panels.Panel
        Artists: ``"path"`` (a :class:`~.robot_plots.PathArtists`
        whose ``line`` holds the path) and ``"z"`` (three lines).

    Examples
    --------
    >>> p = steering_panel(backend="image")
    >>> p.set(theta0_deg=90.0); p.ok
    True
    """
    t = np.linspace(0.0, t_final, 241)
    store = {}

    def draw(ax_p, ax_z):
        path = draw_path(ax_p, np.zeros((3, 2)), n_arrows=10, arrow_length=0.3)
        draw_goal(ax_p, size=0.5)
        lines = [ax_z.plot(t, 0 * t, label=lab)[0] for lab in ("$z_1$ [m]", "$z_2$", "$z_3$")]
        ax_z.axhline(0.0, color="gray", lw=0.8)
        ax_z.legend(loc="upper right")
        store["path"] = path
        return {"path": path.artists(), "z": lines}

    def update(values, artists):
        gains = {p.name: values[p.name] for p in GAIN_PARAMS}
        # picture accuracy (paths within 1 mm of a tight solve; a pixel is ~2 cm); parking
        # at 1 mm spares the solver the last decades of z1
        traj = simulate_robot(
            _pose0(values), t, gains, solver_options={"rtol": 1e-5, "atol": 1e-6}, park_radius=1e-3
        )
        if traj.ok:
            store["path"].update(traj.x)
            z = to_polar(traj.x)
            for line, zi in zip(artists["z"], z, strict=True):
                line.set_data(traj.t, zi)
        return traj

    return panel_from(
        [*START_PARAMS, *GAIN_PARAMS],
        draw,
        update,
        axes=[
            dict(
                _PLANE,
                xlim=(-_REACH, _REACH),
                ylim=(-_REACH, _REACH),
                title="path (arrows: heading)",
            ),
            dict(
                _TIME,
                xlim=(0, t_final),
                ylim=(-3.3, _REACH),
                ylabel="coordinate [m or rad]",
                title="polar coordinates (angles wrapped)",
            ),
        ],
        subplots=dict(width_ratios=[1.0, 1.3], gridspec_kw=_STEERING_GRID),
        title="Steering the robot to the goal",
        prompt="start in front of the goal facing it (x0 = 2, y0 = 0, theta0 = 180): it turns "
        "around; from (-2, 1) lower h to 0.1: it arrives before z2 has settled",
        backend=backend,
        figsize=(10.0, 4.2),
        layout=None,
    )


def limits_noise_panel(
    backend: str = "auto",
    *,
    pose0=(-2.0, 1.5, 0.0),
    t_final: float = 15.0,
    period: float = 0.1,
    n_runs: int = 5,
):
    """Panel: input limits (clip or scale) and measurement noise on a digital controller.

    Each update runs :func:`~.unicycle_sim.simulate_sampled_robot`
    for ``n_runs`` noise realisations; the status line reports the worst final
    distance and heading error.

    Parameters
    ----------
    backend : {"auto", "ipympl", "image"}
        How the figure is shown.
    pose0 : sequence of 3 floats, optional
        Start pose.
    t_final, period : float, optional
        Duration and sampling period [s].
    n_runs : int, optional
        Number of noise realisations drawn.

    Returns
    -------
    nlctrl_helpers.widgets.panels.Panel
        Artists: ``"paths"`` and ``"dist"`` (one line per realisation).

    Examples
    --------
    >>> p = limits_noise_panel(backend="image")
    >>> p.set(sigma=0.02); p.ok
    True
    """
    pose0 = np.asarray(pose0, dtype=float)
    n_steps = int(np.ceil(t_final / period - 1e-9)) + 1
    t = np.arange(n_steps) * period

    def draw(ax_p, ax_d):
        paths = [
            ax_p.plot([], [], lw=1.5 if j == 0 else 0.8, alpha=1.0 if j == 0 else 0.6)[0]
            for j in range(n_runs)
        ]
        draw_goal(ax_p, size=0.3)
        ax_p.plot([pose0[0]], [pose0[1]], "ko", ms=5)
        dist = [ax_d.plot(t, 1 + 0 * t, lw=1)[0] for _ in range(n_runs)]
        return {"paths": paths, "dist": dist}

    def update(values, artists):
        run = simulate_sampled_robot(
            pose0,
            t_final,
            period,
            saturation=values["limits"],
            v_max=values["v_max"],
            w_max=values["w_max"],
            position_noise=values["sigma"],
            park_radius=values["r_park"],
            n_runs=n_runs,
            seed=1,
        )
        for j in range(n_runs):
            artists["paths"][j].set_data(run.pose[0, j], run.pose[1, j])
            artists["dist"][j].set_data(run.t, np.maximum(np.hypot(*run.pose[:2, j]), 1e-6))
        dist, head = pose_error(run.pose[:, :, -1])
        return (
            f"worst final distance {dist.max():.3g} m, heading error {np.rad2deg(head.max()):.1f}"
            " deg"
        )

    return panel_from(
        [*LIMIT_PARAMS, *NOISE_PARAMS],
        draw,
        update,
        axes=[
            dict(
                _PLANE,
                xlim=(-2.8, 1.2),
                ylim=(-1.0, 2.0),
                adjustable="box",
                title=f"{n_runs} noise realisations",
            ),
            dict(
                _TIME,
                yscale="log",
                xlim=(0, t_final),
                ylim=(1e-4, 5.0),
                ylabel="distance to goal $z_1$ [m]",
                title="distance (log scale)",
                grid=dict(which="both", alpha=0.3),
            ),
        ],
        subplots=dict(gridspec_kw=_NOISE_GRID),
        choices={"limits": ["scale", "clip", "none"]},
        title=f"Input limits and measurement noise (digital controller, T = {period:g} s)",
        prompt="set sigma = 0.02 m: the robot twitches within about sigma of the goal; then set "
        "r_park = 0.08 m (4 sigma). Lower w_max to 0.3: 'clip' leaves the path, 'scale' is slower.",
        backend=backend,
        figsize=(10.0, 4.0),
        layout=None,
    )
