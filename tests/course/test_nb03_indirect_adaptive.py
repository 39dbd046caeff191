"""Indirect adaptive control: RLS identification of the sampled plant, then design."""

import numpy as np
import pytest

from nlctrl_helpers.course.nb03_adaptive.indirect_adaptive import (
    IndirectMRAC,
    simulate_indirect,
    zoh_first_order,
)


def test_zoh_model_against_the_exact_solution():
    a, h, u = 0.7, 0.2, 1.5
    alpha, beta = zoh_first_order(a, h)
    x0 = 0.3
    exact = np.exp(a * h) * x0 + (np.exp(a * h) - 1) / a * u
    assert np.isclose(alpha * x0 + beta * u, exact, rtol=1e-14)


def test_identifies_the_plant_and_tracks_the_model():
    tr, ctrl = simulate_indirect({"a": 1.5, "a_m": 2.0}, "sine", t_final=30.0, x0=0.5)
    assert tr.ok
    assert abs(ctrl.a_hat - 1.5) < 1e-4
    assert np.allclose(ctrl.rls.theta, zoh_first_order(1.5, 0.1), rtol=1e-4)
    ts = np.array(ctrl.history["t"])
    x_at_samples = np.interp(ts, tr.t, tr.x[0])
    err = x_at_samples - np.array(ctrl.history["xm"])
    assert np.max(np.abs(err[ts > 20])) < 1e-4


def test_designed_input_matches_the_model_for_exact_estimates():
    ctrl = IndirectMRAC(0.1, 2.0, lambda t: 1.0, a_guess=1.0)
    u = ctrl(0.0, np.array([0.4]))[0]
    alpha, beta = zoh_first_order(1.0, 0.1)
    am = np.exp(-0.2)
    assert np.isclose(alpha * 0.4 + beta * u, am * 0.4 + (1 - am) * 1.0)


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="period must be in"):
        IndirectMRAC(0.0, 1.0, lambda t: 0.0)
    with pytest.raises(ValueError, match="reference must be a callable"):
        IndirectMRAC(0.1, 1.0, 3.0)
    with pytest.raises(ValueError, match="reference must be one of"):
        simulate_indirect({}, "ramp")
