import numpy as np
import pytest
from matplotlib.figure import Figure

from nlctrl_helpers.core.simulation import iterate_map
from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
from nlctrl_helpers.course.nb07_visual_servoing.servo_panels import (
    gamma_panel,
    initial_pose,
    robustness_panel,
    servo_panel,
)
from nlctrl_helpers.course.nb07_visual_servoing.servo_plots import (
    plot_error_norms,
    plot_servo_run,
    sphere_paths,
)
from nlctrl_helpers.course.nb07_visual_servoing.servoing import (
    iterate_linear_model,
    linear_feature_model,
    simulate_servo,
    target_points,
)
from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import image_jacobian, project


def test_sphere_paths_are_unit_vectors_of_the_features():
    P = target_points(5)
    s, _ = project(P)
    paths = sphere_paths(s[:, None])
    assert paths.shape == (5, 3, 1)
    assert np.allclose(paths[:, :, 0].T, P / np.linalg.norm(P, axis=0))
    with pytest.raises(ValueError, match=r"s must have shape \(2N, K\)"):
        sphere_paths(np.zeros((3, 4)))


def test_servo_figure_holds_the_run_data():
    P = target_points(4)
    run = simulate_servo(P, initial_pose(1.25), gamma=0.5, n_steps=30)
    fig, artists = plot_servo_run(run, P)
    x, y, z = artists["camera_path"].get_data_3d()
    assert np.allclose(x[: run.n_steps + 1], run.c[0, : run.n_steps + 1])
    assert np.allclose(artists["error"].get_ydata()[: run.last + 1], run.error_norm[: run.last + 1])
    grew = np.flatnonzero(run.dV > 1e-12)
    assert grew.size > 0 and len(artists["increase"].get_xdata()) == grew.size
    assert len(artists["features"]) == 12
    fig.canvas.draw()  # draws without warnings


def test_error_norms_mark_escaped_runs():
    ax = Figure().add_subplot()
    ok = simulate_servo(target_points(4), initial_pose(0.2), n_steps=10)
    bad = simulate_servo(target_points(4), initial_pose(2.0), n_steps=30)
    lines = plot_error_norms(ax, [ok, bad], ["ok", "bad"])
    assert [line.get_label() for line in lines] == ["ok", "bad"]
    assert len(ax.lines) == 3  # the escaped run gets an end marker
    with pytest.raises(ValueError, match="same length"):
        plot_error_norms(ax, [ok], ["a", "b"])


def test_fast_linear_iteration_equals_the_symbolic_map():
    L = image_jacobian(*project(target_points(4)))
    e0 = np.linspace(-0.2, 0.3, 8)
    a = iterate_linear_model(L, e0, 0.7, 12)
    b = iterate_map(linear_feature_model(L), e0, 12, {"gamma": 0.7}).x
    assert np.allclose(a, b, atol=1e-12)
    c = iterate_linear_model(L, e0, 2.4, 200)
    assert np.isnan(c[0, -1]) and np.isfinite(c[0, 1])


def test_initial_pose_scale():
    assert Pose.identity().distance(initial_pose(0.0)) == (0.0, 0.0)
    dc, ang = Pose.identity().distance(initial_pose(2.0))
    assert np.isclose(dc, 2 * np.sqrt(0.29)) and np.isclose(ang, 2 * np.sqrt(0.77))
    far, _ = Pose.identity().distance(initial_pose(3.5))  # past the slider's 3: allowed
    assert np.isclose(far, 3.5 * np.sqrt(0.29))
    with pytest.raises(ValueError, match="pose_error must be finite"):
        initial_pose(float("nan"))


def test_gamma_panel_headless():
    panel = gamma_panel(backend="image")
    before = panel.artists["linear"].get_ydata().copy()
    panel.set(gamma=1.0, n_points=3)
    assert panel.ok, panel.status
    y = panel.artists["linear"].get_ydata()
    assert not np.allclose(before, y) and y[1] < 1e-20
    assert np.allclose(panel.artists["mark"].get_ydata(), [-1.0])
    panel.set(gamma=2.3)
    assert panel.ok and "linear model diverges" in panel.status and "escaped" in panel.status
    panel.close()


def test_linear_verdict_never_says_ok_while_v_grows():
    # gamma = 2.1, N = 3: |1 - gamma| = 1.1, V grows 1.1^80 ~ 2000-fold in 40 steps, no overflow
    panel = gamma_panel(backend="image")
    panel.set(gamma=2.1, n_points=3)
    V = panel.artists["linear"].get_ydata()
    assert np.isfinite(V[-1]) and V[-1] / V[0] > 1e3
    assert "linear model diverges" in panel.status and " ok" not in panel.status
    panel.set(gamma=2.0)  # |1 - gamma| = 1: V stays
    assert "linear model does not converge" in panel.status
    panel.set(gamma=0.5)
    assert "linear model converges" in panel.status
    panel.close()


def test_servo_panel_headless():
    panel = servo_panel(backend="image")
    assert panel.ok and "ran 60 steps" in panel.status
    before = panel.artists["error"].get_ydata().copy()
    panel.set(pose_error=1.25)
    assert panel.ok and "escaped" in panel.status
    assert not np.allclose(before, panel.artists["error"].get_ydata(), equal_nan=True)
    panel.set(rule="lookahead")
    assert panel.ok and "ran 60 steps" in panel.status
    panel.set(**{"speed limit": True, "dT": 0.04})
    run = panel.state["run"]
    assert np.nanmax(np.linalg.norm(run.u[:3], axis=0)) <= 0.5 + 1e-12
    panel.set(n_points=3, pose_error=0.75, **{"speed limit": False})
    assert panel.state["run"].position_error[-1] > 0.05
    x, _, _ = panel.artists["targets"].get_data_3d()
    assert len(x) == 3
    panel.close()


def test_robustness_panel_headless():
    panel = robustness_panel(backend="image")
    floor = panel.artists["floor"].get_ydata()[0]
    assert np.isclose(floor, np.sqrt(6 * 0.5 * 0.005**2 / 1.5))
    panel.set(range_scale=2.5, gamma=1.0)
    assert panel.ok and "OUTSIDE" in panel.status and "escaped" in panel.status
    panel.set(range_scale=1.0, noise=0.0, gamma=0.5)
    assert panel.ok and "inside" in panel.status
    assert panel.artists["error"].get_ydata()[-1] < 1e-6
    panel.close()
