"""Run small dense linear algebra with one BLAS thread.

SLSQP's subproblems are tiny (tens of variables), yet OpenBLAS may start its worker threads
for them. On a busy machine (two cores shared with a Jupyter front end, or CI) those threads
spin against each other and one solve of 20 variables was measured taking 400 ms instead of
5 ms. :func:`single_blas_thread` pins BLAS to one thread for the duration of a block and
restores the previous setting afterwards.

It uses ``threadpoolctl`` when that is installed; otherwise it calls OpenBLAS's own
``*_set_num_threads`` on the OpenBLAS libraries already loaded into the process (Linux,
found through ``/proc/self/maps``). Where neither works it does nothing.

Both ways find the libraries once, on first use, and keep them: a fresh
``threadpool_limits(...)`` rescans the loaded libraries every time (about 4 ms, as long as
a whole MPC solve of the pendulum). BLAS libraries loaded after the first use are therefore
not limited; the solvers import scipy before entering the block, so its OpenBLAS and
numpy's are both found.
"""

from __future__ import annotations

import ctypes
from contextlib import contextmanager
from functools import cache

_SUFFIXES = ("64_", "")
_PREFIXES = ("scipy_openblas", "openblas")


@cache
def _openblas_controls() -> tuple:
    """(get, set) function pairs of every loaded OpenBLAS; empty where none is found."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as fh:
            paths = sorted({line.split()[-1] for line in fh if "openblas" in line.lower()})
    except OSError:
        return ()
    controls = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for prefix in _PREFIXES:
            found = False
            for suffix in _SUFFIXES:
                get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                put = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                if get is not None and put is not None:
                    get.restype = ctypes.c_int
                    put.argtypes = [ctypes.c_int]
                    controls.append((get, put))
                    found = True
                    break
            if found:
                break
    return tuple(controls)


@cache
def _threadpool_controller():
    """Return a ``threadpoolctl.ThreadpoolController`` of the loaded libraries, or None."""
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:
        return None
    return ThreadpoolController()


@contextmanager
def single_blas_thread():
    """Context manager: BLAS uses one thread inside the block.

    Examples
    --------
    >>> import numpy as np
    >>> with single_blas_thread():
    ...     float(np.ones((3, 3)) @ np.ones(3) @ np.ones(3))
    9.0
    """
    controller = _threadpool_controller()
    if controller is not None:
        with controller.limit(limits=1, user_api="blas"):
            yield
        return
    controls = _openblas_controls()
    previous = [get() for get, _ in controls]
    for _, put in controls:
        put(1)
    try:
        yield
    finally:
        for (_, put), n in zip(controls, previous, strict=True):
            put(max(1, int(n)))
