import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import sinusoid
from nlctrl_helpers.course.nb01_beyond_nominal.feedback import (
    bode_sensitivity_integral,
    disturbance_cases,
    pi_controller,
    sensitivity_functions,
    sensitivity_peak,
    simulate_loop,
    speed_loop,
    speed_plant,
)


def test_speed_loop_closed_loop_poles_match_characteristic_polynomial():
    # (m s + c)(tau s + 1) s + kp s + ki = 0 for the PI loop
    m, c, tau, kp, ki = 2.0, 0.5, 0.05, 8.0, 4.0
    poly = np.polyadd(np.polymul(np.polymul([m, c], [tau, 1.0]), [1.0, 0.0]), [kp, ki])
    expected = np.sort_complex(np.roots(poly))
    got = np.sort_complex(np.linalg.eigvals(speed_loop(kp, ki).A))
    assert np.allclose(got, expected, atol=1e-9)


def test_sensor_bias_passes_straight_through():
    t = np.linspace(0, 30, 3001)
    res = simulate_loop(speed_loop(8.0, 4.0), t, r=1.0, n=0.3)
    assert np.isclose(res.y[-1], 1.0, atol=1e-4)  # the loop is happy with what it measures
    assert np.isclose(res.v[-1], 0.7, atol=1e-4)  # the truth is off by the bias


def test_sinusoidal_wind_is_attenuated_by_the_sensitivity():
    omega, amp = 1.5, 2.0
    t = np.linspace(0, 40, 8001)
    res = simulate_loop(speed_loop(8.0, 4.0), t, w=sinusoid(t, amp, omega))
    steady = np.abs(res.v[t > 25]).max()
    P_u, P_w = speed_plant()
    _, S, _ = sensitivity_functions(P_u, pi_controller(8.0, 4.0))
    predicted = amp * abs(complex(S(1j * omega) * P_w(1j * omega)))
    assert np.isclose(steady, predicted, rtol=2e-3)


def test_sensitivity_peak_matches_a_refined_maximum():
    P_u, _ = speed_plant()
    _, S, T = sensitivity_functions(P_u, pi_controller(8.0, 4.0))
    ms, w_peak = sensitivity_peak(S)
    res = minimize_scalar(
        lambda lw: -abs(complex(S(1j * 10**lw))),
        bounds=(np.log10(w_peak) - 0.1, np.log10(w_peak) + 0.1),
        method="bounded",
    )
    assert np.isclose(ms, -res.fun, rtol=1e-5)
    for w in (0.1, 1.0, 10.0):
        assert np.isclose(complex(S(1j * w) + T(1j * w)), 1.0)


def test_bode_integral_zero_for_relative_degree_two():
    P_u, _ = speed_plant()
    _, S, _ = sensitivity_functions(P_u, pi_controller(8.0, 4.0))
    assert abs(bode_sensitivity_integral(S)) < 1e-5


def test_bode_integral_relative_degree_one_closed_form():
    P_u, _ = speed_plant(actuator_lag=0.0)
    kp, m = 6.0, 2.0
    _, S, _ = sensitivity_functions(P_u, pi_controller(kp, 3.0))
    assert np.isclose(bode_sensitivity_integral(S), -np.pi / 2 * kp / m, rtol=1e-5)


def test_disturbance_cases_show_each_effect():
    t = np.linspace(0, 15, 1501)
    cases = disturbance_cases(t, bias=0.2, mass_factor=2.5)
    assert abs(cases["nominal"].error[-1]) < 1e-3
    assert np.isclose(cases["sensor bias"].error[-1], 0.2, atol=1e-3)
    noisy = cases["sensor noise"]
    assert np.std(np.diff(noisy.u)) > 10 * np.std(np.diff(cases["nominal"].u))
    wind_err = cases["wind"].error
    assert np.abs(wind_err).max() > 0.02
    heavy = cases["model error"]
    t90 = [t[np.argmax(c.v > 0.9)] for c in (cases["nominal"], heavy)]
    assert t90[1] > t90[0]  # the heavier true vehicle is slower


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: pi_controller(-1.0, 1.0), "kp"),
        (lambda: speed_loop(1.0, 1.0, mass=-2.0), "mass"),
        (lambda: simulate_loop(speed_loop(1.0, 1.0), [0.0, 1.0], r=[1.0, 2.0, 3.0]), "r must"),
        (lambda: sensitivity_peak(None, omega_min=0.0), "omega_min"),
        (lambda: disturbance_cases(np.linspace(0, 1, 11), mass_factor=0.0), "mass_factor"),
    ],
)
def test_bad_arguments_raise(call, match):
    with pytest.raises(ValueError, match=match):
        call()
