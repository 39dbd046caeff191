import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import (
    U1,
    UT,
    Z1,
    Z2,
    Z3,
    polar_model,
    to_polar,
)
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import (
    LAMBDA,
    angle_eigenvalues,
    derive_turn_law,
    limit_inputs,
    lyapunov_derivative,
    lyapunov_function,
    polar_closed_loop,
    steering_control,
    steering_law,
)

G, K, H = sp.symbols("gamma k h", positive=True)


def test_notes_vdot():
    expected = -((Z1 * sp.cos(Z3)) ** 2) - Z3**2
    assert sp.simplify(lyapunov_derivative(gains=False) - expected) == 0


def test_gains_vdot_and_turn_law():
    expected = -LAMBDA * G * (Z1 * sp.cos(Z3)) ** 2 - K * Z3**2
    assert sp.simplify(lyapunov_derivative() - expected) == 0
    assert sp.simplify(derive_turn_law() - steering_law(form="division")[UT]) == 0
    # the gains law reduces to the notes' law for gamma = k = h = 1
    law = steering_law(form="division")
    notes = steering_law(gains=False, form="division")
    for key in (U1, UT):
        assert sp.simplify(law[key].subs({G: 1, K: 1, H: 1}) - notes[key]) == 0


def test_sinc_and_division_forms_agree_and_limit():
    a = steering_law(form="division")[UT]
    b = steering_law(form="sinc")[UT]
    pts = np.random.default_rng(0).uniform(-3, 3, (20, 2))
    for z2, z3 in pts:
        vals = {Z2: z2, Z3: z3, G: 1.3, K: 0.7, H: 2.0}
        assert np.isclose(float(a.subs(vals)), float(b.subs(vals)), rtol=1e-12)
    # the limit at z3 = 0 is gamma h z2; the notes' z2 + 2 z3 is the first-order expansion
    assert sp.simplify(sp.limit(a, Z3, 0) - G * H * Z2) == 0
    notes = steering_law(gains=False, form="division")[UT]
    assert sp.simplify(sp.series(notes, Z3, 0, 2).removeO() - (Z2 + 2 * Z3)) == 0
    assert sp.simplify(b.subs(Z3, 0) - G * H * Z2) == 0


def test_closed_loop_is_smooth_at_z1_zero():
    rhs = polar_closed_loop(form="sinc").rhs
    for e in rhs:
        assert Z1 not in sp.denom(sp.together(e)).free_symbols
    # the open-loop model is singular there
    assert Z1 in sp.denom(sp.together(polar_model().rhs[1])).free_symbols
    f = polar_closed_loop(gains=False).numeric_rhs()
    assert np.all(np.isfinite(f(0.0, [0.0, 1.0, 0.0])))
    assert np.allclose(f(0.0, [0.0, 1.0, 0.0]), [0.0, 0.0, -1.0])  # LaSalle: z3 leaves 0


def test_linearisation_at_the_goal():
    # sympy's derivative of sinc is 0/0 at 0, so take the limit of the Jacobian entries
    jac = polar_closed_loop(form="division").jacobians()[0]
    jac = jac.applyfunc(lambda e: sp.limit(e, Z3, 0).subs({Z1: 0, Z2: 0}))
    A = np.array(jac.subs({G: 1.5, K: 0.7, H: 2.0}), dtype=float)
    assert np.allclose(A, [[-1.5, 0, 0], [0, 0, 1.5], [0, -1.5 * 2.0, -0.7]])
    ev = np.sort_complex(np.linalg.eigvals(A[1:, 1:]))
    assert np.allclose(np.sort_complex(angle_eigenvalues(1.5, 0.7, 2.0)), ev)
    crit = angle_eigenvalues(1.5, 2 * 1.5 * np.sqrt(2.0), 2.0)
    assert np.allclose(crit, -1.5 * np.sqrt(2.0), atol=1e-6)


def test_numeric_law_matches_the_symbolic_one():
    rng = np.random.default_rng(5)
    pose = np.vstack([rng.uniform(-3, 3, (2, 30)), rng.uniform(-6, 6, (1, 30))])
    u = steering_control(pose, 1.3, 0.7, 2.0)
    law = steering_law(form="division")
    z = to_polar(pose)
    for j in range(pose.shape[1]):
        vals = {Z1: z[0, j], Z2: z[1, j], Z3: z[2, j], G: 1.3, K: 0.7, H: 2.0}
        assert np.isclose(u[0, j], float(law[U1].subs(vals)), rtol=1e-12)
        assert np.isclose(u[1, j], float(law[UT].subs(vals)), rtol=1e-12)


def test_parking_rule_and_goal():
    u = steering_control([1e-4, 1e-4, 0.4], k=2.0, park_radius=1e-3)
    assert np.allclose(u, [0.0, -0.8], rtol=1e-14)
    assert np.all(np.isfinite(steering_control([0.0, 0.0, 1.0])))


def test_limit_inputs():
    u = np.array([[3.0, -0.2, 0.1], [0.5, -4.0, 0.2]])
    s = limit_inputs(u, 1.0, 2.0, "scale")
    assert np.all(np.abs(s[0]) <= 1.0 + 1e-15) and np.all(np.abs(s[1]) <= 2.0 + 1e-15)
    assert np.allclose(s[0] * u[1], s[1] * u[0])  # same direction of motion
    assert np.allclose(s[:, 2], u[:, 2])  # inside the limits: untouched
    c = limit_inputs(u, 1.0, 2.0, "clip")
    assert c[:, 0].tolist() == [1.0, 0.5] and c[:, 1].tolist() == [-0.2, -2.0]
    assert np.array_equal(limit_inputs(u, 1.0, 2.0, "none"), u)


@pytest.mark.parametrize("name", ["gamma", "k", "h"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_gains_must_be_positive(name, value):
    with pytest.raises(ValueError, match=rf"{name} must be in \(0, inf\)"):
        steering_control([1.0, 0.0, 0.0], **{name: value})
    with pytest.raises(ValueError, match=name):
        angle_eigenvalues(**{name: value})


def test_bad_arguments():
    with pytest.raises(ValueError, match="mode must be one of"):
        limit_inputs([1.0, 1.0], 1.0, 1.0, "cut")
    with pytest.raises(ValueError, match=r"v_max must be in \(0, inf\)"):
        limit_inputs([1.0, 1.0], 0.0, 1.0)
    with pytest.raises(ValueError, match="form must be"):
        steering_law(form="series")
    with pytest.raises(ValueError, match="park_radius"):
        steering_control([1.0, 0.0, 0.0], park_radius=-1.0)


def test_lyapunov_function_positive_definite():
    from nlctrl_helpers.core.lyapunov import check_definite

    V = lyapunov_function().subs({LAMBDA: 2, H: 3})
    assert check_definite(V, [Z1, Z2, Z3], "positive").holds
