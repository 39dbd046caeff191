import numpy as np
import pytest

from nlctrl_helpers.course.nb04_lyapunov import stability_panels


def line_data(line):
    return np.array(line.get_xydata(), dtype=float)


def test_pendulum_panel_status_follows_p12():
    panel = stability_panels.pendulum_panel(backend="image")
    assert panel.ok and "semidefinite" in panel.status
    before = np.array(panel.artists["art"]["img"].get_array())
    panel.set(p12=0.3)
    assert panel.ok and "negative definite" in panel.status
    assert not np.array_equal(before, np.array(panel.artists["art"]["img"].get_array()))
    panel.set(p12=1.0)  # above b = 0.5
    assert panel.ok and "not positive definite" in panel.status
    panel.close()


def test_cubic_panel_and_escape():
    panel = stability_panels.cubic_panel(backend="image")
    lines = panel.artists["art"]["pp"].trajectories
    before = line_data(lines[0])
    panel.set(sigma=1.0)
    assert panel.ok and panel.status.startswith("sigma > 0")
    assert not np.array_equal(before, line_data(lines[0]), equal_nan=True)
    panel.close()


def test_region_panel_estimate_changes_with_q():
    panel = stability_panels.region_panel(backend="image")
    c1 = float(panel.status.split()[2])
    ell = line_data(panel.artists["ell"])
    panel.set(q=5.0)
    c2 = float(panel.status.split()[2])
    assert panel.ok and c1 != c2 and not np.allclose(ell, line_data(panel.artists["ell"]))
    panel.close()


def test_discrete_panel_normal_vs_non_normal():
    panel = stability_panels.discrete_panel(backend="image")
    norms = panel.artists[0].get_ydata()
    assert norms.max() > 1  # h = 2: the norm first grows
    panel.set(h=0.0)
    assert panel.ok and np.all(np.diff(panel.artists[0].get_ydata()) <= 0)
    panel.set(lam=1.05)
    assert panel.ok and "no P exists" in panel.status
    panel.close()


def test_concepts_panel_vinograd_excursion():
    panel = stability_panels.concepts_panel(backend="image")
    panel.set(example="Vinograd (attractive, NOT stable)", delta=0.02)
    assert panel.ok and float(panel.status.split()[3]) > 0.5
    panel.set(example="harmonic oscillator (stable, not attractive)")
    assert float(panel.status.split()[3]) == pytest.approx(0.02, rel=1e-3)
    panel.close()


def test_concepts_panel_limits_follow_delta_without_clipped_tick_labels():
    # the equal-aspect phase plane follows delta: it rescales (a full redraw) when the
    # circle leaves it or fills little of it; the layout of the first draw is kept while
    # the labels fit, and no tick label is ever clipped
    from nlctrl_helpers.widgets._canvas import tick_label_problems

    panel = stability_panels.concepts_panel(backend="image")
    layout = panel._blitter.layout
    full = 0
    for delta in (0.01, 0.05, 0.2, 0.5, 0.75, 1.0, 0.3, 0.05):
        panel.set(delta=delta)
        assert panel.ok, panel.status
        full += panel.last_timing["full"]
        x0, x1 = panel.fig.axes[0].get_xlim()
        assert x0 < -delta and delta < x1  # the start circle is in view
        assert 2 * delta > 0.25 * (x1 - x0)  # and fills the view, not a corner of it
        assert tick_label_problems(panel.fig) == [], delta
    assert full >= 5  # the plane followed delta up and down
    assert layout.layouts < panel.full_draws  # some rescales kept the layout
    panel.close()
