"""Run small dense linear algebra with one BLAS thread.

SLSQP's subproblems are tiny (tens of variables), and the LTI helper's matrices are
15 x 15, yet OpenBLAS may start its worker threads for them. On a busy machine (two
cores shared with a Jupyter front end, or CI) those threads spin against each other:
one solve of 20 variables was measured taking 400 ms instead of 5 ms, an ``expm``
1-6 ms instead of 50 us. :func:`single_blas_thread` pins BLAS to one thread for the
duration of a block and restores the previous setting afterwards.

It uses ``threadpoolctl`` (a dependency). The controller finds the loaded libraries
once, on first use, and is kept: a fresh ``threadpool_limits(...)`` rescans the loaded
libraries every time (about 4 ms, as long as a whole MPC solve of the pendulum). BLAS
libraries loaded after the first use are therefore not limited; the callers import
scipy before entering the block, so its OpenBLAS and numpy's are both found.
"""

from __future__ import annotations

from functools import cache


@cache
def _threadpool_controller():
    """Return the ``threadpoolctl.ThreadpoolController`` of the loaded libraries (kept)."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def single_blas_thread():
    """Return a context manager in which BLAS uses one thread.

    Examples
    --------
    >>> import numpy as np
    >>> with single_blas_thread():
    ...     float(np.ones((3, 3)) @ np.ones(3) @ np.ones(3))
    9.0
    """
    return _threadpool_controller().limit(limits=1, user_api="blas")
