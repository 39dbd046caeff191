import numpy as np
import pytest
from matplotlib.figure import Figure

from nlctrl_helpers.course.nb06_wheeled_robot.robot_plots import (
    arrow_points,
    draw_path,
    plot_coordinates,
    plot_paths,
    robot_animation,
    robot_outline,
)


def test_arrow_points_are_evenly_spaced_in_arc_length():
    t = np.linspace(0, 1, 2001)
    # a quarter circle of radius 2 traversed ever more slowly
    a = 0.5 * np.pi * np.sqrt(t)
    pose = np.vstack([2 * np.cos(a), 2 * np.sin(a), a + np.pi / 2])
    pts = arrow_points(pose, 5)
    angles = np.arctan2(pts[1], pts[0])
    assert np.allclose(np.diff(angles), np.pi / 10, atol=1e-4)
    assert np.allclose(pts[2], angles + np.pi / 2, atol=1e-4)


def test_arrow_points_of_a_standing_robot_and_nan_columns():
    pose = np.array([[1.0, 1.0, np.nan], [2.0, 2.0, np.nan], [0.5, 0.5, np.nan]])
    assert np.allclose(arrow_points(pose, 3), [[1.0] * 3, [2.0] * 3, [0.5] * 3])
    with pytest.raises(ValueError, match="n_arrows"):
        arrow_points(pose, 0)


def test_path_artists_update_in_place():
    fig = Figure()
    ax = fig.add_subplot()
    art = draw_path(ax, np.zeros((3, 2)), n_arrows=4, arrow_length=0.5)
    pose = np.vstack([np.linspace(2, 0, 50), np.zeros(50), np.full(50, np.pi)])
    art.update(pose)
    assert np.allclose(art.line.get_xdata(), pose[0])
    assert np.allclose(art.arrows.U, -0.5) and np.allclose(art.arrows.V, 0.0, atol=1e-12)
    assert np.allclose(art.arrows.get_offsets()[:, 0], [2.0, 1.5, 1.0, 0.5])
    assert len(art.artists()) == 3


def test_plot_paths_and_errors():
    poses = np.zeros((3, 3, 10))
    poses[0] = np.linspace(1, 0, 10)
    fig, ax, paths = plot_paths(poses, labels=["a", "b", "c"])
    assert len(paths) == 3 and ax.get_legend() is not None
    with pytest.raises(ValueError, match="labels must have one entry per path"):
        plot_paths(poses, labels=["a"])
    with pytest.raises(ValueError, match=r"shape \(3, N\)"):
        plot_paths([np.zeros((2, 5))])


def test_plot_coordinates_shape_check():
    fig = Figure()
    ax = fig.add_subplot()
    with pytest.raises(ValueError, match=r"z must have shape \(3, 2\)"):
        plot_coordinates(ax, [0.0, 1.0], np.zeros((3, 3)))


def test_robot_outline_rotates_with_the_heading():
    nose = robot_outline([1.0, 2.0, np.pi / 2], 0.5)[0]
    assert np.allclose(nose, [1.0, 2.5])


def test_animation_is_html_with_the_requested_frames():
    t = np.linspace(0, 3, 31)
    pose = np.vstack([np.exp(-t), 0 * t, 0 * t])
    html = robot_animation(t, pose, n_frames=4).data
    assert "<script" in html
    assert html.count("data:image/png;base64") == 4
    with pytest.raises(ValueError, match="n_frames"):
        robot_animation(t, pose, n_frames=1)
