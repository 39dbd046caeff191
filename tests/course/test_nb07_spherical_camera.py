import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose, so3_exp
from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import (
    bearings,
    condition_number,
    feature_error,
    finite_difference_jacobian,
    image_jacobian,
    jacobian_partitions,
    points_from_features,
    project,
    wrap_angle,
)


def _random_points(rng, n, colat=(0.1, np.pi - 0.1)):
    th = rng.uniform(*colat, size=n)
    ph = rng.uniform(-np.pi, np.pi, size=n)
    r = rng.uniform(0.3, 4.0, size=n)
    return r * np.vstack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])


def test_projection_angles_and_ranges():
    s, r = project([[1.0, 0.0, 0.0, -1.0], [0.0, 2.0, 0.0, -1e-14], [1.0, 0.0, -3.0, 0.0]])
    assert np.allclose(s[0::2], [np.pi / 4, np.pi / 2, np.pi, np.pi / 2])
    assert np.allclose(s[1::2][:3], [0.0, np.pi / 2, 0.0])
    assert -np.pi < s[7] <= np.pi and np.isclose(abs(s[7]), np.pi)  # just below the cut
    assert np.allclose(r, [np.sqrt(2), 2.0, 3.0, 1.0])
    s, _ = project([[-1.0], [0.0], [0.0]])
    assert s[1] == np.pi  # atan2(0, -1) = pi, never -pi


def test_round_trip_through_the_sphere():
    rng = np.random.default_rng(0)
    P = _random_points(rng, 20)
    s, r = project(P)
    assert np.allclose(np.linalg.norm(bearings(s), axis=0), 1.0)
    assert np.allclose(points_from_features(s, r), P)


def test_image_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(10):
        P = _random_points(rng, 5)
        s, r = project(P)
        fd = finite_difference_jacobian(P, h=1e-6)
        worst = max(worst, np.max(np.abs(fd - image_jacobian(s, r))))
    assert worst < 1e-6


def test_finite_differences_of_a_moved_camera():
    # same check from a general pose: points given in the world, camera rotated and shifted
    rng = np.random.default_rng(2)
    pose = Pose(so3_exp([0.3, -0.5, 0.2]), [0.1, 0.2, -0.3])
    Pw = pose.R @ _random_points(rng, 4, colat=(0.3, 2.5)) + pose.c[:, None]
    s, r = project(pose.to_camera(Pw))
    h = 1e-6
    L = image_jacobian(s, r)
    for j in range(6):
        du = np.zeros(6)
        du[j] = h
        sp_, _ = project(pose.step(du, 1.0).to_camera(Pw))
        sm_, _ = project(pose.step(-du, 1.0).to_camera(Pw))
        diff = feature_error(sp_, sm_) / (2 * h)
        assert np.allclose(diff, L[:, j], atol=1e-6)


def test_opposite_convention_flips_every_sign():
    # if u were the velocity of the target relative to the camera, the Jacobian would be -L:
    # a convention difference, not an error of the notes
    rng = np.random.default_rng(3)
    P = _random_points(rng, 3)
    s, r = project(P)
    h = 1e-6
    cols = []
    for j in range(6):
        du = np.zeros(6)
        du[j] = h
        moved = [Pose.identity().step(-sign * du, 1.0).to_camera(P) for sign in (1, -1)]
        # a target moving with twist du == a camera moving with -du
        cols.append(feature_error(project(moved[0])[0], project(moved[1])[0]) / (2 * h))
    assert np.allclose(np.column_stack(cols), -image_jacobian(s, r), atol=1e-6)


def _sympy_point_jacobian():
    """``[L_a, L_b]`` of one point by sympy, as a function of its camera coordinates.

    The route differs from notebook 07's (which differentiates ``P = r p(s)``): here the two
    angles of ``P = (x, y, z)`` are differentiated directly along ``dP/dt = -v - w x P``.
    """
    x, y, z = sp.symbols("x y z", real=True)
    v = sp.Matrix(sp.symbols("v1:4", real=True))
    w = sp.Matrix(sp.symbols("w1:4", real=True))
    P = sp.Matrix([x, y, z])
    angles = sp.Matrix([sp.acos(z / P.norm()), sp.atan2(y, x)])
    L = (angles.jacobian(P) * (-v - w.cross(P))).jacobian([*v, *w])
    return sp.lambdify((x, y, z), L, "numpy")


