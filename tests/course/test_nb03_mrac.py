"""First-order MRAC (with and without a reference input) and the second-order Lyapunov law."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.lyapunov import lie_derivative
from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.course.nb03_adaptive.mrac import (
    first_order_mrac,
    lyapunov_values,
    model_matrix_lyapunov,
    mrac_lyapunov,
    mrac_symbols,
    second_order_lyapunov_mrac,
)

S = mrac_symbols()


def test_vdot_is_minus_am_e_squared_without_and_with_reference():
    e2 = (S["x"] - S["x_m"]) ** 2
    for ref, with_r in (("none", False), ("sine", True), ("square", True)):
        vdot = lie_derivative(mrac_lyapunov(with_r), first_order_mrac(ref))
        assert sp.simplify(vdot + S["a_m"] * e2) == 0


def test_error_dynamics_of_the_notes():
    sys_ = first_order_mrac()
    e1dot = sys_.rhs[0] - sys_.rhs[1]
    kt = S["k"] - S["a"] - S["a_m"]
    e1 = S["x"] - S["x_m"]
    assert sp.expand(e1dot - (-S["a_m"] * e1 - kt * S["x"])) == 0


def test_v_plus_dissipation_is_conserved_along_a_trajectory():
    p = {"a": 1.5, "a_m": 2.0, "gamma": 3.0, "A": 1.0, "omega": 1.3}
    sys_ = first_order_mrac("sine", track_dissipation=True)
    tr = simulate(sys_, [0.5, -0.2, 0.0, 0.0, 0.0], 20.0, p)
    assert tr.ok
    V = lyapunov_values(tr, p)
    total = V + tr["q"]
    assert np.max(np.abs(total - total[0])) < 1e-6 * total[0]
    assert np.all(np.diff(V) <= 1e-8)


def test_parameter_convergence_needs_excitation():
    p = {"a": 1.0, "a_m": 2.0, "gamma": 5.0, "A": 1.0, "omega": 1.0}
    sine = simulate(first_order_mrac("sine"), [0.0, 0.0, 0.0, 0.0], 60.0, p)
    step = simulate(first_order_mrac("step"), [0.0, 0.0, 0.0, 0.0], 60.0, p)
    assert sine.ok and step.ok
    assert abs(sine["ktilde"][-1]) < 1e-3 and abs(sine["ltilde"][-1]) < 1e-3
    # the step is not exciting: tracking works, (k, l) stops on the line l - k = -a, not at (3, 2)
    assert abs(step["e"][-1]) < 1e-6
    k_end, l_end = step["k"][-1], step["l"][-1]
    assert abs((l_end - k_end) - (-1.0)) < 1e-5
    assert abs(k_end - 3.0) > 0.3


def test_bad_reference_is_rejected():
    with pytest.raises(ValueError, match="reference must be one of"):
        first_order_mrac("ramp")
    with pytest.raises(ValueError, match="reference must be one of"):
        second_order_lyapunov_mrac("none")


def test_model_lyapunov_matrix_is_positive_definite_solution():
    Am, b, P = model_matrix_lyapunov()
    assert Am.T * P + P * Am == -sp.eye(2)
    assert all(ev > 0 for ev in P.eigenvals())


def test_second_order_lyapunov_law_has_vdot_minus_e_squared():
    sys_ = second_order_lyapunov_mrac("sine")
    y, yd, ym, ymd, th1, th2 = sys_.states
    a1, a2, g = (p.symbol for p in sys_.params[:3])
    _, _, P = model_matrix_lyapunov()
    e = sp.Matrix([y - ym, yd - ymd])
    V = (e.T * P * e)[0] + ((th1 - (a1 - 2)) ** 2 + (th2 - (a2 - 1)) ** 2) / g
    vdot = lie_derivative(V, sys_)
    assert sp.simplify(vdot + (e.T * e)[0]) == 0


def test_second_order_lyapunov_law_converges_at_a_gain_where_the_mit_rule_fails():
    p = {"gamma": 20.0, "A": 1.0}
    tr = simulate(second_order_lyapunov_mrac("sine"), np.zeros(6), 100.0, p)
    assert tr.ok
    assert np.max(np.abs(tr["e"][-50:])) < 1e-3
    assert abs(tr["theta1"][-1] + 1) < 0.02 and abs(tr["theta2"][-1] - 1) < 0.02


# ---- issue 20: any plant gain b of known sign (Slotine & Li, Section 8.3)
@pytest.mark.parametrize("b", [-2.0, 0.5, 3.0])
@pytest.mark.parametrize("reference", ["none", "sine"])
def test_mrac_with_any_known_sign_gain_has_vdot_minus_am_e2(b, reference):
    sysm = first_order_mrac(reference, b=b)
    vdot = lie_derivative(mrac_lyapunov(reference != "none", b=b), sysm)
    assert sp.simplify(vdot + S["a_m"] * (S["x"] - S["x_m"]) ** 2) == 0
    # V is e^2/2 plus |b|/(2 gamma) times the squared gain errors: positive weights
    V = sp.expand(mrac_lyapunov(reference != "none", b=b))
    assert sp.simplify(V.coeff(S["k"], 2) - sp.nsimplify(abs(b)) / (2 * S["gamma"])) == 0
    ideal = {S["k"]: (S["a"] + S["a_m"]) / sp.nsimplify(b), S["l"]: S["a_m"] / sp.nsimplify(b)}
    assert sp.simplify(V.xreplace(ideal) - (S["x"] - S["x_m"]) ** 2 / 2) == 0


def test_mrac_negative_gain_tracks_and_adapts():
    tr = simulate(first_order_mrac(b=-2.0), [1.0, 0.5, 0.0], 30.0)
    assert tr.ok and abs(tr["e"][-1]) < 1e-4
    # the notes' system is unchanged without b
    assert first_order_mrac() is first_order_mrac(b=None) or first_order_mrac().rhs == (
        first_order_mrac(b=None).rhs
    )
    with pytest.raises(ValueError, match="b must be"):
        first_order_mrac(b=0.0)


def test_a_parameter_beyond_its_slider_range_is_simulated():
    # issue 20: the MRAC model pole a_m = 8 lies past its slider (0.2..5) and must simply run
    from nlctrl_helpers.core.simulation import simulate
    from nlctrl_helpers.course.nb03_adaptive import mrac

    system = mrac.first_order_mrac()
    x0 = [1.0, 1.0, 0.0]  # the model starts at 1 and decays at rate a_m
    run = simulate(system, x0, (0.0, 1.0), params={"a_m": 8.0})
    reference = simulate(system, x0, (0.0, 1.0), params={"a_m": 4.0})
    assert run.ok and reference.ok and not np.allclose(run.x, reference.x)
