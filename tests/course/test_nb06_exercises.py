import math

import numpy as np
import sympy as sp

from nlctrl_helpers.course.nb06_wheeled_robot import exercises as nb06

z1 = sp.Symbol("z1", positive=True)
z2, z3, u1 = sp.symbols("z2 z3 u1", real=True)
g, k, h = sp.symbols("gamma k h", positive=True)


def test_right_answers_pass():
    assert nb06.check_z2dot(-u1 * sp.sin(z3) / z1).passed
    assert nb06.check_turn_law(k * z3 + g * (h * z2 + z3) * sp.cos(z3) * sp.sinc(z3)).passed
    d = nb06.CRITICAL_GAIN_DATA
    assert nb06.check_critical_gain(2 * d["gamma"] * math.sqrt(d["h"])).passed
    assert nb06.check_vdot_zero_set("on the line z1 = 0, z3 = 0 (any z2)").passed

    def turn_rate(z2, z3):
        return z3 + (z2 + z3) * math.cos(z3) * float(np.sinc(z3 / np.pi))

    assert nb06.check_turn_rate_function(turn_rate).passed


def test_critical_gain_is_a_double_root():
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import angle_eigenvalues

    d = nb06.CRITICAL_GAIN_DATA
    ev = angle_eigenvalues(d["gamma"], 2 * d["gamma"] * math.sqrt(d["h"]), d["h"])
    assert np.isclose(ev[0], ev[1], atol=1e-6)


def test_wrong_answers_get_the_intended_hints():
    assert "sign" in nb06.check_z2dot(u1 * sp.sin(z3) / z1).hint
    wrong = k * z3 + g * (z2 + z3) * sp.cos(z3) * sp.sin(z3) / z3
    assert "weight h" in nb06.check_turn_law(wrong).hint
    assert "root" in nb06.check_critical_gain(6.0).hint
    assert "Try z = (0, 1, 0)" in nb06.check_vdot_zero_set("only at z = 0").hint

    def zero_at_origin(z2, z3):
        return z3 + (z2 + z3) * math.cos(z3) * (math.sin(z3) / z3 if z3 else 0.0)

    res = nb06.check_turn_rate_function(zero_at_origin)
    assert not res.passed and "limit" in res.hint


def test_unanswered_and_no_leaks():
    for check in (nb06.check_z2dot, nb06.check_turn_law, nb06.check_critical_gain):
        res = check(...)
        assert not res.answered and not res.passed
    res = nb06.check_critical_gain(1.0)
    assert "4.24" not in str(res) and "4.24" not in repr(nb06.check_critical_gain)
    assert "sin(z3)/z1" not in str(nb06.check_z2dot(sp.Integer(0)))
