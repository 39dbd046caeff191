import numpy as np
import pytest

from nlctrl_helpers.core.lyapunov import decrease_region_estimate, solve_continuous_lyapunov
from nlctrl_helpers.course.nb04_lyapunov.norms import unit_ball_boundary
from nlctrl_helpers.course.nb04_lyapunov.regions import (
    basin_grid,
    inside_curve,
    level_set_lines,
    limit_cycle,
    polygon_area,
)
from nlctrl_helpers.course.nb04_lyapunov.stability_examples import reversed_van_der_pol, van_der_pol


def test_basin_of_reversed_van_der_pol_is_inside_the_cycle():
    cyc = limit_cycle(van_der_pol(), [2.0, 0.0], {"mu": 1.0})
    assert np.linalg.norm(cyc[:, 0] - cyc[:, -1]) < 0.05
    assert np.isclose(cyc[0].max(), 2.0086, atol=2e-3)  # known amplitude for mu = 1
    b = basin_grid(reversed_van_der_pol(), (-3.5, 3.5), (-3.5, 3.5), n=31, params={"mu": 1.0})
    inside = inside_curve(cyc, b.X0)
    decided = ~b.undecided
    assert np.mean(inside[decided] == b.converged[decided]) > 0.99
    # the linearisation's decrease region lies inside the basin
    A = np.array([[0.0, -1.0], [1.0, -1.0]])
    est = decrease_region_estimate(reversed_van_der_pol(), solve_continuous_lyapunov(A, np.eye(2)))
    assert np.all(inside_curve(cyc, est.boundary(200)))
    assert polygon_area(est.boundary(400)) < polygon_area(cyc)


def test_basin_grid_needs_two_states_worth_of_limits():
    with pytest.raises(ValueError, match="increasing pairs"):
        basin_grid(reversed_van_der_pol(), (1, -1), (-1, 1), n=5)
    with pytest.raises(ValueError, match="n must be in"):
        basin_grid(reversed_van_der_pol(), (-1, 1), (-1, 1), n=2)


def test_level_set_lines_lie_on_the_level():
    P = np.array([[2.0, 0.5], [0.5, 1.0]])

    def V(a, b):
        return P[0, 0] * a**2 + 2 * P[0, 1] * a * b + P[1, 1] * b**2

    lines = level_set_lines(V, (-2, 2), (-2, 2), [0.5, 1.0], n_grid=201)
    pts = lines[:, ~np.isnan(lines[0])]
    vals = V(*pts)
    assert np.all(np.minimum(abs(vals - 0.5), abs(vals - 1.0)) < 2e-3)
    assert np.isnan(lines).any()  # two closed curves separated by NaN
    empty = level_set_lines(V, (-2, 2), (-2, 2), [100.0])
    assert empty.shape == (2, 1) and np.all(np.isnan(empty))


def test_polygon_area_and_inside():
    assert np.isclose(polygon_area(unit_ball_boundary("inf", 400)), 4.0)
    assert inside_curve(unit_ball_boundary(1), [[0.4], [0.4]])[0]
    assert not inside_curve(unit_ball_boundary(1), [[0.6], [0.6]])[0]
