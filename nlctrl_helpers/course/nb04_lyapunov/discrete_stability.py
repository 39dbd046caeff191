"""Stability of ``x[k+1] = A x[k]``: the notes' norm argument against ``V = x'Px`` (notes 4.5).

The notes argue for Theorem 4.7 with ``V = ||x||`` and the bound
``||A x|| <= lambda_A ||x||`` (``lambda_A`` the spectral radius). That bound
holds for *normal* matrices (``A A' = A' A``), whose induced 2-norm equals the
spectral radius, and fails for non-normal ones, whose norm ``||x_k||`` can grow
for many steps before it decays (erratum ``4.5-thm47-norm``).
:func:`check_norm_argument` tests the argument on one matrix along sampled
trajectories and compares it with the quadratic function from the discrete
Lyapunov equation ``A'PA - P = -Q``, which always decreases.

Examples
--------
>>> res = check_norm_argument([[0.5, 4.0], [0.0, 0.5]])
>>> res.spectral_radius, res.argument_holds, res.quadratic_decreases
(0.5, False, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._validate import finite_scalar, square_matrix

__all__ = ["NormArgumentTest", "check_norm_argument", "power_norms"]


@dataclass(frozen=True)
class NormArgumentTest:
    """Outcome of :func:`check_norm_argument` for one matrix.

    Attributes
    ----------
    A : numpy.ndarray
        The matrix.
    spectral_radius : float
        ``lambda_A = max |eig(A)|``.
    induced_norm : float
        ``||A||_2``, the largest one-step gain ``||Ax|| / ||x||``.
    normal : bool
        Whether ``A A' = A' A``.
    max_step_ratio : float
        Largest ``||x_{k+1}|| / ||x_k||`` seen on the sampled trajectories.
    argument_holds : bool
        ``||x_{k+1}|| <= lambda_A ||x_k||`` at every sampled step (up to rounding).
    peak_growth : float
        ``max_k ||A^k||_2`` over the horizon: how far ``||x_k||`` can rise above ``||x_0||``.
    P : numpy.ndarray or None
        Solution of ``A'PA - P = -I`` (None when ``lambda_A >= 1``).
    quadratic_decreases : bool or None
        ``x'Px`` decreased at every sampled step (None when ``P`` is None).

    Examples
    --------
    >>> check_norm_argument(np.diag([0.5, -0.8])).argument_holds
    True
    """

    A: np.ndarray
    spectral_radius: float
    induced_norm: float
    normal: bool
    max_step_ratio: float
    argument_holds: bool
    peak_growth: float
    P: np.ndarray | None
    quadratic_decreases: bool | None


def power_norms(A, n_steps: int = 30) -> np.ndarray:
    """Return ``||A^k||_2`` for ``k = 0 .. n_steps``.

    Examples
    --------
    >>> power_norms([[0.5]], 3).tolist()
    [1.0, 0.5, 0.25, 0.125]
    """
    A = square_matrix(A, "A")
    n_steps = int(finite_scalar(n_steps, "n_steps", low=1, high=10_000))
    out, M = [], np.eye(A.shape[0])
    for _ in range(n_steps + 1):
        out.append(np.linalg.norm(M, 2))
        M = A @ M
    return np.array(out)


def check_norm_argument(
    A, n_steps: int = 30, n_directions: int = 32, seed: int = 0
) -> NormArgumentTest:
    """Test the notes' norm argument for Theorem 4.7 on the matrix ``A``.

    Trajectories start from ``n_directions`` unit vectors (random, plus the
    right singular vector of the largest gain) and run ``n_steps`` steps.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The matrix of ``x[k+1] = A x[k]``.
    n_steps : int, optional
        Steps per trajectory.
    n_directions : int, optional
        Number of initial directions.
    seed : int, optional
        Seed of the random directions.

    Returns
    -------
    NormArgumentTest

    Examples
    --------
    >>> rot = 0.9 * np.array([[0.0, -1.0], [1.0, 0.0]])  # normal: the argument holds
    >>> check_norm_argument(rot).argument_holds
    True
    """
    from nlctrl_helpers.core.lyapunov import solve_discrete_lyapunov

    A = square_matrix(A, "A")
    n = A.shape[0]
    n_steps = int(finite_scalar(n_steps, "n_steps", low=1, high=10_000))
    n_directions = int(finite_scalar(n_directions, "n_directions", low=1, high=10_000))
    rho = float(max(abs(np.linalg.eigvals(A))))
    gain = float(np.linalg.norm(A, 2))
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, n_directions))
    X[:, 0] = np.linalg.svd(A)[2][0]
    X /= np.linalg.norm(X, axis=0)
    P = None
    if rho < 1:
        P = solve_discrete_lyapunov(A, np.eye(n))
    ratios, v_ok = [], True
    for _ in range(n_steps):
        Xn = A @ X
        nx = np.linalg.norm(X, axis=0)
        keep = nx > 1e-300
        ratios.append(np.max(np.linalg.norm(Xn[:, keep], axis=0) / nx[keep]) if keep.any() else 0)
        if P is not None and keep.any():
            v0 = np.einsum("im,ij,jm->m", X[:, keep], P, X[:, keep])
            v1 = np.einsum("im,ij,jm->m", Xn[:, keep], P, Xn[:, keep])
            v_ok &= bool(np.all(v1 < v0))
        X = Xn
    max_ratio = float(max(ratios))
    return NormArgumentTest(
        A=A,
        spectral_radius=rho,
        induced_norm=gain,
        normal=bool(np.allclose(A @ A.T, A.T @ A, atol=1e-12 * max(1.0, gain**2))),
        max_step_ratio=max_ratio,
        argument_holds=bool(max_ratio <= rho * (1 + 1e-9) + 1e-12),
        peak_growth=float(power_norms(A, n_steps).max()),
        P=P,
        quadratic_decreases=None if P is None else v_ok,
    )
