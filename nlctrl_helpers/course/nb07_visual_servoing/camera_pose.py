"""Camera pose and its motion under a constant twist (the exponential map of SE(3)).

Convention used by the visual-servoing notebook (``07_visual_servoing``):

* a pose is ``(R, c)``: ``R`` is the world-from-camera rotation (its columns are the camera
  axes written in world coordinates) and ``c`` the camera centre in world coordinates, so a
  world point ``P_w`` has camera coordinates ``P_c = R' (P_w - c)``;
* the control is the camera **twist** ``u = (v, w)`` written **in the camera frame**
  (``v`` linear velocity in m/s, ``w`` angular velocity in rad/s), while the observed points
  are fixed in the world. Then ``dR/dt = R [w]x`` and ``dc/dt = R v``, and a point seen from
  the camera moves as ``dP_c/dt = -v - w x P_c``.

Over one sample period the twist is held constant (zero-order hold), so the new pose is
exactly ``T[k+1] = T[k] exp(dT [u])`` with the closed-form exponential :func:`se3_exp`.

Examples
--------
>>> import numpy as np
>>> pose = Pose.identity().step([0.0, 0.0, 1.0, 0.0, 0.0, 0.0], 0.5)  # 0.5 m along z
>>> pose.c.tolist()
[0.0, 0.0, 0.5]
>>> pose.to_camera(np.array([[0.0], [0.0], [2.0]])).ravel().tolist()
[0.0, 0.0, 1.5]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._validate import finite_array, positive

__all__ = ["Pose", "se3_exp", "so3_exp", "skew", "rotation_angle"]


def skew(w) -> np.ndarray:
    """Return the 3x3 matrix ``[w]x`` with ``[w]x p = w x p``.

    Examples
    --------
    >>> skew([0.0, 0.0, 1.0]) @ np.array([1.0, 0.0, 0.0])
    array([0., 1., 0.])
    """
    w = finite_array(w, "w", shape=(3,))
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def so3_exp(rotvec) -> np.ndarray:
    """Rotation matrix ``exp([rotvec]x)`` (Rodrigues' formula).

    Parameters
    ----------
    rotvec : array_like, shape (3,)
        Rotation vector: axis times angle in rad.

    Returns
    -------
    numpy.ndarray, shape (3, 3)

    Examples
    --------
    >>> np.round(so3_exp([0.0, 0.0, np.pi / 2]) @ [1.0, 0.0, 0.0], 12).tolist()
    [0.0, 1.0, 0.0]
    """
    w = finite_array(rotvec, "rotvec", shape=(3,))
    theta = float(np.linalg.norm(w))
    W = skew(w)
    if theta < 1e-8:  # series: sin(t)/t ~ 1 - t^2/6, (1 - cos t)/t^2 ~ 1/2 - t^2/24
        a, b = 1.0 - theta**2 / 6.0, 0.5 - theta**2 / 24.0
    else:
        a, b = np.sin(theta) / theta, (1.0 - np.cos(theta)) / theta**2
    return np.eye(3) + a * W + b * (W @ W)


def se3_exp(twist, dT: float) -> tuple[np.ndarray, np.ndarray]:
    """Relative motion ``(dR, dt)`` after holding the body twist ``u = (v, w)`` for ``dT``.

    The pose update is ``R[k+1] = R[k] dR`` and ``c[k+1] = c[k] + R[k] dt``: the closed form
    of the 4x4 matrix exponential ``expm(dT * [[ [w]x, v ], [0, 0]])``.

    Parameters
    ----------
    twist : array_like, shape (6,)
        ``(v, w)`` in the camera frame (m/s, rad/s).
    dT : float
        Hold time in s, ``> 0``.

    Returns
    -------
    dR : numpy.ndarray, shape (3, 3)
    dt : numpy.ndarray, shape (3,)

    Examples
    --------
    >>> dR, dt = se3_exp([1.0, 0.0, 0.0, 0.0, 0.0, np.pi], 1.0)  # half a turn while moving
    >>> np.round(dt, 5).tolist()  # a half circle of radius 1/pi: end point at 2/pi
    [0.0, 0.63662, 0.0]
    """
    twist = finite_array(twist, "twist", shape=(6,))
    dT = positive(dT, "dT")
    return _se3_exp(twist * dT)


def _se3_exp(xi) -> tuple[np.ndarray, np.ndarray]:
    """``(dR, dt)`` of the twist-times-time ``xi = (v, w) dT`` (no validation).

    Written out in scalars: it runs once per step of a servoing loop, where a dozen small numpy
    operations would cost more than the arithmetic.
    """
    v0, v1, v2, w0, w1, w2 = (float(x) for x in xi)
    xx, yy, zz = w0 * w0, w1 * w1, w2 * w2
    th2 = xx + yy + zz
    theta = math.sqrt(th2)
    if theta < 1e-6:  # series expansions of the three coefficients
        a, b, c = 1.0 - th2 / 6.0, 0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0
    else:
        sin = math.sin(theta)
        a = sin / theta
        b = (1.0 - math.cos(theta)) / th2
        c = (theta - sin) / (th2 * theta)
    xy, xz, yz = w0 * w1, w0 * w2, w1 * w2
    dR = np.array(
        [
            [1.0 - b * (yy + zz), b * xy - a * w2, b * xz + a * w1],
            [b * xy + a * w2, 1.0 - b * (xx + zz), b * yz - a * w0],
            [b * xz - a * w1, b * yz + a * w0, 1.0 - b * (xx + yy)],
        ]
    )
    wv = w0 * v0 + w1 * v1 + w2 * v2
    cx, cy, cz = w1 * v2 - w2 * v1, w2 * v0 - w0 * v2, w0 * v1 - w1 * v0  # w x v
    dt = np.array(
        [
            v0 + b * cx + c * (w0 * wv - th2 * v0),  # W^2 v = w (w'v) - |w|^2 v
            v1 + b * cy + c * (w1 * wv - th2 * v1),
            v2 + b * cz + c * (w2 * wv - th2 * v2),
        ]
    )
    return dR, dt


def rotation_angle(R) -> float:
    """Angle in rad of the rotation matrix ``R``, in ``[0, pi]``.

    Examples
    --------
    >>> round(rotation_angle(so3_exp([0.3, 0.0, 0.4])), 12)
    0.5
    """
    R = finite_array(R, "R", shape=(3, 3))
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


@dataclass(frozen=True)
class Pose:
    """Camera pose: world-from-camera rotation ``R`` and camera centre ``c``.

    Parameters
    ----------
    R : array_like, shape (3, 3)
        Rotation matrix (orthonormal, determinant +1); columns are the camera axes in world
        coordinates. The camera's optical axis is its z axis (the pole of the sphere).
    c : array_like, shape (3,)
        Camera centre in world coordinates, m.

    Examples
    --------
    >>> Pose(np.eye(3), [0.0, 0.0, -1.0]).to_camera(np.zeros((3, 1))).ravel().tolist()
    [0.0, 0.0, 1.0]
    >>> Pose(2 * np.eye(3), [0.0, 0.0, 0.0])
    Traceback (most recent call last):
    ...
    ValueError: R must be a rotation matrix (R'R = I, det R = +1), got deviation 7
    """

    R: np.ndarray
    c: np.ndarray

    def __post_init__(self):
        R = finite_array(self.R, "R", shape=(3, 3))
        dev = max(np.abs(R.T @ R - np.eye(3)).max(), abs(np.linalg.det(R) - 1.0))
        if dev > 1e-6:
            raise ValueError(
                f"R must be a rotation matrix (R'R = I, det R = +1), got deviation {dev:.3g}"
            )
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "c", finite_array(self.c, "c", shape=(3,)))

    @classmethod
    def identity(cls) -> Pose:
        """Return the camera at the world origin, axes aligned with the world axes.

        Examples
        --------
        >>> Pose.identity().c.tolist()
        [0.0, 0.0, 0.0]
        """
        return cls(np.eye(3), np.zeros(3))

    def to_camera(self, points_world) -> np.ndarray:
        """Camera coordinates ``R' (P_w - c)`` of world points of shape ``(3, N)``.

        Examples
        --------
        >>> Pose(np.eye(3), [1.0, 0.0, 0.0]).to_camera([[1.0], [0.0], [2.0]]).ravel().tolist()
        [0.0, 0.0, 2.0]
        """
        P = finite_array(points_world, "points_world", ndim=2)
        if P.shape[0] != 3:
            raise ValueError(f"points_world must have shape (3, N), got {P.shape}")
        return self.R.T @ (P - self.c[:, None])

    def step(self, twist, dT: float) -> Pose:
        """Pose after holding the camera-frame twist ``(v, w)`` for ``dT`` seconds.

        Examples
        --------
        >>> p = Pose.identity().step([0.0, 0.0, 0.0, 0.0, 0.0, np.pi / 2], 1.0)
        >>> np.round(p.R @ [1.0, 0.0, 0.0], 12).tolist()  # camera x axis now along world y
        [0.0, 1.0, 0.0]
        """
        dR, dt = se3_exp(twist, dT)
        R = self.R @ dR
        u, _, vt = np.linalg.svd(R)  # re-orthonormalise against rounding drift
        return Pose(u @ vt, self.c + self.R @ dt)

    def moved(self, translation, rotvec) -> Pose:
        """Return this pose displaced by ``translation`` and ``rotvec`` (own frame).

        Parameters
        ----------
        translation : array_like, shape (3,)
            Displacement of the centre along the camera axes, m.
        rotvec : array_like, shape (3,)
            Rotation vector (camera axes), rad.

        Examples
        --------
        >>> Pose.identity().moved([0.0, 0.0, -0.5], [0.0, 0.0, 0.0]).c.tolist()
        [0.0, 0.0, -0.5]
        """
        t = finite_array(translation, "translation", shape=(3,))
        return Pose(self.R @ so3_exp(rotvec), self.c + self.R @ t)

    def distance(self, other: Pose) -> tuple[float, float]:
        """Distance to ``other``: centre distance in m and relative rotation angle in rad.

        Examples
        --------
        >>> a = Pose.identity()
        >>> b = a.moved([0.3, 0.4, 0.0], [0.0, 0.0, 0.2])
        >>> np.round(a.distance(b), 12).tolist()
        [0.5, 0.2]
        """
        if not isinstance(other, Pose):
            raise ValueError(f"other must be a Pose, got {type(other).__name__}")
        dc = float(np.linalg.norm(self.c - other.c))
        return dc, rotation_angle(self.R.T @ other.R)