def test_closed_form_jacobian_equals_the_sympy_derivation():
    derived = _sympy_point_jacobian()
    P = _random_points(np.random.default_rng(5), 25)
    s, r = project(P)
    L = image_jacobian(s, r)
    for i in range(P.shape[1]):
        expected = np.array(derived(*P[:, i]), dtype=float)
        assert np.allclose(L[2 * i : 2 * i + 2], expected, rtol=1e-12, atol=1e-12)
    La, Lb = jacobian_partitions(s[0], s[1], r[0])
    assert np.allclose(np.hstack([La, Lb]), np.array(derived(*P[:, 0]), dtype=float))


def test_conditioning_blows_up_like_one_over_sin_near_the_pole():
    conds = []
    for th in (1e-2, 1e-3, 1e-4):
        conds.append(condition_number(np.hstack(jacobian_partitions(th, 0.3, 1.0))))
    assert np.allclose(np.array(conds[:-1]) / np.array(conds[1:]), 0.1, rtol=1e-2)
    # the longitude row carries the 1/sin(s1) growth
    La, Lb = jacobian_partitions(1e-3, 0.3, 1.0)
    assert np.isclose(np.linalg.norm(np.hstack([La, Lb])[1]), np.sqrt(2) / np.sin(1e-3), rtol=1e-3)


def test_wrap_angle_is_half_open():
    a = np.array([np.pi, -np.pi, 3.0, -3.0, 4.0, -4.0, 7.0, 0.0])
    w = wrap_angle(a)
    assert np.all((w > -np.pi) & (w <= np.pi))
    assert np.allclose(np.cos(w), np.cos(a)) and np.allclose(np.sin(w), np.sin(a), atol=1e-12)
    assert w[0] == np.pi and w[1] == np.pi


def test_feature_error_wraps_longitudes_only():
    e = feature_error([3.0, 3.1, 0.2, -3.1], [0.1, -3.1, 0.1, 3.1])
    assert np.allclose(e, [2.9, 6.2 - 2 * np.pi, 0.1, 2 * np.pi - 6.2])
    raw = feature_error([3.0, 3.1], [0.1, -3.1], wrap=False)
    assert np.allclose(raw, [2.9, 6.2])


def test_stacked_rows_belong_to_their_point():
    rng = np.random.default_rng(4)
    P = _random_points(rng, 3)
    s, r = project(P)
    L = image_jacobian(s, r)
    for i in range(3):
        La, Lb = jacobian_partitions(s[2 * i], s[2 * i + 1], r[i])
        assert np.allclose(L[2 * i : 2 * i + 2], np.hstack([La, Lb]))


def test_bad_input_raises_clear_errors():
    with pytest.raises(ValueError, match=r"points_cam\[:, 1\] is at the camera centre"):
        project([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    with pytest.raises(ValueError, match=r"points_cam must have shape \(3, N\)"):
        project(np.zeros((3, 0)))
    with pytest.raises(ValueError, match=r"points_cam must have shape \(3, N\)"):
        project(np.ones((2, 3)))
    with pytest.raises(ValueError, match=r"s must have shape \(2N,\)"):
        image_jacobian([0.1, 0.2, 0.3], [1.0])
    with pytest.raises(ValueError, match=r"r must have shape \(2,\)"):
        image_jacobian([0.5, 0.2, 0.6, 0.1], [1.0])
    with pytest.raises(ValueError, match=r"r\[0\] \(range of point 0\) must be > 0"):
        image_jacobian([0.5, 0.2], [0.0])
    with pytest.raises(ValueError, match="on a pole of the sphere"):
        image_jacobian([np.pi, 0.2], [1.0])
    with pytest.raises(ValueError, match=r"colatitude must be in \(0, 3.14159\)"):
        jacobian_partitions(-0.1, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"s_star must have shape \(4,\)"):
        feature_error([0.1, 0.2, 0.3, 0.4], [0.1, 0.2])
    with pytest.raises(ValueError, match=r"r must be > 0"):
        points_from_features([0.5, 0.1], [-1.0])
    with pytest.raises(ValueError, match=r"h must be in \(0, inf\)"):
        finite_difference_jacobian(np.ones((3, 1)), h=0.0)
    assert condition_number(np.zeros((2, 6))) == np.inf
