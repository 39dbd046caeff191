import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import (
    Pose,
    rotation_angle,
    se3_exp,
    skew,
    so3_exp,
)


def _twist_matrix(u):
    T = np.zeros((4, 4))
    T[:3, :3] = skew(u[3:])
    T[:3, 3] = u[:3]
    return T


@pytest.mark.parametrize("scale", [1e-9, 1e-4, 0.3, 2.0, 3.1])
def test_se3_exp_matches_the_matrix_exponential(scale):
    rng = np.random.default_rng(int(scale * 1e3) % 97)
    u = rng.normal(size=6)
    u[3:] *= scale / np.linalg.norm(u[3:])
    dT = 0.7
    dR, dt = se3_exp(u, dT)
    E = expm(dT * _twist_matrix(u))
    assert np.allclose(dR, E[:3, :3], atol=1e-13)
    assert np.allclose(dt, E[:3, 3], atol=1e-13)


def test_so3_exp_matches_scipy_rotation():
    rng = np.random.default_rng(0)
    for _ in range(20):
        w = rng.normal(size=3)
        assert np.allclose(so3_exp(w), Rotation.from_rotvec(w).as_matrix(), atol=1e-13)
    assert np.allclose(so3_exp([1e-12, 0, 0]), np.eye(3))


def test_points_move_as_minus_v_minus_w_cross_p():
    # the velocity convention: twist in the camera frame, points fixed in the world
    rng = np.random.default_rng(1)
    pose = Pose(so3_exp(rng.normal(size=3)), rng.normal(size=3))
    Pw = rng.normal(size=(3, 5))
    u = rng.normal(size=6)
    h = 1e-6
    rate = (pose.step(u, h).to_camera(Pw) - pose.step(-u, h).to_camera(Pw)) / (2 * h)
    Pc = pose.to_camera(Pw)
    expected = -u[:3, None] - np.cross(u[3:], Pc.T).T
    assert np.allclose(rate, expected, atol=1e-7)


def test_steps_compose_and_stay_rotations():
    u = np.array([0.2, -0.1, 0.3, 0.4, -0.7, 1.1])
    a = Pose.identity().step(u, 0.2).step(u, 0.3)
    b = Pose.identity().step(u, 0.5)
    assert np.allclose(a.R, b.R) and np.allclose(a.c, b.c)
    p = Pose.identity()
    for _ in range(500):
        p = p.step(u, 0.05)
    assert np.allclose(p.R.T @ p.R, np.eye(3), atol=1e-12)


def test_moved_and_distance():
    p = Pose.identity().moved([0.3, 0.0, -0.4], [0.0, 0.0, 0.5])
    dc, ang = Pose.identity().distance(p)
    assert np.isclose(dc, 0.5) and np.isclose(ang, 0.5)
    assert np.isclose(rotation_angle(so3_exp([0.0, 3.0, 0.0])), 3.0)


def test_bad_input_raises_clear_errors():
    with pytest.raises(ValueError, match="R must be a rotation matrix"):
        Pose(np.diag([1.0, 1.0, -1.0]), np.zeros(3))
    with pytest.raises(ValueError, match=r"c must have shape \(3,\)"):
        Pose(np.eye(3), np.zeros(2))
    with pytest.raises(ValueError, match=r"points_world must have shape \(3, N\)"):
        Pose.identity().to_camera(np.zeros((2, 4)))
    with pytest.raises(ValueError, match=r"dT must be in \(0, inf\)"):
        Pose.identity().step(np.zeros(6), -0.1)
    with pytest.raises(ValueError, match=r"twist must have shape \(6,\)"):
        se3_exp(np.zeros(5), 0.1)
    with pytest.raises(ValueError, match="other must be a Pose"):
        Pose.identity().distance("origin")
