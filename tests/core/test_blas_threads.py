import numpy as np
import pytest
import scipy.optimize  # noqa: F401  (loads scipy's OpenBLAS, as a solve does)

from nlctrl_helpers.core._blas_threads import _openblas_controls, single_blas_thread


def test_one_thread_inside_and_previous_setting_restored():
    controls = _openblas_controls()
    before = [get() for get, _ in controls]
    with single_blas_thread():
        assert all(get() == 1 for get, _ in controls)
        assert np.allclose(np.eye(4) @ np.ones(4), 1.0)
    assert [get() for get, _ in controls] == before


def test_restored_after_an_exception():
    controls = _openblas_controls()
    before = [get() for get, _ in controls]
    try:
        with single_blas_thread():
            raise RuntimeError("inside")
    except RuntimeError:
        pass
    assert [get() for get, _ in controls] == before


def test_threadpoolctl_path_limits_blas_inside_and_restores():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from nlctrl_helpers.core._blas_threads import _threadpool_controller

    assert _threadpool_controller() is _threadpool_controller()  # found once, then kept
    before = [lib["num_threads"] for lib in threadpoolctl.threadpool_info()]
    with single_blas_thread():
        inside = threadpoolctl.threadpool_info()
        assert all(lib["num_threads"] == 1 for lib in inside if lib["user_api"] == "blas")
    assert [lib["num_threads"] for lib in threadpoolctl.threadpool_info()] == before
