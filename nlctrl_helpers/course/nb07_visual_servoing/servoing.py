"""Discrete-time visual servoing (notes 4.6.4): the decrease condition, control laws, simulation.

The notes model the features as ``s[k+1] = s[k] + L u[k] dT`` and take ``V = e'e`` with
``e = s - s*``; then ``Delta V = Lbar'(Lbar + 2 e)`` with ``Lbar = L u dT``. The control
``u = -(gamma / dT) L^+ e`` gives ``Lbar = -gamma Pi e`` with the orthogonal projector
``Pi = L L^+`` onto the range of ``L``, hence ``Delta V = -gamma (2 - gamma) |Pi e|^2``.

:func:`simulate_servo` closes the loop around the **true** camera: the twist is held over each
sample period, the pose moves by the exponential map, and the points are re-projected. It is
honest like :mod:`nlctrl_helpers.core.simulation`: every run ends with a status (``"ok"``,
``"escaped"`` when a point leaves the valid region of the sphere, reaches the camera, flies
away or the Jacobian becomes singular, ``"budget"``, ``"error"`` for non-finite numbers).

Examples
--------
>>> import numpy as np
>>> from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
>>> P = target_points(4)
>>> run = simulate_servo(P, Pose.identity().moved([0.05, -0.05, -0.1], [0.0, 0.0, 0.1]),
...                      gamma=0.5, n_steps=40)
>>> run.status, bool(run.error_norm[-1] < 1e-9)
('ok', True)
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive
from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose, _se3_exp
from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import (
    _jacobian,
    project,
    wrap_angle,
)

__all__ = [
    "target_points",
    "check_gamma",
    "pinv_control",
    "decrease_term",
    "range_projector",
    "notes_best_gamma",
    "linear_feature_model",
    "iterate_linear_model",
    "stable_gamma_limit",
    "noise_floor",
    "ServoRun",
    "simulate_servo",
]

_RULES = ("fixed", "notes", "lookahead")


def target_points(n_points: int, *, radius: float = 0.5, depth: float = 1.0) -> np.ndarray:
    """World points of the servoing target, shape ``(3, n_points)``.

    The points lie near a circle of ``radius`` around the world z axis at about ``depth`` in
    front of the reference camera pose (the identity pose), with slightly uneven angles,
    radii and depths so that no symmetry hides a problem. Their colatitudes seen from the
    reference pose are about ``arctan(radius / depth)``, well away from the poles; their
    longitudes go all around, so one of them sits near the ``+-pi`` cut.

    Parameters
    ----------
    n_points : int
        Number of points, 1 to 12 (at least 3 for a full-rank ``2N x 6`` Jacobian).
    radius, depth : float, optional
        Size and distance of the target, m, ``> 0``.

    Examples
    --------
    >>> target_points(3).shape
    (3, 3)
    >>> target_points(0)
    Traceback (most recent call last):
    ...
    ValueError: n_points must be an integer in [1, 12], got 0
    """
    if not (isinstance(n_points, int | np.integer) and 1 <= n_points <= 12):
        raise ValueError(f"n_points must be an integer in [1, 12], got {n_points!r}")
    radius = positive(radius, "radius")
    depth = positive(depth, "depth")
    j = np.arange(n_points)
    angle = 2.0 * np.pi * j / n_points + 0.35 + 0.15 * np.sin(1.7 * j)
    rad = radius * (1.0 + 0.15 * np.cos(2.3 * j + 0.4))
    z = depth * (1.0 + 0.1 * np.sin(1.3 * j + 0.2))
    return np.vstack([rad * np.cos(angle), rad * np.sin(angle), z])


def check_gamma(gamma, *, allow_unstable: bool = False) -> float:
    """Validate the gain: ``0 < gamma < 2`` (the lemma's range), or up to 4 for teaching.

    Parameters
    ----------
    gamma : float
        The gain of ``u = -(gamma / dT) L^+ e``.
    allow_unstable : bool, optional
        Allow ``gamma`` in ``(0, 4]`` to show what happens past 2.

    Examples
    --------
    >>> check_gamma(1.5)
    1.5
    >>> check_gamma(2.5)
    Traceback (most recent call last):
    ...
    ValueError: gamma must be in (0, 2), got 2.5 (pass allow_unstable=True to go up to 4 and watch it diverge)
    >>> check_gamma(2.5, allow_unstable=True)
    2.5
    """  # noqa: E501
    if allow_unstable:
        return finite_scalar(gamma, "gamma", low=0.0, high=4.0, low_open=True)
    try:
        return finite_scalar(gamma, "gamma", low=0.0, high=2.0, low_open=True, high_open=True)
    except ValueError as exc:
        raise ValueError(
            f"{exc} (pass allow_unstable=True to go up to 4 and watch it diverge)"
        ) from None


def _matrix_and_error(L, e):
    L = finite_array(L, "L", ndim=2)
    if L.shape[1] != 6:
        raise ValueError(f"L must have shape (2N, 6), got {L.shape}")
    e = finite_array(e, "e", shape=(L.shape[0],))
    return L, e


def pinv_control(L, e, gamma: float, dT: float, *, allow_unstable: bool = False) -> np.ndarray:
    """Return the notes' control ``u = -(gamma / dT) L^+ e`` (camera twist, camera frame).

    Parameters
    ----------
    L : array_like, shape (2N, 6)
        Image Jacobian (or the controller's estimate of it).
    e : array_like, shape (2N,)
        Feature error ``s - s*`` (longitudes wrapped).
    gamma : float
        Gain, ``0 < gamma < 2`` (see :func:`check_gamma`).
    dT : float
        Sample period in s, ``> 0``.
    allow_unstable : bool, optional
        Allow ``gamma`` up to 4.

    Returns
    -------
    numpy.ndarray, shape (6,)
        ``(v, w)`` in m/s and rad/s.

    Examples
    --------
    >>> u = pinv_control(np.eye(6), np.ones(6), 0.5, 0.1)
    >>> u.tolist()
    [-5.0, -5.0, -5.0, -5.0, -5.0, -5.0]
    >>> pinv_control(np.eye(6), np.ones(6), 0.5, 0.0)
    Traceback (most recent call last):
    ...
    ValueError: dT must be in (0, inf), got 0
    """
    L, e = _matrix_and_error(L, e)
    gamma = check_gamma(gamma, allow_unstable=allow_unstable)
    dT = positive(dT, "dT")
    return -(gamma / dT) * (np.linalg.pinv(L) @ e)


def decrease_term(L, u, e, dT: float) -> float:
    """Return the lemma's ``Lbar'(Lbar + 2e)``, ``Lbar = L u dT`` (``Delta V``, linear model).

    Examples
    --------
    >>> L, e = np.eye(6), np.ones(6)
    >>> round(decrease_term(L, pinv_control(L, e, 0.5, 0.1), e, 0.1), 12)  # -g(2-g)|e|^2
    -4.5
    """
    L, e = _matrix_and_error(L, e)
    u = finite_array(u, "u", shape=(6,))
    Lbar = L @ u * positive(dT, "dT")
    return float(Lbar @ (Lbar + 2.0 * e))


def range_projector(L) -> np.ndarray:
    """Orthogonal projector ``Pi = L L^+`` onto the range of ``L`` (what the control can move).

    Examples
    --------
    >>> Pi = range_projector(np.vstack([np.eye(6), np.zeros((2, 6))]))
    >>> np.diag(Pi).tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
    """
    L = finite_array(L, "L", ndim=2)
    return L @ np.linalg.pinv(L)


def notes_best_gamma(L_model, e, L_true=None) -> float:
    """Return the gain that makes the notes' ``Lbar'(Lbar + 2e)`` most negative.

    With ``d = -L_true L_model^+ e`` the term is ``gamma^2 |d|^2 + 2 gamma d'e``, minimal at
    ``gamma* = -d'e / |d|^2``. When the controller's model is the truth (``L_true`` omitted),
    ``d = -Pi e`` and ``gamma* = 1`` exactly, whatever ``L`` and ``e``.

    Parameters
    ----------
    L_model : array_like, shape (2N, 6)
        The Jacobian the controller inverts.
    e : array_like, shape (2N,)
        Feature error.
    L_true : array_like, shape (2N, 6), optional
        The Jacobian that moves the features (default ``L_model``).

    Returns
    -------
    float
        ``gamma*`` (``nan`` when ``d = 0``: no direction decreases ``V``).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> round(notes_best_gamma(rng.normal(size=(8, 6)), rng.normal(size=8)), 12)
    1.0
    """
    Lm, e = _matrix_and_error(L_model, e)
    Lt = Lm if L_true is None else _matrix_and_error(L_true, e)[0]
    d = -Lt @ (np.linalg.pinv(Lm) @ e)
    dd = float(d @ d)
    if dd <= 1e-20 * max(float(e @ e), 1e-300):  # d = 0 up to rounding
        return float("nan")
    return -float(d @ e) / dd


def linear_feature_model(L, *, gamma_high: float = 2.5):
    """Return the linearised loop ``e[k+1] = e[k] - gamma L L^+ e[k]`` as a discrete system.

    Parameters
    ----------
    L : array_like, shape (2N, 6)
        A fixed image Jacobian (e.g. at the reference features).
    gamma_high : float, optional
        Upper end of the ``gamma`` parameter's range (past 2 to show divergence).

    Returns
    -------
    nlctrl_helpers.core.systems.SymbolicSystem
        ``kind="discrete"``, states ``e1..e2N``, parameter ``gamma``; iterate it with
        :func:`nlctrl_helpers.core.simulation.iterate_map`.

    Examples
    --------
    >>> from nlctrl_helpers.core.simulation import iterate_map
    >>> sys = linear_feature_model(np.eye(6))
    >>> tr = iterate_map(sys, np.ones(6), 3, {"gamma": 0.5})
    >>> tr.x[0].tolist()
    [1.0, 0.5, 0.25, 0.125]
    """
    import sympy as sp

    from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

    L = finite_array(L, "L", ndim=2)
    if L.shape[1] != 6:
        raise ValueError(f"L must have shape (2N, 6), got {L.shape}")
    gamma_high = finite_scalar(gamma_high, "gamma_high", low=0.02, high=4.0)
    n = L.shape[0]
    e = sp.symbols(f"e1:{n + 1}")
    g = Parameter("gamma", min(1.0, gamma_high), 0.01, gamma_high, 0.01, description="gain")
    Pi = sp.Matrix(np.round(range_projector(L), 15))
    ev = sp.Matrix(e)
    return SymbolicSystem(
        e, ev - g.symbol * (Pi * ev), params=[g], kind="discrete", name="linear feature model"
    )


def iterate_linear_model(L, e0, gamma: float, n_steps: int, *, escape_norm: float = 1e3):
    """Iterate ``e[k+1] = (I - gamma L L^+) e[k]`` with numpy (as :func:`linear_feature_model`).

    A fast path for live panels; it stops (NaN afterwards) once ``|e|`` passes ``escape_norm``.

    Returns
    -------
    numpy.ndarray, shape (2N, n_steps + 1)

    Examples
    --------
    >>> iterate_linear_model(np.eye(6), np.ones(6), 1.5, 2)[0].tolist()
    [1.0, -0.5, 0.25]
    """
    L, e = _matrix_and_error(L, e0)
    gamma = check_gamma(gamma, allow_unstable=True)
    if not (isinstance(n_steps, int | np.integer) and n_steps >= 1):
        raise ValueError(f"n_steps must be an integer >= 1, got {n_steps!r}")
    M = np.eye(L.shape[0]) - gamma * range_projector(L)
    out = np.full((L.shape[0], n_steps + 1), np.nan)
    out[:, 0] = e
    for k in range(n_steps):
        e = M @ e
        if not np.linalg.norm(e) <= escape_norm:
            break
        out[:, k + 1] = e
    return out


def stable_gamma_limit(range_scale: float) -> float:
    """Largest stable gain of the linear model when every range estimate is ``range_scale * r``.

    With ``L_hat = L diag(I / kappa, I)`` the loop matrix ``I - gamma L L_hat^+`` has the
    eigenvalues ``1 - gamma kappa`` (translation) and ``1 - gamma`` (rotation) on the range of
    ``L``, so it converges iff ``0 < gamma < min(2, 2 / kappa)``.

    Examples
    --------
    >>> stable_gamma_limit(2.0), stable_gamma_limit(0.5)
    (1.0, 2.0)
    """
    kappa = positive(range_scale, "range_scale")
    return min(2.0, 2.0 / kappa)


def noise_floor(gamma: float, sigma: float, rank: int = 6) -> float:
    """Stationary mean of ``|e|^2`` of the linear loop with feature noise of std ``sigma``.

    With measured features ``s + n`` (``n`` white, std ``sigma`` per entry) the error obeys
    ``e[k+1] = (I - gamma Pi) e[k] - gamma Pi n[k]``; on the ``rank``-dimensional range of
    ``L`` each component has variance ``gamma sigma^2 / (2 - gamma)``.

    Examples
    --------
    >>> round(noise_floor(1.0, 0.01), 12)  # 6 * 1e-4
    0.0006
    """
    gamma = check_gamma(gamma)
    sigma = finite_scalar(sigma, "sigma", low=0.0)
    if not (isinstance(rank, int | np.integer) and 1 <= rank <= 6):
        raise ValueError(f"rank must be an integer in [1, 6], got {rank!r}")
    return float(rank * gamma * sigma**2 / (2.0 - gamma))


@dataclass
class ServoRun:
    """A closed-loop visual-servoing run with the true camera, and how it ended.

    Arrays run along the last axis over the sample instants ``k = 0..n_steps`` (``K + 1``
    entries); entries after a failure, and the inputs at the last instant, are NaN.

    Attributes
    ----------
    t : numpy.ndarray, shape (K+1,)
        Times ``k dT`` in s.
    s : numpy.ndarray, shape (2N, K+1)
        True features.
    e : numpy.ndarray, shape (2N, K+1)
        True feature error ``s - s*`` (longitudes wrapped).
    V : numpy.ndarray, shape (K+1,)
        ``e'e`` of the true error.
    u : numpy.ndarray, shape (6, K+1)
        Applied camera twist ``(v, w)``.
    gamma : numpy.ndarray, shape (K+1,)
        Gain used at each step (after any speed limit).
    predicted : numpy.ndarray, shape (K+1,)
        The lemma's ``Lbar'(Lbar + 2e)`` computed by the controller (its model, its error).
    cond : numpy.ndarray, shape (K+1,)
        Condition number of the Jacobian the controller inverted.
    R : numpy.ndarray, shape (K+1, 3, 3)
        Camera orientations.
    c : numpy.ndarray, shape (3, K+1)
        Camera centres, m.
    position_error, rotation_error : numpy.ndarray, shape (K+1,)
        Distance (m) and rotation angle (rad) to the reference pose.
    status : str
        ``"ok"``, ``"escaped"``, ``"budget"`` or ``"error"``.
    message : str
        What happened.
    n_steps : int
        Completed steps.
    dT : float
        Sample period, s.
    wall_time : float
        Seconds spent.

    Examples
    --------
    >>> run = simulate_servo(target_points(3), Pose.identity().moved([0, 0, -0.2], [0, 0, 0]),
    ...                      n_steps=5)
    >>> run.ok, run.s.shape, run.u.shape
    (True, (6, 6), (6, 6))
    """

    t: np.ndarray
    s: np.ndarray
    e: np.ndarray
    V: np.ndarray
    u: np.ndarray
    gamma: np.ndarray
    predicted: np.ndarray
    cond: np.ndarray
    R: np.ndarray
    c: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    status: str = "ok"
    message: str = ""
    n_steps: int = 0
    dT: float = 0.0
    wall_time: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the run completed every step."""
        return self.status == "ok"

    @property
    def error_norm(self) -> np.ndarray:
        """``|e_k|`` of the true features."""
        return np.sqrt(self.V)

    @property
    def dV(self) -> np.ndarray:
        """Actual one-step change ``V[k+1] - V[k]`` on the true system, shape ``(K,)``."""
        return np.diff(self.V)

    @property
    def final_error(self) -> float:
        """``|e|`` at the last instant that was reached."""
        return float(self.error_norm[self.last])

    @property
    def last(self) -> int:
        """Index of the last instant with valid features."""
        finite = np.flatnonzero(np.isfinite(self.V))
        return int(finite[-1]) if finite.size else 0

    def __repr__(self) -> str:
        return (
            f"<ServoRun {self.status}: {self.n_steps} steps of dT={self.dT:g} s, "
            f"|e| {self.error_norm[0]:.3g} -> {self.final_error:.3g}; "
            f"{self.message}>"
        )


def _error(s, s_star, wrap) -> np.ndarray:
    e = s - s_star
    if wrap:
        e[1::2] = wrap_angle(e[1::2])
    return e


def _bearings(s) -> np.ndarray:
    th, ph = s[0::2], s[1::2]
    return np.vstack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])


