"""Live-tuning panels of the visual-servoing notebook (notes 4.6.4).

* :func:`gamma_panel`: the gain of the linearised feature model against the true camera;
* :func:`servo_panel`: the closed loop with the true camera (gain, sample period, number of
  points, initial pose error, fixed gain or the look-ahead gain, speed limit);
* :func:`robustness_panel`: feature noise and a wrong range estimate in the Jacobian.

A run that escapes is still drawn up to the step where it ended, and the status line says
why; the panel never shows a silent NaN.

Examples
--------
>>> panel = gamma_panel(backend="image")
>>> panel.set(gamma=1.0); panel.ok
True
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from nlctrl_helpers.core.systems import Parameter
from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
from nlctrl_helpers.course.nb07_visual_servoing.servo_plots import light_log_axis
from nlctrl_helpers.course.nb07_visual_servoing.servoing import (
    iterate_linear_model,
    noise_floor,
    simulate_servo,
    stable_gamma_limit,
    target_points,
)
from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import (
    feature_error,
    image_jacobian,
    project,
)
from nlctrl_helpers.widgets.builder import panel_from

__all__ = ["initial_pose", "gamma_panel", "servo_panel", "robustness_panel", "PANEL_PARAMETERS"]

#: direction of the initial pose error at scale 1: translation (m) and rotation vector (rad)
POSE_ERROR_DIRECTION = (np.array([0.3, -0.2, -0.4]), np.array([0.2, -0.3, 0.8]))

#: slider metadata shared by the panels
PANEL_PARAMETERS = {
    "gamma": Parameter("gamma", 0.5, 0.05, 2.5, 0.05, description="gain (the lemma needs < 2)"),
    "dT": Parameter("dT", 0.1, 0.02, 0.5, 0.02, description="sample period", unit="s"),
    "n_points": Parameter("n_points", 4, 3, 8, 1, description="number of points N"),
    "pose_error": Parameter(
        "pose_error", 0.5, 0.0, 3.0, 0.05, description="initial pose error (scale)"
    ),
    "noise": Parameter(
        "noise", 0.005, 0.0, 0.02, 0.001, description="feature noise std", unit="rad"
    ),
    "range_scale": Parameter(
        "range_scale", 1.0, 0.3, 3.0, 0.05, description="range estimate / true range"
    ),
}


def initial_pose(scale: float) -> Pose:
    """Return the panels' initial camera pose: the reference pose moved by ``scale``.

    Scale 1 moves the camera by 0.54 m and turns it by 0.88 rad (mostly about its optical
    axis); scale 0 is the reference pose.

    Examples
    --------
    >>> [round(x, 3) for x in Pose.identity().distance(initial_pose(1.0))]
    [0.539, 0.877]
    """
    scale = PANEL_PARAMETERS["pose_error"].validate(scale)
    t, w = POSE_ERROR_DIRECTION
    return Pose.identity().moved(scale * t, scale * w)


@lru_cache(maxsize=16)
def _reference(n_points: int):
    P = target_points(n_points)
    s_star, r_star = project(P)
    return P, s_star, image_jacobian(s_star, r_star)


def _note(run) -> str:
    if run.ok:
        return (
            f"ran {run.n_steps} steps: |e| = {run.final_error:.2g} rad, camera "
            f"{run.position_error[-1]:.2g} m / {np.degrees(run.rotation_error[-1]):.2g} deg "
            "from the reference pose"
        )
    return f"{run.status}: {run.message} (drawn up to there)"


def _steps_axes(n_steps: int, ylabel: str, ylim, title: str, **more) -> dict:
    """Describe a log-scaled axes over the steps ``0 .. n_steps`` for ``panel_from``.

    The limits are fixed, so every update is a blit.
    """
    xlim = (-0.05 * n_steps, 1.05 * n_steps)
    return dict(yscale="log", xlabel="step k", ylabel=ylabel, xlim=xlim, ylim=ylim, title=title,
                **more)  # fmt: skip


def _linear_verdict(V) -> str:
    """Say whether ``V`` of the linear model fell or grew over the run (for the status line).

    Examples
    --------
    >>> _linear_verdict(np.array([1.0, 0.5, 0.25]))
    'linear model converges (V_end / V_0 = 0.25)'
    >>> _linear_verdict(np.array([1.0, 3.0, np.nan]))
    'linear model diverges (V overflowed)'
    """
    if not np.isfinite(V[-1]):
        return "linear model diverges (V overflowed)"
    ratio = V[-1] / V[0] if V[0] > 0 else 1.0
    if np.isclose(ratio, 1.0, rtol=1e-9, atol=0.0):
        word = "does not converge"
    else:
        word = "diverges" if ratio > 1.0 else "converges"
    return f"linear model {word} (V_end / V_0 = {ratio:.3g})"


def gamma_panel(backend: str = "auto"):
    """Panel: ``V_k`` of the linear feature model and of the true camera, against ``gamma``.

    Examples
    --------
    >>> p = gamma_panel(backend="image")
    >>> p.set(gamma=2.3); p.ok, "linear model diverges" in p.status
    (True, True)
    """
    n_steps = 40
    steps = np.arange(n_steps + 1, dtype=float)
    grid = np.linspace(0.0, 2.5, 251)

    def draw(ax_v, ax_g):
        (lin,) = ax_v.plot(steps, np.ones_like(steps), "C0o-", ms=3, label="linear model")
        (true,) = ax_v.plot(steps, np.ones_like(steps), "C1.-", label="true camera")
        light_log_axis(ax_v)
        ax_v.legend(loc="lower left")
        ax_g.plot(grid, -grid * (2 - grid), "k-", lw=1)
        ax_g.axhline(0, color="0.6", lw=0.8)
        ax_g.axvspan(2.0, 2.5, color="C3", alpha=0.1)
        (mark,) = ax_g.plot([0.5], [-0.75], "C3o", ms=8)
        return {"linear": lin, "true": true, "mark": mark}

    def update(values, artists):
        gamma, n = values["gamma"], int(round(values["n_points"]))
        P, s_star, L_star = _reference(n)
        pose0 = initial_pose(0.3)
        s0, _ = project(pose0.to_camera(P))
        e = iterate_linear_model(L_star, feature_error(s0, s_star), gamma, n_steps)
        V_lin = np.sum(e**2, axis=0)
        artists["linear"].set_data(steps, np.maximum(V_lin, 1e-30))
        run = simulate_servo(P, pose0, gamma=gamma, n_steps=n_steps, allow_unstable=True)
        artists["true"].set_data(steps, np.maximum(run.V, 1e-30))
        artists["mark"].set_data([gamma], [-gamma * (2 - gamma)])
        return f"{_linear_verdict(V_lin)}; true camera: {_note(run)}"

    return panel_from(
        [PANEL_PARAMETERS["gamma"], PANEL_PARAMETERS["n_points"]],
        draw,
        update,
        axes=[
            _steps_axes(
                n_steps,
                "V_k = e'e [rad^2]",
                (1e-20, 1e4),
                "V along the loop (initial pose error scale 0.3)",
            ),  # fmt: skip
            dict(  # fixed limits: the gamma slider's range with margins
                xlabel="gamma",
                ylabel="Delta V / |Pi e|^2 = -gamma (2 - gamma)",
                title="the lemma's decrease per step",
                xlim=(-0.125, 2.625),
                ylim=(-1.2, 1.4),
            ),
        ],
        subplots=dict(width_ratios=(1.6, 1)),
        title="The gain gamma: linear feature model vs the true camera",
        prompt="with N = 3 set gamma = 1 (one step in the linear model); at 1.8 the true camera "
        "already runs away, past 2 (2.1) the linear model diverges too; with N = 4 the true "
        "camera still converges at 1.9.",
        backend=backend,
        figsize=(10, 3.6),
    )


def servo_panel(backend: str = "auto"):
    """Panel: closed loop with the true camera (path, features on the sphere, error norm).

    Examples
    --------
    >>> p = servo_panel(backend="image")
    >>> p.set(pose_error=1.25); p.ok, "escaped" in p.status
    (True, True)
    >>> p.set(rule="lookahead"); "ran 60 steps" in p.status
    True
    """
    from nlctrl_helpers.course.nb07_visual_servoing.servo_plots import plot_servo_run

    n_steps = 60
    state = {}

    def run_for(values):
        n = int(round(values["n_points"]))
        limits = {"max_speed": 0.5, "max_rate": 1.0} if values["speed limit"] else {}
        P = target_points(n)
        run = simulate_servo(
            P,
            initial_pose(values["pose_error"]),
            gamma=values["gamma"],
            dT=values["dT"],
            n_steps=n_steps,
            gamma_rule=values["rule"],
            allow_unstable=True,
            **limits,
        )
        return P, run

    def draw(fig):
        P = target_points(4)  # a one-step run to create the artists; update fills them in
        run = simulate_servo(P, initial_pose(0.5), n_steps=1)
        _, artists = plot_servo_run(run, P, fig=fig, max_points=8)
        artists["error"].axes.set_xlim(0, n_steps)
        state["artists"] = artists
        return artists

    def update(values, artists):
        from nlctrl_helpers.course.nb07_visual_servoing.servo_plots import update_servo_artists

        P, run = run_for(values)
        artists["targets"].set_data_3d(P[0], P[1], P[2])
        update_servo_artists(artists, run)
        state["run"] = run
        speed = np.nanmax(np.linalg.norm(run.u[:3], axis=0)) if run.n_steps else 0.0
        return f"{_note(run)}; peak |v| = {speed:.2g} m/s, {run.n_steps * run.dT:.3g} s"

    panel = panel_from(
        [PANEL_PARAMETERS[k] for k in ("gamma", "dT", "n_points", "pose_error")],
        draw,
        update,
        axes=None,  # plot_servo_run makes them
        choices={"rule": ["fixed", "lookahead"], "speed limit": False},
        title="Visual servoing with the true camera",
        prompt="raise pose_error to 1.25: the fixed gain fails (red triangles: V grew); switch "
        "the rule to lookahead; change dT with and without the speed limit.",
        backend=backend,
        figsize=(11, 3.8),
    )
    panel.state = state
    return panel


def robustness_panel(backend: str = "auto"):
    """Panel: feature noise and a wrong range estimate, against the linear predictions.

    Examples
    --------
    >>> p = robustness_panel(backend="image")
    >>> p.set(range_scale=2.5, gamma=1.0); p.ok, "escaped" in p.status
    (True, True)
    """
    n_steps = 120
    steps = np.arange(n_steps + 1, dtype=float)

    def draw(ax):
        (err,) = ax.plot(steps, np.ones_like(steps), "C0.-", ms=3, label="|e_k| (true)")
        (floor,) = ax.plot(
            steps[[0, -1]],
            [1e-3, 1e-3],
            "k--",
            label="predicted noise floor sqrt(6 gamma sigma^2/(2-gamma))",
        )
        light_log_axis(ax)
        return {"error": err, "floor": floor}

    def update(values, artists):
        gamma = min(values["gamma"], 1.95)
        sigma, kappa = values["noise"], values["range_scale"]
        run = simulate_servo(
            target_points(4),
            initial_pose(values["pose_error"]),
            gamma=gamma,
            n_steps=n_steps,
            noise_std=sigma,
            range_scale=kappa,
            seed=1,
        )
        artists["error"].set_data(steps, np.maximum(run.error_norm, 1e-16))
        level = np.sqrt(noise_floor(gamma, sigma)) if sigma > 0 else 1e-16
        artists["floor"].set_data(steps[[0, -1]], [level, level])
        limit = stable_gamma_limit(kappa)
        verdict = "inside" if gamma < limit else "OUTSIDE"
        return (
            f"gamma = {gamma:g} is {verdict} the linear stable range (0, {limit:.3g}); {_note(run)}"
        )

    return panel_from(
        [
            Parameter("gamma", 0.5, 0.05, 1.95, 0.05, description="gain"),
            PANEL_PARAMETERS["noise"],
            PANEL_PARAMETERS["range_scale"],
            Parameter("pose_error", 0.3, 0.0, 1.5, 0.05, description="initial pose error"),
        ],
        draw,
        update,
        axes=[
            _steps_axes(
                n_steps,
                "|e_k| [rad]",
                (1e-6, 20),
                "4 points, noisy features, ranges misestimated by a factor",
                legend=dict(loc="upper right", fontsize=8),
            )
        ],
        title="Past the notes: noise and a wrong range estimate",
        prompt="raise gamma with noise on: the floor rises like gamma/(2-gamma); set range_scale "
        "to 2 and find the largest gamma that still converges (compare 2/range_scale).",
        backend=backend,
        figsize=(8, 3.6),
    )
