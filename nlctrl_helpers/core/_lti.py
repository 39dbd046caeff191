"""Fast forced response of LTI systems on an evenly spaced grid (private).

``control.forced_response`` steps through the grid in Python with a general
(and slow, ~35 us per step) update; the panels of notebook 01 need many short
runs. This helper discretises once for a first-order hold (exact for inputs that are linear
between samples, the same assumption as ``forced_response`` and
``scipy.signal.lsim``) and agrees with ``forced_response`` to rounding.

Three things keep it fast:

* the recursion ``x(k+1) = Phi x(k) + b(k)`` runs in blocks of about ``sqrt(N)``
  steps: the response inside every block to its own inputs is one matrix product
  (a block-Toeplitz matrix of powers of ``Phi``), and only the ``sqrt(N)`` block
  start states are propagated in a Python loop;
* the discretisation (one ``expm``) is cached per system and step, since panels
  and notebooks simulate the same loop with several inputs;
* the small dense linear algebra runs on one BLAS thread: OpenBLAS threads only
  spin against each other for 15 x 15 matrices (an ``expm`` took 1-6 ms instead
  of 50 us on a busy two-core machine; :mod:`._blas_threads`).
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from nlctrl_helpers.core._blas_threads import single_blas_thread

_CACHE: OrderedDict = OrderedDict()
_CACHE_SIZE = 64


def _discretise(A, B, dt):
    """(Phi, G1 - G2, G2) of the first-order-hold discretisation, cached."""
    key = (A.shape, B.shape, A.tobytes(), B.tobytes(), float(dt))
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    from scipy.linalg import expm

    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n : n + m], M[n : n + m, n + m :] = A * dt, B * dt, np.eye(m)
    E = expm(M)
    Phi, G1, G2 = E[:n, :n], E[:n, n : n + m], E[:n, n + m :]
    value = (Phi, G1 - G2, G2)
    for array in value:
        array.setflags(write=False)
    _CACHE[key] = value
    if len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return value


def _recursion(Phi, BU) -> np.ndarray:
    """States ``X`` (n, K + 1) of ``x(k+1) = Phi x(k) + BU[:, k]`` from ``x(0) = 0``.

    Examples
    --------
    >>> X = _recursion(np.array([[0.5]]), np.ones((1, 3)))
    >>> X.tolist()
    [[0.0, 1.0, 1.5, 1.75]]
    """
    n, K = BU.shape
    X = np.zeros((n, K + 1))
    if K == 0:
        return X
    L = max(1, math.isqrt(K))  # block length
    C = -(-K // L)  # number of blocks
    powers = np.empty((L + 1, n, n))  # Phi^0 ... Phi^L
    powers[0] = np.eye(n)
    for j in range(1, L + 1):
        powers[j] = Phi @ powers[j - 1]
    # inside a block starting at x0: x(j + 1) = Phi^(j+1) x0 + sum_{i <= j} Phi^(j-i) b(i)
    j, i = np.tril_indices(L)
    T = np.zeros((L, n, L, n))
    T[j, :, i, :] = powers[j - i]
    padded = np.zeros((n, C * L))
    padded[:, :K] = BU
    blocks = padded.reshape(n, C, L).transpose(2, 0, 1).reshape(L * n, C)
    forced = (T.reshape(L * n, L * n) @ blocks).reshape(L, n, C)
    starts = np.empty((n, C))
    x = np.zeros(n)
    for c in range(C):
        starts[:, c] = x
        x = powers[L] @ x + forced[L - 1, :, c]
    states = (powers[1:].reshape(L * n, n) @ starts).reshape(L, n, C) + forced
    X[:, 1:] = states.transpose(1, 2, 0).reshape(n, C * L)[:, :K]
    return X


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
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    if sys.nstates == 0:
        return D @ U
    with single_blas_thread():
        Phi, G_now, G_next = _discretise(A, B, dt)
        # x(k+1) = Phi x(k) + (G1 - G2) u(k) + G2 u(k+1): exact for u linear between samples
        X = _recursion(Phi, G_now @ U[:, :-1] + G_next @ U[:, 1:])
        return C @ X + D @ U
