import numpy as np
import pytest
import sympy as sp
from matplotlib.colors import to_hex

from nlctrl_helpers.core.systems import Parameter
from nlctrl_helpers.course.nb05_backstepping.backstepping import (
    NOTES_X0,
    backstep_chain,
    saturate,
    toy_design,
)
from nlctrl_helpers.course.nb05_backstepping.backstepping_panels import (
    response_panel,
    saturation_panel,
)
from nlctrl_helpers.course.nb05_backstepping.ode_checks import escape_time

RANGES = [(-2.5, 2.5), (-15.0, 15.0)]


@pytest.fixture(scope="module")
def design():
    return toy_design()


def test_toy_panel_draws_the_exact_response(design):
    panel = response_panel(design, x0_ranges=RANGES, backend="image")
    assert panel.ok and sorted(panel.values) == ["eta0", "k1", "k2", "xi0"]
    assert panel.values == {"k1": 5.0, "k2": 5.0, "xi0": 1.8, "eta0": 7.4}
    nu_before = panel.artists["nu"].get_ydata().copy()
    panel.set(k1=0.5)
    assert panel.ok and panel.status.startswith("peak |nu| = ")
    t, xi = panel.artists["xi"].get_data()
    exact = design.exact_response(NOTES_X0, t, {"k1": 0.5, "k2": 5.0})
    assert np.max(np.abs(xi - exact[0])) < 1e-4
    nu_after = panel.artists["nu"].get_ydata()
    assert np.abs(nu_after).max() > 1.5 * np.abs(nu_before).max()  # the peak effort doubles
    panel.close()


def test_toy_panel_initial_state_sliders(design):
    panel = response_panel(design, x0_ranges=RANGES, backend="image")
    panel.set(xi0=-1.0, eta0=0.0)
    assert panel.ok
    assert panel.artists["xi"].get_ydata()[0] == pytest.approx(-1.0)
    assert panel.artists["eta"].get_ydata()[0] == pytest.approx(0.0)
    z0 = 0.0 + 1.0 + np.sin(-1.0) - 5.0  # eta + xi^4 + sin(xi) + k1 xi at (-1, 0)
    assert panel.artists["z"].get_ydata()[0] == pytest.approx(z0)
    with pytest.raises(ValueError, match="xi0 must be in"):
        panel.set(xi0=3.0)
    panel.close()


def test_panel_without_initial_state_sliders_and_bad_ranges(design):
    panel = response_panel(design, backend="image")
    assert sorted(panel.values) == ["k1", "k2"]
    panel.close()
    with pytest.raises(ValueError, match="x0_ranges must give one"):
        response_panel(design, x0_ranges=[(-1.0, 1.0)], backend="image")
    with pytest.raises(ValueError, match="x0 must have shape"):
        response_panel(design, x0=[1.0], backend="image")


def test_chain_panel_redraws_the_control():
    x1, x2, x3, u = sp.symbols("x1 x2 x3 u", real=True)
    chain = backstep_chain([x1**2, sp.sin(x1) * x2, 0], [x1, x2, x3], u)
    x0 = [0.8, -0.5, 0.3]
    panel = response_panel(chain, x0, 4.0, backend="image")
    assert sorted(panel.values) == ["k1", "k2", "k3"]
    before = panel.artists["u"].get_ydata().copy()
    panel.set(k3=1.0)
    assert panel.ok and not np.allclose(before, panel.artists["u"].get_ydata())
    t, x1_line = panel.artists["x1"].get_data()
    exact = chain.exact_response(x0, t, {"k1": 5.0, "k2": 5.0, "k3": 1.0})
    assert np.max(np.abs(x1_line - exact[0])) < 1e-5
    panel.close()


def test_saturation_panel_shows_escape_below_the_peak_effort(design):
    panel = saturation_panel(design, backend="image")
    assert panel.ok and panel.status.startswith("converges")  # 800 > peak 764
    assert not panel.artists["escape"].get_visible()
    panel.set(u_max=300.0)
    assert panel.ok and panel.status.startswith("escaped at t = ")
    assert panel.artists["escape"].get_visible()
    t_esc = panel.artists["escape"].get_xdata()[0]
    # the limited control only delays the open-loop escape (nu = 0 escapes at 0.0442 s)
    assert escape_time(lambda s: s**4 + np.sin(s) + 7.4, 1.8) < t_esc < 0.1
    assert np.nanmax(np.abs(panel.artists["nu"].get_ydata())) <= 300.0 + 1e-9
    panel.set(u_max=2000.0)
    assert panel.status.startswith("converges") and not panel.artists["escape"].get_visible()
    panel.close()


def test_home_ranges_keep_common_gain_moves_on_the_blit_path(design):
    homes = [(-400.0, 20.0), (-5.0, 60.0), (-1600.0, 600.0)]
    panel = response_panel(design, x0_ranges=RANGES, ylims=homes, backend="image")
    lims = [ax.get_ylim() for ax in panel.fig.axes]
    for (low, high), (home_low, home_high) in zip(lims, homes, strict=True):
        assert low <= home_low and high >= home_high  # the view contains the home range
    for move in [{"k1": 0.5}, {"k1": 5.0, "k2": 0.5}, {"k2": 5.0}, {"xi0": 0.5, "eta0": 0.0}]:
        panel.set(**move)
        assert panel.ok and panel.last_timing["full"] is False, move
    assert [ax.get_ylim() for ax in panel.fig.axes] == lims
    panel.set(xi0=1.8, eta0=7.4, k1=0.1)  # eta leaves the home range: the view widens
    assert panel.ok and panel.last_timing["full"] is True
    assert panel.fig.axes[0].get_ylim()[0] < lims[0][0]
    panel.set(k1=5.0)  # back inside: the view shrinks back to the home range
    assert panel.fig.axes[0].get_ylim() == pytest.approx(lims[0])
    colors = [to_hex(panel.artists[n].get_color()) for n in ("xi", "eta")]
    assert colors == ["#1f77b4", "#ff7f0e"]  # the invisible home lines take no colour
    panel.close()


def test_home_ranges_are_validated(design):
    with pytest.raises(ValueError, match="three entries"):
        response_panel(design, ylims=[(0.0, 1.0)], backend="image")
    with pytest.raises(ValueError, match=r"ylims\[1\]: low"):
        response_panel(design, ylims=[None, (1.0, 0.0), None], backend="image")


def test_saturation_panel_reuses_a_given_system(design):
    u_max = sp.Symbol("u_max", positive=True)
    law = saturate(design.closed_loop().subs({"k1": 5.0, "k2": 5.0}).outputs["nu"], u_max)
    limit = Parameter(u_max, 800.0, 50.0, 2000.0, step=50.0)
    system = design.open_loop().close_loop({design.nu: law}, params=[limit])
    panel = saturation_panel(design, system=system, backend="image")
    assert panel.ok and panel.status.startswith("converges")
    assert panel.controls["u_max"].step == 50.0  # the slider is the system's parameter
    panel.set(u_max=300.0)
    assert panel.status.startswith("escaped at t = ")
    panel.close()
    with pytest.raises(ValueError, match="is named 'limit'"):
        saturation_panel(design, system=system, u_max=Parameter("limit", 1.0, 0.0, 2.0))
    with pytest.raises(ValueError, match="exactly one parameter"):
        saturation_panel(design, system=design.closed_loop(), backend="image")
