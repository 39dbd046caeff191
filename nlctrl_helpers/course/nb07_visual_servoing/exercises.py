"""Checkers of the visual-servoing exercises (notebook 07, notes 4.6.4).

Examples
--------
>>> check_best_gamma(...).answered
False
>>> check_uncontrolled_dimension(4).passed
True
"""

import numpy as np
import sympy as sp

from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import JACOBIAN_SYMBOLS
from nlctrl_helpers.grading.checks import (
    make_expression_check,
    make_function_check,
    make_matrix_check,
    make_number_check,
)

__all__ = [
    "check_translation_partition",
    "check_lyapunov_ratio",
    "check_best_gamma",
    "check_uncontrolled_dimension",
    "check_wrap",
    "check_noise_variance",
]

_s1, _s2, _r = JACOBIAN_SYMBOLS
_C, _S = sp.cos, sp.sin
_La = sp.Matrix(
    [
        [-_C(_s1) * _C(_s2) / _r, -_C(_s1) * _S(_s2) / _r, _S(_s1) / _r],
        [_S(_s2) / (_r * _S(_s1)), -_C(_s2) / (_r * _S(_s1)), 0],
    ]
)

#: L_{i,a}: colatitude and longitude rates per unit camera velocity v (camera frame)
check_translation_partition = make_matrix_check(
    _La,
    symbols=JACOBIAN_SYMBOLS,
    hints=[
        (
            -_La,
            "Every sign is flipped: the camera moves and the points stay put, so a point "
            "seen from the camera moves with -v.",
        ),
        (
            _La * _r,
            "Each entry should shrink with the range r: a near point moves faster on the "
            "sphere than a far one.",
        ),
        (
            _La.subs(_s1, sp.pi / 2 - _s1),
            "Is s1 the colatitude (angle from the optical axis), not the elevation?",
        ),
    ],
    name="your L_a",
)

_g = sp.Symbol("gamma", positive=True)
#: V[k+1] / V[k] of the linear model with square invertible L and u = -(gamma/dT) L^-1 e
check_lyapunov_ratio = make_expression_check(
    (1 - _g) ** 2,
    symbols=[_g],
    hints=[
        (1 - _g, "That is how e shrinks; V = e'e is quadratic in e."),
        (-_g * (2 - _g), "That is (V[k+1] - V[k]) / V[k], the relative change, not the ratio."),
        ((1 + _g) ** 2, "Check the sign of the control: u points against the error."),
    ],
    name="your ratio V[k+1]/V[k]",
)

#: the gain that makes -gamma (2 - gamma) |Pi e|^2 most negative
check_best_gamma = make_number_check(
    1.0,
    hints=[
        (2.0, "At gamma = 2 the decrease -gamma(2 - gamma)|Pi e|^2 is zero."),
        (0.0, "At gamma = 0 nothing moves."),
    ],
    name="your gamma",
)

#: dimension of the error subspace the pinv law cannot reduce (linear model), N = 5 points
check_uncontrolled_dimension = make_number_check(
    4,
    hints=[
        (6, "6 is the rank of L: the dimension the law CAN reduce."),
        (10, "10 is the number of feature coordinates 2N; subtract what L can reach."),
        (5, "Each point gives two coordinates."),
    ],
    atol=1e-9,
    name="your dimension",
)


def _wrap(a):
    a = np.asarray(a, dtype=float)
    return 0.0 - (np.mod(-a + np.pi, 2.0 * np.pi) - np.pi)


_WRAP_SAMPLES = [
    (0.5,),
    (-0.5,),
    (3.0,),
    (-3.0,),
    (4.0,),
    (-4.0,),
    (7.0,),
    (-9.5,),
    (np.pi,),
    (-np.pi,),
    (np.array([0.1, 6.0, -6.0, np.pi]),),
]

#: wrap an angle (or array of angles) into (-pi, pi]
check_wrap = make_function_check(
    _wrap,
    _WRAP_SAMPLES,
    hints=[
        (
            lambda a: (np.asarray(a, float) + np.pi) % (2 * np.pi) - np.pi,
            "Almost: this maps into [-pi, pi), so pi itself becomes -pi. The interval is "
            "(-pi, pi].",
        ),
        (
            lambda a: np.arctan2(np.sin(a), np.cos(a)),
            "atan2(sin a, cos a) is right except exactly at the cut: -pi must become pi.",
        ),
        (lambda a: np.mod(a, 2 * np.pi), "That maps into [0, 2 pi), not (-pi, pi]."),
    ],
    atol=1e-9,
    name="your wrap function",
)

_sig = sp.Symbol("sigma", positive=True)
#: stationary variance of one error component with feature noise sigma (square L, linear model)
check_noise_variance = make_expression_check(
    _g * _sig**2 / (2 - _g),
    symbols=[_g, _sig],
    hints=[
        (
            _g**2 * _sig**2,
            "That is the variance injected in ONE step; the loop keeps a memory of "
            "earlier noise, weighted by (1 - gamma)^2 per step.",
        ),
        (
            _g**2 * _sig**2 / (1 - (1 + _g) ** 2),
            "Check the pole of the loop: e[k+1] = (1 - gamma) e[k] - gamma n[k].",
        ),
        (_sig**2 / (2 - _g), "Close: the numerator should carry the gain, gamma sigma^2."),
    ],
    name="your variance",
)
