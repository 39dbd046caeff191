"""Gain scheduling of the pitch loop: designs, schedule, manoeuvre and its pitfalls."""

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import T
from nlctrl_helpers.course.nb03_adaptive.gain_scheduling import (
    DESIGN_POINTS,
    Airframe,
    design_gains,
    dynamic_pressure,
    fly,
    frozen_closed_loop,
    frozen_growth_rate,
    manoeuvre_qbar,
    scheduled_pitch_system,
    tracking_rms,
)


@pytest.mark.parametrize("qbar", DESIGN_POINTS)
def test_each_design_places_the_poles_of_the_design_model(qbar):
    af = Airframe()
    kp, kd, kr = design_gains(qbar)
    A = np.array(
        [[0, 1], [qbar * (af.m_alpha - af.m_delta * kp), qbar * (af.m_q - af.m_delta * kd)]]
    )
    want = np.roots([1, 2 * af.zeta * af.omega, af.omega**2])
    assert np.allclose(np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(want))
    assert np.isclose(qbar * af.m_delta * kr, af.omega**2)  # unit DC gain
    assert frozen_growth_rate(qbar, (kp, kd, kr)) < -1.0  # stable with the actuator too


def test_low_speed_gains_are_unstable_at_high_speed_and_high_speed_gains_are_slow():
    assert frozen_growth_rate(30.0, design_gains(2.0)) > 1.0
    assert -0.3 < frozen_growth_rate(2.0, design_gains(40.0)) < 0


def test_interpolated_schedule_passes_through_the_design_points():
    sys_ = scheduled_pitch_system("interpolate")
    kp = sys_.outputs["kp"]
    qhat = sp.Symbol("qhat", real=True)
    for q in DESIGN_POINTS:
        assert np.isclose(float(kp.subs(qhat, q)), design_gains(q)[0])
    mid = float(kp.subs(qhat, 15.0))
    assert np.isclose(mid, (design_gains(10.0)[0] + design_gains(20.0)[0]) / 2)


def test_manoeuvre_matches_the_air_data_formula():
    q = manoeuvre_qbar(4.0)
    assert np.isclose(float(q.subs(T, -100)), dynamic_pressure(100.0, 10_000.0), rtol=1e-9)
    assert np.isclose(float(q.subs(T, 100)), dynamic_pressure(250.0, 2_000.0), rtol=1e-9)


def test_schedule_beats_fixed_gains_and_has_no_feedback_from_performance():
    sched = fly("interpolate")
    low = fly("fixed", 2.0)
    high = fly("fixed", 40.0)
    assert sched.ok and high.ok and low.status == "diverged"  # exponential, no finite escape
    assert tracking_rms(sched) < 0.3 * tracking_rms(high)
    # a weaker elevator: same gains, the schedule does not notice, tracking degrades
    weak = fly("interpolate", params={"eta": 0.4})
    assert tracking_rms(weak) > 2 * tracking_rms(sched)
    assert np.allclose(weak["kp"], sched["kp"], atol=1e-6)


def test_fast_transition_with_a_lagging_scheduler():
    slow = fly("interpolate", params={"T_tr": 8.0, "tau_s": 1.0})
    fast = fly("interpolate", params={"T_tr": 0.5, "tau_s": 1.0})
    quick_sensor = fly("interpolate", params={"T_tr": 0.5, "tau_s": 0.02})
    assert slow.ok and fast.ok and quick_sensor.ok
    peak = {k: np.max(np.abs(tr["e"])) for k, tr in [("s", slow), ("f", fast), ("q", quick_sensor)]}
    assert peak["f"] > 2.5 * peak["s"] and peak["f"] > 2.5 * peak["q"]
    rates = [
        frozen_growth_rate(q, (kp, kd, 0))
        for q, kp, kd in zip(fast["qbar"], fast["kp"], fast["kd"], strict=True)
    ]
    assert max(rates) > 1.0  # for a while, the current gains destabilise the current plant


def test_bad_input_is_rejected():
    with pytest.raises(ValueError, match="mode must be one of"):
        scheduled_pitch_system("adaptive")
    with pytest.raises(ValueError, match="design_points must be"):
        scheduled_pitch_system("interpolate", (5.0, 2.0))
    with pytest.raises(ValueError, match="qbar must be in"):
        design_gains(0.0)
    with pytest.raises(ValueError, match=r"gains must have shape \(3,\)"):
        frozen_closed_loop(2.0, (1.0, 2.0))
