"""Linear-quadratic references for section 2: Riccati recursion, LQR, horizon stability.

For ``x[k+1] = A x_k + B u_k`` and the cost
``J = sum_{k=0}^{T-1} (x_k' Q x_k + u_k' R u_k) + x_T' P x_T`` the unconstrained optimum
is known in closed form: the backward Riccati recursion gives ``u_k = -K_k x_k``. These
functions are the independent yardsticks against which the nonlinear solvers of
:mod:`.optimal_control` and :mod:`.mpc` are tested.

* :func:`finite_horizon_lq` - gains ``K_0..K_{T-1}`` and cost-to-go matrices ``P_0..P_T``;
* :func:`lqr` - infinite-horizon gain and DARE solution (scipy's DARE solver);
* :func:`horizon_stability` - spectral radius of ``A - B K_0(T)`` for each horizon ``T``:
  does receding-horizon control with horizon ``T`` stabilise the linearised plant?
* :func:`linear_feedback` - ``u = -K x``, optionally clipped to input bounds.

Examples
--------
>>> import numpy as np
>>> K, P = lqr([[1.0]], [[1.0]], [[1.0]], [[1.0]])
>>> round(float(P[0, 0]), 6)  # golden ratio: P = 1 + P/(1 + P)
1.618034
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from nlctrl_helpers.core._validate import finite_array, square_matrix

__all__ = ["finite_horizon_lq", "horizon_stability", "linear_feedback", "lqr"]


def _check_weights(A, B, Q, R, P=None):
    A = square_matrix(A, "A")
    n = A.shape[0]
    B = finite_array(B, "B", ndim=(1, 2))
    B = B.reshape(n, -1) if B.ndim == 1 else B
    if B.shape[0] != n:
        raise ValueError(f"B must have {n} rows (one per state), got shape {B.shape}")
    m = B.shape[1]
    Q = psd_matrix(Q, "Q", n, strict=False)
    R = psd_matrix(R, "R", m, strict=True)
    P = np.zeros((n, n)) if P is None else psd_matrix(P, "P", n, strict=False)
    return A, B, Q, R, P


def psd_matrix(M, name: str, size: int, *, strict: bool) -> np.ndarray:
    """Return a weight as a symmetric ``(size, size)`` matrix, checked (semi)definite.

    A scalar means ``M * I`` and a row a diagonal; ``strict`` asks for definite.

    Examples
    --------
    >>> psd_matrix(2.0, "R", 2, strict=True).tolist()
    [[2.0, 0.0], [0.0, 2.0]]
    """
    M = np.atleast_2d(finite_array(M, name, ndim=(0, 1, 2)))
    if M.shape == (1, 1) and size > 1:
        M = M[0, 0] * np.eye(size)
    elif M.shape == (1, size) and size > 1:
        M = np.diag(M[0])
    if M.shape != (size, size):
        raise ValueError(f"{name} must be a scalar, a length-{size} diagonal or {size}x{size}")
    if not np.allclose(M, M.T, rtol=1e-10, atol=1e-12):
        raise ValueError(f"{name} must be symmetric")
    low = float(np.linalg.eigvalsh((M + M.T) / 2).min())
    scale = max(1.0, float(np.abs(M).max()))
    if strict and low <= 1e-12 * scale:
        raise ValueError(
            f"{name} must be positive definite (eigenvalues in (0, inf)), got min {low:g}"
        )
    if not strict and low < -1e-10 * scale:
        raise ValueError(
            f"{name} must be positive semidefinite (eigenvalues in [0, inf)), got min {low:g}"
        )
    return (M + M.T) / 2


def finite_horizon_lq(A, B, Q, R, horizon: int, P=None):
    """Backward Riccati recursion for the finite-horizon linear-quadratic problem.

    Minimises ``sum_{k=0}^{T-1} (x_k'Qx_k + u_k'Ru_k) + x_T'P x_T`` subject to
    ``x[k+1] = A x_k + B u_k`` (no constraints). With ``P_T = P``:
    ``K_k = (R + B'P_{k+1}B)^{-1} B'P_{k+1}A`` and
    ``P_k = Q + A'P_{k+1}(A - B K_k)``; the optimal input is ``u_k = -K_k x_k`` and
    the optimal cost from ``x_0`` is ``x_0' P_0 x_0``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    Q : array_like
        State weight, positive semidefinite (scalar, diagonal or matrix).
    R : array_like
        Input weight, positive definite.
    horizon : int
        Number of stages ``T >= 1``.
    P : array_like, optional
        Terminal weight (zero by default).

    Returns
    -------
    K : numpy.ndarray, shape (T, m, n)
        Time-varying gains, ``K[k]`` for stage ``k``.
    Ps : numpy.ndarray, shape (T + 1, n, n)
        Cost-to-go matrices ``P_0..P_T``.

    Examples
    --------
    >>> K, Ps = finite_horizon_lq([[1.2]], [[1.0]], 1.0, 10.0, 2)
    >>> K[:, 0, 0].round(4).tolist()  # last stage: no reason to act without terminal cost
    [0.1091, 0.0]
    """
    A, B, Q, R, P = _check_weights(A, B, Q, R, P)
    if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
        raise ValueError(f"horizon must be an integer >= 1, got {horizon!r}")
    n, m = B.shape
    Ks = np.zeros((horizon, m, n))
    Ps = np.zeros((horizon + 1, n, n))
    Ps[horizon] = P
    for k in range(horizon - 1, -1, -1):
        Pn = Ps[k + 1]
        Ks[k] = np.linalg.solve(R + B.T @ Pn @ B, B.T @ Pn @ A)
        Pk = Q + A.T @ Pn @ (A - B @ Ks[k])
        Ps[k] = (Pk + Pk.T) / 2
    return Ks, Ps


def lqr(A, B, Q, R):
    """Infinite-horizon discrete LQR gain and DARE solution.

    The DARE is solved by :func:`scipy.linalg.solve_discrete_are` (python-control's ``dlqr``
    gives the same answer, tested, but importing python-control takes a second or more).

    Parameters
    ----------
    A, B : array_like
        Plant matrices, shapes ``(n, n)`` and ``(n, m)``.
    Q, R : array_like
        Weights (``Q`` positive semidefinite, ``R`` positive definite).

    Returns
    -------
    K : numpy.ndarray, shape (m, n)
        Gain of ``u = -K x``.
    P : numpy.ndarray, shape (n, n)
        Solution of the discrete algebraic Riccati equation: ``x'Px`` is the optimal
        infinite-horizon cost, and the natural MPC terminal cost.

    Examples
    --------
    >>> A, B = np.array([[1.0, 0.1], [0.0, 1.0]]), np.array([[0.0], [0.1]])
    >>> K, P = lqr(A, B, 1.0, 1.0)
    >>> K.shape, bool(np.max(np.abs(np.linalg.eigvals(A - B @ K))) < 1)
    ((1, 2), True)
    """
    from scipy.linalg import solve_discrete_are

    A, B, Q, R, _ = _check_weights(A, B, Q, R)
    try:
        P = solve_discrete_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ValueError(
            f"the DARE has no stabilising solution for these A, B, Q, R: {exc}"
        ) from None
    P = (P + P.T) / 2
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    return K, P


def horizon_stability(A, B, Q, R, horizons: Sequence[int], P=None) -> np.ndarray:
    """Spectral radius of the receding-horizon closed loop ``A - B K_0(T)`` per horizon.

    Receding-horizon control of a linear plant without constraints applies only the
    first gain ``K_0`` of the horizon-``T`` problem, at every step. The closed loop is
    stable exactly when the returned spectral radius is below 1.

    Parameters
    ----------
    A, B, Q, R : array_like
        Plant and weights as in :func:`finite_horizon_lq`.
    horizons : sequence of int
        Horizons ``T >= 1`` to test.
    P : array_like, optional
        Terminal weight (none by default).

    Returns
    -------
    numpy.ndarray, shape (len(horizons),)
        ``max |eig(A - B K_0(T))|``.

    Examples
    --------
    >>> rho = horizon_stability([[1.2]], [[1.0]], 1.0, 10.0, [1, 2, 20])
    >>> rho.round(4).tolist()  # T=1: u=0, the open loop; long horizons stabilise
    [1.2, 1.0909, 0.7118]
    """
    A, B, Q, R, P = _check_weights(A, B, Q, R, P)
    horizons = list(horizons)
    if not horizons:
        raise ValueError("horizons must contain at least one horizon")
    out = []
    for T in horizons:
        K, _ = finite_horizon_lq(A, B, Q, R, T, P)
        out.append(float(np.max(np.abs(np.linalg.eigvals(A - B @ K[0])))))
    return np.array(out)


def linear_feedback(K, u_bounds=None):
    """State feedback ``u = -K x``, optionally clipped to input bounds (saturation).

    Parameters
    ----------
    K : array_like, shape (m, n)
        Feedback gain.
    u_bounds : tuple (low, high), optional
        Input bounds (scalars or length-``m`` arrays); the input is clipped to them,
        which is what an actuator does to a controller designed without constraints.

    Returns
    -------
    callable
        ``law(k, x) -> u`` of shape ``(m,)``, the form
        :func:`~nlctrl_helpers.core.simulation.iterate_map` accepts as ``u``.

    Examples
    --------
    >>> law = linear_feedback([[2.0, 1.0]], u_bounds=(-1.0, 1.0))
    >>> law(0, np.array([0.1, 0.1])).tolist(), law(0, np.array([3.0, 0.0])).tolist()
    ([-0.30000000000000004], [-1.0])
    """
    K = np.atleast_2d(finite_array(K, "K", ndim=(1, 2)))
    m = K.shape[0]
    if u_bounds is None:
        low, high = np.full(m, -np.inf), np.full(m, np.inf)
    else:
        low, high = bounds_pair(u_bounds, "u_bounds", m)

    def law(k, x):
        return np.clip(-K @ np.asarray(x, dtype=float), low, high)

    return law


def bounds_pair(bounds, name: str, size: int):
    """Return ``(low, high)`` arrays of length ``size``; ``None`` or +-inf means unbounded.

    Examples
    --------
    >>> [a.tolist() for a in bounds_pair((None, 1.0), "u_bounds", 2)]
    [[-inf, -inf], [1.0, 1.0]]
    """
    if not (isinstance(bounds, tuple | list) and len(bounds) == 2):
        raise ValueError(f"{name} must be a pair (low, high), got {bounds!r}")
    out = []
    for side, value, default in (("low", bounds[0], -np.inf), ("high", bounds[1], np.inf)):
        arr = np.full(size, default) if value is None else np.asarray(value, dtype=float)
        if arr.ndim == 0:
            arr = np.full(size, float(arr))
        if arr.shape != (size,) or np.any(np.isnan(arr)):
            raise ValueError(f"{name} {side} must be a number or {size} numbers, got {value!r}")
        out.append(arr.astype(float))
    low, high = out
    if np.any(low > high) or np.any(low == np.inf) or np.any(high == -np.inf):
        raise ValueError(
            f"{name} are infeasible: need low <= high for every entry, got low={low.tolist()}, "
            f"high={high.tolist()}"
        )
    return low, high
