"""An independent reference for the finite-horizon LQ tests of notebook 02.

The stacked ("batch") least-squares form of the problem, built with plain numpy so that the
Riccati recursion and the optimiser can be compared with it.
"""

import numpy as np
import scipy.linalg


def stacked_lq(A, B, Q, R, P, T):
    """Prediction matrices: X = Phi x0 + Gamma U (U stacked u_0..u_{T-1}), and the weights."""
    n, m = B.shape
    Phi = np.vstack([np.linalg.matrix_power(A, k) for k in range(T + 1)])
    Gamma = np.zeros(((T + 1) * n, T * m))
    for k in range(1, T + 1):
        for j in range(k):
            Gamma[k * n : (k + 1) * n, j * m : (j + 1) * m] = (
                np.linalg.matrix_power(A, k - 1 - j) @ B
            )
    Qbar = scipy.linalg.block_diag(*([Q] * T + [P]))
    Rbar = scipy.linalg.block_diag(*([R] * T))
    return Phi, Gamma, Qbar, Rbar
