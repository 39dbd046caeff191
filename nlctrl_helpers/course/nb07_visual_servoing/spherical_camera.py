"""A spherical camera: point features on the unit sphere and their image Jacobian.

A point with camera coordinates ``P = (x, y, z)`` (see :mod:`.camera_pose`) is
projected onto the unit sphere around the camera centre, ``p = P / r`` with range
``r = |P|``, and described by two angles (notes 4.6.4, ``s_i = (s_i^1, s_i^2)``):

* colatitude ``s^1 = arccos(z / r)`` in ``[0, pi]``, the angle from the optical (z) axis;
* longitude ``s^2 = atan2(y, x)`` in ``(-pi, pi]``, the angle around the optical axis.

The optical axis meets the sphere at the two **poles** ``s^1 = 0`` and ``s^1 = pi``, where the
longitude is undefined and the Jacobian's second row grows like ``1 / sin(s^1)``.

Feature vectors stack the points: ``s = (s_1^1, s_1^2, s_2^1, s_2^2, ...)``, shape ``(2N,)``,
so row block ``i`` of the ``2N x 6`` Jacobian belongs to point ``i``.

Velocity convention: ``u = (v, w)`` is the camera twist in the camera frame and the points are
fixed in the world (``dP/dt = -v - w x P``). With this convention the partitions
``L_{i,a}`` (translation) and ``L_{i,b}`` (rotation) printed in the notes are right in every
entry; :func:`finite_difference_jacobian` checks them against the true projection.

Examples
--------
>>> import numpy as np
>>> s, r = project(np.array([[1.0], [0.0], [1.0]]))
>>> np.round(np.degrees(s), 6).tolist(), np.round(r, 6).tolist()
([45.0, 0.0], [1.414214])
>>> image_jacobian(s, r).shape
(2, 6)
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive

__all__ = [
    "project",
    "bearings",
    "points_from_features",
    "jacobian_partitions",
    "image_jacobian",
    "finite_difference_jacobian",
    "wrap_angle",
    "feature_error",
    "condition_number",
    "JACOBIAN_SYMBOLS",
]

#: sympy symbols ``(s1, s2, r)``: colatitude, longitude and range of one point
JACOBIAN_SYMBOLS = (
    sp.Symbol("s1", real=True),
    sp.Symbol("s2", real=True),
    sp.Symbol("r", positive=True),
)


def _points(points, name: str) -> np.ndarray:
    P = finite_array(points, name, ndim=2)
    if P.shape[0] != 3 or P.shape[1] < 1:
        raise ValueError(f"{name} must have shape (3, N) with N >= 1 points, got {P.shape}")
    return P


def _features(s, name: str = "s") -> np.ndarray:
    s = finite_array(s, name, ndim=1)
    if s.size < 2 or s.size % 2:
        raise ValueError(
            f"{name} must have shape (2N,): (colatitude, longitude) of each point, got {s.shape}"
        )
    return s


def project(points_cam, *, min_range: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Spherical features and ranges of points given in camera coordinates.

    Parameters
    ----------
    points_cam : array_like, shape (3, N)
        Points in the camera frame, m.
    min_range : float, optional
        Points closer than this to the camera centre have no direction: ``ValueError``.

    Returns
    -------
    s : numpy.ndarray, shape (2N,)
        ``(colatitude, longitude)`` of each point, rad; longitude in ``(-pi, pi]``.
    r : numpy.ndarray, shape (N,)
        Ranges, m.

    Examples
    --------
    >>> s, r = project([[0.0, 0.0], [1.0, 0.0], [0.0, -2.0]])
    >>> (np.round(np.degrees(s), 6) + 0.0).tolist(), r.tolist()
    ([90.0, 90.0, 180.0, 0.0], [1.0, 2.0])
    >>> project([[0.0], [0.0], [0.0]])
    Traceback (most recent call last):
    ...
    ValueError: points_cam[:, 0] is at the camera centre (range 0 < min_range=1e-09); it has no direction on the sphere
    """  # noqa: E501
    P = _points(points_cam, "points_cam")
    min_range = positive(min_range, "min_range")
    r = np.linalg.norm(P, axis=0)
    bad = np.flatnonzero(r < min_range)
    if bad.size:
        j = int(bad[0])
        raise ValueError(
            f"points_cam[:, {j}] is at the camera centre (range {r[j]:.3g} < "
            f"min_range={min_range:g}); it has no direction on the sphere"
        )
    return _project(P, r), r


