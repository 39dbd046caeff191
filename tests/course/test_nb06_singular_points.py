"""Issue 18, class 5: the robot's closed loops simulate with every method at their
removable singularities (z3 = 0, the goal), where the exact sympy Jacobian is 0/0.
"""

import pytest

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_sim import cartesian_closed_loop
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import polar_closed_loop


# ------------------------------------------------- 5: Jacobians at removable singularities
@pytest.mark.parametrize("method", ["RK45", "DOP853", "Radau", "BDF", "LSODA"])
def test_robot_closed_loops_at_their_singular_points(method):
    for z0 in ([1.0, 0.0, 0.0], [1.0, 0.5, 0.0], [1e-9, 0.0, 0.0]):
        tr = simulate(polar_closed_loop(), z0, 3.0, method=method)
        assert tr.ok, tr.message
    for p0 in ([0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]):
        tr = simulate(cartesian_closed_loop(), p0, 2.0, method=method)
        assert tr.ok, tr.message
