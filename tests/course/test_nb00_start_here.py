import numpy as np
import sympy as sp

from nlctrl_helpers.course.nb00_start_here.exercises import check_vdot_cubic
from nlctrl_helpers.course.nb00_start_here.start_here import damped_oscillator, oscillator_panel


def test_oscillator_matches_closed_form():
    from nlctrl_helpers.core.simulation import simulate

    zeta, omega = 0.3, 2.0
    tr = simulate(damped_oscillator(), [1.0, 0.0], 5.0, {"zeta": zeta, "omega": omega})
    wd = omega * np.sqrt(1 - zeta**2)
    exact = np.exp(-zeta * omega * tr.t) * (
        np.cos(wd * tr.t) + zeta * omega / wd * np.sin(wd * tr.t)
    )
    assert np.allclose(tr["x"], exact, atol=1e-7)


def test_panel_redraws_and_reports_bad_values():
    panel = oscillator_panel(backend="image")
    assert panel.ok
    before = panel.artists["x"].get_ydata().copy()
    panel.set(zeta=1.0)
    after = panel.artists["x"].get_ydata()
    assert panel.ok and not np.allclose(before, after)
    assert np.all(after >= -1e-9)  # critically damped from x(0)=1, v(0)=0: no overshoot


def test_exercise_accepts_right_and_hints_wrong():
    x = sp.Symbol("x", real=True)
    assert check_vdot_cubic(-(x**4)).passed
    res = check_vdot_cubic(x**4)
    assert not res.passed and "sign" in res.hint
    assert "not answered" in check_vdot_cubic(...).message.lower()
