import numpy as np
import pytest

from nlctrl_helpers.course.nb01_beyond_nominal import nominal_panels as np_panels

CASES = [
    ("disturbance_panel", "sensor bias", {"bias": -0.3}),
    ("sensitivity_panel", "v", {"frequency": 10.0}),
    ("feedforward_panel", "feedforward + trim", {"model_error": 0.5, "plant": "RHP zero"}),
    ("tracking_panel", "both", {"mass_error": 1.0}),
    ("cascade_panel", "step cascade", {"kp": 8.0}),
    ("family_panel", "single 0", {"spread": 8.0}),
]


@pytest.mark.parametrize("factory, key, change", CASES, ids=[c[0] for c in CASES])
def test_panel_updates_its_lines(factory, key, change):
    panel = getattr(np_panels, factory)(backend="image")
    try:
        assert panel.ok, panel.status
        line = panel.artists[key]
        before = np.array(line.get_xydata(), copy=True)
        panel.set(**change)
        assert panel.ok, panel.status
        assert not np.allclose(before, line.get_xydata())
    finally:
        panel.close()


def test_disturbance_panel_bias_offsets_the_true_speed():
    panel = np_panels.disturbance_panel(backend="image")
    panel.set(bias=0.4)
    assert abs(panel.artists["sensor bias"].get_ydata()[-1] - 0.6) < 0.01
    panel.close()


def test_cascade_panel_reports_instability_and_keeps_the_last_plot():
    panel = np_panels.cascade_panel(backend="image")
    good = np.array(panel.artists["step cascade"].get_ydata(), copy=True)
    panel.set(kp=19.0)
    assert not panel.ok and "unstable" in panel.status
    assert np.allclose(panel.artists["step cascade"].get_ydata(), good)
    panel.close()


def test_family_panel_counts_unstable_members():
    panel = np_panels.family_panel(backend="image")
    panel.set(spread=8.0)
    assert "single 2/5" in panel.status and "cascade 0/5" in panel.status
    panel.close()
