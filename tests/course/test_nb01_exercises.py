import numpy as np
import sympy as sp

from nlctrl_helpers.course.nb01_beyond_nominal import exercises as nb01


def test_feedforward_tf_check():
    s, a, b, D = nb01.s, nb01.a, nb01.b, nb01.D
    assert nb01.check_feedforward_tf(-D * (s + a) / b).passed
    assert nb01.check_feedforward_tf("-(s + a)*D/b").passed
    wrong = nb01.check_feedforward_tf((s + a) * D / b)
    assert not wrong.passed and "doubles" in wrong.hint
    assert not nb01.check_feedforward_tf(...).answered


def test_tracking_feedforward_check_matches_the_solved_equation():
    r_next, r_k, a, b, u = nb01.r_next, nb01.r_k, nb01.a, nb01.b, sp.Symbol("u")
    solved = sp.solve(sp.Eq(r_next, a * r_k + b * u), u)[0]
    assert nb01.check_tracking_feedforward(solved).passed
    assert "a r(k)" in nb01.check_tracking_feedforward((r_next - r_k) / b).hint


def test_error_matrix_check():
    A, B, K = (np.array(m) for m in (nb01.A_TRIM, nb01.B_TRIM, nb01.K_TRIM))
    assert nb01.check_error_matrix(A - B @ K).passed
    assert "sign" in nb01.check_error_matrix(A + B @ K).hint


def test_critical_damping_gain_check_against_double_root():
    m, c, kv = 2.0, 0.5, 20.0
    kp = (c + kv) ** 2 / (4 * m * kv)
    roots = np.roots([m, c + kv, kv * kp])
    assert np.isclose(roots[0], roots[1])
    assert nb01.check_critical_damping_gain(kp).passed
    assert not nb01.check_critical_damping_gain(1.5 * kp).passed


def test_choice_check_and_no_answer_leak():
    assert nb01.check_not_rejectable("b").passed
    res = nb01.check_not_rejectable("a constant headwind force")
    assert not res.passed and "integral" in res.hint
    assert "bias" not in repr(nb01.check_feedforward_tf)
