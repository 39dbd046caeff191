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


def test_cascade_panel_shows_an_unstable_cascade_and_says_why():
    from nlctrl_helpers.course.nb01_beyond_nominal.cascade import (
        CascadeGains,
        critical_outer_gain,
        vehicle_loop,
    )

    panel = np_panels.cascade_panel(backend="image")
    kv = panel.values["kv"]
    kc = critical_outer_gain(kv, 2.0 * kv)
    below, above = np.floor(10 * kc) / 10, np.ceil(10 * kc) / 10
    for kp, unstable in ((below, False), (above, True), (20.0, True)):
        loop = vehicle_loop("cascade", CascadeGains(kv, 2.0 * kv, kp))
        assert bool(np.max(np.linalg.eigvals(loop.A).real) > 0) is unstable  # the fact itself
        panel.set(kp=kp)
        assert panel.ok, panel.status  # a reachable position, not a failed update
        assert ("unstable" in panel.status) is unstable, panel.status
    assert f"kp < {kc:.1f}" in panel.status and f"kv = {kv:g}" in panel.status
    step = panel.artists["step cascade"].get_ydata()
    assert np.max(np.abs(step)) > 2 * max(np.abs(panel.fig.axes[0].get_ylim()))  # leaves it
    panel.close()


def test_family_panel_counts_unstable_members():
    panel = np_panels.family_panel(backend="image")
    panel.set(spread=8.0)
    assert "single 2/5" in panel.status and "cascade 0/5" in panel.status
    panel.close()