def _project(P, r) -> np.ndarray:
    """Stacked features of camera-frame points ``P`` with ranges ``r`` (no validation)."""
    s = np.empty(2 * P.shape[1])
    s[0::2] = np.arccos(np.clip(P[2] / r, -1.0, 1.0))
    s[1::2] = np.arctan2(P[1], P[0])
    s[1::2][s[1::2] == -np.pi] = np.pi  # atan2 gives [-pi, pi]; the convention is (-pi, pi]
    return s + 0.0  # no negative zeros


def bearings(s) -> np.ndarray:
    """Return the unit vectors on the sphere for stacked features ``s``, shape ``(3, N)``.

    Examples
    --------
    >>> np.round(bearings([np.pi / 2, np.pi / 2]), 12).ravel().tolist()
    [0.0, 1.0, 0.0]
    """
    s = _features(s)
    colat, lon = s[0::2], s[1::2]
    return np.vstack([np.sin(colat) * np.cos(lon), np.sin(colat) * np.sin(lon), np.cos(colat)])


def points_from_features(s, r) -> np.ndarray:
    """Camera-frame points ``r_i p_i`` from features and ranges (inverse of :func:`project`).

    Examples
    --------
    >>> s, r = project([[0.3], [-0.4], [1.2]])
    >>> np.round(points_from_features(s, r), 12).ravel().tolist()
    [0.3, -0.4, 1.2]
    """
    s = _features(s)
    r = finite_array(r, "r", shape=(s.size // 2,))
    if np.any(r <= 0):
        raise ValueError(f"r must be > 0 (ranges in m), got min {r.min():g}")
    return bearings(s) * r


def jacobian_partitions(colatitude, longitude, r) -> tuple[np.ndarray, np.ndarray]:
    """Return the partitions ``L_{i,a}`` (translation), ``L_{i,b}`` (rotation) of one point.

    Parameters
    ----------
    colatitude, longitude : float
        The point's features ``s_i^1``, ``s_i^2`` in rad; the colatitude must lie strictly
        between the poles (``0 < s^1 < pi``).
    r : float
        Range in m, ``> 0``.

    Returns
    -------
    L_a, L_b : numpy.ndarray, shape (2, 3)
        ``d s_i / dt = L_a v + L_b w`` for the camera twist ``(v, w)`` in the camera frame.

    Examples
    --------
    >>> La, Lb = jacobian_partitions(np.pi / 2, 0.0, 2.0)  # a point on the camera x axis
    >>> (La.round(12) + 0.0).tolist(), (Lb.round(12) + 0.0).tolist()
    ([[0.0, 0.0, 0.5], [0.0, -0.5, 0.0]], [[0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    >>> jacobian_partitions(0.0, 0.0, 1.0)
    Traceback (most recent call last):
    ...
    ValueError: colatitude must be in (0, 3.14159), got 0 (the longitude is undefined at the poles)
    """
    th = finite_scalar(colatitude, "colatitude")
    if not 0.0 < th < np.pi:
        raise ValueError(
            f"colatitude must be in (0, {np.pi:g}), got {th:g} "
            "(the longitude is undefined at the poles)"
        )
    ph = finite_scalar(longitude, "longitude")
    r = positive(r, "r")
    L = _jacobian(np.array([th]), np.array([ph]), np.array([r]))
    return L[:, :3], L[:, 3:]


def image_jacobian(s, r) -> np.ndarray:
    """Stacked ``2N x 6`` image Jacobian: row block ``i`` is ``[L_{i,a}, L_{i,b}]``.

    Parameters
    ----------
    s : array_like, shape (2N,)
        Stacked features (colatitude, longitude per point), rad.
    r : array_like, shape (N,)
        Ranges (or range estimates), m, ``> 0``.

    Returns
    -------
    numpy.ndarray, shape (2N, 6)

    Examples
    --------
    >>> s, r = project([[1.0, -1.0, 0.0], [0.0, 0.5, -1.0], [1.0, 1.0, 1.0]])
    >>> image_jacobian(s, r).shape
    (6, 6)
    >>> image_jacobian([0.0, 0.0], [1.0])
    Traceback (most recent call last):
    ...
    ValueError: s[0] (colatitude of point 0) must be in (0, pi), got 0: the point is on a pole of the sphere
    """  # noqa: E501
    s = _features(s)
    n = s.size // 2
    r = finite_array(r, "r", shape=(n,))
    if np.any(r <= 0):
        j = int(np.flatnonzero(r <= 0)[0])
        raise ValueError(f"r[{j}] (range of point {j}) must be > 0, got {r[j]:g}")
    th, ph = s[0::2], s[1::2]
    on_pole = np.flatnonzero(~((th > 0) & (th < np.pi)))
    if on_pole.size:
        j = int(on_pole[0])
        raise ValueError(
            f"s[{2 * j}] (colatitude of point {j}) must be in (0, pi), got {th[j]:g}: "
            "the point is on a pole of the sphere"
        )
    return _jacobian(th, ph, r)


def _jacobian(th, ph, r) -> np.ndarray:
    """Stacked Jacobian from colatitudes, longitudes and ranges (no validation).

    Vectorised over the points: the twelve entries of a row block are computed for all points
    at once and interleaved by one transpose (a servoing loop calls this at every step).
    The formula is derived with sympy in notebook 07 (section 2); the tests compare it with
    a second sympy derivation.
    """
    ct, st, cp, sp_ = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    rst = r * st
    zero = np.zeros_like(ct)
    entries = np.array(
        [
            -ct * cp / r,
            -ct * sp_ / r,
            st / r,
            sp_,
            -cp,
            zero,
            sp_ / rst,
            -cp / rst,
            zero,
            cp * ct / st,
            sp_ * ct / st,
            zero - 1.0,
        ]
    )  # (12, N): row block i is entries[:, i] reshaped to (2, 6)
    return entries.T.reshape(2 * ct.size, 6)


def wrap_angle(angle):
    """Wrap angles to ``(-pi, pi]`` (so ``pi`` stays ``pi`` and ``-pi`` becomes ``pi``).

    Examples
    --------
    >>> wrap_angle(np.array([np.pi, -np.pi, 3 * np.pi / 2, 0.5])).round(6).tolist()
    [3.141593, 3.141593, -1.570796, 0.5]
    """
    a = np.asarray(angle, dtype=float)
    return 0.0 - (np.mod(-a + np.pi, 2.0 * np.pi) - np.pi)  # 0.0 - x: no negative zero


def feature_error(s, s_star, *, wrap: bool = True) -> np.ndarray:
    """Feature error ``e = s - s*``, with each longitude difference wrapped to ``(-pi, pi]``.

    Parameters
    ----------
    s, s_star : array_like, shape (2N,)
        Current and reference features.
    wrap : bool, optional
        Wrap the longitude differences (``False`` shows the pitfall: a point whose longitude
        crosses ``+-pi`` produces an error near ``2 pi``).

    Examples
    --------
    >>> e = feature_error([0.5, 3.1], [0.5, -3.1])
    >>> np.round(e, 6).tolist(), np.round(feature_error([0.5, 3.1], [0.5, -3.1], wrap=False), 6).tolist()
    ([0.0, -0.083185], [0.0, 6.2])
    """  # noqa: E501
    s = _features(s)
    s_star = _features(s_star, "s_star")
    if s_star.shape != s.shape:
        raise ValueError(f"s_star must have shape {s.shape} like s, got {s_star.shape}")
    e = s - s_star
    if wrap:
        e[1::2] = wrap_angle(e[1::2])
    return e


def condition_number(L) -> float:
    """2-norm condition number ``sigma_max / sigma_min`` (``inf`` if rank-deficient).

    Examples
    --------
    >>> condition_number(np.diag([2.0, 1.0, 0.5]))
    4.0
    """
    L = finite_array(L, "L", ndim=2)
    sv = np.linalg.svd(L, compute_uv=False)
    k = min(L.shape)
    if sv[k - 1] <= sv[0] * 1e-15:
        return float("inf")
    return float(sv[0] / sv[k - 1])


def finite_difference_jacobian(points_cam, h: float = 1e-6) -> np.ndarray:
    """Image Jacobian by central differences of the true projection under camera motion.

    Column ``j`` moves the camera by the twist ``+-h e_j`` (camera frame, points fixed in the
    world), re-projects the points and differences the features (longitudes wrapped). It
    does not use the Jacobian formula, so it checks it.

    Parameters
    ----------
    points_cam : array_like, shape (3, N)
        Points in the camera frame, m.
    h : float, optional
        Step of the twist (held for 1 s), ``> 0``.

    Returns
    -------
    numpy.ndarray, shape (2N, 6)

    Examples
    --------
    >>> P = np.array([[0.4], [-0.3], [1.1]])
    >>> s, r = project(P)
    >>> bool(np.allclose(finite_difference_jacobian(P), image_jacobian(s, r), atol=1e-8))
    True
    """
    from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose

    P = _points(points_cam, "points_cam")
    h = positive(h, "h")
    cols = []
    for j in range(6):
        du = np.zeros(6)
        du[j] = h
        plus, _ = project(Pose.identity().step(du, 1.0).to_camera(P))
        minus, _ = project(Pose.identity().step(-du, 1.0).to_camera(P))
        diff = plus - minus
        diff[1::2] = wrap_angle(diff[1::2])
        cols.append(diff / (2.0 * h))
    return np.column_stack(cols)