def _motion_basis(P_hat, direction):
    """Rows that span the rigidly moved points for every gain: see :func:`_predicted_V`.

    Moving by ``exp(g [direction])`` maps the points to ``dR' (P - dt)`` with
    ``dR = I + a W + b W^2`` and ``dt = g v + b W v + c W^2 v`` (``a, b, c`` depend on ``g``).
    Since ``W^3 = -theta^2 W``, this is a combination, with scalar coefficients per gain, of
    the six fixed arrays ``P, W P, W^2 P, v, W v, W^2 v``: one matrix product evaluates all
    gains at once.
    """
    v, w = direction[:3], direction[3:]
    W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    W2 = W @ W
    n = P_hat.shape[1]
    basis = np.empty((6, 3, n))
    basis[0], basis[1], basis[2] = P_hat, W @ P_hat, W2 @ P_hat
    basis[3], basis[4], basis[5] = v[:, None], (W @ v)[:, None], (W2 @ v)[:, None]
    return basis.reshape(6, 3 * n), float(np.sqrt(w @ w))


def _predicted_V(gains, basis, theta, s_star, wrap, min_range) -> np.ndarray:
    """``V`` after moving the estimated points rigidly by ``exp(g * direction)``, per gain.

    ``basis, theta`` come from :func:`_motion_basis`. With ``dR' = I - a W + b W^2`` and
    ``W^3 = -theta^2 W``, ``dR' (P - dt) = P - a WP + b W^2 P - g v + beta W v + delta W^2 v``
    with ``beta = a g - b + theta^2 (b^2 - a c)`` and ``delta = a b - c - b g + theta^2 b c``.
    """
    gt = gains * theta
    if theta < 1e-9:
        a, b, c = gains, gains**2 / 2.0, gains**3 / 6.0
    else:
        a = np.sin(gt) / theta
        b = (1.0 - np.cos(gt)) / theta**2
        c = (gt - np.sin(gt)) / theta**3
    t2 = theta * theta
    coef = np.empty((gains.size, 6))
    coef[:, 0], coef[:, 1], coef[:, 2], coef[:, 3] = 1.0, -a, b, -gains
    coef[:, 4] = a * gains - b + t2 * (b * b - a * c)
    coef[:, 5] = a * b - c - b * gains + t2 * b * c
    P_next = (coef @ basis).reshape(gains.size, 3, -1)  # (G, 3, N)
    x, y, z = P_next[:, 0], P_next[:, 1], P_next[:, 2]
    r = np.sqrt(x * x + y * y + z * z)  # (G, N)
    th = np.arccos(np.maximum(np.minimum(z / np.maximum(r, 1e-300), 1.0), -1.0))
    e_th = th - s_star[0::2]
    e_ph = np.arctan2(y, x) - s_star[1::2]
    if wrap:
        e_ph = 0.0 - (np.mod(np.pi - e_ph, 2.0 * np.pi) - np.pi)  # wrap_angle, inlined
    V = np.einsum("gn,gn->g", e_th, e_th) + np.einsum("gn,gn->g", e_ph, e_ph)
    V[(r < min_range).any(axis=1)] = np.inf
    return V


