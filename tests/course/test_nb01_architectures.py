import numpy as np
import pytest

from nlctrl_helpers.course.nb01_beyond_nominal.architectures import (
    compare_architectures,
    wind_scenario,
)

T = np.linspace(0.0, 12.0, 1201)


@pytest.fixture(scope="module")
def table():
    runs = compare_architectures(T, wind_scenario(T))
    return {k: r.performance() for k, r in runs.items()}


def test_all_five_architectures_run(table):
    assert list(table) == [
        "feedforward only",
        "feedback only (PID)",
        "feedforward + PID trim",
        "cascade",
        "cascade + feedforward",
    ]


def test_ranking_under_the_same_disturbance(table):
    peak = {k: v.peak_error for k, v in table.items()}
    iae = {k: v.iae for k, v in table.items()}
    # feedforward without trim drifts: the integrating position sums up the residual
    assert iae["feedforward only"] > 5 * iae["feedback only (PID)"]
    # adding the feedforward helps both feedback structures
    assert peak["feedforward + PID trim"] < 0.5 * peak["feedback only (PID)"]
    assert peak["cascade + feedforward"] < 0.5 * peak["cascade"]
    # the cascade beats the single loop at equal tracking speed, and with far less effort
    assert peak["cascade"] < peak["feedback only (PID)"]
    assert table["cascade"].effort_rms < 0.5 * table["feedback only (PID)"].effort_rms


def test_scenario_is_deterministic_and_shared():
    a, b = wind_scenario(T, seed=3), wind_scenario(T, seed=3)
    assert np.array_equal(a.w, b.w) and np.array_equal(a.w_measured, b.w_measured)
    assert not np.array_equal(a.w, a.w_measured)


def test_scenario_on_other_grid_is_rejected():
    with pytest.raises(ValueError, match="same time grid"):
        compare_architectures(T, wind_scenario(T[:100]))
