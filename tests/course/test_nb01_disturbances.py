import numpy as np
import pytest
import scipy.integrate

from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import (
    gust,
    sensor_noise,
    sinusoid,
    vehicle_plant,
    wind,
)


def test_vehicle_plant_matches_newton():
    plant = vehicle_plant(mass=2.0, drag=0.5, actuator_lag=0.1)
    # steady state under a constant command F: F = c v, F_state = F_cmd
    A, B = np.asarray(plant.A), np.asarray(plant.B)
    x = np.array([0.0, 3.0, 1.5])  # p, v, F with F = c v
    assert np.allclose(A @ x + B @ np.array([1.5, 0.0]), [3.0, 0.0, 0.0])
    # wind acts on the speed like force: m v' = w
    assert np.isclose((B @ [0.0, 1.0])[1], 1 / 2.0)


def test_vehicle_plant_without_lag_has_two_states():
    plant = vehicle_plant(actuator_lag=0.0)
    assert plant.nstates == 2
    # speed DC gain from force is 1/c (the speed subsystem is A[1:, 1:])
    A, B = np.asarray(plant.A), np.asarray(plant.B)
    assert np.isclose(-np.linalg.solve(A[1:, 1:], B[1:, :1])[0, 0], 1 / 0.5)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"mass": 0.0}, "mass must be in"), ({"drag": -1.0}, "drag"), ({"actuator_lag": 11}, "lag")],
)
def test_vehicle_plant_rejects_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        vehicle_plant(**kwargs)


def test_gust_shape_and_smoothness():
    t = np.linspace(0, 6, 6001)
    w = gust(t, 3.0, start=1.0, duration=2.0)
    assert w[t < 1.0].max() == 0.0 and w[t > 3.0].max() == 0.0
    assert np.isclose(w.max(), 3.0) and np.isclose(t[np.argmax(w)], 2.0)
    # continuous slope: finite differences stay below the analytic max slope 3 pi / 2
    assert np.max(np.abs(np.diff(w) / np.diff(t))) <= 3 * np.pi / 2 + 1e-6
    # mean of a 1-cos gust over its duration is half its peak
    inside = (t >= 1) & (t <= 3)
    assert np.isclose(scipy.integrate.trapezoid(w[inside], t[inside]) / 2.0, 1.5, rtol=1e-6)


def test_wind_is_bounded_seeded_and_grid_independent():
    t = np.linspace(0, 30, 3001)
    w = wind(t, mean=1.0, amplitude=0.5, frequency=2.0, seed=4)
    assert np.all(np.abs(w - 1.0) <= 0.5)
    assert np.isclose(np.mean(w), 1.0, atol=0.1)
    assert not np.allclose(w, wind(t, 1.0, 0.5, 2.0, seed=5))
    fine = np.linspace(0, 30, 6001)
    assert np.allclose(wind(fine, 1.0, 0.5, 2.0, seed=4)[::2], w)


def test_wind_spectrum_is_centred_on_its_frequency():
    t = np.linspace(0, 400, 40001)
    w = wind(t, 0.0, 1.0, 2.0, seed=0, n_components=40)
    spec = np.abs(np.fft.rfft(w)) ** 2
    omega = 2 * np.pi * np.fft.rfftfreq(t.size, t[1] - t[0])
    band = (omega >= 0.4) & (omega <= 10.0)  # components lie in [0.5, 8] rad/s
    assert spec[band].sum() / spec.sum() > 0.95


def test_sinusoid_and_noise():
    t = np.linspace(0, 2 * np.pi, 101)
    assert np.allclose(sinusoid(t, 2.0, 1.0, np.pi / 2), 2 * np.cos(t))
    n = sensor_noise(np.linspace(0, 1, 50001), std=0.3, seed=2)
    assert abs(n.std() - 0.3) < 0.005
    assert np.array_equal(n, sensor_noise(np.linspace(0, 1, 50001), 0.3, seed=2))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: gust([0, 1], duration=0), "duration"),
        (lambda: wind([0, 1], frequency=0), "frequency"),
        (lambda: wind([0, 1], amplitude=-1), "amplitude"),
        (lambda: wind([0, 1], n_components=0), "n_components"),
        (lambda: sensor_noise([0, 1], std=-0.1), "std"),
        (lambda: sinusoid([1, 0]), "increasing"),
    ],
)
def test_bad_signal_arguments_raise(call, match):
    with pytest.raises(ValueError, match=match):
        call()
