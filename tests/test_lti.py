import control
import numpy as np
import pytest

from nlctrl_helpers._lti import lsim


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
