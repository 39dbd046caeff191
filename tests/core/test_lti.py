import control
import numpy as np
import pytest

from nlctrl_helpers.core._lti import lsim


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lsim_matches_control_forced_response(seed):
    rng = np.random.default_rng(seed)
    sys = control.rss(4, 2, 3, strictly_proper=False)
    sys = control.ss(sys.A, sys.B, sys.C, rng.normal(size=(2, 3)))
    t = np.linspace(0.0, 5.0, 501)
    U = rng.normal(size=(3, t.size))
    ref = control.forced_response(sys, t, U).outputs
    assert np.allclose(lsim(sys, t, U), ref, atol=1e-9 * (1 + np.abs(ref).max()))


def test_lsim_static_gain_and_errors():
    t = np.linspace(0.0, 1.0, 5)
    assert np.allclose(lsim(control.tf([3.0], [1.0]), t, np.ones_like(t)), 3.0)
    with pytest.raises(ValueError, match="evenly spaced"):
        lsim(control.tf([1.0], [1.0, 1.0]), [0.0, 0.1, 0.3], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="U must have shape"):
        lsim(control.tf([1.0], [1.0, 1.0]), t, np.ones((2, 5)))


def _loop_recursion(Phi, BU):
    X = np.zeros((BU.shape[0], BU.shape[1] + 1))
    for k in range(BU.shape[1]):
        X[:, k + 1] = Phi @ X[:, k] + BU[:, k]
    return X


@pytest.mark.parametrize("steps", [1, 2, 3, 17, 1000, 4001])
def test_block_recursion_matches_the_step_by_step_loop(steps):
    from nlctrl_helpers.core._lti import _recursion

    rng = np.random.default_rng(steps)
    Phi = rng.normal(size=(4, 4))
    Phi *= 1.005 / np.abs(np.linalg.eigvals(Phi)).max()  # slightly unstable: errors would grow
    BU = rng.normal(size=(4, steps))
    ref = _loop_recursion(Phi, BU)
    assert np.allclose(_recursion(Phi, BU), ref, rtol=0, atol=1e-11 * np.abs(ref).max())


def test_lsim_reuses_the_discretisation_and_stays_exact():
    from nlctrl_helpers.core import _lti

    sys = control.ss([[0.0, 1.0], [-4.0, -0.4]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    t = np.linspace(0.0, 10.0, 1001)
    _lti._CACHE.clear()
    for u in (np.sin(t), np.ones_like(t)):
        ref = control.forced_response(sys, t, u).outputs
        assert np.allclose(lsim(sys, t, u)[0], ref, atol=1e-12)
    assert len(_lti._CACHE) == 1
    # the same A and B with another output map share it; a changed A is discretised anew
    lsim(control.ss(sys.A, sys.B, [[0.0, 1.0]], [[0.0]]), t, np.ones_like(t))
    assert len(_lti._CACHE) == 1
    stiffer = control.ss([[0.0, 1.0], [-9.0, -0.4]], sys.B, sys.C, sys.D)
    ref = control.forced_response(stiffer, t, np.ones_like(t)).outputs
    assert np.allclose(lsim(stiffer, t, np.ones_like(t))[0], ref, atol=1e-12)
    assert len(_lti._CACHE) == 2