def _lookahead_grids(gamma_max):
    """Return the grids of :func:`_lookahead_gamma`: 24 coarse gains, 21 fine ones per coarse gain.

    They depend only on ``gamma_max``, so a run builds them once (the same numbers as calling
    ``numpy.linspace`` at every step).
    """
    h = gamma_max / 24
    coarse = np.linspace(h, gamma_max, 24)
    fine = np.clip(np.linspace(coarse - h, coarse + h, 21, axis=1), gamma_max / 240, gamma_max)
    return coarse, fine


def _lookahead_gamma(P_hat, s_star, direction, wrap, gamma_max, min_range, grids=None) -> float:
    """Gain in (0, gamma_max] minimising the predicted V: a coarse grid, then a fine one.

    Ties (e.g. once ``e = 0``) go to the linear optimum ``min(1, gamma_max)``.
    """
    coarse, fine = _lookahead_grids(gamma_max) if grids is None else grids
    basis, theta = _motion_basis(P_hat, direction)
    g_one = min(1.0, gamma_max)  # the linear model's optimum: keep it unless beaten clearly
    V = _predicted_V(np.append(coarse, g_one), basis, theta, s_star, wrap, min_range)
    V_one = V[-1]  # g_one is evaluated with the grid: one call
    fine = fine[int(np.argmin(V[:-1]))]
    V = _predicted_V(fine, basis, theta, s_star, wrap, min_range)
    best = int(np.argmin(V))
    if not V[best] < V_one * (1.0 - 1e-6) - 1e-20:  # rounding noise near e = 0 is no reason
        return float(g_one)
    return float(fine[best])


