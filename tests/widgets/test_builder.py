import numpy as np
import pytest
from matplotlib.figure import Figure

from nlctrl_helpers.widgets.builder import lines, panel_from
from nlctrl_helpers.widgets.panels import Panel

T = np.linspace(0.0, 2.0, 101)
PARAMS = {"w": (1.0, 0.5, 5.0, 0.5)}


def sine_update(values, art):
    art["sin"].set_ydata(np.sin(values["w"] * T))
    return f"w = {values['w']:g}"


def test_lines_are_keyed_by_label_in_order_with_zero_data():
    ax = Figure().add_subplot()
    art = lines(ax, ["b", "a", "c"], T, color="k")
    assert list(art) == ["b", "a", "c"]
    assert [line.get_label() for line in art.values()] == ["b", "a", "c"]
    assert all(np.array_equal(line.get_xdata(), T) for line in art.values())
    assert all(not line.get_ydata().any() for line in art.values())
    assert {line.get_color() for line in art.values()} == {"k"}
    assert lines(ax, ["e"])["e"].get_xdata().size == 0


def test_panel_from_returns_a_working_panel_with_draws_artists():
    seen = {}

    def draw(ax):
        seen["ax"] = ax
        return lines(ax, ["sin"], T)

    panel = panel_from(PARAMS, draw, sine_update, backend="image", title="Sine")
    assert isinstance(panel, Panel)
    assert panel.fig.axes == [seen["ax"]]
    assert list(panel.artists) == ["sin"]
    assert panel.ok and panel.status == "w = 1"
    panel.set(w=3.0)
    np.testing.assert_allclose(panel.artists["sin"].get_ydata(), np.sin(3.0 * T))
    assert panel.status == "w = 3"
    assert "Sine" in panel.widget.children[0].value
    panel.close()


def test_axes_descriptions_are_applied_before_draw_grid_and_legend_after():
    state = {}

    def draw(ax1, ax2):
        # the properties are already set when draw runs; no legend exists yet
        state["before"] = (ax1.get_xlabel(), ax2.get_yscale(), ax1.get_legend())
        art = lines(ax1, ["x", "y"], T)
        art["e"] = ax2.plot(T, 1.0 + T, label="e")[0]
        return art

    def update(values, art):
        art["x"].set_ydata(values["w"] * T)

    axes = [
        dict(xlabel="t [s]", ylim=(-1.0, 11.0), grid=True, legend=dict(loc="upper left")),
        dict(yscale="log", title="error", legend=True, grid=dict(which="both", alpha=0.5)),
    ]
    panel = panel_from(PARAMS, draw, update, axes=axes, backend="image")
    ax1, ax2 = panel.fig.axes
    assert state["before"] == ("t [s]", "log", None)
    assert ax1.get_ylim() == (-1.0, 11.0)
    assert ax2.get_title() == "error"
    assert [t.get_text() for t in ax1.get_legend().get_texts()] == ["x", "y"]
    legend, box = ax1.get_legend().get_window_extent(), ax1.get_window_extent()
    assert legend.x0 - box.x0 < box.width / 4 and box.y1 - legend.y1 < box.height / 4  # upper left
    assert ax2.get_legend().get_texts()[0].get_fontsize() < ax1.xaxis.label.get_fontsize()
    assert ax1.xaxis.get_gridlines()[0].get_visible()
    assert ax2.xaxis.get_gridlines()[0].get_alpha() == 0.5
    # the same axes in the same place as fig.subplots(1, 2) makes them
    reference = Figure().subplots(1, 2)
    for made, ref in zip(panel.fig.axes, reference, strict=True):
        assert made.get_subplotspec().get_geometry() == ref.get_subplotspec().get_geometry()
    panel.close()


def test_legends_outside_are_off_every_axes():
    # "right" and "above": the legend's box lies outside its axes, whatever the data
    def draw(ax1, ax2):
        return {**lines(ax1, ["x", "y"], T), **lines(ax2, ["e"], T)}

    axes = [dict(legend="above"), dict(title="error", legend="right")]
    panel = panel_from(PARAMS, draw, lambda v, a: None, axes=axes, backend="image")
    panel.fig.canvas.draw()
    ax1, ax2 = panel.fig.axes
    above, right = ax1.get_legend().get_window_extent(), ax2.get_legend().get_window_extent()
    assert above.y0 >= ax1.get_window_extent().y1  # above ax1, one row (x and y side by side)
    assert above.height < 1.5 * right.height and len(ax1.get_legend().get_texts()) == 2
    assert right.x0 >= ax2.get_window_extent().x1  # right of ax2
    assert right.x1 <= panel.fig.bbox.x1 + 1 and above.y1 <= panel.fig.bbox.y1 + 1  # on the figure
    panel.close()


def test_subplots_keywords_reach_fig_subplots():
    panel = panel_from(
        PARAMS,
        lambda a, b, c: {"line": c.plot(T, T)[0]},
        lambda v, art: art["line"].set_ydata(v["w"] * T),
        axes=[{}, {}, dict(xlabel="t [s]")],
        subplots=dict(nrows=3, sharex=True),
        backend="image",
    )
    top, middle, bottom = panel.fig.axes
    assert [ax.get_subplotspec().rowspan.start for ax in panel.fig.axes] == [0, 1, 2]
    assert top.get_shared_x_axes().joined(top, bottom)
    assert not middle.get_xlabel() and bottom.get_xlabel() == "t [s]"
    assert not middle.xaxis.get_gridlines()[0].get_visible()  # no grid unless asked
    assert middle.get_legend() is None  # no legend unless asked
    panel.close()


def test_axes_none_gives_draw_the_figure():
    def draw(fig):
        ax = fig.add_subplot(projection="polar")
        return ax.plot([0.0, 1.0], [0.0, 1.0])[0]

    panel = panel_from(PARAMS, draw, lambda v, line: None, axes=None, backend="image")
    assert panel.fig.axes[0].name == "polar"
    assert panel.artists in panel.fig.axes[0].lines
    panel.close()


def test_panel_keywords_pass_through():
    panel = panel_from(
        PARAMS,
        lambda ax: lines(ax, ["sin"], T),
        lambda v, art, progress: progress(1.0),
        choices={"flag": False},
        live=False,
        run_on_start=False,
        figsize=(4.0, 2.0),
        dpi=50,
        layout=None,
        backend="image",
    )
    assert panel.run_button is not None and set(panel.controls) == {"w", "flag"}
    assert tuple(panel.fig.get_size_inches()) == (4.0, 2.0) and panel.fig.dpi == 50
    assert panel.fig.get_layout_engine() is None
    panel.close()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(draw="not callable"), "draw must be callable"),
        (dict(axes=[]), "axes must describe at least one subplot"),
        (dict(axes=None, subplots=dict(nrows=2)), "subplots needs axes"),
        (dict(axes=["xlabel"]), r"axes\[0\] must be a dict"),
        (dict(axes=[{}, {}, {}], subplots=dict(nrows=2, ncols=2)), "describes 3 subplots"),
        (dict(axes=[dict(colour="red")]), "colour"),
        (dict(axes=[dict(legend="below")]), r"axes\[0\]\['legend'\] must be True, .* 'right'"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    args = dict(draw=lambda *axes: axes[0].plot(T, T)[0], axes=({},))
    args.update(kwargs)
    with pytest.raises((ValueError, AttributeError), match=message):
        panel_from(PARAMS, args.pop("draw"), lambda v, a: None, backend="image", **args)
