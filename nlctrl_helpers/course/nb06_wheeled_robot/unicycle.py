"""The unicycle (wheeled robot) of notes 4.6.3: Cartesian model and polar coordinates.

* :func:`cartesian_model` - ``x' = u1 cos(theta)``, ``y' = u1 sin(theta)``,
  ``theta' = ut`` as a :class:`~nlctrl_helpers.core.systems.SymbolicSystem`.
* :func:`derive_polar_dynamics` - the polar-coordinate dynamics derived from the
  Cartesian model by ``CoordinateChange.transform_field`` (``z1`` radius, ``z2``
  the four-quadrant angle of the position, ``z3 = z2 - theta``).
* :func:`polar_model` - the same dynamics as a system (singular at ``z1 = 0``).
* :func:`to_polar`, :func:`to_cartesian`, :func:`wrap_angle` - numeric
  conversions (vectorised, angles wrapped to ``(-pi, pi]``).
* :func:`sinc` - ``sin(z)/z`` with its limit 1 at ``z = 0``, exact near 0.

The goal pose is the origin with heading 0. Positions are in metres, angles in
radians, time in seconds.

Examples
--------
>>> rhs = derive_polar_dynamics()
>>> rhs[0]
u1*cos(z3)
>>> to_polar([-1.0, 0.0, 0.0]).round(6).tolist()
[1.0, 3.141593, 3.141593]
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array
from nlctrl_helpers.core.symbolic import CoordinateChange
from nlctrl_helpers.core.systems import SymbolicSystem

__all__ = [
    "X",
    "Y",
    "THETA",
    "U1",
    "UT",
    "Z1",
    "Z2",
    "Z3",
    "cartesian_model",
    "derive_polar_dynamics",
    "polar_model",
    "sinc",
    "to_cartesian",
    "to_polar",
    "wrap_angle",
]

#: Cartesian state symbols: position ``x``, ``y`` [m] and heading ``theta`` [rad].
X, Y, THETA = sp.symbols("x y theta", real=True)
#: Inputs: forward speed ``u1`` [m/s] and turn rate ``ut`` [rad/s].
U1, UT = sp.symbols("u1 ut", real=True)
#: Polar coordinates: radius ``z1`` [m], position angle ``z2``, ``z3 = z2 - theta`` [rad].
Z1, Z2, Z3 = sp.symbols("z1 z2 z3", real=True)


def cartesian_model() -> SymbolicSystem:
    """Return the unicycle kinematics (4.38)-(4.40) with inputs ``u1`` and ``ut``.

    Returns
    -------
    SymbolicSystem
        States ``(x, y, theta)``, inputs ``(u1, ut)``.

    Examples
    --------
    >>> model = cartesian_model()
    >>> model.numeric_rhs()(0.0, [0.0, 0.0, 0.0], u=[2.0, 0.5]).tolist()
    [2.0, 0.0, 0.5]
    """
    return SymbolicSystem(
        [X, Y, THETA],
        [U1 * sp.cos(THETA), U1 * sp.sin(THETA), UT],
        inputs=[U1, UT],
        name="unicycle",
    )


def derive_polar_dynamics() -> sp.Matrix:
    """Derive ``(z1', z2', z3')`` from the Cartesian model with sympy.

    The polar coordinates ``z1 = sqrt(x^2 + y^2)``, ``z2 = atan2(y, x)``, ``z3 = z2 - theta``
    (inverse ``x = z1 cos z2``, ``y = z1 sin z2``, ``theta = z2 - z3``, valid for ``z1 > 0``)
    are a :class:`~nlctrl_helpers.core.symbolic.CoordinateChange`; its ``transform_field``
    applies the chain rule along the Cartesian model. Notebook 06 writes the same derivation
    in its cells; this function serves the tests and the errata proofs.

    Returns
    -------
    sympy.Matrix
        Column ``(z1', z2', z3')`` in ``z1, z2, z3, u1, ut``.

    Examples
    --------
    >>> derive_polar_dynamics().T
    Matrix([[u1*cos(z3), -u1*sin(z3)/z1, -u1*sin(z3)/z1 - ut]])
    """
    model = cartesian_model()
    r = sp.Symbol("r", positive=True)  # z1 > 0 while deriving, so sqrt(r^2) = r
    polar = CoordinateChange(
        {r: sp.sqrt(X**2 + Y**2), Z2: sp.atan2(Y, X), Z3: sp.atan2(Y, X) - THETA},
        inverse={X: r * sp.cos(Z2), Y: r * sp.sin(Z2), THETA: Z2 - Z3},
    )
    _, rhs = polar.transform_field(model.rhs, model.states)
    return rhs.subs(r, Z1)


def polar_model() -> SymbolicSystem:
    """Return the open-loop polar dynamics as a system (singular at ``z1 = 0``).

    Returns
    -------
    SymbolicSystem
        States ``(z1, z2, z3)``, inputs ``(u1, ut)``; the right-hand side is
        that of :func:`derive_polar_dynamics`.

    Examples
    --------
    >>> polar_model().numeric_rhs()(0.0, [2.0, 0.0, 0.0], u=[-1.0, 0.0]).tolist()
    [-1.0, 0.0, 0.0]
    """
    rhs = [
        U1 * sp.cos(Z3),
        -U1 * sp.sin(Z3) / Z1,
        -U1 * sp.sin(Z3) / Z1 - UT,
    ]
    return SymbolicSystem([Z1, Z2, Z3], rhs, inputs=[U1, UT], name="unicycle (polar)")


def wrap_angle(angle):
    """Wrap angles to ``(-pi, pi]``.

    Parameters
    ----------
    angle : float or array_like
        Angles in radians.

    Returns
    -------
    float or numpy.ndarray
        The same angles, wrapped.

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2)), float(wrap_angle(-np.pi))
    (-1.5707963267948966, 3.141592653589793)
    """
    a = np.asarray(angle, dtype=float)
    out = np.pi - np.mod(np.pi - a, 2 * np.pi)
    return float(out) if out.ndim == 0 else out


def to_polar(pose):
    """Convert poses ``(x, y, theta)`` to polar coordinates ``(z1, z2, z3)``.

    ``z2 = atan2(y, x)`` and ``z3 = wrap(z2 - theta)`` are wrapped to
    ``(-pi, pi]``. At the goal position (``z1 = 0``) ``atan2`` returns 0: the
    polar angle of the goal itself is undefined, and this is the convention.

    Parameters
    ----------
    pose : array_like, shape (3,) or (3, ...)
        Poses along the first axis.

    Returns
    -------
    numpy.ndarray
        Polar coordinates, same shape.

    Examples
    --------
    >>> to_polar([0.0, 2.0, np.pi / 2]).tolist()
    [2.0, 1.5707963267948966, 0.0]
    """
    p = finite_array(pose, "pose")
    if p.shape[:1] != (3,):
        raise ValueError(f"pose must have 3 entries (x, y, theta) along axis 0, got {p.shape}")
    z2 = np.arctan2(p[1], p[0])
    return np.stack([np.hypot(p[0], p[1]), z2, wrap_angle(z2 - p[2])])


def to_cartesian(z):
    """Convert polar coordinates ``(z1, z2, z3)`` to poses ``(x, y, theta)``.

    The heading is ``theta = z2 - z3``, not wrapped (so a continuous ``z``
    gives a continuous heading).

    Parameters
    ----------
    z : array_like, shape (3,) or (3, ...)
        Polar coordinates along the first axis.

    Returns
    -------
    numpy.ndarray
        Poses, same shape.

    Examples
    --------
    >>> to_cartesian([1.0, np.pi, np.pi]).round(12).tolist()
    [-1.0, 0.0, 0.0]
    """
    q = finite_array(z, "z")
    if q.shape[:1] != (3,):
        raise ValueError(f"z must have 3 entries (z1, z2, z3) along axis 0, got {q.shape}")
    return np.stack([q[0] * np.cos(q[1]), q[0] * np.sin(q[1]), q[1] - q[2]])


def sinc(z):
    """Return ``sin(z)/z``, with the limit 1 at ``z = 0`` (unnormalised sinc).

    ``sin(z)/z`` is accurate to rounding for every ``z != 0`` (also tiny ones),
    so only ``z == 0`` needs the limit; no series switch is needed.

    Parameters
    ----------
    z : float or array_like
        Argument(s) in radians.

    Returns
    -------
    float or numpy.ndarray

    Examples
    --------
    >>> sinc(0.0), sinc(1e-300), bool(np.isclose(sinc(np.pi / 2), 2 / np.pi))
    (1.0, 1.0, True)
    """
    a = np.asarray(z, dtype=float)
    out = np.divide(np.sin(a), a, out=np.ones_like(a), where=a != 0.0)
    return float(out) if out.ndim == 0 else out