def simulate_servo(
    points_world,
    pose0: Pose,
    *,
    pose_star: Pose | None = None,
    gamma: float = 0.5,
    dT: float = 0.1,
    n_steps: int = 60,
    gamma_rule: str = "fixed",
    noise_std: float = 0.0,
    range_scale: float = 1.0,
    wrap: bool = True,
    max_speed: float | None = None,
    max_rate: float | None = None,
    allow_unstable: bool = False,
    seed: int = 0,
    pole_margin: float = 0.03,
    max_colatitude: float | None = None,
    min_range: float = 0.05,
    max_range: float = 20.0,
    max_cond: float = 1e6,
    max_wall: float = 30.0,
) -> ServoRun:
    """Close the loop ``u = -(gamma/dT) L^+ e`` around the true camera and re-project the points.

    At each instant ``k``: project the world points from the current pose (true features),
    add measurement noise, form the error (longitudes wrapped), build the Jacobian from the
    measured features and the range estimates ``range_scale * r``, pick the gain, apply
    ``u`` for ``dT`` (exponential map of the twist), repeat.

    Parameters
    ----------
    points_world : array_like, shape (3, N)
        Target points in the world, m.
    pose0 : Pose
        Initial camera pose.
    pose_star : Pose, optional
        Reference pose that defines ``s*`` (default the identity pose).
    gamma : float, optional
        Gain (``0 < gamma < 2``; with ``gamma_rule="lookahead"`` the upper bound of the search).
    dT : float, optional
        Sample period, s.
    n_steps : int, optional
        Number of sample periods.
    gamma_rule : {"fixed", "notes", "lookahead"}, optional
        ``"fixed"``: the given ``gamma``. ``"notes"``: the gain that makes the notes'
        decrease term most negative (:func:`notes_best_gamma`, always 1 with the model's own
        Jacobian). ``"lookahead"``: the gain in ``(0, gamma)`` that minimises ``V`` of the
        features predicted by moving the estimated points rigidly (ranges as estimated).
    noise_std : float, optional
        Standard deviation of white noise on every measured feature, rad.
    range_scale : float, optional
        The controller's range estimates are ``range_scale * r`` (1 = the notes' "completely
        known" ranges).
    wrap : bool, optional
        Wrap longitude errors to ``(-pi, pi]`` (``False`` shows the wrap-around pitfall).
    max_speed, max_rate : float, optional
        Limits on ``|v|`` (m/s) and ``|w|`` (rad/s); the twist is scaled down as a whole.
    allow_unstable : bool, optional
        Allow ``gamma`` up to 4.
    seed : int, optional
        Seed of the noise generator.
    pole_margin : float, optional
        A point whose colatitude comes within this angle (rad) of a pole ends the run
        (``"escaped"``): its longitude and the Jacobian are no longer usable.
    max_colatitude : float, optional
        Field of view: a larger colatitude ends the run (default ``pi - pole_margin``).
    min_range, max_range : float, optional
        A point closer than ``min_range`` or farther than ``max_range`` (m) ends the run.
    max_cond : float, optional
        A Jacobian with a larger condition number ends the run (singular).
    max_wall : float, optional
        Wall-clock budget, s (``"budget"``).

    Returns
    -------
    ServoRun

    Examples
    --------
    >>> P = target_points(4)
    >>> far = Pose.identity().moved([0.0, 0.0, -0.3], [0.0, 0.0, 0.2])
    >>> simulate_servo(P, far, gamma=2.5, n_steps=40).status
    Traceback (most recent call last):
    ...
    ValueError: gamma must be in (0, 2), got 2.5 (pass allow_unstable=True to go up to 4 and watch it diverge)
    >>> run = simulate_servo(P, far, gamma=2.5, n_steps=40, allow_unstable=True)
    >>> run.status, run.message  # doctest: +ELLIPSIS
    ('escaped', 'step ...: point ... m away (> max_range 20 m): the camera is running away')
    """  # noqa: E501
    start = _time.perf_counter()
    P = finite_array(points_world, "points_world", ndim=2)
    if P.shape[0] != 3 or P.shape[1] < 1:
        raise ValueError(f"points_world must have shape (3, N) with N >= 1, got {P.shape}")
    if not isinstance(pose0, Pose):
        raise ValueError(f"pose0 must be a Pose, got {type(pose0).__name__}")
    pose_star = Pose.identity() if pose_star is None else pose_star
    if not isinstance(pose_star, Pose):
        raise ValueError(f"pose_star must be a Pose, got {type(pose_star).__name__}")
    if gamma_rule not in _RULES:
        raise ValueError(f"gamma_rule must be one of {_RULES}, got {gamma_rule!r}")
    gamma = check_gamma(gamma, allow_unstable=allow_unstable)
    dT = positive(dT, "dT")
    if not (isinstance(n_steps, int | np.integer) and 1 <= n_steps <= 100_000):
        raise ValueError(f"n_steps must be an integer in [1, 100000], got {n_steps!r}")
    noise_std = finite_scalar(noise_std, "noise_std", low=0.0, high=0.5)
    range_scale = finite_scalar(range_scale, "range_scale", low=0.01, high=100.0)
    pole_margin = finite_scalar(pole_margin, "pole_margin", low=0.0, high=0.5, low_open=True)
    max_colat = np.pi - pole_margin if max_colatitude is None else max_colatitude
    max_colat = finite_scalar(
        max_colat, "max_colatitude", low=pole_margin, high=np.pi, low_open=True
    )
    min_range = positive(min_range, "min_range")
    max_range = finite_scalar(max_range, "max_range", low=min_range, low_open=True)
    max_cond = finite_scalar(max_cond, "max_cond", low=1.0, low_open=True)
    max_wall = positive(max_wall, "max_wall")
    limits = [
        None if m is None else positive(m, name)
        for m, name in ((max_speed, "max_speed"), (max_rate, "max_rate"))
    ]
    rng = np.random.default_rng(seed)

    n = P.shape[1]
    try:
        s_star, _ = project(pose_star.to_camera(P), min_range=min_range)
    except ValueError as exc:
        raise ValueError(f"pose_star: {exc}") from None
    K = n_steps
    nan = np.nan
    s_out, e_out = np.full((2 * n, K + 1), nan), np.full((2 * n, K + 1), nan)
    V_out, u_out = np.full(K + 1, nan), np.full((6, K + 1), nan)
    gamma_out, predicted_out = np.full(K + 1, nan), np.full(K + 1, nan)
    cond_out = np.full(K + 1, nan)
    R_out, c_out = np.full((K + 1, 3, 3), nan), np.full((3, K + 1), nan)
    status, message = "ok", f"ran {K} steps"
    R, c = pose0.R.copy(), pose0.c.copy()
    R_star, c_star = pose_star.R, pose_star.c
    # the loop runs per sample on arrays of a few points: every numpy call counts, so the checks
    # are done on scalars (min / max) and the messages are built only when a check fails
    svd = _small_svd()
    pi, two_pi = np.pi, 2.0 * np.pi
    colat_high = min(pi - pole_margin, max_colat)
    noise_block, block_start = None, 0
    gamma_max = min(gamma, 1.999)
    lookahead_grids = _lookahead_grids(gamma_max) if gamma_rule == "lookahead" else None
    done = 0
    for k in range(K + 1):
        R_out[k], c_out[:, k] = R, c
        Pc = R.T @ (P - c[:, None])
        r = np.sqrt(np.einsum("ij,ij->j", Pc, Pc))
        if not (r.min() >= min_range and r.max() <= max_range):  # also catches NaN
            if not np.all(np.isfinite(Pc)):
                status, message = "error", f"step {k}: the camera pose is not finite"
            else:
                status = "escaped"
                message = f"step {k}: {_range_problem(r, min_range, max_range)}"
            break
        th = np.arccos(np.maximum(np.minimum(Pc[2] / r, 1.0), -1.0))
        ph = np.arctan2(Pc[1], Pc[0])
        s = np.empty(2 * n)
        s[0::2], s[1::2] = th, ph
        if ph.min() == -pi:  # atan2 gives [-pi, pi]; the convention is (-pi, pi]
            s[1::2][ph == -pi] = pi
        s += 0.0  # no negative zeros
        if th.min() < pole_margin or th.max() > colat_high:
            status, message = "escaped", f"step {k}: {_sphere_problem(s, pole_margin, max_colat)}"
            break
        e = s - s_star
        if wrap:
            e[1::2] = 0.0 - (np.mod(pi - e[1::2], two_pi) - pi)  # wrap_angle, inlined
        s_out[:, k], e_out[:, k], V_out[k] = s, e, float(e @ e)
        if k == K:
            break
        s_meas, e_meas = s, e
        if noise_std > 0:
            if noise_block is None or k - block_start >= noise_block.shape[0]:
                # the same draws as one standard_normal(2N) per step, fetched in blocks
                block_start = k
                noise_block = rng.standard_normal((min(256, K - k), 2 * n))
            s_meas = s + noise_std * noise_block[k - block_start]
            s_meas[1::2] = wrap_angle(s_meas[1::2])
            s_meas[0::2] = np.clip(s_meas[0::2], 1e-9, np.pi - 1e-9)
            e_meas = _error(s_meas, s_star, wrap)
        r_hat = range_scale * r
        L_hat = _jacobian(s_meas[0::2], s_meas[1::2], r_hat)
        U, sv, Vt = svd(L_hat)
        cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else np.inf
        cond_out[k] = cond
        if cond > max_cond:
            status = "escaped"
            message = f"step {k}: the Jacobian is singular (condition number {cond:.3g})"
            break
        if sv[-1] > sv[0] * 1e-12:
            direction = -(Vt.T @ ((U.T @ e_meas) / sv))  # -L^+ e
        else:
            keep = sv > sv[0] * 1e-12
            direction = -(Vt[keep].T @ ((U[:, keep].T @ e_meas) / sv[keep]))
        if gamma_rule == "fixed":
            g = gamma
        elif gamma_rule == "notes":
            g = notes_best_gamma(L_hat, e_meas)
            g = 0.0 if not np.isfinite(g) else g
        else:
            P_hat = _bearings(s_meas) * r_hat
            g = _lookahead_gamma(
                P_hat, s_star, direction, wrap, gamma_max, min_range, lookahead_grids
            )
        u = g * direction / dT
        scale = 1.0
        for part, limit in zip((u[:3], u[3:]), limits, strict=True):
            if limit is not None:
                size = math.sqrt(float(part @ part))
                if size > limit:
                    scale = min(scale, limit / size)
        if scale != 1.0:
            u = u * scale
        if not np.all(np.isfinite(u)):
            status, message = "error", f"step {k}: the control is not finite"
            break
        u_out[:, k], gamma_out[k] = u, g * scale
        Lbar = L_hat @ u * dT
        predicted_out[k] = float(Lbar @ (Lbar + 2.0 * e_meas))
        dR, dt = _se3_exp(u * dT)
        R, c = R @ dR, c + R @ dt
        done = k + 1
        if _time.perf_counter() - start > max_wall:
            status = "budget"
            message = f"wall-clock budget of {max_wall:g} s ran out at step {done}"
            break
    out = {
        "s": s_out,
        "e": e_out,
        "V": V_out,
        "u": u_out,
        "gamma": gamma_out,
        "predicted": predicted_out,
        "cond": cond_out,
        "R": R_out,
        "c": c_out,
        "position_error": np.sqrt(np.sum((c_out - c_star[:, None]) ** 2, axis=0)),
        "rotation_error": _rotation_errors(R_out, R_star),
    }
    return ServoRun(
        t=dT * np.arange(K + 1),
        **out,
        status=status,
        message=message,
        n_steps=done,
        dT=dT,
        wall_time=_time.perf_counter() - start,
    )


