"""Lyapunov steering of the unicycle to the origin (notes 4.6.3), with gains.

The law, in the polar coordinates of :mod:`.unicycle`::

    u1 = -gamma z1 cos z3
    ut = k z3 + gamma (z3 + h z2) cos(z3) sin(z3) / z3

The notes' law is ``gamma = k = h = 1``. With ``V = (lambda z1^2 + h z2^2 +
z3^2) / 2`` it gives ``Vdot = -lambda gamma (z1 cos z3)^2 - k z3^2``, for any
``lambda > 0``. The division by ``z3`` is removable: ``sin(z3)/z3`` is written
with :func:`sympy.sinc` (symbolic) or :func:`.unicycle.sinc`
(numeric), both exact at 0.

* :func:`steering_law`, :func:`polar_closed_loop`, :func:`lyapunov_function`,
  :func:`lyapunov_derivative`, :func:`derive_turn_law` - the symbolic design.
* :func:`angle_eigenvalues` - the linearisation of the angle loop
  ``(z2, z3)``: ``s^2 + k s + gamma^2 h``.
* :func:`steering_control` and :func:`limit_inputs` - the numeric law on
  Cartesian poses (angles wrapped, a parking rule at the goal) and input limits.

Examples
--------
>>> lyapunov_derivative(gains=False)
-z1**2*cos(z3)**2 - z3**2
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive
from nlctrl_helpers.core.lyapunov import lie_derivative
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import (
    U1,
    UT,
    Z1,
    Z2,
    Z3,
    polar_model,
    sinc,
    wrap_angle,
)

__all__ = [
    "GAIN_PARAMS",
    "NOTES_GAINS",
    "LAMBDA",
    "angle_eigenvalues",
    "derive_turn_law",
    "limit_inputs",
    "lyapunov_derivative",
    "lyapunov_function",
    "polar_closed_loop",
    "steering_control",
    "steering_law",
]

_GAMMA, _K, _H = sp.symbols("gamma k h", positive=True)
#: Weight of ``z1^2`` in the Lyapunov function (any positive value works).
LAMBDA = sp.Symbol("lambda", positive=True)

#: Gains as slider parameters (the theory needs all three positive).
GAIN_PARAMS = (
    Parameter(_GAMMA, 1.0, 0.1, 4.0, 0.05, description="speed gain gamma", unit="1/s"),
    Parameter(_K, 1.0, 0.1, 8.0, 0.05, description="turn gain k", unit="1/s"),
    Parameter(_H, 1.0, 0.1, 8.0, 0.05, description="weight h of z2"),
)
#: The notes' law: all gains 1.
NOTES_GAINS = {"gamma": 1.0, "k": 1.0, "h": 1.0}

_SATURATIONS = ("none", "clip", "scale")


def _gain_symbols(gains: bool):
    if gains:
        return _GAMMA, _K, _H
    return sp.S.One, sp.S.One, sp.S.One


def steering_law(*, gains: bool = True, form: str = "sinc") -> dict:
    """Return the steering law ``{u1: ..., ut: ...}`` in the polar coordinates.

    Parameters
    ----------
    gains : bool, optional
        With the gains ``gamma, k, h`` (symbols), or the notes' law (all 1).
    form : {"sinc", "division"}, optional
        ``"division"`` writes ``cos(z3) sin(z3) / z3`` as in the notes
        (undefined at ``z3 = 0``); ``"sinc"`` writes ``cos(z3) sinc(z3)``,
        equal for ``z3 != 0`` and equal to the limit at ``z3 = 0``.

    Returns
    -------
    dict
        ``{U1: expression, UT: expression}``.

    Examples
    --------
    >>> steering_law(gains=False, form="division")[UT]
    z3 + (z2 + z3)*sin(z3)*cos(z3)/z3
    """
    if form not in ("sinc", "division"):
        raise ValueError(f"form must be 'sinc' or 'division', got {form!r}")
    g, k, h = _gain_symbols(gains)
    ratio = sp.sin(Z3) / Z3 if form == "division" else sp.sinc(Z3)
    return {U1: -g * Z1 * sp.cos(Z3), UT: k * Z3 + g * (Z3 + h * Z2) * sp.cos(Z3) * ratio}


@cache
def polar_closed_loop(*, gains: bool = True, form: str = "sinc") -> SymbolicSystem:
    """Return the polar model with the steering law substituted.

    After substituting ``u1``, the ``z1`` in the denominators cancels: the
    closed loop is smooth on all of ``R^3``, including ``z1 = 0``.

    Parameters
    ----------
    gains : bool, optional
        Gains ``gamma, k, h`` as parameters (defaults 1), or the notes' law.
    form : {"sinc", "division"}, optional
        See :func:`steering_law`; ``"sinc"`` (default) can be simulated
        through ``z3 = 0``.

    Returns
    -------
    SymbolicSystem
        States ``(z1, z2, z3)``, outputs ``u1``, ``ut`` (cached: the same
        object for the same arguments).

    Examples
    --------
    >>> polar_closed_loop(gains=False).rhs[1]
    sin(z3)*cos(z3)
    """
    params = GAIN_PARAMS if gains else ()
    return polar_model().close_loop(
        steering_law(gains=gains, form=form), params=params, name="unicycle (polar, closed)"
    )


def lyapunov_function(*, gains: bool = True):
    """Return ``V = (lambda z1^2 + h z2^2 + z3^2) / 2`` (notes: ``z'z / 2``).

    Parameters
    ----------
    gains : bool, optional
        With ``lambda`` and ``h`` (symbols), or the notes' ``V = z'z / 2``.

    Returns
    -------
    sympy expression

    Examples
    --------
    >>> lyapunov_function(gains=False)
    z1**2/2 + z2**2/2 + z3**2/2
    """
    if gains:
        return (LAMBDA * Z1**2 + _H * Z2**2 + Z3**2) / 2
    return (Z1**2 + Z2**2 + Z3**2) / 2


def lyapunov_derivative(*, gains: bool = True):
    """Return ``Vdot`` along the closed loop, computed with sympy.

    The law is used in the notes' division form (``z3 != 0``); expanding the
    Lie derivative cancels the ``z1`` and ``z3`` denominators (no general
    ``simplify`` needed). The result is a smooth expression, so it also holds
    at ``z3 = 0`` by continuity.

    Parameters
    ----------
    gains : bool, optional
        With gains (``-lambda gamma z1^2 cos^2 z3 - k z3^2``) or the notes'
        law (``-(z1 cos z3)^2 - z3^2``).

    Returns
    -------
    sympy expression

    Examples
    --------
    >>> lyapunov_derivative()
    -gamma*lambda*z1**2*cos(z3)**2 - k*z3**2
    """
    closed = polar_closed_loop(gains=gains, form="division")
    vdot = lie_derivative(lyapunov_function(gains=gains), closed)
    return sp.expand(vdot)


def derive_turn_law():
    """Solve ``Vdot = -lambda gamma (z1 cos z3)^2 - k z3^2`` for the turn rate ``ut``.

    With ``u1 = -gamma z1 cos z3`` substituted, ``Vdot`` of the weighted
    ``V`` is affine in ``ut``; requiring the target decrease gives one
    solution, the gains law of :func:`steering_law` (division form).

    Returns
    -------
    sympy expression
        ``ut`` in ``z2, z3`` and the gains.

    Examples
    --------
    >>> from nlctrl_helpers.core.symbolic import check_identity
    >>> check_identity(derive_turn_law(), steering_law(form="division")[UT]).holds
    True
    """
    g = _GAMMA
    f = polar_model().rhs.subs(U1, -g * Z1 * sp.cos(Z3))
    vdot = lie_derivative(lyapunov_function(gains=True), (f, [Z1, Z2, Z3]))
    target = -LAMBDA * g * (Z1 * sp.cos(Z3)) ** 2 - _K * Z3**2
    # one linear equation in ut: solve's simplification and check only cost time
    (solution,) = sp.solve(vdot - target, UT, check=False, simplify=False)
    return sp.expand(solution)


def angle_eigenvalues(gamma: float = 1.0, k: float = 1.0, h: float = 1.0) -> np.ndarray:
    """Eigenvalues of the angle loop linearised at 0: roots of ``s^2 + k s + gamma^2 h``.

    Near the goal ``z2' = gamma z3`` and ``z3' = -gamma h z2 - k z3``
    (and ``z1' = -gamma z1``): the angles settle at the rate ``-Re(s)``,
    critically damped for ``k = 2 gamma sqrt(h)``.

    Parameters
    ----------
    gamma, k, h : float
        Gains, all > 0.

    Returns
    -------
    numpy.ndarray
        The two eigenvalues (complex), sorted by real part.

    Examples
    --------
    >>> angle_eigenvalues(1.0, 2.0, 1.0).real.tolist()
    [-1.0, -1.0]
    """
    gamma, k, h = positive(gamma, "gamma"), positive(k, "k"), positive(h, "h")
    ev = np.linalg.eigvals(np.array([[0.0, gamma], [-gamma * h, -k]])).astype(complex)
    return ev[np.argsort(ev.real, kind="stable")]


def _gains(gamma, k, h):
    return positive(gamma, "gamma"), positive(k, "k"), positive(h, "h")


def steering_control(
    pose, gamma: float = 1.0, k: float = 1.0, h: float = 1.0, *, park_radius: float = 0.0
) -> np.ndarray:
    """Evaluate the steering law at Cartesian poses (vectorised).

    The polar angles are wrapped to ``(-pi, pi]`` (:func:`~.unicycle.to_polar`).
    Within ``park_radius`` of the goal the polar angle ``z2`` carries no
    information (it is undefined at the goal), so the robot stops driving and
    turns in place to the goal heading: ``u1 = 0``, ``ut = -k wrap(theta)``.

    Parameters
    ----------
    pose : array_like, shape (3,) or (3, m)
        Poses ``(x, y, theta)``.
    gamma, k, h : float, optional
        Gains, all > 0 (the notes' law: all 1).
    park_radius : float, optional
        Parking radius in metres, >= 0.

    Returns
    -------
    numpy.ndarray, shape (2,) or (2, m)
        ``(u1, ut)``.

    Examples
    --------
    >>> steering_control([1.0, 0.0, 0.0]).tolist()  # facing away: reverse straight in
    [-1.0, 0.0]
    >>> steering_control([1e-4, 0.0, 0.5], park_radius=1e-3).tolist()
    [0.0, -0.5]
    """
    gamma, k, h = _gains(gamma, k, h)
    park_radius = finite_scalar(park_radius, "park_radius", low=0.0)
    p = finite_array(pose, "pose")
    if p.shape[:1] != (3,):
        raise ValueError(f"pose must have 3 entries (x, y, theta) along axis 0, got {p.shape}")
    return _control(p, gamma, k, h, park_radius)


def _control(p, gamma, k, h, park_radius):
    """Evaluate the law of :func:`steering_control` without input checks (inner loops)."""
    z1 = np.hypot(p[0], p[1])
    z2 = np.arctan2(p[1], p[0])
    a = z2 - p[2]
    z3 = np.arctan2(np.sin(a), np.cos(a))  # wrapped to (-pi, pi]
    c3 = np.cos(z3)
    u1 = -gamma * z1 * c3
    ut = k * z3 + gamma * (z3 + h * z2) * c3 * sinc(z3)
    parked = z1 < park_radius
    if np.any(parked):
        u1 = np.where(parked, 0.0, u1)
        ut = np.where(parked, -k * wrap_angle(p[2]), ut)
    return np.array([u1, ut], dtype=float)


def limit_inputs(u, v_max: float, w_max: float, mode: str = "scale") -> np.ndarray:
    """Enforce ``|u1| <= v_max`` and ``|ut| <= w_max``.

    Parameters
    ----------
    u : array_like, shape (2,) or (2, m)
        Inputs ``(u1, ut)``.
    v_max, w_max : float
        Speed limit [m/s] and turn-rate limit [rad/s], both > 0.
    mode : {"none", "clip", "scale"}, optional
        ``"clip"`` clips each input on its own (changes the direction of
        motion, and ``Vdot <= 0`` is lost); ``"scale"`` divides both by the
        same factor ``max(1, |u1|/v_max, |ut|/w_max)``: for this driftless
        system that only slows the motion along the same path, and ``Vdot``
        keeps its sign. ``"none"`` returns ``u`` unchanged.

    Returns
    -------
    numpy.ndarray
        Limited inputs, same shape.

    Examples
    --------
    >>> limit_inputs([4.0, 1.0], 2.0, 2.0, "clip").tolist()
    [2.0, 1.0]
    >>> limit_inputs([4.0, 1.0], 2.0, 2.0, "scale").tolist()
    [2.0, 0.5]
    """
    if mode not in _SATURATIONS:
        raise ValueError(f"mode must be one of {_SATURATIONS}, got {mode!r}")
    v_max, w_max = positive(v_max, "v_max"), positive(w_max, "w_max")
    u = finite_array(u, "u")
    if u.shape[:1] != (2,):
        raise ValueError(f"u must have 2 entries (u1, ut) along axis 0, got {u.shape}")
    return _limit(u, v_max, w_max, mode)


def _limit(u, v_max, w_max, mode):
    """Apply the limits of :func:`limit_inputs` without input checks (inner loops)."""
    if mode == "none":
        return u.copy()
    if mode == "clip":
        return np.array([np.clip(u[0], -v_max, v_max), np.clip(u[1], -w_max, w_max)])
    factor = np.maximum(1.0, np.maximum(np.abs(u[0]) / v_max, np.abs(u[1]) / w_max))
    return u / factor
