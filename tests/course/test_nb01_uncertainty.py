import control
import numpy as np
import pytest

from nlctrl_helpers.course.nb01_beyond_nominal.cascade import CascadeGains, vehicle_loop
from nlctrl_helpers.course.nb01_beyond_nominal.uncertainty import response_family

T = np.linspace(0.0, 5.0, 501)


def test_first_order_family_matches_closed_form():
    a = np.array([0.5, 1.0, 2.0])
    fam = response_family(lambda v: control.ss([[-v]], [[v]], [[1.0]], [[0.0]]), a, T)
    assert np.allclose(fam.outputs, 1 - np.exp(-np.outer(a, T)), atol=1e-6)
    assert np.allclose(fam.max_real_pole, -a)


def test_unstable_members_are_flagged_and_cut():
    fam = response_family(
        lambda v: control.ss([[v]], [[1.0]], [[1.0]], [[0.0]]), [2.0], T, bound=10
    )
    assert not fam.stable[0]
    assert np.isnan(fam.outputs[0, -1]) and np.all(np.abs(fam.outputs[0, :10]) <= 10)


def test_nominal_cascade_loses_stability_when_the_motor_is_much_slower():
    g = CascadeGains(50.0, 100.0, 2.0)
    fam = response_family(lambda lag: vehicle_loop("cascade", g, actuator_lag=lag), [0.05, 0.4], T)
    assert fam.stable.tolist() == [True, False]


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="build must be"):
        response_family(None, [1.0], T)
    with pytest.raises(ValueError, match="input_index"):
        response_family(
            lambda v: control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), [1.0], T, input_index=3
        )
