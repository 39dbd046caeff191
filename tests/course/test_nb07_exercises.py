import numpy as np
import sympy as sp

from nlctrl_helpers.course.nb07_visual_servoing.exercises import (
    check_best_gamma,
    check_lyapunov_ratio,
    check_noise_variance,
    check_translation_partition,
    check_uncontrolled_dimension,
    check_wrap,
)
from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import JACOBIAN_SYMBOLS

gamma, sigma = sp.symbols("gamma sigma", positive=True)
s1, s2, r = JACOBIAN_SYMBOLS
# the right L_{i,a} (derived in notebook 07; checked against the numeric Jacobian in
# test_nb07_spherical_camera), written out in a form different from the checker's
RIGHT_LA = (
    sp.Matrix(
        [
            [-sp.cos(s1) * sp.cos(s2), -sp.cos(s1) * sp.sin(s2), sp.sin(s1)],
            [sp.sin(s2) / sp.sin(s1), -sp.cos(s2) / sp.sin(s1), 0],
        ]
    )
    / r
)


def _no_leak(result, *forbidden):
    text = f"{result} {result.hint or ''}"
    for item in forbidden:
        assert item not in text


def test_right_answers_pass():
    assert check_translation_partition(RIGHT_LA).passed
    assert check_lyapunov_ratio(1 - 2 * gamma + gamma**2).passed
    assert check_best_gamma(1).passed
    assert check_uncontrolled_dimension(4).passed
    assert check_wrap(lambda a: -((np.pi - np.asarray(a)) % (2 * np.pi) - np.pi)).passed
    assert check_noise_variance(gamma * sigma**2 / (2 - gamma)).passed


def test_placeholders_are_not_answered_yet():
    for check in (
        check_translation_partition,
        check_lyapunov_ratio,
        check_best_gamma,
        check_uncontrolled_dimension,
        check_wrap,
        check_noise_variance,
    ):
        result = check(...)
        assert not result.passed and not result.answered


def test_intended_hints_and_no_leaks():
    r = check_translation_partition(-RIGHT_LA)
    assert not r.passed and "sign" in r.hint
    r = check_lyapunov_ratio(1 - gamma)
    assert "quadratic" in r.hint
    _no_leak(r, "(1 - gamma)**2", "(gamma - 1)**2")
    r = check_best_gamma(2.0)
    assert "zero" in r.hint
    r = check_uncontrolled_dimension(6)
    assert "rank" in r.hint
    r = check_wrap(lambda a: (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi)
    assert not r.passed and "(-pi, pi]" in r.hint
    r = check_wrap(lambda a: np.arctan2(np.sin(a), np.cos(a)))
    assert not r.passed and "cut" in r.hint
    r = check_noise_variance(gamma**2 * sigma**2)
    assert not r.passed and "memory" in r.hint
    _no_leak(r, "2 - gamma")