def _small_svd():
    """Return ``svd(L) -> (U, sv, Vt)`` (thin) with little per-call overhead.

    LAPACK's ``dgesdd`` through scipy costs about half of ``numpy.linalg.svd`` on a ``2N x 6``
    matrix; a failed decomposition falls back to numpy (which raises ``LinAlgError``).
    """
    try:
        from scipy.linalg.lapack import dgesdd
    except ImportError:  # pragma: no cover - scipy is a dependency
        return lambda L: np.linalg.svd(L, full_matrices=False)

    def svd(L):
        U, sv, Vt, info = dgesdd(L, full_matrices=0)
        if info != 0:
            return np.linalg.svd(L, full_matrices=False)
        return U, sv, Vt

    return svd


def _rotation_errors(R, R_star) -> np.ndarray:
    """Angles (rad) from ``R_star`` to each ``R[k]``, from the chordal distance.

    ``|R - R*|_F = 2 sqrt(2) sin(theta / 2)``; unlike ``arccos((tr(R*' R) - 1) / 2)`` this is
    accurate for tiny angles (the arccos form cannot resolve angles below about 1.5e-8 rad).
    NaN where ``R[k]`` is NaN.
    """
    chord = np.sqrt(np.sum((R - R_star) ** 2, axis=(1, 2)))
    return 2.0 * np.arcsin(np.minimum(chord / (2.0 * np.sqrt(2.0)), 1.0))


def _range_problem(r, min_range, max_range) -> str | None:
    if np.any(r < min_range):
        j = int(np.argmin(r))
        return f"point {j} reached the camera (range {r[j]:.3g} m < min_range {min_range:g} m)"
    if np.any(r > max_range):
        j = int(np.argmax(r))
        return (
            f"point {j} is {r[j]:.3g} m away (> max_range {max_range:g} m): "
            "the camera is running away"
        )
    return None


def _sphere_problem(s, pole_margin, max_colat) -> str | None:
    colat = s[0::2]
    near = np.flatnonzero((colat < pole_margin) | (colat > np.pi - pole_margin))
    if near.size:
        j = int(near[0])
        return (
            f"point {j} left the valid region of the sphere: colatitude "
            f"{np.degrees(colat[j]):.2f} deg is within {np.degrees(pole_margin):.2f} deg of a pole"
        )
    out = np.flatnonzero(colat > max_colat)
    if out.size:
        j = int(out[0])
        return (
            f"point {j} left the valid region (field of view): colatitude "
            f"{np.degrees(colat[j]):.1f} deg > {np.degrees(max_colat):.1f} deg"
        )
    return None
