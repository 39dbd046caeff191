import numpy as np
import pytest

from nlctrl_helpers.course.nb01_beyond_nominal.performance import (
    Performance,
    measure,
    performance_table,
)


def test_metrics_against_closed_forms():
    t = np.linspace(0, 2 * np.pi, 20001)
    row = measure(t, np.sin(t), 3 * np.cos(t), "sine")
    assert np.isclose(row.peak_error, 1.0, atol=1e-6)
    assert np.isclose(row.iae, 4.0, rtol=1e-6)  # integral of |sin| over a period
    assert np.isclose(row.effort_rms, 3 / np.sqrt(2), rtol=1e-3)
    assert np.isclose(row.effort_peak, 3.0)


def test_iae_converges_with_the_grid():
    vals = [
        measure(np.linspace(0, 1, n), np.exp(np.linspace(0, 1, n)), np.zeros(n)).iae
        for n in (11, 21, 41)
    ]
    errs = np.abs(np.array(vals) - (np.e - 1))
    assert np.allclose(errs[:-1] / errs[1:], 4.0, rtol=0.05)  # trapezoid: second order


def test_table_rows_and_scaling():
    text = performance_table(
        [Performance("a", 0.001, 0.002, 1.0, 2.0), Performance("b", 0.01, 0.02, 0.5, 1.5)],
        "mm",
        scale=1e3,
    )
    lines = text.splitlines()
    assert len(lines) == 4
    assert lines[2] == "| a | 1 | 2 | 1 | 2 |"
    assert "[mm s]" in lines[0]


def test_bad_input_raises():
    with pytest.raises(ValueError, match="error must have shape"):
        measure([0, 1, 2], [1, 2], [0, 0, 0])
    with pytest.raises(ValueError, match="increasing"):
        measure([0, 0], [1, 2], [0, 0])
    with pytest.raises(ValueError, match="Performance objects"):
        performance_table([("a", 1)])
