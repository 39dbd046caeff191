"""Recursive least squares (RLS): the identification step of indirect adaptive control.

For a model linear in its parameters, ``y_k = phi_k' theta + noise``, RLS
updates the estimate one sample at a time,

``K = P phi / (lam + phi' P phi)``, ``theta <- theta + K (y - phi' theta)``,
``P <- (P - K phi' P) / lam``,

with forgetting factor ``0 < lam <= 1``. Started from ``theta0`` and
``P0 = p0 I`` it gives exactly the minimiser of
``sum_k lam^(N-k) (y_k - phi_k' theta)^2 + lam^N |theta - theta0|^2 / p0``
(:func:`batch_least_squares`), without storing the data.

Examples
--------
>>> import numpy as np
>>> rls = RecursiveLeastSquares(2, p0=1e6)
>>> for x in [1.0, 2.0, 3.0, 4.0]:
...     _ = rls.update([x, 1.0], 2.0 * x + 1.0)
>>> np.round(rls.theta, 4)
array([2., 1.])
"""

from __future__ import annotations

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive

__all__ = ["RecursiveLeastSquares", "batch_least_squares"]


class RecursiveLeastSquares:
    """Recursive least-squares estimator with exponential forgetting.

    Parameters
    ----------
    n_params : int
        Number of parameters, >= 1.
    theta0 : array_like, optional
        Initial estimate (zeros by default).
    p0 : float, optional
        Initial covariance scale, ``P0 = p0 I`` (> 0; large means "know little").
    forgetting : float, optional
        Forgetting factor ``lam`` in ``(0, 1]``; 1 weighs all data equally.

    Attributes
    ----------
    theta : numpy.ndarray
        Current estimate.
    P : numpy.ndarray
        Current covariance matrix (symmetric positive definite).
    n_updates : int
        Number of samples processed.

    Examples
    --------
    >>> rls = RecursiveLeastSquares(1, theta0=[0.0], p0=100.0)
    >>> float(rls.update([2.0], 6.0)[0]) * 401 / 1200  # = p0*phi*y / (1 + p0*phi^2)
    1.0
    """

    def __init__(self, n_params: int, theta0=None, p0: float = 1000.0, forgetting: float = 1.0):
        if not (isinstance(n_params, int | np.integer) and n_params >= 1):
            raise ValueError(f"n_params must be an integer >= 1, got {n_params!r}")
        self.n_params = int(n_params)
        self.theta = (
            np.zeros(self.n_params)
            if theta0 is None
            else finite_array(theta0, "theta0", shape=(self.n_params,)).copy()
        )
        self.p0 = positive(p0, "p0")
        self.forgetting = finite_scalar(forgetting, "forgetting", low=0.0, high=1.0, low_open=True)
        self.P = self.p0 * np.eye(self.n_params)
        self.n_updates = 0

    def predict(self, phi) -> float:
        """Predicted output ``phi' theta`` for a regressor ``phi``.

        Examples
        --------
        >>> RecursiveLeastSquares(2, theta0=[1.0, 2.0]).predict([3.0, 4.0])
        11.0
        """
        phi = finite_array(phi, "phi", shape=(self.n_params,))
        return float(phi @ self.theta)

    def update(self, phi, y) -> np.ndarray:
        """Process one sample ``(phi, y)`` and return the new estimate (a copy).

        Parameters
        ----------
        phi : array_like, shape (n_params,)
            Regressor.
        y : float
            Measured output.

        Returns
        -------
        numpy.ndarray
            The updated estimate.

        Examples
        --------
        >>> rls = RecursiveLeastSquares(1, p0=1e8)
        >>> rls.update([1.0], 5.0).round(6)
        array([5.])
        """
        phi = finite_array(phi, "phi", shape=(self.n_params,))
        y = finite_scalar(y, "y")
        lam = self.forgetting
        Pphi = self.P @ phi
        gain = Pphi / (lam + phi @ Pphi)
        self.theta = self.theta + gain * (y - phi @ self.theta)
        P = (self.P - np.outer(gain, Pphi)) / lam
        self.P = 0.5 * (P + P.T)  # keep it symmetric against round-off
        self.n_updates += 1
        return self.theta.copy()


def batch_least_squares(Phi, y, theta0=None, p0: float = np.inf, forgetting: float = 1.0):
    """Weighted, regularised batch least squares: what RLS computes recursively.

    Minimises ``sum_k lam^(N-k) (y_k - Phi_k theta)^2 + lam^N |theta - theta0|^2 / p0``
    (``k = 1..N``; no prior term when ``p0`` is infinite).

    Parameters
    ----------
    Phi : array_like, shape (N, n)
        One regressor per row.
    y : array_like, shape (N,)
        Outputs.
    theta0 : array_like, shape (n,), optional
        Prior estimate (zeros by default).
    p0 : float, optional
        Prior covariance scale, > 0 (``inf``: plain least squares).
    forgetting : float, optional
        Forgetting factor in ``(0, 1]``.

    Returns
    -------
    numpy.ndarray, shape (n,)

    Examples
    --------
    >>> batch_least_squares([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]], [3.0, 5.0, 7.0])
    array([2., 1.])
    """
    Phi = finite_array(Phi, "Phi", ndim=2)
    N, n = Phi.shape
    y = finite_array(y, "y", shape=(N,))
    theta0 = np.zeros(n) if theta0 is None else finite_array(theta0, "theta0", shape=(n,))
    lam = finite_scalar(forgetting, "forgetting", low=0.0, high=1.0, low_open=True)
    p0 = float(p0)
    if not p0 > 0:
        raise ValueError(f"p0 must be in (0, inf], got {p0!r}")
    weights = lam ** np.arange(N - 1, -1, -1, dtype=float)
    H = Phi.T @ (weights[:, None] * Phi)
    g = Phi.T @ (weights * y)
    if np.isfinite(p0):
        H = H + lam**N / p0 * np.eye(n)
        g = g + lam**N / p0 * theta0
    return np.linalg.solve(H, g)
