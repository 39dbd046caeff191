import numpy as np
import pytest

from nlctrl_helpers.course.nb06_wheeled_robot.robot_panels import limits_noise_panel, steering_panel


def test_steering_panel_redraws_path_and_coordinates():
    panel = steering_panel(backend="image")
    try:
        assert panel.ok, panel.status
        line = panel.artists["path"][0]
        before = line.get_xydata().copy()
        z_before = panel.artists["z"][2].get_ydata().copy()
        panel.set(x0=2.0, y0=0.0, theta0_deg=180.0)
        assert panel.ok, panel.status
        after = line.get_xydata()
        assert not np.allclose(before, after)
        assert np.allclose(after[0], [2.0, 0.0])
        assert np.hypot(*after[-1]) < 1e-2  # arrived
        assert not np.allclose(z_before, panel.artists["z"][2].get_ydata())
        with pytest.raises(ValueError, match=r"k must be in \[0.1, 8\]"):
            panel.set(k=0.0)
    finally:
        panel.close()


def test_limits_noise_panel_reports_final_errors():
    panel = limits_noise_panel(backend="image")
    try:
        assert panel.ok and "worst final distance" in panel.status
        before = panel.artists["paths"][0].get_xydata().copy()
        panel.set(sigma=0.02)
        noisy = panel.status
        assert panel.ok and not np.allclose(before, panel.artists["paths"][0].get_xydata())
        panel.set(r_park=0.1)
        assert panel.status != noisy
        panel.set(limits="clip", w_max=0.3)
        assert panel.ok
    finally:
        panel.close()
