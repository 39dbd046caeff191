"""Fast forced response of LTI systems on an evenly spaced grid (private).

``control.forced_response`` steps through the grid in Python with a general
(and slow, ~35 us per step) update; the panels of notebook 01 need many short
runs. This helper discretises once for a first-order hold (exact for inputs that are linear
between samples, the same assumption as ``forced_response`` and
``scipy.signal.lsim``) and runs the recursion with precomputed input terms,
agreeing with ``forced_response`` to rounding.
"""

from __future__ import annotations

import numpy as np


def lsim(sys, t, U) -> np.ndarray:
    """Return the outputs, shape (p, N), of ``sys`` (StateSpace or TransferFunction) from rest.

    Examples
    --------
    >>> import control
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> y = lsim(control.tf([1.0], [1.0, 1.0]), t, np.ones_like(t))
    >>> bool(abs(y[0, -1] - (1 - np.exp(-1.0))) < 1e-12)
    True
    """
    import control

    t = np.asarray(t, dtype=float)
    dt = t[1] - t[0]
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=1e-12):
        raise ValueError("t must be evenly spaced")
    sys = control.ss(sys)
    U = np.atleast_2d(np.asarray(U, dtype=float))
    if U.shape != (sys.ninputs, t.size):
        raise ValueError(f"U must have shape ({sys.ninputs}, {t.size}), got {U.shape}")
    if sys.nstates == 0:
        return np.asarray(sys.D) @ U
    from scipy.linalg import expm

    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n : n + m], M[n : n + m, n + m :] = A * dt, B * dt, np.eye(m)
    E = expm(M)
    Phi, G1, G2 = E[:n, :n], E[:n, n : n + m], E[:n, n + m :]
    # x(k+1) = Phi x(k) + (G1 - G2) u(k) + G2 u(k+1): exact for u linear between samples
    BU = (G1 - G2) @ U[:, :-1] + G2 @ U[:, 1:]
    X = np.empty((n, t.size))
    x = np.zeros(n)
    X[:, 0] = x
    for k in range(t.size - 1):
        x = Phi @ x + BU[:, k]
        X[:, k + 1] = x
    return C @ X + D @ U
