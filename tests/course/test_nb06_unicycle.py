import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import (
    U1,
    UT,
    Z1,
    Z2,
    Z3,
    cartesian_model,
    derive_polar_dynamics,
    polar_model,
    sinc,
    to_cartesian,
    to_polar,
    wrap_angle,
)


def test_derived_polar_dynamics_match_the_notes_and_the_model():
    rhs = derive_polar_dynamics()
    notes = sp.Matrix([U1 * sp.cos(Z3), -U1 * sp.sin(Z3) / Z1, -U1 * sp.sin(Z3) / Z1 - UT])
    assert sp.simplify(rhs - notes) == sp.zeros(3, 1)
    assert sp.simplify(rhs - polar_model().rhs) == sp.zeros(3, 1)


def test_polar_rates_match_finite_differences_of_a_cartesian_run():
    # roughly a circle around the goal (all four quadrants), with a wobble in speed
    def u(t, x):
        return np.array([1.5 + 0.3 * np.sin(2 * t), 1.0])

    t = np.linspace(0.0, 12.0, 24001)
    tr = simulate(cartesian_model(), [0.0, -1.5, 0.0], t, u=u, rtol=1e-11, atol=1e-12)
    assert tr.ok
    z = to_polar(tr.x)
    z_cont = np.vstack([z[0], np.unwrap(z[1]), np.unwrap(z[2])])
    dt = t[1] - t[0]
    fd = (z_cont[:, 2:] - z_cont[:, :-2]) / (2 * dt)
    uu = np.array([u(ti, None) for ti in t[1:-1]]).T
    # the derived model itself (derive_polar_dynamics), not only the hand-written polar_model
    f = sp.lambdify((Z1, Z2, Z3, U1, UT), derive_polar_dynamics(), "numpy")
    exact = np.column_stack(
        [np.ravel(f(*z[:, i + 1], *uu[:, i])) for i in range(0, t.size - 2, 97)]
    )
    assert np.min(z[0]) > 0.1  # away from the singular goal
    assert np.allclose(fd[:, ::97], exact, atol=1e-5)
    assert np.ptp(z_cont[1]) > 2 * np.pi - 1  # it did go around


def test_to_polar_quadrants_and_round_trip():
    rng = np.random.default_rng(3)
    pose = np.vstack([rng.uniform(-3, 3, (2, 50)), rng.uniform(-np.pi, np.pi, (1, 50))])
    z = to_polar(pose)
    assert np.all(z[1] > -np.pi) and np.all(z[1] <= np.pi)
    assert np.all(z[2] > -np.pi) and np.all(z[2] <= np.pi)
    back = to_cartesian(z)
    assert np.allclose(back[:2], pose[:2])
    assert np.allclose(wrap_angle(back[2] - pose[2]), 0.0, atol=1e-12)
    # behind the goal: polar angle pi, not the arctan(y/x) answer 0
    assert np.isclose(to_polar([-2.0, 0.0, 0.0])[1], np.pi)


def test_wrap_angle_range_and_values():
    a = np.linspace(-20, 20, 1001)
    w = wrap_angle(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    assert np.allclose(np.exp(1j * w), np.exp(1j * a))
    assert wrap_angle(np.pi) == np.pi and wrap_angle(-np.pi) == np.pi


def test_sinc_exact_near_zero_and_away():
    z = np.array([0.0, 1e-300, 1e-8, 1e-4, 0.5, 3.0, -2.0])
    series = 1 - z**2 / 6 + z**4 / 120 - z**6 / 5040
    assert sinc(0.0) == 1.0
    assert np.allclose(sinc(z[:4]), series[:4], rtol=1e-15, atol=0)
    assert np.allclose(sinc(z[4:]), np.sin(z[4:]) / z[4:], rtol=1e-15)


@pytest.mark.parametrize("func", [to_polar, to_cartesian])
def test_conversions_reject_bad_shapes(func):
    with pytest.raises(ValueError, match="3 entries"):
        func([1.0, 2.0])
    with pytest.raises(ValueError, match="finite"):
        func([1.0, np.nan, 0.0])
