import numpy as np
import scipy.optimize  # noqa: F401  (loads scipy's OpenBLAS, as a solve does)
import threadpoolctl

from nlctrl_helpers.core._blas_threads import _threadpool_controller, single_blas_thread


def _blas_threads():
    return [
        lib["num_threads"] for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"
    ]


def test_one_thread_inside_and_previous_setting_restored():
    before = _blas_threads()
    with single_blas_thread():
        assert all(n == 1 for n in _blas_threads())
        assert np.allclose(np.eye(4) @ np.ones(4), 1.0)
    assert _blas_threads() == before


def test_restored_after_an_exception():
    before = _blas_threads()
    try:
        with single_blas_thread():
            raise RuntimeError("inside")
    except RuntimeError:
        pass
    assert _blas_threads() == before


def test_controller_is_found_once_then_kept():
    assert _threadpool_controller() is _threadpool_controller()
    before = [lib["num_threads"] for lib in threadpoolctl.threadpool_info()]
    with single_blas_thread():
        pass
    assert [lib["num_threads"] for lib in threadpoolctl.threadpool_info()] == before
