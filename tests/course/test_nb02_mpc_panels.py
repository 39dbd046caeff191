import numpy as np
import pytest

from nlctrl_helpers.course.nb02_optimisation_mpc.mpc_panels import mpc_panel, optimal_control_panel


@pytest.fixture
def oc_panel():
    panel = optimal_control_panel(backend="image")
    yield panel
    panel.close()


def test_optimal_control_panel_resolves_and_respects_the_bound(oc_panel):
    before = oc_panel.artists["u"].get_ydata().copy()
    oc_panel.set(u_max=2.0, T=20)
    assert oc_panel.ok, oc_panel.status
    u = oc_panel.artists["u"].get_ydata()
    assert len(u) == 21 and np.max(np.abs(u)) <= 2.0 + 1e-9
    assert np.isclose(np.max(np.abs(u)), 2.0)  # the bound is active from 0.4 rad
    assert not np.array_equal(before, u)
    assert "J* =" in oc_panel.status and "KKT residual" in oc_panel.status
    assert "iteration" not in oc_panel.status  # a count the scipy release and CPU decide
    assert list(oc_panel.artists["u_high"].get_ydata()) == [2.0, 2.0]


def test_optimal_control_panel_rejects_out_of_range_values(oc_panel):
    with pytest.raises(ValueError, match=r"u_max must be in \[1, 15\]"):
        oc_panel.set(u_max=0.5)


def test_mpc_panel_runs_only_on_the_button_and_reports_stability():
    panel = mpc_panel(n_steps=40, backend="image")
    try:
        assert panel.ok and "stabilised" in panel.status
        count = panel.update_count
        panel.set(T=3.0)
        assert panel.update_count == count and "press Run" in panel.status
        before = panel.artists["theta"].get_ydata().copy()
        panel.run()
        assert panel.ok and "NOT stabilised" in panel.status
        assert panel.progress_bar.value == 100
        falls = panel.artists["theta"].get_ydata()
        assert np.max(np.abs(falls)) > 1.0 and not np.array_equal(before, falls)
        panel.set(terminal_cost=True)
        panel.run()
        assert panel.ok and panel.status.startswith("stabilised")
        assert np.max(np.abs(panel.artists["theta"].get_ydata()[-5:])) < 1e-2
        u = panel.artists["u"].get_ydata()
        assert np.max(np.abs(u)) <= 5.0 + 1e-9
        # the status says what was measured: the cost and the peak input, not a solve time
        peak = float(panel.status.split("peak |u| ")[1].split()[0])
        assert peak == pytest.approx(np.max(np.abs(u)), rel=0.05) and "(limit 5)" in panel.status
        assert "closed-loop cost" in panel.status and " ms" not in panel.status
        # the saturated LQR reference is drawn too
        assert len(panel.artists["theta_lqr"].get_ydata()) == 41
    finally:
        panel.close()
