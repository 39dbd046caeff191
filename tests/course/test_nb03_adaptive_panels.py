"""Panels of notebook 03, driven headlessly."""

import numpy as np

from nlctrl_helpers.course.nb03_adaptive.adaptive_panels import (
    mrac_panel,
    scheduling_panel,
    second_order_panel,
)
from nlctrl_helpers.course.nb03_adaptive.gain_scheduling import fly


def test_mrac_panel_k_converges_only_with_excitation():
    panel = mrac_panel(backend="image")
    k_none = panel.artists[2].get_ydata().copy()
    assert panel.ok and abs(k_none[-1] - 3.0) > 0.5
    assert panel.artists[3].get_xydata().size == 0  # no feedforward gain without r
    panel.set(reference="sine", gamma=5.0)
    assert panel.ok and abs(panel.artists[2].get_ydata()[-1] - 3.0) < 0.01
    panel.close()


def test_scheduling_panel_draws_a_diverging_run_and_reuses_simulations():
    panel = scheduling_panel(backend="image")
    panel.set(controller="fixed, designed at 2 kPa")
    assert panel.ok and panel.status.startswith("diverged: past the escape bound at t =")
    theta = panel.artists[0].get_ydata()
    assert np.isfinite(theta).sum() > 10  # drawn up to the escape
    assert fly("fixed", 2.0) is fly("fixed", 2.0)
    panel.close()


def test_second_order_panel_switches_law():
    panel = second_order_panel(backend="image")
    before = panel.artists[2].get_ydata().copy()
    panel.set(law="Lyapunov", gamma=20.0)
    after = panel.artists[2].get_ydata()
    assert panel.ok and not np.allclose(before, after)
    assert abs(after[-1] + 1) < 0.05  # theta1 -> theta1* = a1 - 2 = -1
    panel.set(law="MIT rule", gamma=40.0, A=3.0)
    # gamma = 40: formerly reported as an escape; the norm passes 1e3 only on a transient
    # that comes back (or not at all at this horizon), so the panel draws it as a run
    assert panel.ok
    panel.close()
