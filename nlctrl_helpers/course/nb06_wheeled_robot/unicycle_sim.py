"""Simulating the steered unicycle: Cartesian closed loop, input limits, sampling and noise.

* :func:`cartesian_closed_loop` - the unicycle with the steering law of
  :mod:`.unicycle_steering` substituted *in Cartesian
  coordinates*: angles from ``atan2`` (wrapped), a parking rule at the goal
  (where the polar angle is undefined), optional input limits.
* :func:`simulate_robot`, :func:`simulate_robot_batch`, :func:`simulate_polar`
  - continuous-time runs (:class:`~nlctrl_helpers.core.simulation.Trajectory`).
* :func:`simulate_sampled_robot` - a digital controller (zero-order hold,
  period ``T``) that sees noisy pose measurements; the robot moves on exact
  arcs between samples (:func:`arc_step`), many noise realisations at once.
* :func:`lyapunov_along`, :func:`pose_error` - what to look at afterwards.

Examples
--------
>>> tr = simulate_robot([-1.0, 0.5, 0.0], 25.0)
>>> tr.status, bool(pose_error(tr.x[:, -1])[0] < 1e-6)
('ok', True)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive
from nlctrl_helpers.core.simulation import Trajectory, simulate, simulate_batch
from nlctrl_helpers.core.simulation import solver_options as _solver_options
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import (
    THETA,
    U1,
    UT,
    X,
    Y,
    cartesian_model,
    sinc,
    to_polar,
    wrap_angle,
)
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import (
    GAIN_PARAMS,
    NOTES_GAINS,
    _control,
    _limit,
    polar_closed_loop,
)

__all__ = [
    "LIMIT_PARAMS",
    "PARK_RADIUS",
    "SampledRun",
    "arc_step",
    "cartesian_closed_loop",
    "lyapunov_along",
    "path_gap",
    "pose_error",
    "simulate_polar",
    "simulate_robot",
    "simulate_robot_batch",
    "simulate_sampled_robot",
]

#: Parking radius: inside it the robot stops and turns in place to heading 0.
PARK_RADIUS = Parameter("r_park", 1e-6, 0.0, 0.5, 1e-3, description="parking radius", unit="m")
#: Input limits (speed, turn rate).
LIMIT_PARAMS = (
    Parameter("v_max", 1.0, 0.05, 5.0, 0.05, description="speed limit", unit="m/s"),
    Parameter("w_max", 1.0, 0.05, 10.0, 0.05, description="turn-rate limit", unit="rad/s"),
)
_SATURATIONS = ("none", "clip", "scale")


def _wrap_sym(a):
    return sp.atan2(sp.sin(a), sp.cos(a))


# min/max through Abs: a nested Piecewise would be folded by sympy into conditions that
# numpy's select cannot broadcast. Abs is left unevaluated: its evaluation queries the
# assumptions of the whole (Piecewise) argument, which costs a few tenths of a second.
def _abs(e):
    return sp.Abs(e, evaluate=False)


def _clip_sym(u, limit):
    return (_abs(u + limit) - _abs(u - limit)) / 2


def _max_sym(a, b):
    return (a + b + _abs(a - b)) / 2


@cache
def cartesian_closed_loop(saturation: str = "none") -> SymbolicSystem:
    """Return the unicycle with the steering law in Cartesian coordinates.

    ``z1 = sqrt(x^2 + y^2)``, ``z2 = atan2(y, x)``, ``z3 = atan2(sin(z2 -
    theta), cos(z2 - theta))`` (both angles in ``(-pi, pi]``). For ``z1 <
    r_park``: ``u1 = 0``, ``ut = -k wrap(theta)`` (see
    :func:`~.unicycle_steering.steering_control`, which
    computes the same law numerically). The result is cached per mode.

    Parameters
    ----------
    saturation : {"none", "clip", "scale"}, optional
        Input limits ``v_max``, ``w_max`` (parameters) applied as in
        :func:`~.unicycle_steering.limit_inputs`.

    Returns
    -------
    SymbolicSystem
        States ``(x, y, theta)``; parameters ``gamma, k, h, r_park`` (and
        ``v_max, w_max``); outputs ``u1``, ``ut`` (the applied inputs).

    Examples
    --------
    >>> sys = cartesian_closed_loop()
    >>> [p.name for p in sys.params]
    ['gamma', 'k', 'h', 'r_park']
    """
    if saturation not in _SATURATIONS:
        raise ValueError(f"saturation must be one of {_SATURATIONS}, got {saturation!r}")
    g, k, h = (p.symbol for p in GAIN_PARAMS)
    r_park = PARK_RADIUS.symbol
    z1 = sp.sqrt(X**2 + Y**2)
    z2 = sp.atan2(Y, X)
    z3 = _wrap_sym(z2 - THETA)
    parked = z1 < r_park
    u1 = sp.Piecewise((0, parked), (-g * z1 * sp.cos(z3), True))
    ut = sp.Piecewise(
        (-k * _wrap_sym(THETA), parked),
        (k * z3 + g * (z3 + h * z2) * sp.cos(z3) * sp.sinc(z3), True),
    )
    params = [*GAIN_PARAMS, PARK_RADIUS]
    if saturation != "none":
        v_max, w_max = (p.symbol for p in LIMIT_PARAMS)
        params += list(LIMIT_PARAMS)
        if saturation == "clip":
            u1, ut = _clip_sym(u1, v_max), _clip_sym(ut, w_max)
        else:
            factor = _max_sym(_max_sym(_abs(u1) / v_max, _abs(ut) / w_max), sp.S.One)
            u1, ut = u1 / factor, ut / factor
    return cartesian_model().close_loop(
        {U1: u1, UT: ut}, params=params, name=f"steered unicycle ({saturation})"
    )


def _params(gains, saturation, park_radius, v_max, w_max) -> dict:
    values = dict(NOTES_GAINS)
    if gains is not None:
        unknown = set(gains) - set(values)
        if unknown:
            raise ValueError(f"gains must be among gamma, k, h, got {sorted(unknown)}")
        values.update({n: positive(v, n) for n, v in gains.items()})
    values["r_park"] = finite_scalar(park_radius, "park_radius", low=0.0)
    if saturation != "none":
        values["v_max"], values["w_max"] = positive(v_max, "v_max"), positive(w_max, "w_max")
    return values


def simulate_robot(
    pose0,
    t=20.0,
    gains=None,
    *,
    saturation: str = "none",
    v_max: float = 1.0,
    w_max: float = 1.0,
    park_radius: float = 1e-6,
    solver_options: Mapping | None = None,
    n_points: int = 401,
) -> Trajectory:
    """Simulate the steered robot from one start pose (Cartesian closed loop).

    Parameters
    ----------
    pose0 : array_like, shape (3,)
        Start pose ``(x, y, theta)`` in m, m, rad.
    t : float, pair or array, optional
        Final time [s] or output times (as in :func:`~nlctrl_helpers.core.simulation.simulate`).
    gains : mapping, optional
        ``gamma``, ``k``, ``h`` (> 0); missing ones are 1 (the notes' law).
    saturation, v_max, w_max : optional
        Input limits, see :func:`cartesian_closed_loop`.
    park_radius : float, optional
        Parking radius [m].
    solver_options : mapping, optional
        Solver keywords for :func:`~nlctrl_helpers.core.simulation.simulate`
        (``method``, ``rtol``, ``atol``, ...; defaults ``rtol=1e-8``, ``atol=1e-12``:
        ``atol`` is small because the position shrinks to ``park_radius``).
    n_points : int, optional
        Number of output points.

    Returns
    -------
    Trajectory
        States ``x, y, theta`` (heading not wrapped) and outputs ``u1``, ``ut``.

    Examples
    --------
    >>> tr = simulate_robot([1.0, 0.0, 0.0], 10.0)  # facing away: backs straight in
    >>> bool(np.allclose(tr["x"], np.exp(-tr.t), atol=1e-7))
    True
    """
    system = cartesian_closed_loop(saturation)
    values = _params(gains, saturation, park_radius, v_max, w_max)
    options = _solver_options(solver_options, rtol=1e-8, atol=1e-12)
    return simulate(system, pose0, t, values, n_points=n_points, **options)


def simulate_robot_batch(
    poses,
    t=20.0,
    gains=None,
    *,
    saturation: str = "none",
    v_max: float = 1.0,
    w_max: float = 1.0,
    park_radius: float = 1e-6,
    solver_options: Mapping | None = None,
    n_points: int = 201,
) -> Trajectory:
    """Simulate many start poses at once (one vectorised solve).

    Parameters are those of :func:`simulate_robot`, with ``poses`` of shape
    ``(3, m)``, one start pose per column (``solver_options`` defaults
    ``rtol=1e-7``, ``atol=1e-11``).

    Returns
    -------
    Trajectory
        ``x`` of shape ``(3, m, N)``.

    Examples
    --------
    >>> tr = simulate_robot_batch([[1.0, -1.0], [0.0, 1.0], [0.0, 0.0]], 25.0)
    >>> bool(np.all(pose_error(tr.x[:, :, -1])[0] < 1e-6))
    True
    """
    system = cartesian_closed_loop(saturation)
    values = _params(gains, saturation, park_radius, v_max, w_max)
    options = _solver_options(solver_options, rtol=1e-7, atol=1e-11)
    return simulate_batch(system, poses, t, values, n_points=n_points, **options)


def simulate_polar(z0, t=20.0, gains=None, *, n_points: int = 401) -> Trajectory:
    """Simulate the smooth polar closed loop (angles not wrapped).

    Parameters
    ----------
    z0 : array_like, shape (3,)
        Start ``(z1, z2, z3)``.
    t : float, pair or array, optional
        Final time or output times.
    gains : mapping, optional
        ``gamma``, ``k``, ``h``; missing ones are 1.
    n_points : int, optional
        Number of output points.

    Returns
    -------
    Trajectory
        States ``z1, z2, z3``.

    Examples
    --------
    >>> tr = simulate_polar([1.0, 0.0, 0.0], 2.0)  # on the x axis, facing away
    >>> round(float(tr["z1"][-1]), 6) == round(float(np.exp(-2.0)), 6)
    True
    """
    values = {k: v for k, v in _params(gains, "none", 0.0, 1, 1).items() if k != "r_park"}
    return simulate(polar_closed_loop(), z0, t, values, n_points=n_points)


def arc_step(pose, u, dt: float) -> np.ndarray:
    """Move unicycles exactly for ``dt`` seconds under constant inputs (an arc or a line).

    ``theta(dt) = theta + ut dt`` and the position moves by ``u1 dt
    sinc(ut dt / 2)`` along the mean heading ``theta + ut dt / 2``: the exact
    solution of the kinematics, no integrator involved.

    Parameters
    ----------
    pose : array_like, shape (3,) or (3, m)
        Poses ``(x, y, theta)``.
    u : array_like, shape (2,) or (2, m)
        Inputs ``(u1, ut)``, held for ``dt``.
    dt : float
        Duration, >= 0.

    Returns
    -------
    numpy.ndarray
        Poses after ``dt``.

    Examples
    --------
    >>> arc_step([1.0, 0.0, np.pi / 2], [1.0, 1.0], np.pi).round(12).tolist()  # half circle
    [-1.0, 0.0, 4.712388980385]
    """
    p = finite_array(pose, "pose")
    u = finite_array(u, "u")
    if p.shape[:1] != (3,) or u.shape[:1] != (2,):
        raise ValueError(f"pose must have 3 and u 2 entries along axis 0, got {p.shape}, {u.shape}")
    return _arc(p, u, finite_scalar(dt, "dt", low=0.0))


def _arc(p, u, dt):
    half = 0.5 * u[1] * dt
    mean = p[2] + half
    dist = u[0] * dt * sinc(half)
    return np.array([p[0] + dist * np.cos(mean), p[1] + dist * np.sin(mean), p[2] + 2 * half])


@dataclass
class SampledRun:
    """Result of :func:`simulate_sampled_robot`.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times [s].
    pose : numpy.ndarray, shape (3, m, N)
        True poses at the sample times (heading not wrapped).
    u : numpy.ndarray, shape (2, m, N)
        Inputs applied from each sample time on (the last column repeats the
        one before).
    status : str
        ``"ok"`` (always: the exact steps cannot fail).
    message : str
        Summary.

    Examples
    --------
    >>> run = simulate_sampled_robot([1.0, 0.0, 0.0], 1.0, 0.5)
    >>> run.pose.shape, run.status
    ((3, 1, 3), 'ok')
    """

    t: np.ndarray
    pose: np.ndarray
    u: np.ndarray
    status: str = "ok"
    message: str = ""


def simulate_sampled_robot(
    pose0,
    t_final: float,
    period: float,
    gains=None,
    *,
    saturation: str = "none",
    v_max: float = 1.0,
    w_max: float = 1.0,
    position_noise: float = 0.0,
    heading_noise: float = 0.0,
    park_radius: float = 0.0,
    n_runs: int = 1,
    seed: int = 0,
) -> SampledRun:
    """Run a digital steering controller on noisy pose measurements, ``n_runs`` realisations.

    At each sample time ``t_j = j T`` the controller measures the pose plus
    independent Gaussian noise (standard deviation ``position_noise`` [m] on
    ``x`` and ``y``, ``heading_noise`` [rad] on ``theta``), computes
    :func:`~.unicycle_steering.steering_control`, applies the
    limits, and holds the input until ``t_{j+1}``; the robot moves on the
    exact arc (:func:`arc_step`).

    Parameters
    ----------
    pose0 : array_like, shape (3,) or (3, m)
        Start pose(s); a single pose is used for every run.
    t_final, period : float
        Duration and sampling period ``T`` [s], ``0 < T <= t_final``.
    gains : mapping, optional
        ``gamma``, ``k``, ``h``; missing ones are 1.
    saturation, v_max, w_max : optional
        Input limits, see :func:`~.unicycle_steering.limit_inputs`.
    position_noise, heading_noise : float, optional
        Measurement noise standard deviations, >= 0.
    park_radius : float, optional
        Parking radius [m] applied to the *measured* distance.
    n_runs : int, optional
        Number of noise realisations (ignored when ``pose0`` has several columns).
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    SampledRun

    Examples
    --------
    >>> run = simulate_sampled_robot([-1.0, 1.0, 0.0], 25.0, 0.05)
    >>> bool(pose_error(run.pose[:, 0, -1])[0] < 1e-3)
    True
    """
    if saturation not in _SATURATIONS:
        raise ValueError(f"saturation must be one of {_SATURATIONS}, got {saturation!r}")
    values = _params(gains, saturation, park_radius, v_max, w_max)
    t_final = positive(t_final, "t_final")
    period = finite_scalar(period, "period", low=0.0, high=t_final, low_open=True)
    position_noise = finite_scalar(position_noise, "position_noise", low=0.0)
    heading_noise = finite_scalar(heading_noise, "heading_noise", low=0.0)
    p0 = finite_array(pose0, "pose0", ndim=(1, 2))
    if p0.shape[0] != 3:
        raise ValueError(f"pose0 must have shape (3,) or (3, m), got {p0.shape}")
    if p0.ndim == 1:
        if not (isinstance(n_runs, int | np.integer) and n_runs >= 1):
            raise ValueError(f"n_runs must be an integer >= 1, got {n_runs!r}")
        p0 = np.repeat(p0[:, None], int(n_runs), axis=1)
    m = p0.shape[1]
    n_steps = int(np.ceil(t_final / period - 1e-9))
    t = np.arange(n_steps + 1) * period
    pose = np.empty((3, m, n_steps + 1))
    u = np.empty((2, m, n_steps + 1))
    pose[:, :, 0] = p0
    rng = np.random.default_rng(seed)
    scale = np.array([position_noise, position_noise, heading_noise])[:, None]
    noisy = bool(position_noise or heading_noise)
    noise = scale * rng.standard_normal((n_steps, 3, m)) if noisy else None
    gains = (values["gamma"], values["k"], values["h"])
    if saturation != "none":
        v_max, w_max = values["v_max"], values["w_max"]
    for j in range(n_steps):
        measured = pose[:, :, j] + noise[j] if noisy else pose[:, :, j]
        cmd = _control(measured, *gains, values["r_park"])
        if saturation != "none":
            cmd = _limit(cmd, v_max, w_max, saturation)
        u[:, :, j] = cmd
        pose[:, :, j + 1] = _arc(pose[:, :, j], cmd, period)
    u[:, :, -1] = u[:, :, -2] if n_steps else 0.0
    return SampledRun(t, pose, u, "ok", f"{m} run(s), {n_steps} samples of {period:g} s")


def lyapunov_along(pose, gains=None, lam: float = 1.0) -> np.ndarray:
    """``V = (lam z1^2 + h z2^2 + z3^2) / 2`` along poses, with the wrapped polar angles.

    Parameters
    ----------
    pose : array_like, shape (3, ...)
        Poses along the first axis.
    gains : mapping, optional
        Only ``h`` is used (default 1).
    lam : float, optional
        Weight of ``z1^2``, > 0.

    Returns
    -------
    numpy.ndarray
        ``V`` with the shape of ``pose[0]``.

    Examples
    --------
    >>> float(lyapunov_along([-1.0, 0.0, 0.0]) - (1 + 2 * np.pi**2) / 2)
    0.0
    """
    h = positive(dict(gains or {}).get("h", 1.0), "h")
    lam = positive(lam, "lam")
    z1, z2, z3 = to_polar(pose)
    return 0.5 * (lam * z1**2 + h * z2**2 + z3**2)


def pose_error(pose) -> tuple:
    """Distance to the goal [m] and wrapped heading error [rad] of poses.

    Examples
    --------
    >>> pose_error([3.0, 4.0, 2 * np.pi + 0.1])[0], round(float(pose_error([0, 0, 6.3])[1]), 4)
    (5.0, 0.0168)
    """
    p = finite_array(pose, "pose")
    if p.shape[:1] != (3,):
        raise ValueError(f"pose must have 3 entries along axis 0, got {p.shape}")
    dist = np.hypot(p[0], p[1])
    head = np.abs(wrap_angle(p[2]))
    if np.ndim(dist) == 0:
        return float(dist), float(head)
    return dist, head


def path_gap(path, reference) -> float:
    """Largest distance from the points of ``path`` to the polyline ``reference`` [m].

    Used to check that two runs drive along the same curve at different speeds
    (e.g. with scaled input limits). Non-finite columns are ignored.

    Parameters
    ----------
    path, reference : array_like, shape (2, N) or (3, N)
        Positions (a heading row is ignored).

    Returns
    -------
    float

    Examples
    --------
    >>> line = np.array([[0.0, 2.0], [0.0, 0.0]])
    >>> path_gap(np.array([[0.5, 1.5], [0.1, -0.2]]), line)
    0.2
    """
    a = finite_array(np.asarray(path, dtype=float)[:2], "path", ndim=2)
    b = np.asarray(reference, dtype=float)[:2]
    b = b[:, np.all(np.isfinite(b), axis=0)]
    if b.ndim != 2 or b.shape[1] < 2:
        raise ValueError("reference must have at least two finite points")
    start, seg = b[:, :-1], np.diff(b, axis=1)
    length2 = np.maximum(np.sum(seg**2, axis=0), 1e-300)
    worst = 0.0
    for chunk in np.array_split(np.arange(a.shape[1]), max(1, a.shape[1] // 64)):
        rel = a[:, chunk, None] - start[:, None, :]
        s = np.clip(np.sum(rel * seg[:, None, :], axis=0) / length2, 0.0, 1.0)
        d = np.hypot(*(rel - s * seg[:, None, :]))
        worst = max(worst, float(d.min(axis=1).max()))
    return worst
