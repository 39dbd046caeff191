"""Example systems of notebook 04 (notes 4.2-4.5), each separating two stability notions.

Continuous time (``xdot = f(x)``, equilibrium at the origin):

=========================  =====================================================
:func:`harmonic_oscillator`  stable, not attractive (closed orbits)
:func:`damped_oscillator`    exponentially stable (linear, damping ``c``)
:func:`cubic_decay`          asymptotically but not exponentially stable
:func:`local_cubic`          locally, not globally, asymptotically stable
:func:`quadratic_escape`     unstable (finite escape on one side)
:func:`vinograd`             attractive but **not** stable (Vinograd 1957)
:func:`cubic_oscillator`     linearisation inconclusive; the cubic sign decides
:func:`damped_pendulum`      the energy gives only ``Vdot <= 0``
:func:`reversed_van_der_pol` bounded basin of attraction (a limit cycle)
=========================  =====================================================

Discrete time: :func:`linear_map`, :func:`saturating_map` (``x/(1+x^2)``).

Plus :func:`pendulum_lyapunov` (weighted candidates for the pendulum),
:func:`fit_exponential_bound` and :func:`lyapunov_exponential_bound`
(the constants ``a, b`` of ``||x(t)|| <= a ||x0|| exp(-b t)``).

Examples
--------
>>> sys = cubic_oscillator()
>>> sys.state_names, [str(e) for e in sys.rhs]
(('x1', 'x2'), ['sigma*x1**3 + x2', 'sigma*x2**3 - x1'])
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive, square_matrix
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

__all__ = [
    "harmonic_oscillator",
    "damped_oscillator",
    "cubic_decay",
    "local_cubic",
    "quadratic_escape",
    "vinograd",
    "cubic_oscillator",
    "damped_pendulum",
    "pendulum_lyapunov",
    "reversed_van_der_pol",
    "van_der_pol",
    "linear_map",
    "saturating_map",
    "fit_exponential_bound",
    "lyapunov_exponential_bound",
]

X1, X2 = sp.symbols("x1 x2", real=True)
X = sp.Symbol("x", real=True)


def harmonic_oscillator() -> SymbolicSystem:
    """Return ``x1' = x2, x2' = -omega^2 x1``: stable, not attractive.

    Examples
    --------
    >>> harmonic_oscillator().param_defaults
    {'omega': 1.0}
    """
    w = sp.Symbol("omega", positive=True)
    return SymbolicSystem(
        [X1, X2],
        [X2, -(w**2) * X1],
        params=[Parameter(w, 1.0, 0.2, 3.0, description="frequency", unit="rad/s")],
        name="harmonic oscillator",
    )


def damped_oscillator() -> SymbolicSystem:
    """Return ``x1' = x2, x2' = -x1 - c x2``: exponentially stable for ``c > 0``.

    Examples
    --------
    >>> damped_oscillator().linearize([0, 0], [], {"c": 1.0}, 0.0)[0]
    array([[ 0.,  1.],
           [-1., -1.]])
    """
    c = sp.Symbol("c", nonnegative=True)
    return SymbolicSystem(
        [X1, X2],
        [X2, -X1 - c * X2],
        params=[Parameter(c, 1.0, 0.0, 3.0, description="damping", unit="1/s")],
        name="damped oscillator",
    )


def cubic_decay() -> SymbolicSystem:
    """Return ``x' = -x^3``: asymptotically stable, not exponentially.

    The solution ``x0 / sqrt(1 + 2 x0^2 t)`` decays like ``1/sqrt(t)``.

    Examples
    --------
    >>> cubic_decay().rhs[0]
    -x**3
    """
    return SymbolicSystem([X], [-(X**3)], name="cubic decay")


def local_cubic() -> SymbolicSystem:
    """Return ``x' = -x + x^3``: asymptotically stable for ``|x0| < 1`` only.

    From ``|x0| > 1`` the solution escapes in finite time.

    Examples
    --------
    >>> local_cubic().rhs[0]
    x**3 - x
    """
    return SymbolicSystem([X], [-X + X**3], name="local cubic")


def quadratic_escape() -> SymbolicSystem:
    """Return ``x' = x^2``: unstable (attracts from ``x0 < 0``, escapes from ``x0 > 0``).

    Examples
    --------
    >>> quadratic_escape().rhs[0]
    x**2
    """
    return SymbolicSystem([X], [X**2], name="quadratic escape")


def vinograd() -> SymbolicSystem:
    """Return Vinograd's system: every solution tends to 0, yet 0 is not stable.

    ``x' = (x^2 (y - x) + y^5) / (r^2 (1 + r^4))``,
    ``y' = y^2 (y - 2x) / (r^2 (1 + r^4))`` with ``r^2 = x^2 + y^2``
    (the field is 0 at the origin by continuous extension; do not start there).

    Examples
    --------
    >>> f = vinograd().numeric_rhs()
    >>> f(0.0, [1.0, 0.0]).tolist()
    [-0.5, -0.0]
    """
    r2 = X1**2 + X2**2
    den = r2 * (1 + r2**2)
    return SymbolicSystem(
        [X1, X2],
        [(X1**2 * (X2 - X1) + X2**5) / den, X2**2 * (X2 - 2 * X1) / den],
        name="Vinograd",
    )


def cubic_oscillator() -> SymbolicSystem:
    """Return ``x1' = x2 + sigma x1^3, x2' = -x1 + sigma x2^3``.

    The linearisation is a centre for every ``sigma``; with ``V = x1^2 + x2^2``,
    ``Vdot = 2 sigma (x1^4 + x2^4)``: globally asymptotically stable for
    ``sigma < 0``, stable for ``sigma = 0``, unstable for ``sigma > 0``.

    Examples
    --------
    >>> cubic_oscillator().param_defaults
    {'sigma': -1.0}
    """
    s = sp.Symbol("sigma", real=True)
    return SymbolicSystem(
        [X1, X2],
        [X2 + s * X1**3, -X1 + s * X2**3],
        params=[Parameter(s, -1.0, -1.0, 1.0, description="cubic sign")],
        name="cubic oscillator",
    )


def damped_pendulum() -> SymbolicSystem:
    """Return the damped pendulum ``x1' = x2, x2' = -a sin(x1) - b x2``.

    ``x1`` is the angle from the hanging position [rad], ``x2`` the rate
    [rad/s], ``a = g/l`` [1/s^2] and ``b = k/m`` [1/s] the damping.

    Examples
    --------
    >>> damped_pendulum().param_defaults
    {'a': 1.0, 'b': 0.5}
    """
    a, b = sp.symbols("a b", positive=True)
    return SymbolicSystem(
        [X1, X2],
        [X2, -a * sp.sin(X1) - b * X2],
        params=[
            Parameter(a, 1.0, 0.2, 5.0, description="g/l", unit="1/s^2"),
            Parameter(b, 0.5, 0.05, 2.0, description="damping k/m", unit="1/s"),
        ],
        name="damped pendulum",
    )


def pendulum_lyapunov(p12=None):
    """Return the pendulum candidate ``V = a (1 - cos x1) + x'Px/2``.

    The weights are ``P = [[b p12, p12], [p12, 1]]``, positive definite for ``0 <= p12 < b``
    (semi-definite at ``p12 = 0``).

    ``p12 = 0`` is the mechanical energy, whose derivative ``-b x2^2`` is only
    negative *semi*-definite. For ``0 < p12 < b``,
    ``Vdot = -a p12 x1 sin(x1) - (b - p12) x2^2`` is negative definite on
    ``|x1| < pi`` (Khalil, *Nonlinear Systems*, Example 4.4).

    Parameters
    ----------
    p12 : sympy expression or float, optional
        The cross weight; the symbol ``p12`` by default.

    Returns
    -------
    sympy expression
        ``V`` in ``x1, x2, a, b`` (and ``p12``).

    Examples
    --------
    >>> from nlctrl_helpers.core.lyapunov import lie_derivative
    >>> V = pendulum_lyapunov(0)
    >>> sp.simplify(lie_derivative(V, damped_pendulum()))
    -b*x2**2
    """
    a, b = sp.symbols("a b", positive=True)
    w = sp.Symbol("p12", real=True) if p12 is None else sp.sympify(p12)
    x = sp.Matrix([X1, X2])
    P = sp.Matrix([[b * w, w], [w, 1]])
    return a * (1 - sp.cos(X1)) + (x.T * P * x)[0] / 2


def reversed_van_der_pol() -> SymbolicSystem:
    """Return ``x1' = -x2, x2' = x1 + mu (x1^2 - 1) x2`` (Van der Pol in reverse time).

    The origin is asymptotically stable; its basin of attraction is the inside
    of the unstable limit cycle (the stable cycle of :func:`van_der_pol`).
    Outside it, solutions escape.

    Examples
    --------
    >>> reversed_van_der_pol().linearize([0, 0], [], {"mu": 1.0}, 0.0)[0]
    array([[ 0., -1.],
           [ 1., -1.]])
    """
    mu = sp.Symbol("mu", positive=True)
    return SymbolicSystem(
        [X1, X2],
        [-X2, X1 + mu * (X1**2 - 1) * X2],
        params=[Parameter(mu, 1.0, 0.2, 3.0, description="nonlinearity")],
        name="reversed Van der Pol",
    )


def van_der_pol() -> SymbolicSystem:
    """Return ``x1' = x2, x2' = -x1 + mu (1 - x1^2) x2`` (its limit cycle attracts).

    Examples
    --------
    >>> van_der_pol().param_defaults
    {'mu': 1.0}
    """
    mu = sp.Symbol("mu", positive=True)
    return SymbolicSystem(
        [X1, X2],
        [X2, -X1 + mu * (1 - X1**2) * X2],
        params=[Parameter(mu, 1.0, 0.2, 3.0, description="nonlinearity")],
        name="Van der Pol",
    )


def linear_map(A, name: str = "linear map") -> SymbolicSystem:
    """Return the discrete-time system ``x[k+1] = A x[k]``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The matrix.
    name : str, optional
        Label.

    Examples
    --------
    >>> from nlctrl_helpers.core.simulation import iterate_map
    >>> iterate_map(linear_map([[0.5]]), [2.0], 2).x[0].tolist()
    [2.0, 1.0, 0.5]
    """
    A = square_matrix(A, "A")
    xs = sp.symbols(f"x1:{A.shape[0] + 1}", real=True)
    M = sp.Matrix(A.tolist()) * sp.Matrix(xs)
    return SymbolicSystem(list(xs), list(M), kind="discrete", name=name)


def saturating_map() -> SymbolicSystem:
    """Return ``x[k+1] = x[k] / (1 + x[k]^2)``: globally asymptotically, not exponentially, stable.

    With ``V = |x|``: ``V(x+) - V(x) = -|x|^3 / (1 + x^2)``, a class-K-infinity
    decrease, so Theorem 4.6 applies.

    Examples
    --------
    >>> saturating_map().rhs[0]
    x/(x**2 + 1)
    """
    return SymbolicSystem([X], [X / (1 + X**2)], kind="discrete", name="saturating map")


def fit_exponential_bound(t, x, b: float) -> float:
    """Return the smallest ``a`` with ``||x(t)|| <= a ||x(t0)|| exp(-b (t - t0))`` on the samples.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times, ``t[0] = t0``.
    x : array_like, shape (n, N) or (n, m, N)
        One trajectory or a batch (as ``Trajectory.x``); runs starting at 0 are ignored.
    b : float
        Decay rate, ``b >= 0``.

    Returns
    -------
    float
        The fitted ``a`` (at least 1). It grows with the horizon when ``b`` exceeds the
        true decay rate, so compare fits on two horizons before trusting one.

    Examples
    --------
    >>> t = np.linspace(0, 5, 51)
    >>> x = np.exp(-t)[None, :] * np.array([[2.0]])
    >>> round(fit_exponential_bound(t, x, 0.5), 6)
    1.0
    """
    t = finite_array(t, "t", ndim=1)
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 2:
        arr = arr[:, None, :]
    if arr.ndim != 3 or arr.shape[-1] != t.size:
        raise ValueError(
            f"x must have shape (n, N) or (n, m, N) with N = {t.size}, got {arr.shape}"
        )
    b = finite_scalar(b, "b", low=0.0)
    norms = np.linalg.norm(arr, axis=0)
    n0 = norms[:, 0]
    keep = n0 > 0
    if not np.any(keep):
        raise ValueError("x must contain a run with a nonzero initial state")
    ratio = norms[keep] / n0[keep, None] * np.exp(b * (t - t[0]))[None, :]
    return float(np.nanmax(ratio))


def lyapunov_exponential_bound(A, Q=None) -> tuple[float, float]:
    """Return ``(a, b)`` with ``||exp(A t) x0|| <= a ||x0|| exp(-b t)`` proved by ``V = x'Px``.

    With ``A'P + PA = -Q``: ``Vdot = -x'Qx <= -(lambda_min(Q)/lambda_max(P)) V``, so
    ``a = sqrt(lambda_max(P) / lambda_min(P))`` and
    ``b = lambda_min(Q) / (2 lambda_max(P))``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Hurwitz matrix.
    Q : array_like, shape (n, n), optional
        Symmetric positive definite; identity by default.

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> a, b = lyapunov_exponential_bound([[-1.0, 0.0], [0.0, -1.0]])
    >>> float(a), float(b)
    (1.0, 1.0)
    """
    from nlctrl_helpers.core.lyapunov import solve_continuous_lyapunov

    A = square_matrix(A, "A")
    Q = np.eye(A.shape[0]) if Q is None else square_matrix(Q, "Q")
    P = solve_continuous_lyapunov(A, Q)
    lp = np.linalg.eigvalsh(P)
    lq = np.linalg.eigvalsh((Q + Q.T) / 2)
    positive(lq[0], "smallest eigenvalue of Q")
    return float(np.sqrt(lp[-1] / lp[0])), float(lq[0] / (2 * lp[-1]))
