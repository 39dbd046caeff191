"""Feedforward with feedback trim for reference tracking, state-space form (notes 1.2.2).

For ``x(k+1) = A x(k) + B u(k)`` and a reference ``r(k)``, the feedforward is
chosen so that ``r(k+1) = A r(k) + B u_ff(k)`` and the trim ``u_fb`` acts on
``dx = x - r``. If the reference is not exactly feasible (``r(k+1) - A r(k)`` is
not in the range of ``B``), the least-squares ``u_ff`` leaves a residual
``w(k) = r(k+1) - A r(k) - B u_ff(k)`` and the error dynamics become

    dx(k+1) = A dx(k) + B u_fb(k) - w(k),

which is the notes' equation plus a forcing term (:func:`error_dynamics`
derives both with sympy). The example is a planar vehicle (a point mass with
drag in x and y, zero-order hold) following a curve.

Examples
--------
>>> A, B = planar_vehicle(period=0.1)
>>> r = curve_reference(0.1, 200)
>>> plan = feedforward_inputs(A, B, r)
>>> plan.u_ff.shape, plan.exact
((2, 200), False)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, square_matrix

__all__ = [
    "FeedforwardPlan",
    "TrackingResult",
    "curve_reference",
    "error_dynamics",
    "feedforward_inputs",
    "planar_vehicle",
    "track_reference",
    "trim_gain",
]


def planar_vehicle(period: float = 0.1, mass: float = 2.0, drag: float = 0.5):
    """Zero-order-hold model of a point-mass vehicle in the plane.

    States ``(px, vx, py, vy)`` (m, m/s), inputs ``(Fx, Fy)`` (N); in each
    direction ``m v' = -c v + F``, ``p' = v``, discretised exactly for a force
    held constant over each period.

    Parameters
    ----------
    period : float
        Sampling period in s, in ``(0, 10]``.
    mass : float
        Mass in kg, ``> 0``.
    drag : float
        Drag coefficient in N s/m, ``>= 0``.

    Returns
    -------
    A : numpy.ndarray, shape (4, 4)
    B : numpy.ndarray, shape (4, 2)

    Examples
    --------
    >>> A, B = planar_vehicle(period=0.5, mass=1.0, drag=0.0)  # double integrator
    >>> A[0].tolist(), B[:2, 0].tolist()
    ([1.0, 0.5, 0.0, 0.0], [0.125, 0.5])
    """
    from scipy.linalg import expm

    T = finite_scalar(period, "period", low=0.0, high=10.0, low_open=True)
    m = finite_scalar(mass, "mass", low=0.0, low_open=True)
    c = finite_scalar(drag, "drag", low=0.0)
    Ac = np.array([[0.0, 1.0], [0.0, -c / m]])
    Bc = np.array([[0.0], [1.0 / m]])
    M = np.zeros((3, 3))
    M[:2, :2], M[:2, 2:] = Ac, Bc
    E = expm(M * T)
    Ad, Bd = E[:2, :2], E[:2, 2:]
    A = np.kron(np.eye(2), Ad)
    B = np.kron(np.eye(2), Bd)
    return A, B


def curve_reference(
    period: float,
    n_steps: int,
    kind: str = "figure eight",
    size: float = 5.0,
    lap_time: float = 20.0,
) -> np.ndarray:
    """Positions and velocities of a closed curve, sampled every ``period``.

    Parameters
    ----------
    period : float
        Sampling period in s, ``> 0``.
    n_steps : int
        Number of steps; the reference has ``n_steps + 1`` samples.
    kind : {"figure eight", "circle"}
        ``"figure eight"``: ``px = a sin(w t)``, ``py = (a/2) sin(2 w t)``;
        ``"circle"``: ``px = a sin(w t)``, ``py = a (1 - cos(w t))``.
    size : float
        ``a`` in m, ``> 0``.
    lap_time : float
        Time for one lap in s (``w = 2 pi / lap_time``), ``> 0``.

    Returns
    -------
    numpy.ndarray, shape (4, n_steps + 1)
        Rows ``px, vx, py, vy``.

    Examples
    --------
    >>> r = curve_reference(0.1, 4, kind="circle")
    >>> r[:, 0].tolist()  # starts at the origin moving along +x
    [0.0, 1.5707963267948966, 0.0, 0.0]
    """
    T = finite_scalar(period, "period", low=0.0, low_open=True)
    if not (isinstance(n_steps, int | np.integer) and n_steps >= 1):
        raise ValueError(f"n_steps must be an integer >= 1, got {n_steps!r}")
    a = finite_scalar(size, "size", low=0.0, low_open=True)
    w = 2.0 * np.pi / finite_scalar(lap_time, "lap_time", low=0.0, low_open=True)
    t = T * np.arange(n_steps + 1)
    if kind == "figure eight":
        px, vx = a * np.sin(w * t), a * w * np.cos(w * t)
        py, vy = 0.5 * a * np.sin(2 * w * t), a * w * np.cos(2 * w * t)
    elif kind == "circle":
        px, vx = a * np.sin(w * t), a * w * np.cos(w * t)
        py, vy = a * (1.0 - np.cos(w * t)), a * w * np.sin(w * t)
    else:
        raise ValueError(f"kind must be 'figure eight' or 'circle', got {kind!r}")
    return np.vstack([px, vx, py, vy])


@dataclass(frozen=True)
class FeedforwardPlan:
    """The feedforward of a reference and how well it reproduces it.

    Attributes
    ----------
    u_ff : numpy.ndarray, shape (m, N)
        Feedforward inputs ``u_ff(0..N-1)``.
    residual : numpy.ndarray, shape (n, N)
        ``w(k) = r(k+1) - A r(k) - B u_ff(k)``.
    exact : bool
        Whether the residual is zero up to rounding.

    Examples
    --------
    >>> FeedforwardPlan(np.zeros((1, 3)), np.zeros((2, 3)), True).exact
    True
    """

    u_ff: np.ndarray
    residual: np.ndarray
    exact: bool


def _check_AB(A, B):
    A = square_matrix(A, "A")
    B = finite_array(B, "B", ndim=2)
    if B.shape[0] != A.shape[0]:
        raise ValueError(f"B must have {A.shape[0]} rows (one per state), got shape {B.shape}")
    return A, B


def feedforward_inputs(A, B, r, rtol: float = 1e-9) -> FeedforwardPlan:
    """Solve ``B u_ff(k) = r(k+1) - A r(k)`` for every ``k``: exactly or by least squares.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    r : array_like, shape (n, N + 1)
        Reference states (states along the first axis).
    rtol : float
        The plan is ``exact`` when ``max |w| <= rtol * max(1, max |r|)``.

    Returns
    -------
    FeedforwardPlan
        ``u_ff`` minimises ``|w(k)|`` (Euclidean) at every step.

    Examples
    --------
    >>> A, B = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.5], [1.0]])
    >>> u = np.array([[1.0, -2.0, 0.5]])
    >>> r = np.zeros((2, 4))
    >>> for k in range(3):
    ...     r[:, k + 1] = A @ r[:, k] + B @ u[:, k]
    >>> plan = feedforward_inputs(A, B, r)
    >>> plan.exact, np.allclose(plan.u_ff, u)
    (True, True)
    """
    A, B = _check_AB(A, B)
    r = finite_array(r, "r", ndim=2)
    if r.shape[0] != A.shape[0] or r.shape[1] < 2:
        raise ValueError(f"r must have shape ({A.shape[0]}, N + 1) with N >= 1, got {r.shape}")
    tol = finite_scalar(rtol, "rtol", low=0.0, low_open=True)
    target = r[:, 1:] - A @ r[:, :-1]
    u_ff, *_ = np.linalg.lstsq(B, target, rcond=None)
    residual = target - B @ u_ff
    exact = bool(np.max(np.abs(residual)) <= tol * max(1.0, float(np.max(np.abs(r)))))
    return FeedforwardPlan(u_ff, residual, exact)


def trim_gain(A, B, q: float = 1.0, rho: float = 1.0) -> np.ndarray:
    """Return a stabilising trim gain ``K`` (``u_fb = -K dx``) from a discrete LQR.

    Minimises ``sum(q |dx|^2 + rho |u_fb|^2)``; larger ``q / rho`` gives a
    stiffer trim.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    q, rho : float
        State and input weights, ``> 0``.

    Returns
    -------
    numpy.ndarray, shape (m, n)
        ``K`` with all eigenvalues of ``A - B K`` inside the unit circle.

    Examples
    --------
    >>> A, B = planar_vehicle()
    >>> K = trim_gain(A, B)
    >>> bool(np.max(np.abs(np.linalg.eigvals(A - B @ K))) < 1)
    True
    """
    import control

    A, B = _check_AB(A, B)
    q = finite_scalar(q, "q", low=0.0, low_open=True)
    rho = finite_scalar(rho, "rho", low=0.0, low_open=True)
    K, _, _ = control.dlqr(A, B, q * np.eye(A.shape[0]), rho * np.eye(B.shape[1]))
    return np.asarray(K, dtype=float)


def error_dynamics(n: int = 2, m: int = 1) -> dict:
    """Derive the tracking-error dynamics symbolically, with general ``A`` and ``B``.

    Substitutes ``x = r + dx`` and ``u = u_ff + u_fb`` into ``x(k+1) = A x + B u``
    and uses ``r(k+1) = A r(k) + B u_ff(k) + w(k)`` (``w = 0`` for an exactly
    feasible reference, as in the notes).

    Parameters
    ----------
    n, m : int
        Number of states and inputs (the identity is linear, so small sizes
        with fully symbolic entries prove the general case entry by entry).

    Returns
    -------
    dict
        ``"A", "B", "r", "r_next", "dx", "u_ff", "u_fb", "w"`` (sympy matrices),
        ``"dx_next"`` (``x(k+1) - r(k+1)`` computed from the model) and
        ``"claimed"`` (``A dx + B u_fb - w``).

    Examples
    --------
    >>> e = error_dynamics()
    >>> sp.simplify(e["dx_next"] - e["claimed"]) == sp.zeros(2, 1)
    True
    """
    for value, name in ((n, "n"), (m, "m")):
        if not (isinstance(value, int) and 1 <= value <= 6):
            raise ValueError(f"{name} must be an integer in [1, 6], got {value!r}")
    A = sp.Matrix(n, n, lambda i, j: sp.Symbol(f"a{i + 1}{j + 1}"))
    B = sp.Matrix(n, m, lambda i, j: sp.Symbol(f"b{i + 1}{j + 1}"))

    def vec(name, size):
        return sp.Matrix([sp.Symbol(f"{name}{i + 1}") for i in range(size)])

    r, dx, w = vec("r", n), vec("dx", n), vec("w", n)
    u_ff, u_fb = vec("uff", m), vec("ufb", m)
    r_next = A * r + B * u_ff + w
    x = r + dx
    x_next = A * x + B * (u_ff + u_fb)
    return {
        "A": A,
        "B": B,
        "r": r,
        "r_next": r_next,
        "dx": dx,
        "u_ff": u_ff,
        "u_fb": u_fb,
        "w": w,
        "dx_next": sp.expand(x_next - r_next),
        "claimed": sp.expand(A * dx + B * u_fb - w),
    }


@dataclass(frozen=True)
class TrackingResult:
    """A tracking run: states, inputs and the error to the reference.

    Attributes
    ----------
    trajectory : nlctrl_helpers.core.simulation.Trajectory
        The simulated states (``t`` holds step indices).
    u : numpy.ndarray, shape (m, N)
        Applied inputs ``u_ff + u_fb``.
    u_fb : numpy.ndarray, shape (m, N)
        Trim part of the inputs.
    error : numpy.ndarray, shape (n, N + 1)
        ``x - r``.

    Examples
    --------
    >>> from nlctrl_helpers.core.simulation import Trajectory
    >>> tr = Trajectory(np.arange(2.0), np.zeros((1, 2)), ("x1",))
    >>> TrackingResult(tr, np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 2))).error.shape
    (1, 2)
    """

    trajectory: object
    u: np.ndarray
    u_fb: np.ndarray
    error: np.ndarray

    @property
    def position_error(self) -> np.ndarray:
        """Distance to the reference point, ``|(dx_1, dx_3)|`` for the planar vehicle."""
        return np.hypot(self.error[0], self.error[2])


def _linear_map(A, B):
    """Return the map ``x(k+1) = A x + B u`` (entries of ``A``, ``B`` as parameters), values.

    One symbolic system (and one compiled right-hand side) per shape ``(n, m)``, so a
    new plant (a panel's mass slider) only changes parameter values.
    """
    n, m = B.shape
    if (n, m) not in _MAPS:
        _MAPS[(n, m)] = _build_linear_map(n, m)
    values = {f"A_{i}_{j}": float(A[i, j]) for i in range(n) for j in range(n)}
    values |= {f"B_{i}_{j}": float(B[i, j]) for i in range(n) for j in range(m)}
    return _MAPS[(n, m)], values


_MAPS: dict = {}
_ENTRY_BOUND = 1e300


def _build_linear_map(n, m):
    from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

    xs = sp.symbols(f"x1:{n + 1}")
    us = sp.symbols(f"u1:{m + 1}")
    A = sp.Matrix(n, n, lambda i, j: sp.Symbol(f"A_{i}_{j}"))
    B = sp.Matrix(n, m, lambda i, j: sp.Symbol(f"B_{i}_{j}"))
    entries = [*A, *B]
    params = [Parameter(e, 0.0, -_ENTRY_BOUND, _ENTRY_BOUND) for e in entries]
    rhs = A * sp.Matrix(xs) + B * sp.Matrix(us)
    return SymbolicSystem(xs, rhs, inputs=us, params=params, kind="discrete", name="linear map")


def track_reference(A, B, r, u_ff, K=None, x0=None) -> TrackingResult:
    """Run ``x(k+1) = A x + B (u_ff(k) - K (x(k) - r(k)))`` from ``x0``.

    ``A, B`` are the *true* plant here (they may differ from the model that
    gave ``u_ff`` and ``K``); the run uses :func:`~nlctrl_helpers.core.simulation.iterate_map`.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    r : array_like, shape (n, N + 1)
        Reference.
    u_ff : array_like, shape (m, N)
        Feedforward inputs.
    K : array_like, shape (m, n), optional
        Trim gain; ``None`` means feedforward only.
    x0 : array_like, shape (n,), optional
        Initial state (default ``r(0)``).

    Returns
    -------
    TrackingResult
        ``trajectory.status`` is ``"escaped"`` if the run diverged.

    Examples
    --------
    >>> A, B = planar_vehicle()
    >>> r = curve_reference(0.1, 100)
    >>> plan = feedforward_inputs(A, B, r)
    >>> res = track_reference(A, B, r, plan.u_ff, trim_gain(A, B), x0=r[:, 0] + 0.5)
    >>> bool(res.position_error[-1] < 0.05 < res.position_error[0])
    True
    """
    from nlctrl_helpers.core.simulation import iterate_map

    A, B = _check_AB(A, B)
    n, m = B.shape
    r = finite_array(r, "r", ndim=2)
    if r.shape[0] != n or r.shape[1] < 2:
        raise ValueError(f"r must have shape ({n}, N + 1) with N >= 1, got {r.shape}")
    N = r.shape[1] - 1
    u_ff = finite_array(u_ff, "u_ff", shape=(m, N))
    K = np.zeros((m, n)) if K is None else finite_array(K, "K", shape=(m, n))
    x0 = r[:, 0] if x0 is None else finite_array(x0, "x0", shape=(n,))
    u_fb = np.full((m, N), np.nan)

    def control_law(k, x):
        fb = -K @ (x - r[:, k])
        u_fb[:, k] = fb
        return u_ff[:, k] + fb

    system, entries = _linear_map(A, B)
    traj = iterate_map(system, x0, N, entries, u=control_law, escape_norm=1e6)
    steps = traj.x.shape[1]
    error = np.full((n, N + 1), np.nan)
    error[:, :steps] = traj.x - r[:, :steps]
    return TrackingResult(traj, u_ff + u_fb, u_fb, error)
