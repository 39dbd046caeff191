"""Reference signals and the second-order example's ideal parameters."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import (
    T,
    closed_loop_coefficients,
    ideal_parameters,
    reference_signal,
    second_order_symbols,
)


def test_reference_signals_values():
    assert reference_signal("none") == 0
    assert reference_signal("step", 2.5) == 2.5
    f = sp.lambdify(T, reference_signal("sine", 2.0, 3.0))
    assert np.isclose(f(0.5), 2.0 * np.sin(1.5))
    sq = sp.lambdify(T, reference_signal("square", 1.0, 1.0, sharpness=50.0))
    assert np.isclose(sq(np.pi / 2), 1.0, atol=1e-12) and np.isclose(sq(3 * np.pi / 2), -1.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"kind": "ramp"}, "kind must be one of"), ({"kind": "sine", "sharpness": 0}, "sharpness")],
)
def test_reference_signal_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        reference_signal(**kwargs)


def test_ideal_parameters_match_the_model():
    s = second_order_symbols()
    t1, t2 = ideal_parameters(s["a1"], s["a2"])
    c1, c0 = closed_loop_coefficients(s["a1"], s["a2"], t1, t2)
    assert sp.simplify(c1 - 2) == 0 and sp.simplify(c0 - 1) == 0
    assert ideal_parameters(0.5, 4.0) == (-1.5, 3.0)
    with pytest.raises(ValueError, match="a2 must be finite"):
        ideal_parameters(1.0, float("nan"))
